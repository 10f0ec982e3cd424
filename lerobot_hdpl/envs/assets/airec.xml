<!--
  AIREC (Tokyo Robotics), simulated: a dual-arm humanoid upper body for the bimanual
  box-lifting task of experiment 2 of "Real-time Coordinated Motion Generation: A Hierarchical
  Deep Predictive Learning Model for Bimanual Tasks" (section V).

  Written for this repository from primitive geoms; the link lengths are human-like (upper arm
  0.30 m, forearm 0.25 m), not the vendor's drawings. Frame: x forward (towards the table),
  y to the robot's left, z up; the torso stands on the floor behind the table.

  Arms: 7 joints each. Along the chain: shoulder pitch `joint_1` (y), shoulder roll `joint_2` (x),
  upper-arm rotation `joint_7` (z), elbow `joint_3` (y), forearm rotation `joint_4` (z), wrist
  flexion `joint_5` (x), wrist deviation `joint_6` (about the palm normal). The task records and
  commands joints 1..6 (paper section V-A: 6 arm joints per side); joint 7, the redundant
  upper-arm rotation, is held at 0, which leaves an anthropomorphic 6-DoF arm (3 positioning
  joints and a spherical wrist: its three axes meet at the wrist centre).
  The right arm mirrors the left through the sagittal plane: its x and z axes are negated, so
  equal joint values give mirror-image poses and both arms share the same ranges.

  Hands: a palm, a thumb and index / middle / ring fingers. The real hand has 6 DoF (thumb 3,
  one per finger); the task keeps the hand open and never records hand joints. Here the index
  and middle finger joints (`<side>_index_joint`, `<side>_middle_joint`) are passive springs
  that hold the fingers open and let each fingertip give under load, so both share the squeeze;
  the thumb and ring finger are rigid (they never touch the box; fewer DoF, faster).
  Index and middle fingertips carry a pad with a 2x2 grid of touch taxels (touch sensors
  `<side>_<finger>_force_1..4`, newtons of normal force on the taxel's quarter of the pad:
  1 proximal / away from the thumb, 2 proximal / thumb side, 3 distal / away from the thumb,
  4 distal / thumb side). The pads stand 6 mm proud of the palm (fingers slightly flexed), so
  they take the squeeze first.

  Contacts: the hand geoms have friction 0.05 and solmix 0.001, so the box's friction and
  compliance (set per object by airec.py) govern every hand-box contact (MuJoCo takes the larger
  friction of the two geoms and mixes solref by solmix).
  Collisions: only hands (palm, fingertip pads), the box and the table collide
  (the bits of box_task.xml: hand geoms contype 1, conaffinity 0); arm links are visual.
  Actuators: joint position servos (not mocap: a mocap palm carries no velocity and slides out
  of a squeeze grasp). Arm bodies have gravity compensation, as the real arm controller does.
