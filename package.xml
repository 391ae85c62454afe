<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>p3dx_kinematics</name>
  <version>0.1.0</version>
  <description>
    Mobile-robot kinematics of the Pioneer P3-DX on ROS 2 Jazzy: exact SE(2) pose
    calculation, keyboard teleoperation with a Qt speed GUI, wheel-speed profile
    following, polar-coordinate go-to-pose control, live path plots, and a pymunk
    physics simulator that stands in for V-REP.
  </description>
  <maintainer email="maintainers@p3dx-kinematics.invalid">p3dx_kinematics maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <!-- /tf: optional on the pip route (no wheel); the simulator runs without it. -->
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-pyqt5</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- Babel: the report's gettext catalogues and dates (p3dx_report, p3dx_compare). -->
  <exec_depend>python3-babel</exec_depend>
  <!-- p3dx_replay's GIF fallback (Pillow; matplotlib needs it too). -->
  <exec_depend>python3-pil</exec_depend>
  <!-- The bag of each run (path_plotter writes bag/ with rosbags; a pip key). Without it
       path_plotter says so in one line and records no bag. -->
  <exec_depend>python3-rosbags-pip</exec_depend>
  <!-- The terminal of teleop_keyboard under teleop.launch.py (its default prefix:=xterm -e);
       not needed with teleop:=false or another prefix. -->
  <exec_depend>xterm</exec_depend>
  <!-- Pip-only, without a usable rosdep key; install them with pip (requirements.txt pins
       them, docs/running.md says how on Ubuntu 24.04; test/test_package_xml.py keeps this
       list and the imports in step):
       pymunk: the simulator's physics engine, required; rosdistro's rosdep/python.yaml has
         no key for it, and an unknown key would make `rosdep install` fail for the whole
         workspace.
       imageio-ffmpeg: the ffmpeg of p3dx_replay and video:=true; without it an ffmpeg on
         the PATH is used, else a GIF is written. No rosdep key.
       fpdf2, uharfbuzz: the PDF of p3dx_report; without them it says so in one line.
         uharfbuzz has no rosdep key; fpdf2's (python3-fpdf2-pip) is Ubuntu 24.04's
         python3-fpdf 2.7, older than the 2.8 this package is tested with. -->

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-pytest-timeout</test_depend>
  <!-- The launch test (test/launch_tests) and the tests of the ros2 command line verbs. -->
  <test_depend>launch_testing</test_depend>
  <test_depend>ros2launch</test_depend>
  <test_depend>ros2param</test_depend>
  <test_depend>ros2pkg</test_depend>
  <test_depend>ros2run</test_depend>
  <test_depend>ros2service</test_depend>
  <test_depend>ros2topic</test_depend>
  <!-- test_colcon.py builds and tests the package in a throw-away workspace. -->
  <test_depend>python3-colcon-common-extensions</test_depend>
  <!-- Reads the bags back, independently of rosbags (a pip key; it brings mcap). -->
  <test_depend>mcap-ros2-support</test_depend>
  <!-- Pip-only test readers (their tests skip, saying so, when missing):
       pypdf: reads the report's PDF back; rosdep's python3-pypdf has no Ubuntu 24.04 entry.
       imageio-ffmpeg (above) decodes the videos' frames. -->

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
