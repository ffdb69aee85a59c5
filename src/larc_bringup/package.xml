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
  <!-- The embedded runner's bag writer and CDR encoders; larc_recorder of the graph. -->
  <exec_depend>larc_recording</exec_depend>
  <!-- static_transform_publisher of a vehicle trial (left out, visibly, where absent). -->
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- The trial commands pick the graph backend when rclpy imports. -->
  <exec_depend>rclpy</exec_depend>
  <test_depend>launch_testing</test_depend>
  <!-- test_sim_launch.py talks to the launched simulator. -->
  <test_depend>geometry_msgs</test_depend>
  <test_depend>nav_msgs</test_depend>
  <test_depend>rosgraph_msgs</test_depend>

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
