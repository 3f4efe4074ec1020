# ROS 2 parameters of the paper's free case: DASS at c0 (both nodes; --ros-args --params-file)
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
    controller_type: passive
    passive_u: nominal
    window: [5.0, 15.0]
