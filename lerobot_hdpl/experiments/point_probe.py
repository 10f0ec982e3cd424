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

Points that see the box are not yet a reach that follows it. With `reach_steps` the probe goes on
in closed loop from each reset for that many steps, and runs the demonstrator from the same reset,
and `ReachProbe` asks, step by step, of the policy and the demonstrator alike:

- how far each hand has moved sideways per metre the box stands aside (`sideways_gain`, the slope
  over resets: the demonstrator's reaches 1 as its palms arrive, a reach that ignores the box stays 0);
- how far the hands' gap has changed per metre of box width (`width_gain`; TOMM's widths);
- how well a linear readout of each LSTM's hidden state predicts the box's sideways position
  (`state_readout_rms_m`, ridge, leave one out): whether the LSTMs carry what the points saw.

So a blind reach is told from one that knows where the box is and does not act on it. The states
carry the box whenever the points move with it, even in a barely trained policy (a 4-step one reads
it to 0.4-1.3 cm): the readout says what the states hold, the gains what the hands do with it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from lerobot_hdpl.experiments.closed_loop import GYM_IDS
from lerobot_hdpl.policies.sarnn.core import SIDES  # the sides the policy's `<side>_points` trace keys name


STATE_READOUT_RIDGES = (0.1, 1.0, 10.0, 100.0, 1000.0)
"""Ridge penalties tried for the hidden-state readouts (standardised features), the best kept, as
scikit-learn's RidgeCV picks its alpha by the same leave-one-out error: an LSTM state has more
dimensions than the probe has resets, where plain least squares would fit any target exactly, and
how much to shrink depends on how many of them carry the box. Keeping the best of five is slightly
optimistic; a state that carries nothing still reads out no better than the mean."""


def loo_readout_rms(features: np.ndarray, target: np.ndarray, ridge: float = 0.0) -> float:
    """RMS error of a linear readout (with bias) of `target` (N,) from `features` (N, F), leave one out:
    each sample is predicted by a readout fitted on all the others, so one that only memorises gets no
    credit. `ridge` 0: least squares on the raw features; > 0: features standardised and their
    weights (not the bias) penalised by `ridge`, for more features than samples."""
    n = len(target)
    if n < 3:
        raise ValueError(f"a leave-one-out readout needs at least 3 resets, got {n}")
    if ridge > 0:
        scaled = (features - features.mean(axis=0)) / (features.std(axis=0) + 1e-8)
        design = np.concatenate([scaled, np.ones((n, 1))], axis=1)
        penalty = ridge * np.diag([1.0] * scaled.shape[1] + [0.0])
        hat = design @ np.linalg.solve(design.T @ design + penalty, design.T)
        # A linear smoother's leave-one-out residual, without refitting N times.
        errors = (target - hat @ target) / (1.0 - np.diag(hat))
        return float(np.sqrt(np.mean(np.square(errors))))
    design = np.concatenate([features, np.ones((n, 1))], axis=1)
    errors = []
    for held_out in range(n):
        kept = np.arange(n) != held_out
        weights, *_ = np.linalg.lstsq(design[kept], target[kept], rcond=None)
        errors.append(design[held_out] @ weights - target[held_out])
    return float(np.sqrt(np.mean(np.square(errors))))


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
        return loo_readout_rms(self.points.reshape(len(self.points), -1), self.box_xy_m[:, axis])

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


