<!-- TOMM (Tactile Omnidirectional Mobile Manipulator, TUM ICS), simplified for the box-lifting task
     of Experiment 1: a torso with two UR5 arms (UR5 link lengths and joint axes), an Allegro-like hand on
     each, a palm skin giving one normal-force value (touch) and one proximity value (rangefinder along the
     palm normal), and a head camera over the table. Primitive geoms only. Only the palm pads collide
     (with the box and the table); the arms and the rest of the hands are visual. -->
<mujoco model="tomm">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="tomm">
      <default class="ur5_large">
        <!-- UR5 shoulder/elbow: 150 N m; stiff position servo (kv adds damping) -->
        <joint armature="0.1" damping="20" range="-6.2832 6.2832"/>
        <position kp="3000" kv="80" forcerange="-150 150" ctrlrange="-6.2832 6.2832"/>
      </default>
      <default class="ur5_small">
        <!-- UR5 wrists: 28 N m -->
        <joint armature="0.05" damping="4" range="-6.2832 6.2832"/>
        <position kp="600" kv="12" forcerange="-28 28" ctrlrange="-6.2832 6.2832"/>
      </default>
      <default class="palm_skin">
        <!-- compliant skin/pad: 500 N/m over 3 cm of travel, then the hard stop (arm stiffness) -->
        <joint type="slide" axis="0 0 1" stiffness="500" springref="0" damping="8" range="-0.03 0.0005" armature="0.01"/>
      </default>
      <default class="palm">
        <!-- the pad defers friction and compliance to what it touches (MuJoCo takes the larger friction
             and mixes solref by solmix), so each box's own friction (cardboard 1.0) and solref apply -->
        <geom type="box" size="0.05 0.045 0.01" rgba="0.15 0.15 0.15 1" contype="1" conaffinity="0"
              condim="4" friction="0.05 0.005 0.0001" solmix="0.001"/>
      </default>
      <default class="skin">
        <site type="box" size="0.055 0.05 0.02" pos="0 0 0.01" rgba="0.2 0.6 1 0.0"/>
      </default>
      <default class="proximity">
        <!-- rangefinder from the pad centre along the palm normal (its own pad is excluded from the ray);
             the reading minus the pad half-thickness is the distance from the palm surface -->
        <site type="sphere" size="0.004" pos="0 0 0" rgba="0 1 0 0.0"/>
      </default>
      <default class="visual_arm">
        <geom contype="0" conaffinity="0" group="2" rgba="0.72 0.75 0.78 1" density="0"/>
      </default>
      <default class="visual_dark">
        <geom contype="0" conaffinity="0" group="2" rgba="0.25 0.35 0.55 1" density="0"/>
      </default>
      <default class="visual_hand">
        <geom contype="0" conaffinity="0" group="2" rgba="0.1 0.1 0.1 1" density="0"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="torso" pos="0 0 0" childclass="tomm">
      <geom class="visual_dark" type="box" size="0.14 0.16 0.5" pos="-0.12 0 0.5" name="torso_visual"/>
      <geom class="visual_arm" type="box" size="0.08 0.28 0.04" pos="-0.02 0 0.91" name="shoulder_bar_visual"/>
      <geom class="visual_arm" type="cylinder" size="0.04 0.21" pos="-0.12 0 1.21" name="neck_visual"/>
      <geom class="visual_dark" type="box" size="0.08 0.09 0.1" pos="-0.13 0 1.52" name="head_visual"/>
      <!-- RealSense-like camera on top of the head, looking down at the table -->
      <geom class="visual_dark" type="box" size="0.025 0.06 0.03" pos="-0.08 0 1.65" name="camera_visual"/>
      <camera name="head_camera" pos="-0.05 0 1.70" xyaxes="0 -1 0 0.90 0 0.63" fovy="40"/>

    <!-- left arm: UR5 kinematics (DH: d1 0.089159, a2 0.425, a3 0.39225, d4 0.10915, d5 0.09465, d6 0.0823) -->
    <body name="left_base" pos="0.0 0.22 0.95" quat="1 0 0 0">
      <geom class="visual_dark" type="cylinder" size="0.06 0.04" pos="0 0 0.04" name="left_base_visual"/>
      <body name="left_shoulder_link" gravcomp="1" pos="0 0 0.089159">
        <inertial mass="3.7" pos="0 0 0" diaginertia="0.0103 0.0103 0.0067"/>
        <joint name="left_shoulder_pan" class="ur5_large" axis="0 0 1"/>
        <geom class="visual_arm" type="cylinder" size="0.06 0.06" name="left_shoulder_visual"/>
        <body name="left_upper_arm_link" gravcomp="1" pos="0 0.13585 0" quat="0.707107 0 0.707107 0">
          <inertial mass="8.393" pos="0 0 0.28" diaginertia="0.2269 0.2269 0.0151"/>
          <joint name="left_shoulder_lift" class="ur5_large" axis="0 1 0"/>
          <geom class="visual_arm" type="capsule" fromto="0 0 0 0 0 0.425" size="0.054" name="left_upper_arm_visual"/>
          <body name="left_forearm_link" gravcomp="1" pos="0 -0.1197 0.425">
            <inertial mass="2.275" pos="0 0 0.25" diaginertia="0.0312 0.0312 0.0041"/>
            <joint name="left_elbow" class="ur5_large" axis="0 1 0" range="-3.1416 3.1416"/>
            <geom class="visual_arm" type="capsule" fromto="0 0 0 0 0 0.39225" size="0.045" name="left_forearm_visual"/>
            <body name="left_wrist_1_link" gravcomp="1" pos="0 0 0.39225" quat="0.707107 0 0.707107 0">
              <inertial mass="1.219" pos="0 0 0" diaginertia="0.0022 0.0022 0.0022"/>
              <joint name="left_wrist_1" class="ur5_small" axis="0 1 0"/>
              <geom class="visual_dark" type="cylinder" fromto="0 -0.04 0 0 0.1 0" size="0.04" name="left_wrist_1_visual"/>
              <body name="left_wrist_2_link" gravcomp="1" pos="0 0.093 0">
                <inertial mass="1.219" pos="0 0 0" diaginertia="0.0022 0.0022 0.0022"/>
                <joint name="left_wrist_2" class="ur5_small" axis="0 0 1"/>
                <geom class="visual_dark" type="cylinder" fromto="0 0 -0.04 0 0 0.09" size="0.04" name="left_wrist_2_visual"/>
                <body name="left_wrist_3_link" gravcomp="1" pos="0 0 0.09465">
                  <inertial mass="0.1879" pos="0 0.06 0" diaginertia="0.0003 0.0003 0.0003"/>
                  <joint name="left_wrist_3" class="ur5_small" axis="0 1 0"/>
                  <geom class="visual_dark" type="cylinder" fromto="0 0 0 0 0.0823 0" size="0.038" name="left_wrist_3_visual"/>
                  <!-- Allegro-like hand on the tool flange (d6 = 0.0823 along +y); hand frame: z = palm normal, x = fingers -->
                  <body name="left_hand" gravcomp="1" pos="0 0.0823 0" quat="0.707107 -0.707107 0 0">
                    <inertial mass="1.0" pos="0 0 0.04" diaginertia="0.002 0.002 0.002"/>
                    <geom class="visual_hand" type="box" size="0.05 0.045 0.025" pos="0 0 0.025" name="left_hand_visual"/>
                    <geom class="visual_hand" type="box" size="0.05 0.010 0.012" pos="0.095 0.032 0.04" name="left_finger_index_visual"/>
                    <geom class="visual_hand" type="box" size="0.05 0.010 0.012" pos="0.095 0.0 0.04" name="left_finger_middle_visual"/>
                    <geom class="visual_hand" type="box" size="0.05 0.010 0.012" pos="0.095 -0.032 0.04" name="left_finger_ring_visual"/>
                    <site name="left_hand_point" pos="0 0 0.070" size="0.01" rgba="1 0 0 0.5"/>
                    <!-- palm skin: a compliant pad (passive slide along the palm normal) -->
                    <body name="left_palm" gravcomp="1" pos="0 0 0.06">
                      <inertial mass="0.05" pos="0 0 0" diaginertia="0.00003 0.00003 0.00003"/>
                      <joint name="left_palm_compression" class="palm_skin"/>
                      <geom class="palm" name="left_palm_pad"/>
                      <site class="skin" name="left_palm_skin"/>
                      <site class="proximity" name="left_palm_proximity"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
    <!-- right arm: UR5 kinematics (DH: d1 0.089159, a2 0.425, a3 0.39225, d4 0.10915, d5 0.09465, d6 0.0823) -->
    <body name="right_base" pos="0.0 -0.22 0.95" quat="0 0 0 1">
      <geom class="visual_dark" type="cylinder" size="0.06 0.04" pos="0 0 0.04" name="right_base_visual"/>
      <body name="right_shoulder_link" gravcomp="1" pos="0 0 0.089159">
        <inertial mass="3.7" pos="0 0 0" diaginertia="0.0103 0.0103 0.0067"/>
        <joint name="right_shoulder_pan" class="ur5_large" axis="0 0 1"/>
        <geom class="visual_arm" type="cylinder" size="0.06 0.06" name="right_shoulder_visual"/>
        <body name="right_upper_arm_link" gravcomp="1" pos="0 0.13585 0" quat="0.707107 0 0.707107 0">
          <inertial mass="8.393" pos="0 0 0.28" diaginertia="0.2269 0.2269 0.0151"/>
          <joint name="right_shoulder_lift" class="ur5_large" axis="0 1 0"/>
          <geom class="visual_arm" type="capsule" fromto="0 0 0 0 0 0.425" size="0.054" name="right_upper_arm_visual"/>
          <body name="right_forearm_link" gravcomp="1" pos="0 -0.1197 0.425">
            <inertial mass="2.275" pos="0 0 0.25" diaginertia="0.0312 0.0312 0.0041"/>
            <joint name="right_elbow" class="ur5_large" axis="0 1 0" range="-3.1416 3.1416"/>
            <geom class="visual_arm" type="capsule" fromto="0 0 0 0 0 0.39225" size="0.045" name="right_forearm_visual"/>
            <body name="right_wrist_1_link" gravcomp="1" pos="0 0 0.39225" quat="0.707107 0 0.707107 0">
              <inertial mass="1.219" pos="0 0 0" diaginertia="0.0022 0.0022 0.0022"/>
              <joint name="right_wrist_1" class="ur5_small" axis="0 1 0"/>
              <geom class="visual_dark" type="cylinder" fromto="0 -0.04 0 0 0.1 0" size="0.04" name="right_wrist_1_visual"/>
              <body name="right_wrist_2_link" gravcomp="1" pos="0 0.093 0">
                <inertial mass="1.219" pos="0 0 0" diaginertia="0.0022 0.0022 0.0022"/>
                <joint name="right_wrist_2" class="ur5_small" axis="0 0 1"/>
                <geom class="visual_dark" type="cylinder" fromto="0 0 -0.04 0 0 0.09" size="0.04" name="right_wrist_2_visual"/>
                <body name="right_wrist_3_link" gravcomp="1" pos="0 0 0.09465">
                  <inertial mass="0.1879" pos="0 0.06 0" diaginertia="0.0003 0.0003 0.0003"/>
                  <joint name="right_wrist_3" class="ur5_small" axis="0 1 0"/>
                  <geom class="visual_dark" type="cylinder" fromto="0 0 0 0 0.0823 0" size="0.038" name="right_wrist_3_visual"/>
                  <!-- Allegro-like hand on the tool flange (d6 = 0.0823 along +y); hand frame: z = palm normal, x = fingers -->
                  <body name="right_hand" gravcomp="1" pos="0 0.0823 0" quat="0.707107 -0.707107 0 0">
                    <inertial mass="1.0" pos="0 0 0.04" diaginertia="0.002 0.002 0.002"/>
                    <geom class="visual_hand" type="box" size="0.05 0.045 0.025" pos="0 0 0.025" name="right_hand_visual"/>
                    <geom class="visual_hand" type="box" size="0.05 0.010 0.012" pos="0.095 0.032 0.04" name="right_finger_index_visual"/>
                    <geom class="visual_hand" type="box" size="0.05 0.010 0.012" pos="0.095 0.0 0.04" name="right_finger_middle_visual"/>
                    <geom class="visual_hand" type="box" size="0.05 0.010 0.012" pos="0.095 -0.032 0.04" name="right_finger_ring_visual"/>
                    <site name="right_hand_point" pos="0 0 0.070" size="0.01" rgba="1 0 0 0.5"/>
                    <!-- palm skin: a compliant pad (passive slide along the palm normal) -->
                    <body name="right_palm" gravcomp="1" pos="0 0 0.06">
                      <inertial mass="0.05" pos="0 0 0" diaginertia="0.00003 0.00003 0.00003"/>
                      <joint name="right_palm_compression" class="palm_skin"/>
                      <geom class="palm" name="right_palm_pad"/>
                      <site class="skin" name="right_palm_skin"/>
                      <site class="proximity" name="right_palm_proximity"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
    </body>
  </worldbody>

  <actuator>
    <position class="ur5_large" name="left_shoulder_pan" joint="left_shoulder_pan"/>
    <position class="ur5_large" name="left_shoulder_lift" joint="left_shoulder_lift"/>
    <position class="ur5_large" name="left_elbow" joint="left_elbow"/>
    <position class="ur5_small" name="left_wrist_1" joint="left_wrist_1"/>
    <position class="ur5_small" name="left_wrist_2" joint="left_wrist_2"/>
    <position class="ur5_small" name="left_wrist_3" joint="left_wrist_3"/>
    <position class="ur5_large" name="right_shoulder_pan" joint="right_shoulder_pan"/>
    <position class="ur5_large" name="right_shoulder_lift" joint="right_shoulder_lift"/>
    <position class="ur5_large" name="right_elbow" joint="right_elbow"/>
    <position class="ur5_small" name="right_wrist_1" joint="right_wrist_1"/>
    <position class="ur5_small" name="right_wrist_2" joint="right_wrist_2"/>
    <position class="ur5_small" name="right_wrist_3" joint="right_wrist_3"/>
  </actuator>

  <sensor>
    <touch name="left_palm_force" site="left_palm_skin"/>
    <rangefinder name="left_palm_proximity" site="left_palm_proximity"/>
    <framepos name="left_hand_position" objtype="site" objname="left_hand_point"/>
    <touch name="right_palm_force" site="right_palm_skin"/>
    <rangefinder name="right_palm_proximity" site="right_palm_proximity"/>
    <framepos name="right_hand_position" objtype="site" objname="right_hand_point"/>
  </sensor>
</mujoco>
