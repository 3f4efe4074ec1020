<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>polode_ros</name>
  <version>0.1.0</version>
  <description>
    Semi-active suspension control by damping control of polodes: a planar mechanism
    engine with tunable dampers, the half-car DASS and MDSS models, a successive-linearization
    LQR that outputs damping coefficients, and ROS 2 nodes (plant simulator, controller).
  </description>
  <maintainer email="maintainers@polode-ros.dev">polode_ros maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <!-- python-control, numba, rosbags and osqp have no rosdep keys on every platform, and the
       studies' runner (dask, distributed, pyarrow, pandas, bokeh) is no node's dependency:
       they come from requirements.txt (pip); see README "ROS 2 Jazzy users". -->

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
