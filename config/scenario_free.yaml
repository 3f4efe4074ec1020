# The paper's free case (§4.2): DASS, both dampers at c0 = 3593 N s/m, lateral force
# F = 2 sin(2 pi f t) kN at G with f = the model's own damped roll frequency, 15 s.
name: free
model: half_car_dass.yaml
duration: 15.0
step: 0.001
record_every: 1
damping: nominal
excitation:
  force: F
  kind: sine
  amplitude: 2000.0
  frequency: roll
