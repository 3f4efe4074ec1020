# The loop on what a car can measure: plant_sim with its sensors (config/sensors.yaml),
# state_estimator on them and controller on the estimate, realtime, until stopped.
#   ros2 run polode_ros plant_sim --ros-args --params-file config/ros_estimator.yaml
#   ros2 run polode_ros state_estimator --ros-args --params-file config/ros_estimator.yaml
#   ros2 run polode_ros controller --ros-args --params-file config/ros_estimator.yaml \
#       -r polode/state:=polode/state_estimate
/**/plant_sim:
  ros__parameters:
    model: half_car_dass
    sensors: sensors
    inputs_on: topics                  # the estimator takes the force from its topic
/**/state_estimator:
  ros__parameters:
    model: half_car_dass
    sensors: sensors
    filter: ekf
    publish_on: external_force         # an estimate at the plant's tick, which it answers
/**/controller:
  ros__parameters:
    model: half_car_dass
