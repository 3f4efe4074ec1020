# MDSS with its lower tunable dampers (LTDs) locked at 1e8 N s/m -- the paper's way of making
# the MDSS emulate the DASS (§4.1.2) -- and the upper ones (UTDs) at c0; same force as the
# free case at this model's damped roll frequency.  Exercises the stiff end of the damping
# range; it is the 15 s MDSS run of the performance figures.
name: mdss_locked
model: half_car_mdss.yaml
duration: 15.0
step: 0.001
record_every: 1
damping: {u_L1: 1.0e+8, u_R1: 1.0e+8}
excitation:
  force: F
  kind: sine
  amplitude: 2000.0
  frequency: roll
