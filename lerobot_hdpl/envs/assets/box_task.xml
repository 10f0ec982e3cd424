<!-- The bimanual box-lifting task shared by the TOMM and AIREC scenes: floor, table, one box on a free
     joint, a light. The box's size, mass, friction, colour and pose are set per episode by
     lerobot_hdpl.envs.box_lift (these are placeholders). Names the task code relies on:
     body `box`, joint `box_joint`, geom `box_geom`, site `box_center`, geom `table_top`.
     Collision bits: palms contype 1; box contype 2 (collides with palms, table, floor);
     table and floor contype 4. Nothing else collides. -->
<mujoco model="box_task">
  <default>
    <default class="task">
      <default class="table">
        <geom type="box" contype="4" conaffinity="3" condim="3" friction="0.8 0.005 0.0001" rgba="0.55 0.42 0.30 1"/>
      </default>
      <default class="box">
        <!-- cardboard: friction 1, condim 4 (torsional friction) -->
        <geom type="box" contype="2" conaffinity="5" condim="4" friction="1 0.02 0.001" rgba="0.72 0.55 0.36 1"/>
      </default>
    </default>
  </default>

  <asset>
    <texture name="floor_texture" type="2d" builtin="checker" rgb1="0.32 0.34 0.36" rgb2="0.26 0.28 0.30" width="64" height="64"/>
    <material name="floor_material" texture="floor_texture" texrepeat="6 6"/>
  </asset>

  <worldbody>
    <light name="top_light" pos="0.4 0 2.5" dir="0 0 -1" directional="true" castshadow="false" diffuse="0.7 0.7 0.7" ambient="0.35 0.35 0.35"/>
    <geom name="floor" type="plane" size="3 3 0.1" material="floor_material" contype="4" conaffinity="2"/>
    <!-- table: top surface at z = 0.75 m, front edge at x = 0.30 m -->
    <body name="table" pos="0.65 0 0.73" childclass="task">
      <geom name="table_top" class="table" size="0.35 0.6 0.02"/>
      <geom name="table_leg_visual" type="box" size="0.3 0.5 0.355" pos="0 0 -0.375" contype="0" conaffinity="0" rgba="0.4 0.3 0.22 1"/>
    </body>
    <body name="box" pos="0.58 0 0.83" childclass="task">
      <joint name="box_joint" type="free" damping="0.001"/>
      <geom name="box_geom" class="box" size="0.10 0.13 0.08" mass="0.35"/>
      <site name="box_center" size="0.005" rgba="1 1 0 0"/>
    </body>
  </worldbody>
</mujoco>
