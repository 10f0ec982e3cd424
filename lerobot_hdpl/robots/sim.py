"""The MuJoCo sims as LeRobot robots: what `tomm_sim` and `airec_sim` share.

`send_action` takes the next 10 Hz command and steps the env once; the env applies Eq. 3's
50 Hz interpolation inside that step (`lerobot_hdpl.control`, the same helper the real robots'
low-level loop uses). When the env's episode ends, the robot resets it with the next seed
(`config.seed + episodes done`), so a recording tool that only knows about time, like
`lerobot-record`, keeps getting observations; `reset_episode()` starts one explicitly (the
`lerobot-hdpl collect` protocol does that).

With `lerobot-record` the dataset's episodes are cut by `--dataset.episode_time_s` and
`--dataset.reset_time_s`, not by the env: at 10 fps, `episode_time_s=18` (TOMM, 180 frames) or
`15.1` (AIREC, 151 frames) with `reset_time_s=0` keeps them aligned as long as the loop keeps
up with real time; `lerobot-hdpl collect` records the exact protocol without that caveat.
`lerobot-replay` of episode k of a collect dataset starts the sim exactly as recorded with
`--robot.seed=<seed> --robot.condition_index=<condition_index> --robot.repetition=<repetition>`
(the values of episode k in meta/hdpl_protocol.json), plus `--robot.position_jitter_m=<placement_jitter_m>`
for a dataset recorded with `collect --placement-jitter-mm` and
`--robot.close_hesitation_steps=<close_hesitation_steps>` for one recorded with `collect --close-hesitation-steps`
(and `--robot.squeeze_by_force=true` for `collect --squeeze-by-force`). An episode recorded with
`collect --squeeze-overpress-mm` replays without its pushes, which were sent but not recorded (as
`--command-noise`'s), so its palms press less than they did.
"""

from __future__ import annotations

import logging

import numpy as np
from lerobot.robots import Robot
from lerobot.utils.decorators import check_if_already_connected, check_if_not_connected

from lerobot_hdpl.robots import names, sim_registry
from lerobot_hdpl.robots.device_mixins import BimanualFeaturesMixin, NoCalibrationMixin

logger = logging.getLogger(__name__)


class SimBimanualRobot(BimanualFeaturesMixin, NoCalibrationMixin, Robot):
    """Base of `TommSim` / `AirecSim`; subclasses set `family` and `gym_id`."""

    gym_id: str = ""

    def __init__(self, config):
        super().__init__(config)
        self.config = config
        self.cameras: dict = {}  # rendered by the env, not LeRobot cameras
        self.env = None
        self._init_features(config)
        self.last_obs: dict | None = None
        self.last_info: dict = {}
        self.episodes_started = 0
        self.episode_steps = 0
        self.episode_done = False

    @property
    def is_connected(self) -> bool:
        return self.env is not None

    @property
    def unwrapped(self):
        return self.env.unwrapped

    @check_if_already_connected
    def connect(self, calibrate: bool = True) -> None:
        import gymnasium as gym

        import lerobot_hdpl.envs  # noqa: F401  (registers the gym ids)

        env = gym.make(self.gym_id, task=self.config.task, ease_grip=self.config.ease_grip,
                       eased_grip_depth_m=self.config.eased_grip_depth_m, guarded_close=self.config.guarded_close,
                       close_hesitation_steps=self.config.close_hesitation_steps,
                       squeeze_by_force=self.config.squeeze_by_force,
                       squeeze_overpress_m=self.config.squeeze_overpress_m,
                       position_jitter_m=self.config.position_jitter_m,
                       squeeze_depth_m=self.config.squeeze_depth_m,
                       stay_after_release=self.config.stay_after_release, disable_env_checker=True)
        u = env.unwrapped
        if list(u.state_names) != self.state_names or list(u.action_names) != self.action_names:
            env.close()
            raise RuntimeError(
                f"{self.gym_id} names do not match {self.name}'s features (docs/architecture.md):\n"
                f"  env state  {list(u.state_names)}\n  robot      {self.state_names}\n"
                f"  env action {list(u.action_names)}\n  robot      {self.action_names}"
            )
        self.env = env
        self.reset_episode()
        sim_registry.register(self.id, self)
        logger.info("%s connected (%s, task %s).", self, self.gym_id, self.config.task)

    def reset_episode(self, seed: int | None = None, options: dict | None = None) -> dict:
        """Start a new env episode (default seed: config.seed + episodes started so far)."""
        if seed is None:
            seed = self.config.seed + self.episodes_started
        if options is None and self.config.condition_index is not None:
            options = {"condition_index": self.config.condition_index, "repetition": self.config.repetition or 0}
        obs, info = self.env.reset(seed=int(seed), options=options)
        self.episodes_started += 1
        self.episode_steps = 0
        self.episode_done = False
        self.last_command = None
        self.last_obs, self.last_info = obs, dict(info)
        return obs

    def _to_robot_obs(self, obs: dict) -> dict:
        state = np.asarray(obs["agent_pos"], dtype=np.float32)
        out = {n: float(v) for n, v in zip(self.state_keys, state, strict=True)}
        out["left"] = np.asarray(obs["pixels"]["left"], dtype=np.uint8)
        out["right"] = np.asarray(obs["pixels"]["right"], dtype=np.uint8)
        return out

    @check_if_not_connected
    def get_observation(self) -> dict:
        return self._to_robot_obs(self.last_obs)

    @check_if_not_connected
    def send_action(self, action: dict) -> dict:
        command = names.action_to_array(action, self.action_names, self.feature_suffix)
        self.last_command = command
        obs, _reward, terminated, truncated, info = self.env.step(command)
        self.episode_steps += 1
        self.last_obs, self.last_info = obs, dict(info)
        if terminated or truncated:
            self.episode_done = True
            self.final_info = dict(info)
            logger.info("%s episode ended after %d steps: %s", self, self.episode_steps, info.get("outcome"))
            if self.config.auto_reset:  # the next observation is the next episode's first
                self.reset_episode()
        space = self.env.action_space  # the env clamps commands to its limits: return what it applied
        sent = np.clip(command, space.low, space.high)
        return {n: float(v) for n, v in zip(self.action_keys, sent, strict=True)}

    def expert_action(self) -> dict:
        """The scripted demonstrator's next command for the current episode, named."""
        if self.episode_done and self.last_command is not None:
            q = self.last_command  # the episode ended early: hold (the env ignores it anyway)
        else:
            q = np.asarray(self.unwrapped.expert_action(), dtype=np.float32)
        return {n: float(v) for n, v in zip(self.action_keys, q, strict=True)}

    def expert_overpress(self) -> dict | None:
        """With `squeeze_overpress_m`: the demonstrator's over-press to add to the command sent this
        step, named as `expert_action()` (the recorded command stays the expert's); None otherwise."""
        if not self.config.squeeze_overpress_m or self.episode_done:
            return None
        push = self.unwrapped.expert_overpress()
        return {n: float(v) for n, v in zip(self.action_keys, push, strict=True)}

    @check_if_not_connected
    def disconnect(self) -> None:
        sim_registry.unregister(self.id, self)
        self.env.close()
        self.env = None
        logger.info("%s disconnected.", self)
