# The test track: every controller on every scenario, on the DASS with tires.
# Weights of the LQRs: Bryson's rule as in study_paper.yaml (roll 0.01 rad, rates 0.05 rad/s
# or m/s), plus the body's heave rate for comfort; chosen once, not tuned to any result.
model: half_car_dass_tires
step: 0.001                # plant integrator step, s
control_period: 0.005      # 200 Hz
settle: 2.0                # s left out of every figure (the ISO filters settle from rest)
reference: passive max     # the table gives each figure relative to this controller's
controllers:
  passive min: {type: passive, u: min}
  passive max: {type: passive, u: max}
  skyhook: {type: skyhook, mode: on_off, c_sky: 2.0e+4}
  groundhook: {type: groundhook}
  ADD: {type: add}
  SH-ADD: {type: sh_add}
  clipped LQR: {type: clipped_lqr, q_weights: {phi: 1.0e+4, phi_dot: 400.0, y_G_dot: 400.0}}
  polode LQR: {type: lqr, q_weights: {phi: 1.0e+4, phi_dot: 400.0, y_G_dot: 400.0},
               r_weight: 1.0, riccati: care_warm}
scenarios:
  - {name: road B 50, road: {class: B, speed_kmh: 50, seed: 1}, duration: 10.0}
  - {name: road C 50, road: {class: C, speed_kmh: 50, seed: 2}, duration: 10.0}
  - {name: road D 50, road: {class: D, speed_kmh: 50, seed: 3}, duration: 10.0}
  - {name: road B 100, road: {class: B, speed_kmh: 100, seed: 4}, duration: 10.0}
  - {name: road C 100, road: {class: C, speed_kmh: 100, seed: 5}, duration: 10.0}
  - {name: road D 100, road: {class: D, speed_kmh: 100, seed: 6}, duration: 10.0}
  - {name: bump, event: {kind: bump, track: left, height: 0.05, length: 0.5, at: 25.0},
     speed_kmh: 40, duration: 5.0}
  # The paper's DASS is soft in roll and sway (0.71 Hz; 0.03 rad of roll per 0.1 g
  # steady, a wheel tilting 0.6 rad about its contact patch at 0.1 g): the standard
  # amplitudes drive it out of its range under every controller, and the track reports
  # how long each holds.  The "gentle" variants are the same shapes at what it can take.
  - {name: lane change 60, manoeuvre: {kind: double_lane_change, speed_kmh: 60.0,
                                       lead_in: 2.5}}
  - {name: lane change 80, manoeuvre: {kind: double_lane_change, speed_kmh: 80.0,
                                       lead_in: 2.5}}
  - {name: lane change 60 gentle, manoeuvre: {kind: double_lane_change, speed_kmh: 60.0,
                                              mu: 0.05, lead_in: 2.5}}
  - {name: step steer, manoeuvre: {kind: step_steer, a_ss: 4.0, start: 2.5, duration: 6.0}}
  - {name: step steer gentle, manoeuvre: {kind: step_steer, a_ss: 0.5, start: 2.5,
                                          duration: 6.0}}
  - {name: sine sweep gentle, manoeuvre: {kind: sine_sweep, amplitude: 0.3, f0: 0.1, f1: 3.0,
                                          duration: 30.0}}
  - {name: paper, force: {amplitude: 2000.0, frequency_hz: 0.71}, duration: 15.0}
quick: [road C 50, bump, lane change 60 gentle, paper]     # `study track --quick`
