<launch>
  <!-- tube_validation: live deployment of config/tube_validation.yaml.
       rviz:=true opens rviz/tube_validation.rviz (rviz_config:=); record:=true records every node topic, /clock and
       /tf into bag:= from t = 0 to the end of the run (scripts/record_run starts the run once it is
       subscribed, and closes the bag at the end); rate:= is the real-time factor (default 0.05; <= 0: as
       fast as possible); set:= is a list of scenario overrides,
       e.g. set:="['integrator.duration_s=0.2', 'members.tube.refinement=2']". The launch ends, visibly,
       when the node does (required). -->
  <arg name="scenario" default="$(find inflatable_deployment)/config/tube_validation.yaml"/>
  <arg name="rviz" default="false"/>
  <arg name="rviz_config" default="tube_validation"/>
  <arg name="record" default="false"/>
  <arg name="bag" default="/tmp/tube_validation.bag"/>
  <arg name="rate" default="0.05"/>
  <arg name="color_by" default="member"/>
  <arg name="marker_rate_hz" default="30.0"/>
  <arg name="set" default="[]"/>
  <arg name="autostart" default="true"/>
  <arg name="use_sim_time" default="true"/>

  <!-- rviz, rosbag and controllers follow the simulated time the node publishes on /clock -->
  <param name="/use_sim_time" value="$(arg use_sim_time)"/>

  <node pkg="inflatable_deployment" type="deployment_node" name="deployment" output="screen" required="true">
    <param name="scenario" value="$(arg scenario)"/>
    <param name="real_time_factor" value="$(arg rate)"/>
    <param name="color_by" value="$(arg color_by)"/>
    <param name="marker_rate_hz" value="$(arg marker_rate_hz)"/>
    <!-- when recording, the recorder starts the run once it is subscribed -->
    <param if="$(arg record)" name="autostart" value="false"/>
    <param unless="$(arg record)" name="autostart" value="$(arg autostart)"/>
    <rosparam param="set" subst_value="true">$(arg set)</rosparam>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find inflatable_deployment)/rviz/$(arg rviz_config).rviz"/>

  <node if="$(arg record)" pkg="inflatable_deployment" type="record_run" name="record" output="screen"
        args="$(arg bag) --node /deployment"/>
</launch>
