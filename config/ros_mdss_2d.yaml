# ROS 2 parameters of MDSS_2D: lower dampers (LTDs) held at 1e8 N s/m, upper ones controlled
/**/plant_sim:
  ros__parameters:
    model: half_car_mdss
    timing_mode: lockstep
    use_sim_time: true                 # lockstep: the plant's simulated time on /clock
    step: 0.001
    control_period: 0.005
    duration: 15.0
    frequency_model: half_car_dass     # excited at the DASS's damped roll frequency
    excitation_amplitude: 2000.0
    u_min: [1.0e+8, 1.0e+8, 1000.0, 1000.0]
    u_max: [1.0e+8, 1.0e+8, 50000.0, 50000.0]
/**/controller:
  ros__parameters:
    use_sim_time: true
    state_qos: reliable
    model: half_car_mdss
    controller_type: lqr
    q_state_names: [phi, phi_dot, x_G_dot, y_G_dot]
    q_weights: [1.0e+4, 400.0, 400.0, 400.0]
    r_weight: 1.0
    riccati: care_warm
    reference_hold: [x_G, y_G]
    u_min: [1.0e+8, 1.0e+8, 1000.0, 1000.0]
    u_max: [1.0e+8, 1.0e+8, 50000.0, 50000.0]
    window: [5.0, 15.0]
