<!-- TOMM box-lifting scene (Experiment 1 of the paper): the robot (tomm.xml) and the task (box_task.xml).
     Physics: 2 ms steps, elliptic friction cones with impratio 10 (a squeeze grasp holds a box by
     friction without slipping). Rendering: no shadows, offscreen buffer sized to the 64x128 head image. -->
<mujoco model="tomm_scene">
  <include file="tomm.xml"/>
  <include file="box_task.xml"/>

  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>

  <visual>
    <global offwidth="128" offheight="64"/>
    <!-- software rendering: no shadows, no multisampling, coarse tessellation of the primitive geoms -->
    <quality shadowsize="0" offsamples="0" numslices="8" numstacks="4" numquads="1"/>
    <headlight ambient="0.25 0.25 0.25" diffuse="0.4 0.4 0.4"/>
  </visual>

  <statistic center="0.4 0 1.0" extent="1.2"/>
</mujoco>
