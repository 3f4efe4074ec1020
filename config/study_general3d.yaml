# The general 3D method's cases (python -m polode_ros.study general3d [--case NAME]):
# each model released from its reference pose with an initial velocity (v_G in world
# axes, omega in body axes), the dampers at their nominal coefficients.
step: 0.001
cases:
  elemental_planar:
    model: spatial_elemental_planar
    duration: 3.0
    v_g: [0.05, 0.0, 0.0]
    omega: [0.0, 0.0, 0.4]
  hexapod:
    model: spatial_hexapod
    duration: 3.0
    v_g: [0.05, 0.02, 0.0]
    omega: [0.3, -0.2, 0.1]
  car_body_8:
    model: spatial_car_body_8
    duration: 4.0
    v_g: [0.0, 0.0, 0.0]
    omega: [0.3, 0.15, 0.0]      # roll and pitch together
