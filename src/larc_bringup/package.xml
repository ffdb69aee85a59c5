<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>larc_bringup</name>
  <version>0.1.0</version>
  <description>
    Launch files and parameter files that bring up the LARC software-in-the-loop stack or the
    stack on the real vehicle.
  </description>
  <maintainer email="auv-team@example.org">LARC AUV team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>auv_sim_node</exec_depend>
  <exec_depend>larc_common</exec_depend>
  <exec_depend>larc_guidance</exec_depend>
  <exec_depend>larc_dynamics_ctrl</exec_depend>
  <exec_depend>ilc_learner</exec_depend>
  <!-- static_transform_publisher of a vehicle trial (left out, visibly, where absent). -->
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- larc_recorder: rclpy and the message packages of the trial topics it subscribes to. -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <test_depend>launch_testing</test_depend>

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
