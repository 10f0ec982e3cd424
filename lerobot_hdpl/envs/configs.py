"""LeRobot env types `tomm` and `airec`: `lerobot-eval --env.type=tomm --env.task=box_22cm`.

Each is a small dataclass over `BoxLiftEnvConfig`, which declares the features LeRobot maps to policy
inputs (`pixels/left` -> `observation.images.left`, `pixels/right` -> `observation.images.right`,
`agent_pos` -> `observation.state`, `action`) and hands `task` and the box overrides to the Gymnasium env.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from lerobot.configs import FeatureType, PolicyFeature
from lerobot.envs.configs import EnvConfig
from lerobot.utils.constants import ACTION, OBS_IMAGES, OBS_STATE

IMAGE_SHAPE = (64, 64, 3)


@dataclass
class BoxLiftEnvConfig(EnvConfig):
    """Shared fields of the box-lifting env types (not registered itself).

    task: condition set (`taught` cycles the taught conditions by seed; see `conditions(robot, task)`).
    fps: policy rate, 10 Hz as in the paper. episode_length: control steps per episode.
    box_*: optional overrides of every box parameter (None keeps the condition's value).
    position_jitter_m: box placement noise per episode.
    outcome_log: JSONL file that gets each finished episode's seed, condition and outcome class (None: off);
        `lerobot-hdpl reproduce` reads it beside lerobot-eval's eval_info.json.
    """

    task: str | None = "taught"
    fps: int = 10
    episode_length: int = 180
    box_width: float | None = None
    box_depth: float | None = None
    box_height: float | None = None
    box_mass: float | None = None
    box_friction: float | None = None
    box_yaw_deg: float | None = None
    box_position: list[float] | None = None
    box_rgba: list[float] | None = None
    box_solref: list[float] | None = None
    position_jitter_m: float = 0.005
    outcome_log: str | None = None
    features: dict[str, PolicyFeature] = field(default_factory=dict)
    features_map: dict[str, str] = field(
        default_factory=lambda: {
            ACTION: ACTION,
            "agent_pos": OBS_STATE,
            "pixels/left": f"{OBS_IMAGES}.left",
            "pixels/right": f"{OBS_IMAGES}.right",
        }
    )

    # Per robot (class attributes, not CLI fields).
    GYM_ID = ""
    STATE_DIM = 0
    ACTION_DIM = 0

    def __post_init__(self):
        if not self.features:
            self.features = {
                ACTION: PolicyFeature(type=FeatureType.ACTION, shape=(self.ACTION_DIM,)),
                "agent_pos": PolicyFeature(type=FeatureType.STATE, shape=(self.STATE_DIM,)),
                "pixels/left": PolicyFeature(type=FeatureType.VISUAL, shape=IMAGE_SHAPE),
                "pixels/right": PolicyFeature(type=FeatureType.VISUAL, shape=IMAGE_SHAPE),
            }

    @property
    def package_name(self) -> str:
        return "lerobot_hdpl.envs"

    @property
    def gym_id(self) -> str:
        return self.GYM_ID

    @property
    def gym_kwargs(self) -> dict:
        kwargs = {
            "task": self.task,
            "max_episode_steps": self.episode_length,
            "episode_steps": self.episode_length,
            "position_jitter_m": self.position_jitter_m,
        }
        if self.outcome_log:
            kwargs["outcome_log"] = self.outcome_log
        for name in ("box_width", "box_depth", "box_height", "box_mass", "box_friction", "box_yaw_deg"):
            if getattr(self, name) is not None:
                kwargs[name] = getattr(self, name)
        for name in ("box_position", "box_rgba", "box_solref"):
            if getattr(self, name) is not None:
                kwargs[name] = tuple(getattr(self, name))
        return kwargs


@EnvConfig.register_subclass("tomm")
@dataclass
class TommEnv(BoxLiftEnvConfig):
    """TOMM (Experiment 1). task: box_26cm, box_32cm, box_22cm (untaught), taught. 180 steps."""

    task: str | None = "taught"
    episode_length: int = 180
    GYM_ID = "lerobot_hdpl/TommBoxLift-v0"
    STATE_DIM = 10
    ACTION_DIM = 6


@EnvConfig.register_subclass("airec")
@dataclass
class AirecEnv(BoxLiftEnvConfig):
    """AIREC (Experiment 2). task: fabric, cardboard, blue, white, untrained, taught. 151 steps."""

    task: str | None = "taught"
    episode_length: int = 151
    GYM_ID = "lerobot_hdpl/AirecBoxLift-v0"
    STATE_DIM = 28
    ACTION_DIM = 12
