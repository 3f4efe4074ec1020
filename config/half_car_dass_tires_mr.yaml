# The test-track DASS on tires (half_car_dass_tires.yaml) with MR dampers for its two tunable
# dampers: everything else is the base file's.
# Damper: the modified Bouc-Wen model of Spencer et al. (1997), parameter set spencer_1997
# of mr_dampers.yaml, driven by a coil current of 0-2 A (the source's 0-2.25 V driver:
# 1.125 V/A) through a coil lag of 10 ms (the issue's 5-20 ms).  Scaled to the base model's
# damper bounds [1, 50] kN s/m: the equivalent damping under a 2 cm, 1.5 Hz stroke
# (0.19 m/s peak) is 1 kN s/m at 0 A and 50 kN s/m at 2 A, from
#   python -m polode_ros.simulation.mr_scaling --bounds 1000 50000 --i-max 2.0 \
#       --volts-per-ampere 1.125 --amplitude 0.02 --frequency 1.5
# (test_mr_damper.py checks these numbers against that fit).  The source's damper spans
# 2.4-8.0 kN s/m (3.3:1) under its own 1.5 cm, 2.5 Hz test; the paper's bounds ask 50:1, so
# the field terms are scaled 148 times as much as the field-free ones (58.5 against
# 0.395): an idealized MR damper with the source's shape of loop, not a catalogue part.
name: half_car_dass_tires_mr
base: half_car_dass_tires
dampers:                         # the command is the coil current, A
  - {name: u_L, between: [B_L, P_L], type: mr_damper, nominal: 0.0, bounds: [0.0, 2.0],
     time_constant: 0.01, bouc_wen: spencer_1997, volts_per_ampere: 1.125,
     scale: [0.395474799, 58.4679461]}
  - {name: u_R, between: [B_R, P_R], type: mr_damper, nominal: 0.0, bounds: [0.0, 2.0],
     time_constant: 0.01, bouc_wen: spencer_1997, volts_per_ampere: 1.125,
     scale: [0.395474799, 58.4679461]}
