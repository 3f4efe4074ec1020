# The paper's §4.2 comparison, and the baselines a user would pick instead.
# Every controlled case runs the same force, F = 2 sin(2 pi f t) kN at G with f the DASS's
# own damped roll frequency at c0 (the paper excites at f_n^roll), for 15 s; controllers act
# in [5, 15] s.  Weights: Bryson's rule, chosen once, not tuned to any result -- roll 0.01
# rad, rates 0.05 rad/s or m/s, and the scaled damping u/u_max weighted 1.
duration: 15.0
step: 0.001                # plant integrator step, s
control_period: 0.005      # 200 Hz: inside the 5-15 ms an MR damper needs to respond
window: [5.0, 15.0]
excitation:
  amplitude: 2000.0
  frequency_from: half_car_dass    # its damped roll frequency at nominal damping
cost:                      # the common yardstick of the table (same for all cases)
  q_weights: &q_mdss {phi: 1.0e+4, phi_dot: 400.0, x_G_dot: 400.0, y_G_dot: 400.0}
  r_weight: 1.0
lqr_dass: &lqr_dass
  type: lqr
  q_weights: {phi: 1.0e+4, phi_dot: 400.0}
  r_weight: 1.0
  riccati: care_warm
lqr_mdss: &lqr_mdss
  type: lqr
  q_weights: *q_mdss
  r_weight: 1.0
  riccati: care_warm
  reference_hold: [x_G, y_G]       # eq. 88
# The MDSS stands only while its lower dampers resist the sway its preloaded springs and
# wheels drive (docs/engine.md: "Physics worth knowing"); before the window it runs as the paper's
# MDSS emulating the DASS: lower dampers locked at 1e8 N s/m, upper ones at c0.
mdss_locked: &mdss_locked {u_L1: 1.0e+8, u_R1: 1.0e+8}
scenarios:
  - name: free
    model: half_car_dass
    controller: {type: passive, u: nominal}
  - name: DASS
    model: half_car_dass
    controller: *lqr_dass
  - name: MDSS_2D
    model: half_car_mdss
    controller:
      <<: *lqr_mdss
      bounds: {u_L1: [1.0e+8, 1.0e+8], u_R1: [1.0e+8, 1.0e+8]}
  - name: MDSS_4D
    model: half_car_mdss
    pre_damping: *mdss_locked
    controller: *lqr_mdss
  # baselines on the DASS
  - {name: DASS passive u_max, model: half_car_dass, controller: {type: passive, u: max}}
  - {name: DASS skyhook on-off, model: half_car_dass,
     controller: {type: skyhook, mode: on_off, c_sky: 2.0e+4}}
  - {name: DASS skyhook continuous, model: half_car_dass,
     controller: {type: skyhook, mode: continuous, c_sky: 2.0e+4}}
  - {name: DASS clipped LQR, model: half_car_dass,
     controller: {type: clipped_lqr, q_weights: {phi: 1.0e+4, phi_dot: 400.0}}}
  # baselines on the MDSS with its lower dampers locked (the MDSS_2D configuration)
  - name: MDSS_2D passive u_max
    model: half_car_mdss
    controller: {type: passive, u: max, bounds: {u_L1: [1.0e+8, 1.0e+8], u_R1: [1.0e+8, 1.0e+8]}}
  - name: MDSS_2D skyhook on-off
    model: half_car_mdss
    controller: {type: skyhook, mode: on_off, c_sky: 2.0e+4,
                 bounds: {u_L1: [1.0e+8, 1.0e+8], u_R1: [1.0e+8, 1.0e+8]}}
  - name: MDSS_2D clipped LQR
    model: half_car_mdss
    controller: {type: clipped_lqr, q_weights: *q_mdss,
                 bounds: {u_L1: [1.0e+8, 1.0e+8], u_R1: [1.0e+8, 1.0e+8]}}
  # all four dampers within [1, 50] kN s/m, passively at their stiffest
  - name: MDSS_4D passive u_max
    model: half_car_mdss
    pre_damping: *mdss_locked
    controller: {type: passive, u: max}
