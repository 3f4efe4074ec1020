# The general 3D method's cases (python -m polode_ros.study general3d [--case NAME]):
# each model released from its reference pose with an initial velocity (v_G in world
# axes, omega in body axes), the dampers at their nominal coefficients.
step: 0.001
cases:
  elemental_planar:
    model: spatial_elemental_planar
    duration: 3.0
    v_g: [0.05, 0.0, 0.0]
    omega: [0.0, 0.0, 0.4]
  hexapod:
    model: spatial_hexapod
    duration: 3.0
    v_g: [0.05, 0.02, 0.0]
    omega: [0.3, -0.2, 0.1]
  car_body_8:
    # a combined roll-and-pitch excitation: a harmonic torque about x and y at the body's
    # roll-pitch frequency, the paper's LQR against passive max
    model: spatial_car_body_8
    duration: 6.0
    control_period: 0.005
    loads:
      torque: {amplitude: [1500.0, 2500.0, 0.0], frequency_hz: 1.2}
    controllers:
      passive max: {type: passive, u: max}
      skyhook: {type: skyhook}
      polode LQR: {type: lqr, q_weights: {phi: 1.0e+6, theta: 1.0e+6, phi_dot: 4.0e+4,
                                          theta_dot: 4.0e+4}, r_weight: 1.0,
                   riccati: care_warm}
  car_body_8_axis:
    # the body driven to swing about a target axis (roll and pitch together): a line along
    # (1, 0.6, 0) 0.9 m above the wheel centres (0.35 m above G); the same torque supplies
    # the energy, the LQR tracks the swing about that line (the screw axis's position), the
    # passive and skyhook runs show where the axis is without it
    model: spatial_car_body_8
    duration: 6.0
    control_period: 0.005
    loads:
      torque: {amplitude: [1500.0, 900.0, 0.0], frequency_hz: 1.2}
    axis_reference: {point: [0.0, 0.0, 0.9], direction: [1.0, 0.6, 0.0], amplitude: 0.003,
                     frequency_hz: 1.2}
    controllers:
      passive max: {type: passive, u: max}
      skyhook: {type: skyhook}
      polode LQR: {type: lqr, q_weights: {x_G: 1.0e+6, y_G: 1.0e+6, z_G: 1.0e+6,
                                          phi: 1.0e+6, theta: 1.0e+6, psi: 1.0e+6,
                                          x_G_dot: 1.0e+3, y_G_dot: 1.0e+3,
                                          z_G_dot: 1.0e+3, phi_dot: 1.0e+3,
                                          theta_dot: 1.0e+3, psi_dot: 1.0e+3},
                   r_weight: 1.0, riccati: care_warm}
