# ROS 2 parameters of the paper's controlled DASS (successive-linearization LQR in [5, 15] s)
/**/plant_sim:
  ros__parameters:
    model: half_car_dass
    timing_mode: lockstep
    use_sim_time: true                 # lockstep: the plant's simulated time on /clock
    step: 0.001
    control_period: 0.005
    duration: 15.0
    excitation_amplitude: 2000.0
/**/controller:
  ros__parameters:
    use_sim_time: true
    state_qos: reliable
    model: half_car_dass
    controller_type: lqr
    q_state_names: [phi, phi_dot]
    q_weights: [1.0e+4, 400.0]
    r_weight: 1.0
    riccati: care_warm
    window: [5.0, 15.0]
