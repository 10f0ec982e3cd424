<!--
  AIREC box-lifting scene (experiment 2 of the paper, section V): the robot (airec.xml) and the
  shared task (box_task.xml: floor, table with its top at z = 0.75 m, one box on a free joint).
  The box's size, mass, friction, compliance, colour and pose are set per condition from
  lerobot_hdpl/envs/airec.py.

  Physics: 2 ms steps, elliptic friction cones with impratio 10 (a squeeze grasp holds a box by
  friction without slip), implicitfast integration for the stiff joint servos.
  Rendering: shadows off, offscreen buffer sized to the 128 x 64 head-camera frame that is
  cropped into the 64 x 64 left / right images (software rendering cost is dominated by shadow
  maps and buffer size).
-->
<mujoco model="airec_scene">
  <include file="airec.xml"/>
  <include file="box_task.xml"/>

  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>

  <visual>
    <global offwidth="128" offheight="64"/>
    <!-- software rendering: no shadow map, no multisampling, coarse tessellation of capsules -->
    <quality shadowsize="0" offsamples="0" numslices="12" numstacks="6"/>
    <headlight ambient="0.3 0.3 0.3" diffuse="0.4 0.4 0.4"/>
  </visual>

  <statistic center="0.35 0 1.0" extent="1.2"/>
</mujoco>
