# ROS 2 parameters of the paper's controlled DASS in realtime (wall clock, ROS-time stamps,
# sensor-data QoS for the state): the nodes' defaults, written out, with the controller
# acting from 5 s of plant time on.  The fault runs and the benchmark start from this file.
/**/plant_sim:
  ros__parameters:
    model: half_car_dass
    timing_mode: realtime
    step: 0.001
    control_period: 0.005
    excitation_amplitude: 2000.0
/**/controller:
  ros__parameters:
    model: half_car_dass
    controller_type: lqr
    state_qos: sensor_data
    q_state_names: [phi, phi_dot]
    q_weights: [1.0e+4, 400.0]
    r_weight: 1.0
    riccati: care_warm
    window: [5.0, 1.0e+9]
