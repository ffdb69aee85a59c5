<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ilc_learner</name>
  <version>0.1.0</version>
  <description>
    Offline iterative-learning (ILC) learner: reads a recorded rosbag2 of an inspection run and
    writes the feedforward profile of the next run.
  </description>
  <maintainer email="auv-team@example.org">LARC AUV team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>larc_common</exec_depend>
  <exec_depend>larc_guidance</exec_depend>
  <!-- The fast CDR decoders of the recorded topics. -->
  <exec_depend>larc_recording</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
