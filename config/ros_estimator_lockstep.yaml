# The loop on what a car can measure, in lockstep (deterministic; closed_loop estimator,
# scripts/main estimator): plant_sim with its sensors, state_estimator on them, controller
# on the estimate (-r polode/state:=polode/state_estimate).  config/ros_estimator.yaml runs
# the same three nodes in realtime until stopped.
/**/plant_sim:
  ros__parameters:
    model: half_car_dass
    sensors: sensors
    sensor_seed: 1
    inputs_on: topics                  # the estimator takes the force from its topic
    timing_mode: lockstep
    use_sim_time: true
    step: 0.001
    control_period: 0.005
    duration: 3.0
    excitation_amplitude: 2000.0
/**/state_estimator:
  ros__parameters:
    model: half_car_dass
    sensors: sensors
    filter: ekf
    timing_mode: lockstep
    state_qos: reliable
    use_sim_time: true
    prior_sigma_q: 1.0e-4              # the plant starts from the model at rest: a known start
    prior_sigma_qdot: 1.0e-3           # (a wide prior's first updates move the estimate
                                       # further than its velocities allow, which the
                                       # controller refuses as a jump)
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
    window: [0.0, 1.0e+9]
