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
  <!-- imageio-ffmpeg (the ffmpeg of p3dx_replay and video:=true) is a pip dependency:
       rosdep has no key for it. Install it with `pip install imageio-ffmpeg` (see
       requirements.txt); without it an ffmpeg on the PATH is used, else a GIF is written.
       fpdf2 and uharfbuzz (the PDF of p3dx_report) are pip dependencies for the same reason;
       without them p3dx_report says so in one line (docs/running.md). -->
  <!-- pymunk (the simulator's physics engine) is a pip dependency: rosdistro's
       rosdep/python.yaml has no key for it (no python3-pymunk, no python3-pymunk-pip),
       and an unknown key would make `rosdep install` fail for the whole workspace.
       Install it with `pip install pymunk` (see README). -->

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
