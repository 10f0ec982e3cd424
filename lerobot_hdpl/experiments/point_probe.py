"""Do the attention points see the box? A probe of the first control step.

At an episode's first step both arms are in their home pose, so everything that differs between
episodes in the images is the box: its position and which object it is. The SARNN policies see
the images only through their attention points, so whatever the points do not encode at that step,
the LSTMs cannot know before touch: where to reach. The probe resets the sim over many conditions
and seeds, runs one `select_action` each, and asks two things of the encoded points:

- how far each point moves between resets (`point_spread`): a point that sits on the same pixel in
  every reset ignores the scene;
- how well a linear readout of all points predicts the box's position (`readout_rms_m`, leave one
  reset out): near the box's own spread, the points carry nothing about where it stands.

A readout is the least a downstream LSTM could extract, not the most; but points that do not
move at all between resets carry nothing for any readout.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from lerobot_hdpl.experiments.closed_loop import GYM_IDS
from lerobot_hdpl.policies.sarnn.core import SIDES  # the sides the policy's `<side>_points` trace keys name


@dataclass
class PointProbe:
    """The first step's attention points of `resets` sim resets, with where the box stood."""

    tasks: list[str]
    """The env task of each reset."""
    box_xy_m: np.ndarray
    """(N, 2): the box's start position on the table (x forward, y to the robot's left), privileged."""
    points: np.ndarray
    """(N, 2, k, 2): each reset's encoded points, per side (left, right), (x, y) in image widths."""
    first_images: np.ndarray
    """(2, H, W, 3) uint8: the left and right images of the first reset, to draw the points on."""

    def point_spread(self) -> np.ndarray:
        """(2, k): how far each point moves between resets, the RMS distance from its mean (image widths)."""
        centred = self.points - self.points.mean(axis=0, keepdims=True)
        return np.sqrt(np.mean(np.sum(centred**2, axis=-1), axis=0))

    def box_spread_m(self, axis: int = 1) -> float:
        """The std of the box's start position along `axis` (0: x, 1: y) over the resets."""
        return float(np.std(self.box_xy_m[:, axis]))

    def readout_rms_m(self, axis: int = 1) -> float:
        """RMS error of a least-squares linear readout of the box's position along `axis` from all points.

        Leave one out: each reset is predicted by a readout fitted on all the others, so a readout
        that only memorises gives no credit. Points that never move leave only the bias, and the
        error is then the box's spread times N / (N - 1), the price of leaving one out.
        """
        n = len(self.box_xy_m)
        if n < 3:
            raise ValueError(f"a leave-one-out readout needs at least 3 resets, got {n}")
        features = np.concatenate([self.points.reshape(n, -1), np.ones((n, 1))], axis=1)
        target = self.box_xy_m[:, axis]
        errors = []
        for held_out in range(n):
            kept = np.arange(n) != held_out
            weights, *_ = np.linalg.lstsq(features[kept], target[kept], rcond=None)
            errors.append(features[held_out] @ weights - target[held_out])
        return float(np.sqrt(np.mean(np.square(errors))))

    def summary(self) -> dict[str, object]:
        """The probe's numbers, JSON-ready (metres and image widths)."""
        return {
            "resets": len(self.tasks),
            "tasks": sorted(set(self.tasks)),
            "box_y_spread_m": self.box_spread_m(1),
            "box_y_readout_rms_m": self.readout_rms_m(1),
            "box_x_spread_m": self.box_spread_m(0),
            "box_x_readout_rms_m": self.readout_rms_m(0),
            "point_spread": {side: self.point_spread()[i].round(4).tolist() for i, side in enumerate(SIDES)},
        }


@torch.no_grad()
def probe_first_step(policy, preprocessor, postprocessor, robot: str, tasks: list[str] | tuple[str, ...],
                     resets_per_task: int, seed: int) -> PointProbe:
    """Reset the sim `resets_per_task` times per task (seeds `seed`, `seed` + 1, ...: each cycles the
    task's positions) and encode the first step's points, as `lerobot-eval`'s first step does."""
    import gymnasium as gym
    from lerobot.envs.utils import preprocess_observation

    names, box_xy, points, first_images = [], [], [], None
    for task in tasks:
        env = gym.make(GYM_IDS[robot], task=task)
        try:
            for i in range(resets_per_task):
                obs, _ = env.reset(seed=seed + i)
                policy.reset()
                policy.select_action(preprocessor(preprocess_observation(obs)))
                step = policy.last_step
                points.append(np.stack([step[f"{side}_points"][0].float().numpy() for side in SIDES]))
                box_xy.append(np.asarray(env.unwrapped.box_start_pos[:2], dtype=np.float64))
                names.append(task)
                if first_images is None:
                    first_images = np.stack([obs["pixels"][side] for side in SIDES])
        finally:
            env.close()
    policy.reset()
    return PointProbe(names, np.stack(box_xy), np.stack(points), first_images)
