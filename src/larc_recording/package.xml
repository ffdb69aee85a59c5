<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>larc_recording</name>
  <version>0.1.0</version>
  <description>
    Recording of the LARC net-cage inspection stack: the rosbag2 writer (MCAP or sqlite3, bag
    format 9 with Jazzy's metadata), byte-exact fast CDR encoders and decoders, and the
    larc_recorder node that records the trial topics of the ROS graph.
  </description>
  <maintainer email="auv-team@example.org">LARC AUV team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>larc_common</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- zstd chunk compression of MCAP bags. -->
  <exec_depend>python3-zstandard</exec_depend>
  <!-- rosbags and mcap are pip-only (no rosdep key): see the README for the venv. -->
  <!-- larc_recorder: rclpy and the message packages of the trial topics it subscribes to. -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
