# The wire contract of polode_ros: the single source of truth for every topic's name, type,
# field layout, units, frame, QoS and publisher.  Both nodes and the tests read this file
# (installed to share/polode_ros/msg_defs/).  Standard messages only, so a real MR damper
# driver (e.g. behind a ros2_control forward_command_controller) can take the commands.
version: 1
frame_id: world     # the plane of the mechanism: x lateral, y up, road at y = 0
qos:
  # realtime: the sensor-data profile for what is measured each period (best effort, keep the
  # last few: a late state is worth less than the next one); lockstep: reliable, the loop
  # must not lose a state.  Commands: keep the last one only -- a late command is worthless.
  sensor_data: {reliability: best_effort, durability: volatile, history: keep_last, depth: 5}
  reliable:    {reliability: reliable, durability: volatile, history: keep_last, depth: 10}
  # lockstep: reliable and deep, so that a reader which stalls (a recorder's garbage
  # collection, a busy core) for up to 1000 messages loses none: a writer of depth 10 lost
  # 45 states from a fresh clone's bag in a 0.27 s stall.  Keep-last never blocks the writer.
  # Transient local: a reader matched after a message was written still gets it.  The loop
  # waits for each answer, so one lost message stops it: a fresh clone's estimator loop hung
  # at t = 0 with both estimates in the bag and none at the controller, whose reader the
  # estimator's writer had counted before the controller's side had matched it.
  lockstep:    {reliability: reliable, durability: transient_local, history: keep_last,
                depth: 1000}
  command:     {reliability: reliable, durability: volatile, history: keep_last, depth: 1}
  # command_qos best_effort (both nodes): no acknowledgements, a lost command is the previous
  # one applied over that period (bench --ros-loop measures what it buys)
  command_best_effort: {reliability: best_effort, durability: volatile, history: keep_last,
                        depth: 1}
  diagnostics: {reliability: reliable, durability: volatile, history: keep_last, depth: 10}
  clock:       {reliability: reliable, durability: volatile, history: keep_last, depth: 10}
# The bound inputs (states at the controller, commands and force at the plant and controller)
# drain their reader's queue each turn and act on the bound publisher's newest message only,
# so a late message is never acted on; the queue is deeper than the publisher's so that a
# flood from another publisher must overwrite this many messages before a real one is lost.
bound_reader_depth: 50
# Time base of every stamp.  realtime: the publishing node's clock (ROS time: wall clock,
# or /clock where use_sim_time is true); lockstep: simulated time, which the plant also
# publishes on /clock -- nodes that take it set use_sim_time (config/ros_*.yaml do).
time_base:
  realtime: >-
    ROS time of the node clock, on the plant's period grid (the run's start on the clock plus
    plant time: intervals are whole periods); back on the clock where it lags by more than 0.1 s
  lockstep: simulated plant time (0 at the start of the run), published on /clock
