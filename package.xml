<?xml version="1.0"?>
<package format="3">
  <name>inflatable_deployment</name>
  <version>0.1.0</version>
  <description>
    Deployment simulation of folded inflatable space antenna structures (the parametric-model
    method of Xu Yan et al., Zhejiang University): Z-folded tubes, a zigzag-folded torus, a folded
    parabolic reflector with canopy and tension cables assembled like NASA's Inflatable Antenna
    Experiment; a spring-mass membrane, multi-compartment gas dynamics, fold-hinge moments,
    penalty self-contact and explicit central-difference integration. A ROS-free core library,
    a roscpp node (rviz markers, pressure topics, tf2 joint frames, valve services) and a batch
    command-line tool.
  </description>
  <maintainer email="inflatable-deployment@example.org">inflatable_deployment developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>geometry_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_msgs</depend>
  <depend>eigen</depend>
  <depend>yaml-cpp</depend>

  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>rosbag</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>gtest</test_depend>
</package>
