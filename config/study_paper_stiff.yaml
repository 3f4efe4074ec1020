# The §4.2 comparison on half_car_mdss_stiff: the MDSS with a spring of 1.5 k* in parallel
# with each tunable damper, which makes it statically stable (`study stability`).  The two-
# and four-damper successive-linearization LQR against the passive bounds, everything else
# as study_paper.yaml: F = 2 sin(2 pi f t) kN at G at the DASS's damped roll frequency, 15 s,
# control in [5, 15] s at 200 Hz, the same weights and cost yardstick.
#   python -m polode_ros.study paper --study study_paper_stiff --out results/paper_stiff
duration: 15.0
step: 0.001
control_period: 0.005
window: [5.0, 15.0]
excitation:
  amplitude: 2000.0
  frequency_from: half_car_dass
cost:
  q_weights: &q_mdss {phi: 1.0e+4, phi_dot: 400.0, x_G_dot: 400.0, y_G_dot: 400.0}
  r_weight: 1.0
lqr_mdss: &lqr_mdss
  type: lqr
  q_weights: *q_mdss
  r_weight: 1.0
  riccati: care_warm
  reference_hold: [x_G, y_G]       # eq. 88
locked: &locked {u_L1: [1.0e+8, 1.0e+8], u_R1: [1.0e+8, 1.0e+8]}
scenarios:
  - {name: "stiff free (c0)", model: half_car_mdss_stiff, controller: {type: passive, u: nominal}}
  - name: stiff MDSS_2D, successive LQR
    model: half_car_mdss_stiff
    controller: {<<: *lqr_mdss, bounds: *locked}
  - name: stiff MDSS_2D passive u_min
    model: half_car_mdss_stiff
    controller: {type: passive, u: min, bounds: *locked}
  - name: stiff MDSS_2D passive u_max
    model: half_car_mdss_stiff
    controller: {type: passive, u: max, bounds: *locked}
  - {name: "stiff MDSS_4D, successive LQR", model: half_car_mdss_stiff, controller: *lqr_mdss}
  - name: stiff MDSS_4D passive u_min
    model: half_car_mdss_stiff
    controller: {type: passive, u: min}
  - name: stiff MDSS_4D passive u_max
    model: half_car_mdss_stiff
    controller: {type: passive, u: max}
