# ROS 2 parameters of the MR loop: three processes in lockstep, the DASS on tires with MR
# dampers (half_car_dass_tires_mr.yaml) over one scenario of study_track.yaml (the bump
# under the left wheel at 40 km/h).  The controller keeps the ideal model and commands
# damping; mr_damper_driver turns it into coil currents; the plant takes the currents:
#   ros2 run polode_ros plant_sim --ros-args --params-file config/ros_mr.yaml
#   ros2 run polode_ros mr_damper_driver --ros-args --params-file config/ros_mr.yaml
#   ros2 run polode_ros controller --ros-args --params-file config/ros_mr.yaml
# (scripts/main mr runs the three into a bag and a report.)
/**/plant_sim:
  ros__parameters:
    model: half_car_dass_tires_mr      # actuator mr follows: the plant takes coil currents
    scenario: bump
    timing_mode: lockstep
    use_sim_time: true
    step: 0.00025                      # the default for MR dampers (docs/mr_loop.md: MR dampers)
    control_period: 0.005
/**/mr_damper_driver:
  ros__parameters:
    use_sim_time: true
    model: half_car_dass_tires_mr
    state_qos: reliable
    control_period: 0.005
    compensate_lag: true
/**/controller:
  ros__parameters:
    use_sim_time: true
    state_qos: reliable
    model: half_car_dass_tires
    controller_type: lqr
    q_state_names: [phi, phi_dot, y_G_dot]
    q_weights: [1.0e+4, 400.0, 400.0]
    r_weight: 1.0
    riccati: care_warm
    window: [0.0, 1.0e+9]
    start_subscribers: 1
