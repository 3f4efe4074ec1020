# The paper's §3 study: polode tracking with 4 and 8 tunable sliders (`study polode`).
# The reference pendulum (Fig. 6) and the load (Fig. 7); the paper gives l = 0.5 m, m = 1 kg,
# a = 0.75 m, b = 0.5 m and T-bar = 5 s; the rest is chosen here:
# - pivot P = (0, 1.5) m: the pendulum hangs towards the origin, so the pull F towards the
#   origin acts like gravity in a central field (P at the origin would give it no moment);
# - F = 4 N; the pendulum starts at the bottom, theta = 0, with theta_dot = 1.5 rad/s (a swing
#   of about +-0.5 rad, period about 2 s: 2.5 swings in T-bar);
# - the body starts on the target (x0 = x_r(0)).
models: {4: polode_4d, 8: polode_8d}
duration: 5.0             # T-bar, s (eq. 41)
step: 0.001               # integrator step, s
control_period: 0.001     # s
pendulum:
  length: 0.5
  pivot: [0.0, 1.5]
  force: 4.0              # N; must equal the tension of the models' `pull` spring
  theta0: 0.0
  omega0: 1.5
controller:               # the same SuccessiveLQR as the half car, tracking x_r(t)
  q_weights: {x_G: 1000.0, y_G: 1000.0, phi: 1000.0,
              x_G_dot: 1000.0, y_G_dot: 1000.0, phi_dot: 1000.0}
  r_weight: 10.0
  riccati: care_warm
  reference_control: bounded   # admissible u_r by bounded least squares (A.4 with U)
  reference_at: measured       # Theta, Phi of A.4 at the measured state
  stroke_velocity_min: 1.0e-6
