"""Feature names shared by the simulated and the real robots (docs/architecture.md, "Features").

Vectors are ordered left side first, then right side, halves of equal size. The sims expose
the same lists as `env.unwrapped.state_names` / `action_names`; the sim robots check that they
agree when they connect, so a robot's features can be described before anything is connected
(LeRobot asks for `observation_features` before `connect()`).
"""

from __future__ import annotations

SIDES = ("left", "right")
CAMERAS = ("left", "right")
"""Camera names: the head camera image cropped to each side (paper Fig. 2 / Fig. 3)."""
IMAGE_SHAPE = (64, 64, 3)

TOMM_STATE_NAMES = [
    f"{side}_{name}" for side in SIDES for name in ("hand_x", "hand_y", "hand_z", "force", "proximity")
]
TOMM_ACTION_NAMES = [f"{side}_{name}" for side in SIDES for name in ("hand_x", "hand_y", "hand_z")]
TOMM_FORCE_NAMES = ["left_force", "right_force"]

AIREC_STATE_NAMES = [
    f"{side}_{name}"
    for side in SIDES
    for name in (
        [f"joint_{i}" for i in range(1, 7)]
        + [f"index_force_{i}" for i in range(1, 5)]
        + [f"middle_force_{i}" for i in range(1, 5)]
    )
]
AIREC_ACTION_NAMES = [f"{side}_joint_{i}" for side in SIDES for i in range(1, 7)]
AIREC_FORCE_NAMES = {
    side: [f"{side}_{finger}_force_{i}" for finger in ("index", "middle") for i in range(1, 5)] for side in SIDES
}

ROBOT_NAMES = {
    "tomm": (TOMM_STATE_NAMES, TOMM_ACTION_NAMES),
    "airec": (AIREC_STATE_NAMES, AIREC_ACTION_NAMES),
}
"""robot family -> (state names, action names)."""


ROLLOUT_SUFFIX = ".pos"
"""`lerobot-rollout` 0.6.1 hands the policy only scalar features named `*.pos` / `*.vel`
(rollout/context.py); a robot config's `feature_suffix=".pos"` makes ours pass that filter."""


def observation_features(family: str, suffix: str = "") -> dict[str, type | tuple]:
    """LeRobot `observation_features`: named floats (+ `suffix`), then the two 64x64x3 cameras."""
    state_names, _ = ROBOT_NAMES[family]
    return {**dict.fromkeys((n + suffix for n in state_names), float), **dict.fromkeys(CAMERAS, IMAGE_SHAPE)}


def action_features(family: str, suffix: str = "") -> dict[str, type]:
    _, action_names = ROBOT_NAMES[family]
    return dict.fromkeys((n + suffix for n in action_names), float)


def action_to_array(action: dict, names: list[str], suffix: str = ""):
    """Named action dict -> float32 vector in `names` order; a clear error on missing names.

    Accepts each name with or without `suffix`, so a teleoperator that speaks the plain
    names drives a robot configured with a suffix.
    """
    import numpy as np

    values, missing = [], []
    for n in names:
        if n + suffix in action:
            values.append(float(action[n + suffix]))
        elif n in action:
            values.append(float(action[n]))
        else:
            missing.append(n + suffix)
    if missing:
        expected = {n + suffix for n in names} | set(names)
        extra = sorted(set(action) - expected)
        raise KeyError(f"action is missing {missing}" + (f" (it has unexpected {extra})" if extra else ""))
    return np.asarray(values, dtype=np.float32)
