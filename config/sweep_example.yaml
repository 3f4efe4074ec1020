# A small sweep of the test track (python -m polode_ros.study sweep sweep_example), the
# runner's benchmark (bench --sweep): the best baseline and the paper's LQR over road C at
# two speeds and two seeds, with the car body 10 % lighter or heavier and the dampers
# behind 0 or 20 ms of lag; every combination, 32 cases.
model: half_car_dass_tires
track: study_track               # named scenarios come from it
step: 0.001
control_period: 0.005
settle: 2.0
controllers:
  SH-ADD: {type: sh_add}
  polode LQR: {type: lqr, q_weights: {phi: 1.0e+4, phi_dot: 400.0, y_G_dot: 400.0},
               r_weight: 1.0, riccati: care_warm}
scenarios:
  - {roads: {class: [C], speed_kmh: [50, 100], seed: [1, 2]}, duration: 6.0}
parameters:
  mass_scale: [0.9, 1.1]
  actuator_tau: [0.0, 0.02]
plan: {kind: product}
