"""The LeRobot policy wrapper both SARNN policies share: batch dictionaries in, tensors to `SarnnCore`.

Trace API (for analysis: PCA of internal states, attention plots)
-----------------------------------------------------------------
After every `select_action(batch)`, `policy.last_step` is a dict of tensors, batch first:

- recurrent state the next step continues from: hierarchical `left_h, left_c, right_h, right_c,
  union_h, union_c` (left/right `_c` after the Union-LSTM's Eq. 2 update), plus `left_c_lstm,
  right_c_lstm` (the side LSTMs' own Eq. 1 cell states) and `left_c_hat, right_c_hat` (the
  Union-LSTM's prediction); single `h, c`;
- `left_points, right_points` (B, k, 2): attention points encoded from this step's images, (x, y) in [0, 1];
- `left_points_pred, right_points_pred` (B, k, 2): the points predicted for the next step;
- `state_pred` (B, S): the predicted next sensor state, `action_pred` (B, A): the predicted
  command, both in the paper's normalized [0, 1] range;
- `left_image_pred, right_image_pred` (B, 3, H, W): only with `predict_images_at_inference=True`.

With `config.record_trace=True` (or `policy.record_trace = True`) every step's dict is also
appended to `policy.trace`; `policy.stacked_trace()` stacks them to (T, B, ...) tensors.
`reset()` (called by lerobot-eval per episode) zeroes the recurrent state and clears the trace.
`predict_action_chunk` returns the one-step "chunk" (B, 1, A) and advances the state like
`select_action`: SARNN predicts one step at a time.
"""

from __future__ import annotations

import torch
from lerobot.policies.pretrained import PreTrainedPolicy
from lerobot.utils.constants import ACTION, OBS_STATE
from torch import Tensor

from lerobot_hdpl.policies.sarnn.configuration_sarnn_base import SarnnConfigBase
from lerobot_hdpl.policies.sarnn.core import SIDES, SarnnCore


def _all_finite(x: Tensor, chunk: int = 1 << 20) -> bool:
    """torch.isfinite(x).all(), in chunks so that a training batch needs no full-size temporaries."""
    flat = x.reshape(-1)
    return all(bool(torch.isfinite(part).all()) for part in flat.split(chunk))


