# The car's sensors as plant_sim measures them (polode_ros/simulation/sensors.py): an IMU
# on the car body and a travel sensor on each strut.  sensors_unsprung.yaml adds an
# accelerometer on each wheel carrier (models with tires).  Units: SI (m/s^2, rad/s, m);
# noise_density per sqrt(Hz), bias_walk per sqrt(s); a sensor's rate must be a whole number
# of the plant's integrator steps (1 ms in the shipped params files).
#
# IMU: the accelerometer and gyroscope figures of Bosch's BMA280 and BMG160 as the Bosch
# CISS manual lists them (its section 4.11, sensor description): noise density 120 ug/sqrt(Hz)
# and 0.014 deg/s/sqrt(Hz); zero-g offset +-50 mg and zero-rate offset +-1 deg/s (typical,
# over lifetime: the constant bias draws of bias_sigma); zero-rate offset change 0.015
# deg/s/K.  Ranges and resolutions: the BMA280's +-4 g range at 14 bit (0.488 mg a step)
# and the BMG160's +-125 deg/s at 16 bit (262.4 LSB per deg/s).  Chosen, not from the
# datasheets: the gyroscope's bias walk (the 0.015 deg/s/K over a warm-up of 10 K in an
# hour, taken as a random walk: 0.0025 deg/s/sqrt(s)), the accelerometer's (1e-4 m/s^2
# /sqrt(s), about 0.6 mg in an hour), the 500 Hz rate and the 2 ms latency.
# Strut travel: a contactless ride-height sensor on each damper, 12 bit over 0.25 m of
# travel (61 um a step); its noise (1e-5 m/sqrt(Hz), 0.14 mm at 200 Hz), rate and latency
# are chosen (no ride-height sensor's datasheet was at hand).
# A fault to inject: fails_at (s after the first sample) makes a sensor report with no data
# from then on (none here; test_state_estimator fails the IMU at 1.2 s).
sensors:
  imu:
    kind: imu
    point: G                  # the car body's centre of mass
    rate: 500.0
    latency: 0.002
    dropout: 0.0
    accelerometer:
      noise_density: 1.177e-3   # 120 ug/sqrt(Hz) x 9.80665
      bias: 0.0
      bias_sigma: 0.49          # 50 mg
      bias_walk: 1.0e-4
      quantum: 4.79e-3          # 8 g / 2^14
      limit: 39.23              # 4 g
    gyroscope:
      noise_density: 2.443e-4   # 0.014 deg/s/sqrt(Hz)
      bias: 0.0
      bias_sigma: 0.01745       # 1 deg/s
      bias_walk: 4.36e-5        # 0.0025 deg/s/sqrt(s)
      quantum: 6.65e-5          # 1 / 262.4 deg/s
      limit: 2.182              # 125 deg/s
  strut_travel:
    kind: strut_travel
    rate: 200.0
    latency: 0.001
    dropout: 0.0
    travel:
      noise_density: 1.0e-5
      quantum: 6.1e-5           # 0.25 m / 2^12
      limit: 2.0                # a strut's length is well inside; no clipping in range