# Names: every polode topic is relative, so `--ros-args -r __ns:=/car2` moves a plant and its
# controller to /car2/polode/...; the root namespace gives /polode/....  /diagnostics and
# /clock are the ROS-wide absolute topics.
# Recording and echo: `ros2 topic echo` and `ros2 bag record` (Jazzy) adapt their QoS to the
# publishers they find, so no override is needed; a subscriber started before the publisher
# should ask for best effort (`--qos-reliability best_effort`) to hear a realtime state.
topics:
  state:
    name: polode/state
    type: sensor_msgs/msg/JointState
    publisher: plant_sim
    qos: {realtime: sensor_data, lockstep: lockstep}
    rate: one message per control period
    layout:
      header.stamp: see time_base (ROS time in realtime, simulated time in lockstep)
      header.frame_id: world
      name: every generalized coordinate of the model, in model order (half car x_G, y_G, phi, chi, psi), then each internal state of its force elements as <element>.<state> (a lagged damper u_L's applied coefficient u_L.c; an MR damper's u_L.z, u_L.e, u_L.i); a controller takes the internal states of its own model and ignores those of a plant's dampers it models as ideal
      position: coordinate values [m for x_G, y_G; rad for angles], then the internal states' values [their units, N s/m for a coefficient]
      velocity: the coordinates' rates [m/s; rad/s], then 0 for each internal state
      effort: >-
        empty; with the plant's inputs_on state (or both) each known input of the same stamp
        is one more entry after those above, named by its key (external_force,
        frame_acceleration; position and velocity 0), and effort holds 0 for every entry but
        these, whose effort is the input's magnitude along the model's direction [N; m/s^2]
  external_force:
    name: polode/external_force
    type: geometry_msgs/msg/WrenchStamped
    publisher: plant_sim
    qos: {realtime: sensor_data, lockstep: lockstep}
    rate: one message per control period, published just before the state of the same stamp
    layout:
      header.stamp: as the state
      header.frame_id: world
      wrench.force: the model's external force (the paper's y) at its point (G) [N]; z = 0
      wrench.torque: zero
  frame_acceleration:
    name: polode/frame_acceleration
    type: geometry_msgs/msg/AccelStamped
    publisher: plant_sim (models with a frame_acceleration force only)
    qos: {realtime: sensor_data, lockstep: lockstep}
    rate: one message per control period, published just before the state of the same stamp
    layout:
      header.stamp: as the state
      header.frame_id: world
      accel.linear: the road frame's acceleration a(t) along the force's direction (a
        steering manoeuvre's lateral a_y) [m/s^2]; z = 0; what an IMU on the body would
        measure less the body's own motion
      accel.angular: zero
  road:
    name: polode/road
    type: std_msgs/msg/Float64MultiArray
    publisher: plant_sim (models with tires on road tracks only)
    qos: {realtime: sensor_data, lockstep: lockstep}
    rate: one message per control period, published just before the state of the same stamp
    layout:
      data: the road height under each track [m], then their rates [m/s] (the model's
        input vector after its forces)
      layout.dim[0]: {label: 'height,rate', size: 2, stride: 2 * tracks}
      layout.dim[1]: {label: '<track>,<track>... (the model order, e.g. left,right)',
        size: tracks, stride: tracks}
      header: none; the stamp of the state it belongs to is layout.dim[0].label's
        ';stamp=<sec>.<nanosec>' suffix, as the commands carry it
  imu:
    name: polode/imu
    type: sensor_msgs/msg/Imu
    publisher: plant_sim (with a sensors file, its sensors parameter)
    qos: {realtime: sensor_data, lockstep: lockstep}
    rate: the IMU's own rate (sensors file), each sample once its latency has passed
    layout:
      header.stamp: the sample's own time (as the state's time base), not its delivery
      header.frame_id: imu, the car body's axes at the IMU's point (x lateral, y up, as the
        plane's; z = x cross y, out of the plane)
      orientation: zero
      orientation_covariance: element 0 is -1 (no orientation estimate)
      angular_velocity: z the body's roll rate [rad/s]; x, y = 0 (the plane's motion)
      angular_velocity_covariance: >-
        elements 0 and 4 are 0 (no axis), 8 the gyroscope's noise variance per sample
        [rad^2/s^2], off-diagonal 0
      linear_acceleration: >-
        x, y the specific force along the body's axes [m/s^2] (what an accelerometer
        reads, acceleration less gravity: +9.81 up at rest); z = 0
      linear_acceleration_covariance: >-
        elements 0 and 4 the channels' noise variance per sample [m^2/s^4], 8 is 0
  strut_travel:
    name: polode/strut_travel
    type: sensor_msgs/msg/JointState
    publisher: plant_sim (with a sensors file, its sensors parameter)
    qos: {realtime: sensor_data, lockstep: lockstep}
    rate: the travel sensors' own rate, each sample once its latency has passed
    layout:
      header.stamp: the sample's own time
      name: the dampers measured, in the sensors file's order (e.g. u_L, u_R)
      position: each strut's length between its mounts [m]
      velocity: empty
      effort: empty
  wheel_acceleration:
    name: polode/wheel_acceleration
    type: sensor_msgs/msg/Imu
    publisher: plant_sim (with accelerometers in its sensors file)
    qos: {realtime: sensor_data, lockstep: lockstep}
    rate: each accelerometer's own rate, each sample once its latency has passed
    layout:
      header.stamp: the sample's own time
      header.frame_id: the accelerometer's name (sensors file), its body's axes
      orientation_covariance: element 0 is -1 (no orientation)
      angular_velocity_covariance: element 0 is -1 (no gyroscope)
      linear_acceleration: x, y the specific force along the body's axes [m/s^2]; z = 0
      linear_acceleration_covariance: as polode/imu's
  state_estimate:
    name: polode/state_estimate
    type: sensor_msgs/msg/JointState
    publisher: state_estimator
    qos: {realtime: sensor_data, lockstep: lockstep}
    rate: one message per measurement taken (realtime) or per state stamp (lockstep)
    layout:
      header.stamp: the stamp of the newest measurement the estimate used, predicted to it
      header.frame_id: world
      name, position, velocity, effort: exactly polode/state's layout, so a controller takes
        it in place of the state (-r polode/state:=polode/state_estimate)
  state_covariance:
    name: polode/state_covariance
    type: std_msgs/msg/Float64MultiArray
    publisher: state_estimator
    qos: {realtime: sensor_data, lockstep: lockstep}
    rate: with each estimate
    layout:
      data: the estimate's covariance P, row-major, over the estimator's state
      layout.dim[0]: {label: 'row;stamp=<sec>.<nanosec> of the estimate', size: n,
        stride: n * n}
      layout.dim[1]: {label: 'the state entries, comma-separated (q_i, <q_i>_dot,
        internal states, road.<track>, road_rate.<track>, bias.<sensor>.<axis>)', size: n,
        stride: n}
  damping_command:
    name: polode/damping_command
    type: std_msgs/msg/Float64MultiArray
    publisher: controller
    qos: {realtime: command, lockstep: lockstep}
    rate: one message per state message
    layout:
      data: damping coefficients [N s/m], one per damper in the order of damper_names
      layout.dim[0].label: >-
        damper, or damper;stamp=<sec>.<nanosec> with the stamp of the state the command
        answers (for lockstep and latency); drivers may ignore it
      layout.dim[0].size: number of dampers
      layout.dim[0].stride: number of dampers
      layout.data_offset: 0
  applied_damping:
    name: polode/applied_damping
    type: std_msgs/msg/Float64MultiArray
    publisher: plant_sim
    qos: {realtime: reliable, lockstep: lockstep}
    rate: one message per control period, when the plant applies it
    layout:
      data: damping applied over the period that starts at the stamped state [N s/m]
        (clamped into the plant's bounds; holds and the passive fallback included)
      layout.dim[0].label: damper;stamp=<sec>.<nanosec> of that state
  damper_force:
    name: polode/damper_force
    type: std_msgs/msg/Float64MultiArray
    publisher: plant_sim (MR dampers only)
    qos: {realtime: reliable, lockstep: lockstep}
    rate: one message per control period, with the applied damping
    layout:
      data: each damper's force at the stamped state [N, tension positive], in damper order
      layout.dim[0].label: damper;stamp=<sec>.<nanosec> of that state
  coil_current:
    name: polode/coil_current
    type: std_msgs/msg/Float64MultiArray
    publisher: mr_damper_driver
    qos: {realtime: command, lockstep: lockstep}
    rate: one message per damping command (and the fail-safe current on a stale one)
    layout:
      data: coil current per MR damper [A], in [0, i_max], in damper order (the ros2_control
        forward-command convention; what plant_sim with actuator mr takes)
      layout.dim[0].label: as the damping command it answers (damper;stamp=... of the state)
  expected_damping:
    name: polode/expected_damping
    type: std_msgs/msg/Float64MultiArray
    publisher: mr_damper_driver
    qos: {realtime: reliable, lockstep: lockstep}
    rate: with each coil current
    layout:
      data: the damping the driver expects the dampers to realize over the period [N s/m]
        (its inverse model's force at the current the coil reaches / the elongation rate)
      layout.dim[0].label: as the coil current
  damper_rates:
    name: polode/damper_rates
    type: std_msgs/msg/Float64MultiArray
    publisher: a real suspension's stroke sensors (plant_sim gives the state instead)
    qos: {realtime: sensor_data, lockstep: lockstep}
    rate: one message per control period
    layout:
      data: each damper's elongation rate [m/s], in damper order
      layout.dim[0].label: damper, or damper;stamp=<sec>.<nanosec> of the measurement
  roll_centre:
    name: polode/roll_centre
    type: geometry_msgs/msg/PointStamped
    publisher: controller
    qos: {realtime: reliable, lockstep: lockstep}
    rate: with each command, only where the dynamic instant centre (eq. 1) is defined
    layout:
      header: as the state
      point: dynamic roll centre RC_D [m]; z = 0
  diagnostics:
    name: /diagnostics
    type: diagnostic_msgs/msg/DiagnosticArray
    publisher: controller, plant_sim, mr_damper_driver
    qos: diagnostics
    rate: diagnostics_rate parameter (Hz) of each node
    layout:
      status[].name: >-
        polode controller: loop, polode plant_sim: loop and polode mr_damper_driver: loop
        (REP-107 style)
      status[].values: key/value pairs, units in the key (see docs/ros.md)
  clock:
    name: /clock
    type: rosgraph_msgs/msg/Clock
    publisher: plant_sim (lockstep only)
    qos: clock
    rate: one message per control period
    layout:
      clock: simulated time
