# A small sweep of the test track (python -m polode_ros.study sweep sweep_example): two
# controllers over road C at two speeds and three seeds, with the car body 10 % lighter or
# heavier and the dampers behind 0 or 20 ms of lag; a Latin hypercube of 32 of those cases.
model: half_car_dass_tires
track: study_track               # named scenarios and the controllers' weights come from it
step: 0.001
control_period: 0.005
settle: 2.0
controllers:
  passive max: {type: passive, u: max}
  SH-ADD: {type: sh_add}
  polode LQR: {type: lqr, q_weights: {phi: 1.0e+4, phi_dot: 400.0, y_G_dot: 400.0},
               r_weight: 1.0, riccati: care_warm}
scenarios:
  - {roads: {class: [C], speed_kmh: [50, 100], seed: [1, 2, 3]}, duration: 6.0}
  - bump
parameters:
  mass_scale: [0.9, 1.0, 1.1]
  actuator_tau: [0.0, 0.02]
plan: {kind: lhs, n: 32, seed: 7}
