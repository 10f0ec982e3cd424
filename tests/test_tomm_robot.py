"""The TOMM model: UR5 kinematics, named MJCF elements, lean physics, IK with fixed hand orientation."""

import itertools

import lerobot_hdpl  # noqa: F401,I001  (before mujoco: it chooses the headless GL backend)
import mujoco
import numpy as np
import pytest

from lerobot_hdpl.envs.description import ASSETS_DIR
from lerobot_hdpl.envs.tomm import (
    HAND_ROTATIONS,
    HOME_HAND_POSITIONS,
    TOMM_ACTION_HIGH,
    TOMM_ACTION_LOW,
    UR5_JOINTS,
    TommBoxLiftEnv,
)

# UR5 (CB3) DH parameters, metres: d1, a2, a3, d4, d5, d6.
UR5_DH = {"d1": 0.089159, "a2": 0.425, "a3": 0.39225, "d4": 0.10915, "d5": 0.09465, "d6": 0.0823}


@pytest.fixture(scope="module")
def model():
    return mujoco.MjModel.from_xml_path(str(ASSETS_DIR / "tomm_scene.xml"))


@pytest.mark.parametrize("side", ["left", "right"])
def test_ur5_link_lengths_and_axes(model, side):
    pos = {b: model.body(f"{side}_{b}").pos for b in
           ("shoulder_link", "upper_arm_link", "forearm_link", "wrist_1_link", "wrist_2_link", "wrist_3_link", "hand")}
    assert pos["shoulder_link"][2] == pytest.approx(UR5_DH["d1"])
    assert pos["forearm_link"][2] == pytest.approx(UR5_DH["a2"])
    assert pos["wrist_1_link"][2] == pytest.approx(UR5_DH["a3"])
    # The shoulder, elbow and wrist-1 offsets sum to d4 along the joint axes.
    assert pos["upper_arm_link"][1] + pos["forearm_link"][1] + pos["wrist_2_link"][1] == pytest.approx(UR5_DH["d4"])
    assert pos["wrist_3_link"][2] == pytest.approx(UR5_DH["d5"])
    assert pos["hand"][1] == pytest.approx(UR5_DH["d6"])
    axes = [tuple(model.joint(f"{side}_{j}").axis) for j in UR5_JOINTS]
    assert axes == [(0, 0, 1), (0, 1, 0), (0, 1, 0), (0, 1, 0), (0, 0, 1), (0, 1, 0)]
    assert all(model.joint(f"{side}_{j}").type == mujoco.mjtJoint.mjJNT_HINGE for j in UR5_JOINTS)


def test_named_sensors_camera_and_actuators(model):
    sensors = {model.sensor(i).name: model.sensor(i).type for i in range(model.nsensor)}
    for side in ("left", "right"):
        assert sensors[f"{side}_palm_force"] == mujoco.mjtSensor.mjSENS_TOUCH
        assert sensors[f"{side}_palm_proximity"] == mujoco.mjtSensor.mjSENS_RANGEFINDER
    assert model.camera("head_camera").id >= 0
    assert model.nu == 12
    assert all(model.actuator(i).name for i in range(model.nu))
    assert all(model.body(i).name for i in range(1, model.nbody))
    assert all(model.geom(i).name for i in range(model.ngeom))
    assert all(model.site(i).name for i in range(model.nsite))


def test_only_palms_box_table_floor_collide(model):
    colliding = {model.geom(i).name for i in range(model.ngeom) if model.geom_contype[i] or model.geom_conaffinity[i]}
    assert colliding == {"left_palm_pad", "right_palm_pad", "box_geom", "table_top", "floor"}
    # Palms are on joints (not mocap), with the measured grasp settings.
    assert not model.body_mocapid[model.body("left_palm").id] >= 0
    assert model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC and model.opt.impratio == 10
    g = model.geom("left_palm_pad").id
    # condim 4; the pad defers friction (MuJoCo takes the larger) and compliance (solmix) to the box,
    # whose cardboard friction is 1.0 as measured for a squeeze grasp.
    assert model.geom_condim[g] == 4 and model.geom_friction[g][0] < 0.1 and model.geom_solmix[g] < 0.01
    assert model.geom_priority[g] == 0


def test_rendering_is_lean(model):
    assert model.vis.global_.offwidth == 128 and model.vis.global_.offheight == 64
    assert model.vis.quality.shadowsize == 0
    assert not any(model.light_castshadow)


def test_home_pose_and_fixed_hand_orientation():
    env = TommBoxLiftEnv()
    obs, _ = env.reset(seed=0)
    np.testing.assert_allclose(obs["agent_pos"][0:3], HOME_HAND_POSITIONS[0], atol=3e-3)
    np.testing.assert_allclose(obs["agent_pos"][5:8], HOME_HAND_POSITIONS[1], atol=3e-3)
    # Move the hands around the workspace: positions track, orientation stays fixed.
    targets = [np.array([0.6, 0.25, 0.85, 0.6, -0.25, 0.85]), np.array([0.5, 0.1, 1.0, 0.7, -0.2, 0.82])]
    for target in targets:
        for _ in range(15):
            obs, *_ = env.step(target.astype(np.float32))
        np.testing.assert_allclose(obs["agent_pos"][[0, 1, 2, 5, 6, 7]], target, atol=4e-3)
        for k, side in enumerate(("left", "right")):
            rot = env.data.site(f"{side}_hand_point").xmat.reshape(3, 3)
            angle = np.degrees(np.arccos(np.clip((np.trace(HAND_ROTATIONS[k].T @ rot) - 1) / 2, -1, 1)))
            assert angle < 2.0
    env.close()


@pytest.mark.parametrize("corner", list(itertools.product((0, 1), repeat=3)))
def test_workspace_box_is_reachable_at_its_corners(corner):
    """The clamp box is the whole workspace rule: the hands reach each of its corners (both at once,
    mirrored), through the sim's own low level. The box is moved out of the way (a small one in the
    table's far corner) so that only reach is tested."""
    env = TommBoxLiftEnv(box_width=0.05, box_depth=0.05, box_height=0.05, box_position=(0.95, 0.55))
    env.reset(seed=0)
    left = np.array([(TOMM_ACTION_LOW, TOMM_ACTION_HIGH)[c][i] for i, c in enumerate(corner)])
    right = left * np.array([1, -1, 1])
    target = np.r_[left, right].astype(np.float32)
    start = env._command.copy()
    for t in range(40):  # a sane ramp over 3 s, then hold
        obs, _, term, _, info = env.step((start + min(1.0, (t + 1) / 30) * (target - start)).astype(np.float32))
    assert not term, info["end_reason"]
    np.testing.assert_allclose(obs["agent_pos"][[0, 1, 2, 5, 6, 7]], target, atol=5e-3)
    env.close()
