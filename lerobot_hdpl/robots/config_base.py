"""Fields the TOMM and AIREC robot configs share: one base for the two sims, one for the two
real robots. Not registered themselves; `config_<robot>.py` registers each robot type."""

from __future__ import annotations

from dataclasses import dataclass

from lerobot.robots import RobotConfig


@dataclass
class SimRobotConfig(RobotConfig):
    """A MuJoCo sim as a LeRobot robot, cameras `left`/`right` 64x64x3.

    Attributes:
        task: the env's condition name (TOMM: `taught`, `box_26cm`, `box_32cm`, `box_22cm`;
            AIREC: `taught`, `fabric`, `cardboard`, `blue`, `white`, `untrained`).
        seed: seed of the first episode; episode k is reset with `seed + k`.
        auto_reset: start the next episode as soon as one ends (needed by `lerobot-record`,
            which only counts time); `lerobot-hdpl collect` resets explicitly.
        condition_index / repetition: pin every episode to one condition of `task` (empty:
            the env picks it from the seed). With `seed`, they reproduce a recorded episode,
            e.g. for `lerobot-replay` (the values are in a collect dataset's
            meta/hdpl_protocol.json).
        feature_suffix: appended to every motor/sensor feature name. Leave empty for recording
            (the dataset names of docs/architecture.md); `.pos` for `lerobot-rollout`, which in
            LeRobot 0.6.1 hands the policy only scalar features named `*.pos` / `*.vel`.
        ease_grip: the scripted demonstrator (`bimanual_scripted`) relaxes its squeeze on the
            set-down box before letting go (the env's `ease_grip`; `lerobot-hdpl collect --ease-grip`).
        eased_grip_depth_m: with `ease_grip`, how far inside the box faces the hands relax to
            (negative: clear of them; None: `envs.expert.EASED_GRIP_DEPTH_M`, 3 mm).
        guarded_close: the scripted demonstrator reaches a pre-grasp pose fixed on the table and
            closes each hand until it touches the box (TOMM and AIREC; `lerobot-hdpl collect --guarded-close`).
        close_hesitation_steps: with `guarded_close`, each hand's pauses before and within its close
            last up to this many control steps (0: none; `lerobot-hdpl collect --close-hesitation-steps`).
        squeeze_by_force: with `guarded_close`, each hand squeezes to a felt palm force, not to a
            depth (`lerobot-hdpl collect --squeeze-by-force`).
        squeeze_overpress_m: with `squeeze_by_force`, how far past its squeeze each hand is pushed at
            most, a few steps at a time, in the command sent only (0: never; `lerobot-hdpl collect
            --squeeze-overpress-mm`, which adds the robot's `expert_overpress()` to what it sends;
            `lerobot-record` sends the teleoperator's command as it is).
        position_jitter_m: box placement noise per episode, uniform on each horizontal axis (None:
            the env's 5 mm; `lerobot-hdpl collect --placement-jitter-mm`).
        squeeze_depth_m: [low, high] metres the scripted demonstrator squeezes past the box faces,
            drawn per episode (None: its own range; `lerobot-hdpl collect --squeeze-depth-mm`).
        stay_after_release: the scripted demonstrator's opened hands stay beside the put-back box
            instead of going home (`lerobot-hdpl collect --stay-after-release`).
    """

    task: str = "taught"
    seed: int = 0
    auto_reset: bool = True
    condition_index: int | None = None
    repetition: int | None = None
    feature_suffix: str = ""
    ease_grip: bool = False
    eased_grip_depth_m: float | None = None
    guarded_close: bool = False
    close_hesitation_steps: float = 0.0
    squeeze_by_force: bool = False
    squeeze_overpress_m: float = 0.0
    position_jitter_m: float | None = None
    squeeze_depth_m: list[float] | None = None
    stay_after_release: bool = False


@dataclass
class RealRobotConfig(RobotConfig):
    """A real robot reached through ROS 2, with the same features as its sim.

    Attributes:
        head_camera_topic: sensor_msgs/msg/Image (rgb8 or bgr8), cropped to `left_crop` /
            `right_crop` ([x, y, w, h] pixels; empty: that half) and resized to 64x64.
        force_limit_n: a hand force above this stops all commands (the paper's force error).
        low_level_rate_hz: rate of the Eq. 3 interpolated commands (paper: 50 Hz).
        connect_timeout_s: how long `connect()` waits for every topic's first message.
        feature_suffix: appended to every motor/sensor feature name (see `SimRobotConfig`).
    """

    head_camera_topic: str = ""
    left_crop: list[int] | None = None
    right_crop: list[int] | None = None
    force_limit_n: float = 20.0
    low_level_rate_hz: int = 50
    connect_timeout_s: float = 5.0
    feature_suffix: str = ""

    def __post_init__(self):
        super().__post_init__()
        for name in ("left_crop", "right_crop"):
            crop = getattr(self, name)
            if crop is not None and len(crop) == 0:
                setattr(self, name, None)
            elif crop is not None and len(crop) != 4:
                raise ValueError(f"{name} must be [x, y, w, h], got {crop}")

    def _check_limits(self, low_name: str, high_name: str, size: int, what: str) -> None:
        """Both limit lists have `size` entries and low <= high element-wise."""
        low, high = getattr(self, low_name), getattr(self, high_name)
        for name, values in ((low_name, low), (high_name, high)):
            if len(values) != size:
                raise ValueError(f"{name} must be {what}, got {values}")
        if any(lo > hi for lo, hi in zip(low, high, strict=True)):
            raise ValueError(f"{low_name} {low} must be <= {high_name} {high}")
