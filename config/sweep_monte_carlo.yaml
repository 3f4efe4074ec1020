# A Monte Carlo of the test track (python -m polode_ros.study sweep sweep_monte_carlo): the
# paper's LQR against passive max and the best baseline, each on the same 80 draws of a
# Latin hypercube over rough roads (classes C and D, 50 and 100 km/h, ten seeds), a car
# body 15 % lighter to 15 % heavier, top mounts 5 cm in or out, the dampers' upper bound
# and 0-20 ms of actuator lag: 240 cases.  The controllers model the nominal car.
model: half_car_dass_tires
track: study_track
step: 0.001
control_period: 0.005
settle: 2.0
paper: polode LQR
reference: passive max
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
  mount_b: [[-0.43, 1.0], [-0.48, 1.0], [-0.53, 1.0]]
  damper_bounds: [[1000.0, 30000.0], [1000.0, 40000.0], [1000.0, 50000.0]]
  actuator_tau: [0.0, 0.005, 0.01, 0.02]
plan: {kind: lhs, n: 80, seed: 11}