def per_step_slopes(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Per step, the least-squares slope of y (N, T, ...) on x (N,) over the resets still running there
    (finite y); NaN where fewer than 3 are, or x does not vary."""
    slopes = np.full(y.shape[1:], np.nan)
    for t in range(y.shape[1]):
        for index in np.ndindex(y.shape[2:]):
            values = y[(slice(None), t, *index)]
            running = np.isfinite(values)
            if running.sum() >= 3 and np.ptp(x[running]) > 1e-9:
                slopes[(t, *index)] = np.polyfit(x[running], values[running], 1)[0]
    return slopes


@dataclass
class ReachProbe:
    """The first control steps of closed-loop episodes from many resets, with the demonstrator's from
    the same resets; rows after an episode ended early are NaN."""

    box_xy_m: np.ndarray
    """(N, 2): the box's start position on the table (x forward, y to the robot's left), privileged."""
    box_width_m: np.ndarray
    """(N,): the box's width, the distance between the faces the hands close on."""
    hands_m: np.ndarray
    """(N, T, 2, 3): the policy's left and right hand points (world frame) at each step, before its command."""
    demonstrator_hands_m: np.ndarray
    """(N, T, 2, 3): the demonstrator's, from the same resets."""
    states: dict[str, np.ndarray]
    """Each LSTM's hidden state the policy continues from after each step (`left_h`, ...): (N, T, H)."""

    def sideways_gain(self, demonstrator: bool = False) -> np.ndarray:
        """(T, 2): each hand's sideways position per metre of the box's (left, right): 1 follows it."""
        hands = self.demonstrator_hands_m if demonstrator else self.hands_m
        return per_step_slopes(self.box_xy_m[:, 1], hands[..., 1])

    def width_gain(self, demonstrator: bool = False) -> np.ndarray | None:
        """(T,): the hands' sideways gap per metre of box width (1: closes to each width); None with one width."""
        if np.ptp(self.box_width_m) < 1e-9:
            return None
        hands = self.demonstrator_hands_m if demonstrator else self.hands_m
        return per_step_slopes(self.box_width_m, hands[:, :, 0, 1] - hands[:, :, 1, 1])

    def state_readout_rms_m(self) -> dict[str, np.ndarray]:
        """Per LSTM, (T,): the RMS error of reading the box's sideways position from its hidden state
        (the best of `STATE_READOUT_RIDGES`, leave one out), over the resets still running at each step."""
        readouts = {}
        for key, states in self.states.items():
            rms = np.full(states.shape[1], np.nan)
            for t in range(states.shape[1]):
                running = np.isfinite(states[:, t]).all(axis=-1)
                if running.sum() >= 3:
                    rms[t] = min(loo_readout_rms(states[running, t], self.box_xy_m[running, 1], ridge)
                                 for ridge in STATE_READOUT_RIDGES)
            readouts[key] = rms
        return readouts

    def summary(self) -> dict[str, object]:
        """The probe's curves, JSON-ready (NaN as null), and their values at the last step."""
        def listed(values: np.ndarray) -> list:
            return [None if not np.isfinite(v) else round(float(v), 4) for v in values]

        curves = {}
        for who, demonstrator in (("policy", False), ("demonstrator", True)):
            gain, width = self.sideways_gain(demonstrator), self.width_gain(demonstrator)
            curves[who] = {"sideways_gain": {side: listed(gain[:, i]) for i, side in enumerate(SIDES)},
                           "width_gain": None if width is None else listed(width)}
        curves["policy"]["state_box_y_readout_rms_m"] = {k: listed(v) for k, v in self.state_readout_rms_m().items()}
        last = {who: {"sideways_gain": {side: c["sideways_gain"][side][-1] for side in SIDES},
                      "width_gain": None if c["width_gain"] is None else c["width_gain"][-1]}
                for who, c in curves.items()}
        last["policy"]["state_box_y_readout_rms_m"] = {
            k: v[-1] for k, v in curves["policy"]["state_box_y_readout_rms_m"].items()}
        return {"resets": len(self.box_xy_m), "steps": self.hands_m.shape[1],
                "box_y_spread_m": float(np.std(self.box_xy_m[:, 1])), "last_step": last, **curves}


def _hidden_state_keys(step: dict) -> list[str]:
    """The trace's LSTM hidden states: hierarchical `left_h`, `right_h`, `union_h`; single `h`."""
    return [key for key in step if key == "h" or key.endswith("_h")]


