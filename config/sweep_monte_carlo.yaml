# A Monte Carlo of the test track (python -m polode_ros.study sweep sweep_monte_carlo): the
# paper's LQR against passive max and the best baseline over rough roads at two speeds and
# ten seeds each, a car body 15 % lighter to 15 % heavier and dampers behind 0-20 ms of lag;
# 240 Latin-hypercube draws of that product.
model: half_car_dass_tires
track: study_track
step: 0.001
control_period: 0.005
settle: 2.0
controllers:
  passive max: {type: passive, u: max}
  SH-ADD: {type: sh_add}
  polode LQR: {type: lqr, q_weights: {phi: 1.0e+4, phi_dot: 400.0, y_G_dot: 400.0},
               r_weight: 1.0, riccati: care_warm}
scenarios:
  - {roads: {class: [C, D], speed_kmh: [50, 100], seed: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]},
     duration: 6.0}
parameters:
  mass_scale: [0.85, 0.9, 0.95, 1.0, 1.05, 1.1, 1.15]
  actuator_tau: [0.0, 0.005, 0.01, 0.02]
plan: {kind: lhs, n: 240, seed: 11}
