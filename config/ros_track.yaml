# ROS 2 parameters of a test-track run: the DASS on tires over one scenario of
# study_track.yaml (here the bump under the left wheel at 40 km/h), lockstep, with the
# track's successive-linearization LQR (its weights: study_track.yaml).  Another scenario:
#   -p "scenario:=lane change 60 gentle"   (any name of config/study_track.yaml)
/**/plant_sim:
  ros__parameters:
    model: half_car_dass_tires
    scenario: bump
    timing_mode: lockstep
    use_sim_time: true                 # lockstep: the plant's simulated time on /clock
    step: 0.001
    control_period: 0.005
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
