# ROS 2 parameters of MDSS_4D: all four dampers controlled in [1, 50] kN s/m from 5 s; before
# that the plant holds the lower dampers at 1e8 N s/m (the paper's DASS emulation), as the
# offline study does.  (With exact constraints the MDSS_4D leaves its range after ~3 s of
# control: docs/engine.md, "Physics worth knowing".)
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
    hold_damping: [1.0e+8, 1.0e+8, 0.0, 0.0]
    hold_until: 5.0
    on_divergence: hold                # where it leaves its range, it stays there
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
    window: [5.0, 15.0]