-->
<mujoco model="airec">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="airec">
      <joint damping="8" armature="0.05" frictionloss="0"/>
      <position kp="400" forcerange="-150 150"/>
      <geom contype="0" conaffinity="0" group="2" rgba="0.85 0.85 0.88 1"/>
      <default class="shoulder">
        <joint damping="10"/>
        <position kp="500"/>
      </default>
      <default class="elbow">
        <joint damping="8"/>
        <position kp="400"/>
      </default>
      <default class="wrist">
        <joint damping="3" armature="0.02"/>
        <position kp="350" forcerange="-60 60"/>
      </default>
      <default class="visual_link">
        <geom type="capsule" rgba="0.88 0.88 0.9 1"/>
      </default>
      <default class="visual_joint">
        <geom rgba="0.25 0.27 0.3 1" mass="0"/>
      </default>
      <default class="torso">
        <geom rgba="0.9 0.9 0.92 1"/>
      </default>
      <default class="palm">
        <geom type="box" size="0.040 0.012 0.045" contype="1" conaffinity="0" group="2"
              condim="4" friction="0.05 0.005 0.0001" solmix="0.001" rgba="0.3 0.3 0.33 1" mass="0.35"/>
      </default>
      <default class="finger">
        <geom type="capsule" size="0.0085" rgba="0.3 0.3 0.33 1" mass="0.02"/>
      </default>
      <default class="thumb">
        <geom type="capsule" size="0.0095" rgba="0.3 0.3 0.33 1" mass="0.03"/>
      </default>
      <default class="pad">
        <geom type="box" size="0.009 0.0045 0.012" contype="1" conaffinity="0" group="2"
              condim="4" friction="0.05 0.005 0.0001" solmix="0.001" rgba="0.15 0.15 0.16 1" mass="0.005"/>
      </default>
      <default class="finger_spring">
        <!-- passive finger joint held open by a spring: F x 6 cm lever / 15 N m/rad, so 15 N on a
             pad moves it back 3.6 mm (of the 6 mm it stands proud of the palm) -->
        <joint type="hinge" stiffness="15" springref="0" damping="0.3" armature="0.002" range="-0.05 0.25"/>
      </default>
      <default class="taxel">
        <site type="box" size="0.0046 0.005 0.0061" group="4" rgba="1 0.2 0.2 0.3"/>
      </default>
      <default class="palm_site">
        <site type="sphere" size="0.006" group="4" rgba="0.2 1 0.2 0.5"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="torso" pos="-0.02 0 0.75" childclass="airec">
      <geom name="torso_geom" class="torso" type="box" pos="-0.1 0 0.2" size="0.10 0.15 0.22"/>
      <geom name="pelvis_geom" class="torso" type="cylinder" pos="-0.1 0 -0.37" size="0.09 0.37"/>
      <body name="head" pos="-0.1 0 0.66">
        <geom name="head_geom" class="torso" type="sphere" size="0.09"/>
        <geom name="neck_geom" class="visual_joint" type="cylinder" pos="0 0 -0.09" size="0.035 0.05"/>
        <camera name="head_camera" pos="0.08 0 0.02" xyaxes="0 -1 0 0.69 0 0.72" fovy="42"/>
      </body>

    <body name="left_shoulder_link" pos="0 0.19 0.4" gravcomp="1">
      <inertial pos="0 0 0" mass="0.5" diaginertia="0.001 0.001 0.001"/>
      <joint name="left_joint_1" class="shoulder" axis="0 1 0" range="-2.6 0.8"/>
      <geom class="visual_link" type="sphere" size="0.055"/>
      <body name="left_upper_arm_roll_link" gravcomp="1">
        <inertial pos="0 0 0" mass="0.5" diaginertia="0.001 0.001 0.001"/>
        <joint name="left_joint_2" class="shoulder" axis="1 0 0" range="-0.6 1.6"/>
        <body name="left_upper_arm_link" gravcomp="1">
          <joint name="left_joint_7" class="shoulder" axis="0 0 1" range="-1.5 1.5"/>
          <geom class="visual_link" fromto="0 0 -0.04 0 0 -0.27" size="0.045" mass="2.0"/>
          <body name="left_forearm_link" pos="0 0 -0.3" gravcomp="1">
            <joint name="left_joint_3" class="elbow" axis="0 1 0" range="-2.4 0"/>
            <geom class="visual_joint" type="sphere" size="0.045"/>
            <geom class="visual_link" fromto="0 0 -0.02 0 0 -0.23" size="0.035" mass="1.2"/>
            <body name="left_wrist_link" pos="0 0 -0.25" gravcomp="1">
              <inertial pos="0 0 0" mass="0.2" diaginertia="0.0003 0.0003 0.0003"/>
              <joint name="left_joint_4" class="wrist" axis="0 0 1" range="-1.6 1.6"/>
              <geom class="visual_joint" type="sphere" size="0.035"/>
              <body name="left_wrist_pitch_link" gravcomp="1">
                <inertial pos="0 0 0" mass="0.2" diaginertia="0.0003 0.0003 0.0003"/>
                <joint name="left_joint_5" class="wrist" axis="1 0 0" range="-1.2 1.2"/>
                <body name="left_hand" gravcomp="1">
                  <joint name="left_joint_6" class="wrist" axis="0 1 0" range="-0.8 0.8"/>
                  <geom name="left_palm" class="palm" pos="0 0 -0.06"/>
                  <site name="left_palm_site" class="palm_site" pos="0 -0.012 -0.06"/>
                  <geom class="thumb" fromto="0.045 -0.01 -0.03 0.05 -0.02 -0.09"/>
                  <body name="left_index_link" pos="0.022 0 -0.105" gravcomp="1">
                    <joint name="left_index_joint" class="finger_spring" axis="1 0 0"/>
                    <geom name="left_index_geom" class="finger" fromto="0 0 0 0 -0.004 -0.07"/>
                    <geom name="left_index_pad" class="pad" pos="0 -0.0135 -0.06"/>
                    <site name="left_index_taxel_1" class="taxel" pos="-0.0045 -0.018 -0.054"/>
                    <site name="left_index_taxel_2" class="taxel" pos="0.0045 -0.018 -0.054"/>
                    <site name="left_index_taxel_3" class="taxel" pos="-0.0045 -0.018 -0.066"/>
                    <site name="left_index_taxel_4" class="taxel" pos="0.0045 -0.018 -0.066"/>
                  </body>
                  <body name="left_middle_link" pos="0 0 -0.105" gravcomp="1">
                    <joint name="left_middle_joint" class="finger_spring" axis="1 0 0"/>
                    <geom name="left_middle_geom" class="finger" fromto="0 0 0 0 -0.004 -0.07"/>
                    <geom name="left_middle_pad" class="pad" pos="0 -0.0135 -0.06"/>
                    <site name="left_middle_taxel_1" class="taxel" pos="-0.0045 -0.018 -0.054"/>
                    <site name="left_middle_taxel_2" class="taxel" pos="0.0045 -0.018 -0.054"/>
                    <site name="left_middle_taxel_3" class="taxel" pos="-0.0045 -0.018 -0.066"/>
                    <site name="left_middle_taxel_4" class="taxel" pos="0.0045 -0.018 -0.066"/>
                  </body>
                  <body name="left_ring_link" pos="-0.022 0 -0.105">
                    <geom name="left_ring_geom" class="finger" fromto="0 0 0 0 -0.004 -0.07"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>

    <body name="right_shoulder_link" pos="0 -0.19 0.4" gravcomp="1">
      <inertial pos="0 0 0" mass="0.5" diaginertia="0.001 0.001 0.001"/>
      <joint name="right_joint_1" class="shoulder" axis="0 1 0" range="-2.6 0.8"/>
      <geom class="visual_link" type="sphere" size="0.055"/>
      <body name="right_upper_arm_roll_link" gravcomp="1">
        <inertial pos="0 0 0" mass="0.5" diaginertia="0.001 0.001 0.001"/>
        <joint name="right_joint_2" class="shoulder" axis="-1 0 0" range="-0.6 1.6"/>
        <body name="right_upper_arm_link" gravcomp="1">
          <joint name="right_joint_7" class="shoulder" axis="0 0 -1" range="-1.5 1.5"/>
          <geom class="visual_link" fromto="0 0 -0.04 0 0 -0.27" size="0.045" mass="2.0"/>
          <body name="right_forearm_link" pos="0 0 -0.3" gravcomp="1">
            <joint name="right_joint_3" class="elbow" axis="0 1 0" range="-2.4 0"/>
            <geom class="visual_joint" type="sphere" size="0.045"/>
            <geom class="visual_link" fromto="0 0 -0.02 0 0 -0.23" size="0.035" mass="1.2"/>
            <body name="right_wrist_link" pos="0 0 -0.25" gravcomp="1">
              <inertial pos="0 0 0" mass="0.2" diaginertia="0.0003 0.0003 0.0003"/>
              <joint name="right_joint_4" class="wrist" axis="0 0 -1" range="-1.6 1.6"/>
              <geom class="visual_joint" type="sphere" size="0.035"/>
              <body name="right_wrist_pitch_link" gravcomp="1">
                <inertial pos="0 0 0" mass="0.2" diaginertia="0.0003 0.0003 0.0003"/>
                <joint name="right_joint_5" class="wrist" axis="-1 0 0" range="-1.2 1.2"/>
                <body name="right_hand" gravcomp="1">
                  <joint name="right_joint_6" class="wrist" axis="0 1 0" range="-0.8 0.8"/>
                  <geom name="right_palm" class="palm" pos="0 0 -0.06"/>
                  <site name="right_palm_site" class="palm_site" pos="0 0.012 -0.06"/>
                  <geom class="thumb" fromto="0.045 0.01 -0.03 0.05 0.02 -0.09"/>
                  <body name="right_index_link" pos="0.022 0 -0.105" gravcomp="1">
                    <joint name="right_index_joint" class="finger_spring" axis="-1 0 0"/>
                    <geom name="right_index_geom" class="finger" fromto="0 0 0 0 0.004 -0.07"/>
                    <geom name="right_index_pad" class="pad" pos="0 0.0135 -0.06"/>
                    <site name="right_index_taxel_1" class="taxel" pos="-0.0045 0.018 -0.054"/>
                    <site name="right_index_taxel_2" class="taxel" pos="0.0045 0.018 -0.054"/>
                    <site name="right_index_taxel_3" class="taxel" pos="-0.0045 0.018 -0.066"/>
                    <site name="right_index_taxel_4" class="taxel" pos="0.0045 0.018 -0.066"/>
                  </body>
                  <body name="right_middle_link" pos="0 0 -0.105" gravcomp="1">
                    <joint name="right_middle_joint" class="finger_spring" axis="-1 0 0"/>
                    <geom name="right_middle_geom" class="finger" fromto="0 0 0 0 0.004 -0.07"/>
                    <geom name="right_middle_pad" class="pad" pos="0 0.0135 -0.06"/>
                    <site name="right_middle_taxel_1" class="taxel" pos="-0.0045 0.018 -0.054"/>
                    <site name="right_middle_taxel_2" class="taxel" pos="0.0045 0.018 -0.054"/>
                    <site name="right_middle_taxel_3" class="taxel" pos="-0.0045 0.018 -0.066"/>
                    <site name="right_middle_taxel_4" class="taxel" pos="0.0045 0.018 -0.066"/>
                  </body>
                  <body name="right_ring_link" pos="-0.022 0 -0.105">
                    <geom name="right_ring_geom" class="finger" fromto="0 0 0 0 0.004 -0.07"/>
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
    <position name="left_joint_1" class="shoulder" joint="left_joint_1" ctrlrange="-2.6 0.8"/>
    <position name="left_joint_2" class="shoulder" joint="left_joint_2" ctrlrange="-0.6 1.6"/>
    <position name="left_joint_3" class="elbow" joint="left_joint_3" ctrlrange="-2.4 0"/>
    <position name="left_joint_4" class="wrist" joint="left_joint_4" ctrlrange="-1.6 1.6"/>
    <position name="left_joint_5" class="wrist" joint="left_joint_5" ctrlrange="-1.2 1.2"/>
    <position name="left_joint_6" class="wrist" joint="left_joint_6" ctrlrange="-0.8 0.8"/>
    <position name="left_joint_7" class="shoulder" joint="left_joint_7" ctrlrange="-1.5 1.5"/>
    <position name="right_joint_1" class="shoulder" joint="right_joint_1" ctrlrange="-2.6 0.8"/>
    <position name="right_joint_2" class="shoulder" joint="right_joint_2" ctrlrange="-0.6 1.6"/>
    <position name="right_joint_3" class="elbow" joint="right_joint_3" ctrlrange="-2.4 0"/>
    <position name="right_joint_4" class="wrist" joint="right_joint_4" ctrlrange="-1.6 1.6"/>
    <position name="right_joint_5" class="wrist" joint="right_joint_5" ctrlrange="-1.2 1.2"/>
    <position name="right_joint_6" class="wrist" joint="right_joint_6" ctrlrange="-0.8 0.8"/>
    <position name="right_joint_7" class="shoulder" joint="right_joint_7" ctrlrange="-1.5 1.5"/>
  </actuator>

  <sensor>
    <touch name="left_index_force_1" site="left_index_taxel_1"/>
    <touch name="left_index_force_2" site="left_index_taxel_2"/>
    <touch name="left_index_force_3" site="left_index_taxel_3"/>
    <touch name="left_index_force_4" site="left_index_taxel_4"/>
    <touch name="left_middle_force_1" site="left_middle_taxel_1"/>
    <touch name="left_middle_force_2" site="left_middle_taxel_2"/>
    <touch name="left_middle_force_3" site="left_middle_taxel_3"/>
    <touch name="left_middle_force_4" site="left_middle_taxel_4"/>
    <touch name="right_index_force_1" site="right_index_taxel_1"/>
    <touch name="right_index_force_2" site="right_index_taxel_2"/>
    <touch name="right_index_force_3" site="right_index_taxel_3"/>
    <touch name="right_index_force_4" site="right_index_taxel_4"/>
    <touch name="right_middle_force_1" site="right_middle_taxel_1"/>
    <touch name="right_middle_force_2" site="right_middle_taxel_2"/>
    <touch name="right_middle_force_3" site="right_middle_taxel_3"/>
    <touch name="right_middle_force_4" site="right_middle_taxel_4"/>
  </sensor>
</mujoco>