@torch.no_grad()
def probe_box(policy, preprocessor, postprocessor, robot: str, tasks: list[str] | tuple[str, ...],
              resets_per_task: int, seed: int, reach_steps: int = 0,
              demonstrator: dict | None = None) -> tuple[PointProbe, ReachProbe | None]:
    """Reset the sim `resets_per_task` times per task (seeds `seed`, `seed` + 1, ...: each cycles the
    task's positions) and encode the first step's points, as `lerobot-eval`'s first step does; with
    `reach_steps` > 0, go on in closed loop for that many steps and run the demonstrator from the same
    resets (the `ReachProbe`; else None). `demonstrator`: the env's demonstrator arguments
    (`training_data.demonstrator_settings`; None: plain); they change its plan, not the scene."""
    import gymnasium as gym

    names, box_xy, widths, points, first_images = [], [], [], [], None
    hands, demonstrator_hands, states = [], [], []
    for task in tasks:
        env = gym.make(GYM_IDS[robot], task=task, **(demonstrator or {}))
        sim = env.unwrapped
        try:
            for i in range(resets_per_task):
                obs, _ = env.reset(seed=seed + i)
                box_xy.append(np.asarray(sim.box_start_pos[:2], dtype=np.float64))
                widths.append(sim.condition.width_m)
                names.append(task)
                if first_images is None:
                    first_images = np.stack([obs["pixels"][side] for side in SIDES])
                first_points, episode_hands, episode_states = _policy_reach(
                    env, obs, policy, preprocessor, postprocessor, max(reach_steps, 1))
                points.append(first_points)
                if reach_steps:
                    hands.append(episode_hands)
                    states.append(episode_states)
                    demonstrator_hands.append(_demonstrator_hands(env, seed + i, reach_steps))
        finally:
            env.close()
    policy.reset()
    point_probe = PointProbe(names, np.stack(box_xy), np.stack(points), first_images)
    if not reach_steps:
        return point_probe, None
    stacked_states = {key: np.stack([s[key] for s in states]) for key in states[0]}
    return point_probe, ReachProbe(np.stack(box_xy), np.asarray(widths, dtype=np.float64), np.stack(hands),
                                   np.stack(demonstrator_hands), stacked_states)


def _policy_reach(env, obs, policy, preprocessor, postprocessor, steps: int):
    """The policy in closed loop from a reset's `obs` for up to `steps` steps: the first step's points
    (2, k, 2), the hand points (steps, 2, 3) before each command, and each LSTM's hidden state after
    it (key -> (steps, H)); NaN after the episode ended."""
    from lerobot.envs.utils import preprocess_observation

    sim = env.unwrapped
    policy.reset()
    hands = np.full((steps, 2, 3), np.nan)
    states: dict[str, np.ndarray] = {}
    for t in range(steps):
        hands[t] = sim.hand_positions_m
        action = postprocessor(policy.select_action(preprocessor(preprocess_observation(obs))))
        step = policy.last_step
        if t == 0:
            first_points = np.stack([step[f"{side}_points"][0].float().numpy() for side in SIDES])
        for key in _hidden_state_keys(step):
            hidden = step[key][0].float().numpy()
            if key not in states:
                states[key] = np.full((steps, hidden.shape[-1]), np.nan)
            states[key][t] = hidden
        obs, _, terminated, truncated, _ = env.step(action[0].numpy())
        if terminated or truncated:
            break
    return first_points, hands, states


def _demonstrator_hands(env, seed: int, steps: int) -> np.ndarray:
    """(steps, 2, 3): the demonstrator's hand points from `env.reset(seed)`, NaN after its episode ended."""
    env.reset(seed=seed)
    sim = env.unwrapped
    hands = np.full((steps, 2, 3), np.nan)
    for t in range(steps):
        hands[t] = sim.hand_positions_m
        _, _, terminated, truncated, _ = env.step(sim.expert_action())
        if terminated or truncated:
            break
    return hands
