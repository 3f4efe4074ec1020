# The tests' sweep (test_sweep.py): short bump runs of two controllers, two masses, 12 cases.
model: half_car_dass_tires
track: study_track
step: 0.001
control_period: 0.005
settle: 0.5
controllers:
  passive max: {type: passive, u: max}
  SH-ADD: {type: sh_add}
scenarios:
  - {roads: {class: [C], speed_kmh: [50], seed: [1, 2, 3]}, duration: 1.0}
parameters:
  mass_scale: [0.9, 1.1]
plan: {kind: product}