class SarnnPolicyBase(PreTrainedPolicy):
    """Shared LeRobot wrapper; subclasses set `config_class`, `name` and `core_class`."""

    config_class = SarnnConfigBase
    name = "sarnn_base"
    core_class: type[SarnnCore] = SarnnCore

    def __init__(self, config: SarnnConfigBase, **kwargs):
        super().__init__(config)
        config.validate_features()
        self.config = config
        self.model = self.core_class(config)
        # lerobot-train passes the dataset statistics the processors normalize with; loading a
        # checkpoint (lerobot-eval) restores the map they gave from the saved weights instead.
        if config.action_offset_from_state and kwargs.get("dataset_stats") is not None:
            self.model.map_states_to_commands(kwargs["dataset_stats"])
        # Optimizer steps taken so far: drives the point-loss ramp; saved with the weights so a
        # resumed run continues the ramp where it stopped.
        self.register_buffer("train_steps", torch.zeros((), dtype=torch.long))
        self.record_trace = config.record_trace
        self.reset()

    # --- LeRobot API -------------------------------------------------------------------------------
    def get_optim_params(self) -> dict:
        return self.parameters()

    def reset(self) -> None:
        """Zero the recurrent state (the paper's initial state) and clear the trace."""
        self._rec_state: dict[str, Tensor] | None = None
        self.last_step: dict[str, Tensor] | None = None
        self.trace: list[dict[str, Tensor]] = []

    def update(self) -> None:
        """Called by lerobot-train after each optimizer step."""
        self.train_steps += 1

    def point_loss_weight(self) -> float:
        ramp = self.config.point_loss_ramp_steps
        frac = 1.0 if ramp <= 0 else min(1.0, float(self.train_steps) / ramp)
        return self.config.point_loss_weight * frac

    def _check_observation(self, batch: dict[str, Tensor], sequence: bool) -> dict[str, Tensor]:
        cfg = self.config
        keys = {"left": cfg.left_image_key, "right": cfg.right_image_key}
        for side, key in keys.items():
            if key not in batch:
                raise KeyError(
                    f"{self.name}: the {side} image '{key}' is missing from the observation "
                    f"(keys: {sorted(k for k in batch if k.startswith('observation'))})"
                )
        if OBS_STATE not in batch:
            raise KeyError(f"{self.name}: '{OBS_STATE}' is missing from the observation")
        lead = 2 if sequence else 1
        state = batch[OBS_STATE]
        if state.dim() != lead + 1 or state.shape[-1] != cfg.state_dim:
            raise ValueError(
                f"{self.name}: '{OBS_STATE}' has shape {tuple(state.shape)}; expected "
                f"{'(B, T, ' if sequence else '(B, '}{cfg.state_dim}) to match the side split "
                f"{len(cfg.side_split()['left_state'])} left + {len(cfg.side_split()['right_state'])} right"
            )
        expected = tuple(cfg.image_shape)
        for key in keys.values():
            img = batch[key]
            if img.dim() != lead + 3 or tuple(img.shape[lead:]) != expected:
                raise ValueError(
                    f"{self.name}: '{key}' has shape {tuple(img.shape)}; the encoders were built for "
                    f"{'(B, T, ' if sequence else '(B, '}{', '.join(map(str, expected))}) images"
                )
        for key in (*keys.values(), OBS_STATE):
            if not _all_finite(batch[key]):
                raise ValueError(f"{self.name}: '{key}' contains NaN or infinite values")
        return {side: batch[key] for side, key in keys.items()}

    @torch.no_grad()
    def predict_action_chunk(self, batch: dict[str, Tensor], **kwargs) -> Tensor:
        """One step: (B, 1, A). Advances the recurrent state."""
        self.eval()
        images = self._check_observation(batch, sequence=False)
        self.model.set_temperature(self.config.temperature)
        action, self._rec_state, trace = self.model.step(
            images,
            batch[OBS_STATE],
            self._rec_state,
            self.config.predict_images_at_inference,
            measured_weight=self.config.measured_input_weight,
            previous=self.last_step,
            measured_point_weight=self.config.measured_point_weight,
            measured_motion_weight=self.config.measured_motion_weight,
        )
        if not torch.isfinite(action).all():
            # Never hand a NaN command to a robot: inputs were checked, so the weights are broken.
            raise RuntimeError(f"{self.name}: the model produced a non-finite action; check the checkpoint")
        self.last_step = trace
        if self.record_trace:
            self.trace.append(trace)
        return action[:, None]

    @torch.no_grad()
    def select_action(self, batch: dict[str, Tensor], **kwargs) -> Tensor:
        """The next command (B, A) in normalized units; carries the recurrent state to the next call."""
        return self.predict_action_chunk(batch)[:, 0]

    def stacked_trace(self) -> dict[str, Tensor]:
        """`policy.trace` as tensors (T, B, ...) per key."""
        if not self.trace:
            return {}
        return {key: torch.stack([step[key] for step in self.trace]) for key in self.trace[0]}

    def forward(self, batch: dict[str, Tensor], reduction: str = "mean") -> tuple[Tensor, dict]:
        """Training loss on sequences (B, T, ...) from LeRobot's delta indices, masked by `*_is_pad`."""
        if reduction != "mean":
            raise NotImplementedError(
                f"{self.name} computes a batch-mean loss only (got reduction={reduction!r})"
            )
        images = self._check_observation(batch, sequence=True)
        state = batch[OBS_STATE]
        b, t = state.shape[:2]
        action = batch[ACTION]
        if action.dim() != 3 or action.shape[:2] != (b, t):
            raise ValueError(
                f"{self.name}: '{ACTION}' has shape {tuple(action.shape)}; expected ({b}, {t}, A)"
            )
        no_pad = torch.zeros(b, t, dtype=torch.bool, device=state.device)
        state_pad = batch.get(f"{OBS_STATE}_is_pad", no_pad)
        for key in (self.config.left_image_key, self.config.right_image_key):
            state_pad = state_pad | batch.get(f"{key}_is_pad", no_pad)
        action_pad = batch.get(f"{ACTION}_is_pad", no_pad)
        temperature = self.config.training_temperature(int(self.train_steps))
        self.model.set_temperature(temperature)
        loss, info = self.model.forward_sequence(
            {s: images[s] for s in SIDES}, state, action, state_pad, action_pad, self.point_loss_weight()
        )
        if self.config.temperature_anneal_from is not None:
            info["temperature"] = temperature
        return loss, info
