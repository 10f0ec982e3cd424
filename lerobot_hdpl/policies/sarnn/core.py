"""The tensor model both SARNN policies share; only the recurrent part differs between them.

`SarnnCore` holds, per side (left, right): the SARNN vision (position encoder, image encoder,
image decoder) of that side's camera and the heads that read that side's next state, next
action and next attention points from a hidden vector. A subclass supplies the recurrence:
`HierarchicalSarnnCore` (Left/Right-LSTM coupled by the Union-LSTM, Eq. 1 and 2) and
`SingleSarnnCore` (one LSTM over both sides, the paper's Fig. 4).

Speed: the encoders and decoders do not depend on the recurrent state, so `forward_sequence`
runs them on all B x T frames at once (in chunks under activation checkpointing, so a
24-episode x 180-step batch fits in a few GB), precomputes every LSTM's input projection for
all steps in one matrix product, and leaves only `h @ W_hh` and the gate arithmetic in the
sequential loop. Inference (`step`) runs only the position encoders unless images are asked for.

Ranges: states and actions arrive in LeRobot's MIN_MAX range [-1, 1]; `to_unit_range` maps them
to the paper's [0, 1], the model works and computes its losses there, and `from_unit_range`
maps predictions back so LeRobot's unnormalizer returns physical units.
"""

from __future__ import annotations

import contextlib
import functools
import logging

import torch
import torch.nn.functional as F  # noqa: N812
from torch import Tensor, nn
from torch.utils.checkpoint import checkpoint

from lerobot_hdpl.policies.sarnn.configuration_sarnn_base import SarnnConfigBase
from lerobot_hdpl.policies.sarnn.layers import LEAKY_SLOPE, SarnnVision, init_weights_like_keras

SIDES = ("left", "right")
NO_FAST_BF16 = "this CPU has no fast bf16 convolutions (AVX-512): bf16 autocast falls back to fp32"
"""What the policies log, and the benchmarks print, where `cpu_runs_bf16()` is False."""

logger = logging.getLogger(__name__)


@functools.cache
def cpu_runs_bf16() -> bool:
    """Whether PyTorch's oneDNN runs bf16 convolutions on this CPU (AVX-512 and newer).

    Without it (an AVX2-only CPU) a bf16 convolution falls back to PyTorch's reference loop: a
    training step of one AIREC episode pair took 8.9 s with the bf16 image codec against 2.1 s in
    fp32 on a 2-core AVX2 machine. So bf16 is only used where it is fast.
    """
    try:
        fast = bool(torch.ops.mkldnn._is_mkldnn_bf16_supported())  # the test PyTorch dispatches on
    except (AttributeError, RuntimeError):  # not in every build: the capability it amounts to
        fast = torch.backends.cpu.get_cpu_capability() == "AVX512"
    if not fast:  # once per process (cached)
        logger.info(NO_FAST_BF16)
    return fast


def to_unit_range(x: Tensor) -> Tensor:
    """LeRobot MIN_MAX [-1, 1] -> the paper's [0, 1]."""
    return (x + 1.0) * 0.5


def from_unit_range(x: Tensor) -> Tensor:
    """The paper's [0, 1] -> LeRobot MIN_MAX [-1, 1]."""
    return x * 2.0 - 1.0


def lstm_cell(gates_x: Tensor, h: Tensor, c: Tensor, cell: nn.LSTMCell) -> tuple[Tensor, Tensor]:
    """One step of `cell` (PyTorch LSTMCell gate order i, f, g, o) whose input projection
    `gates_x = x @ W_ih^T + b_ih + b_hh` was computed beforehand, for all steps at once."""
    gates = torch.addmm(gates_x, h, cell.weight_hh.t())
    i, f, g, o = gates.chunk(4, dim=-1)
    c = torch.sigmoid(f) * c + torch.sigmoid(i) * torch.tanh(g)
    h = torch.sigmoid(o) * torch.tanh(c)
    return h, c


def input_projection(x: Tensor, cell: nn.LSTMCell) -> Tensor:
    """`x @ W_ih^T + b_ih + b_hh` for any leading shape (all time steps in one product)."""
    return F.linear(x, cell.weight_ih, cell.bias_ih + cell.bias_hh)


def masked_mse(pred: Tensor, target: Tensor, valid: Tensor) -> Tensor:
    """MSE over the entries whose leading (B, T) position is valid; 0 when none is."""
    valid = valid.to(pred.dtype)
    while valid.dim() < pred.dim():
        valid = valid.unsqueeze(-1)
    n = valid.expand_as(pred).sum()
    return ((pred - target) ** 2 * valid).sum() / n.clamp_min(1.0)


def offset_entries(config: SarnnConfigBase, action_dim: int) -> list[int] | None:
    """The entries of a side's command read out as offsets from its measured state (None: none)."""
    if not config.action_offset_from_state:
        return None
    return list(range(action_dim)) if config.action_offset_entries is None else list(config.action_offset_entries)


class SideHeads(nn.Module):
    """One side's readouts from a hidden vector: next state, action (next motor command), next points.
    Linear + Leaky ReLU as the reference SARNN's joint and point decoders.

    With `offset_entries` (indices into the side's command), each of those command entries is the
    measured state's entry of the same index, carried into the command's normalized units by the
    fixed map `state_to_command_scale` / `_shift` (state and command have their own min-max ranges;
    `SarnnCore.map_states_to_commands` sets it from the dataset statistics, saved with the weights),
    plus a linear readout of h: the motion, signed, so without the Leaky ReLU. The other entries
    stay positions."""

    def __init__(self, hidden: int, state_dim: int, action_dim: int, k: int,
                 offset_entries: list[int] | None = None):
        super().__init__()
        self.k = k
        self.state = nn.Linear(hidden, state_dim)
        self.action = nn.Linear(hidden, action_dim)
        self.points = nn.Linear(hidden, 2 * k)
        self.offset_from_state = offset_entries is not None
        if self.offset_from_state:
            self.register_buffer("offset_entries", torch.tensor(offset_entries, dtype=torch.long), persistent=False)
            # Fixed, not learned: a learned scale of the measured hand is a second, position-dependent
            # path to the command, and one above 1 amplifies every deviation each step (TOMM, offsets
            # on all axes: learned 1.01-1.09, the hands ran to the workspace limits; docs/
            # investigations.md). Identity until the statistics are known.
            self.register_buffer("state_to_command_scale", torch.ones(len(offset_entries)))
            self.register_buffer("state_to_command_shift", torch.zeros(len(offset_entries)))

    def next_state(self, h: Tensor) -> Tensor:
        """The next-state readout alone (what a training step fed its own states needs inside the loop)."""
        return F.leaky_relu(self.state(h), LEAKY_SLOPE)

    def command(self, h: Tensor, measured_state: Tensor | None) -> Tensor:
        """The action readout; `measured_state` (the side's state in [0, 1]) is needed with `offset_from_state`."""
        raw = self.action(h)
        command = F.leaky_relu(raw, LEAKY_SLOPE)
        if not self.offset_from_state:
            return command
        idx = self.offset_entries
        offset = raw[..., idx] + self.state_to_command_scale * measured_state[..., idx] + self.state_to_command_shift
        return command.index_copy(command.dim() - 1, idx, offset)

    def forward(self, h: Tensor, measured_state: Tensor | None = None) -> tuple[Tensor, Tensor, Tensor]:
        pts = F.leaky_relu(self.points(h), LEAKY_SLOPE)
        return self.next_state(h), self.command(h, measured_state), pts.reshape(*pts.shape[:-1], self.k, 2)


class SarnnCore(nn.Module):
    """SARNN vision and heads per side around a recurrence that subclasses define.

    Subclasses implement:
      - `side_hidden_sizes` -> (left, right) sizes of the hidden vectors the heads read;
      - `initial_state(batch, device)` -> dict of zero state tensors;
      - `project_inputs(x_left, x_right)` -> dict of input projections (any leading shape);
      - `recurrent_step(proj_t, state)` -> (h_left, h_right, new state, extra trace entries).
    """

    def __init__(self, config: SarnnConfigBase):
        super().__init__()
        self.config = config
        split = config.side_split()
        for name, idx in split.items():
            self.register_buffer(f"{name}_idx", torch.tensor(idx, dtype=torch.long), persistent=False)
        # The default split (first half left, second half right) needs no gather: slice and concatenate.
        self._halves = {
            what: split[f"left_{what}"] == list(range(len(split[f"left_{what}"])))
            and split[f"right_{what}"]
            == list(
                range(len(split[f"left_{what}"]), len(split[f"left_{what}"]) + len(split[f"right_{what}"]))
            )
            for what in ("state", "action")
        }
        self._n_left = {what: len(split[f"left_{what}"]) for what in ("state", "action")}
        _, height, width = config.image_shape
        self.k = config.k_points
        self.vision = nn.ModuleDict(
            {
                side: SarnnVision(height, width, config.k_points, config.temperature, config.heatmap_size)
                for side in SIDES
            }
        )
        self.side_input_dims = {side: 2 * self.k + len(split[f"{side}_state"]) for side in SIDES}
        self.build_recurrence()
        hidden = self.side_hidden_sizes
        self.heads = nn.ModuleDict(
            {
                side: SideHeads(hidden[i], len(split[f"{side}_state"]), len(split[f"{side}_action"]), self.k,
                                offset_entries=offset_entries(config, len(split[f"{side}_action"])))
                for i, side in enumerate(SIDES)
            }
        )
        self.apply(init_weights_like_keras)

    @torch.no_grad()
    def map_states_to_commands(self, stats: dict) -> None:
        """Set each offset head's state-to-command map from the min-max statistics the processors
        normalize with ({"observation.state": {"min", "max"}, "action": {...}}, original units), so
        that a zero readout commands exactly the measured position: with x = s01 * s_range + s_min,
        the command's [0, 1] value is s01 * s_range / a_range + (s_min - a_min) / a_range."""
        def bounds(key: str, idx: list[int]) -> tuple[Tensor, Tensor]:
            if not {"min", "max"} <= set(stats.get(key, {})):
                raise ValueError(f"action_offset_from_state needs the min and max statistics of '{key}'; "
                                 f"the dataset statistics have {sorted(stats.get(key, {}))}")
            low, high = (torch.as_tensor(stats[key][bound], dtype=torch.float64).reshape(-1)[idx] for bound in ("min", "max"))
            span = high - low
            return low, torch.where(span == 0, torch.full_like(span, 1e-8), span)  # as LeRobot's MIN_MAX

        for side, head in self.heads.items():
            if not head.offset_from_state:
                continue
            entries = head.offset_entries.tolist()
            s_low, s_span = bounds("observation.state", getattr(self, f"{side}_state_idx")[entries].tolist())
            a_low, a_span = bounds("action", getattr(self, f"{side}_action_idx")[entries].tolist())
            head.state_to_command_scale.copy_(s_span / a_span)
            head.state_to_command_shift.copy_((s_low - a_low) / a_span)

    # --- to be defined by the recurrence -------------------------------------------------------
    def build_recurrence(self) -> None:
        raise NotImplementedError

    @property
    def side_hidden_sizes(self) -> tuple[int, int]:
        raise NotImplementedError

    def initial_state(self, batch_size: int, device: torch.device) -> dict[str, Tensor]:
        raise NotImplementedError

    def project_inputs(self, x_left: Tensor, x_right: Tensor) -> dict[str, Tensor]:
        raise NotImplementedError

    def recurrent_step(
        self, proj: dict[str, Tensor], state: dict[str, Tensor]
    ) -> tuple[Tensor, Tensor, dict[str, Tensor], dict[str, Tensor]]:
        raise NotImplementedError

    # --- shared helpers ------------------------------------------------------------------------
    def _conv_autocast(self, device: torch.device, part: str):
        """bf16 autocast for `part` ("points": the position encoder, "codec": image encoder + decoder)."""
        if device.type != "cpu":
            return contextlib.nullcontext()
        if self.training and torch.is_grad_enabled():
            on = self.config.train_bf16 and part == "codec"
        else:
            on = self.config.inference_bf16
        on = on and cpu_runs_bf16()
        return torch.autocast("cpu", dtype=torch.bfloat16) if on else contextlib.nullcontext()

    def _no_autocast(self, device: torch.device):
        return torch.autocast(device.type, enabled=False)

    def _split_state(self, state: Tensor) -> dict[str, Tensor]:
        if self._halves["state"] and state.shape[-1] == self._n_left["state"] + len(self.right_state_idx):
            left, right = state.split(
                [self._n_left["state"], state.shape[-1] - self._n_left["state"]], dim=-1
            )
            return {"left": left, "right": right}
        return {side: state.index_select(-1, getattr(self, f"{side}_state_idx")) for side in SIDES}

    def _merge_action(self, left: Tensor, right: Tensor) -> Tensor:
        if self._halves["action"]:
            return torch.cat([left, right], dim=-1)
        out = left.new_empty(*left.shape[:-1], left.shape[-1] + right.shape[-1])
        out[..., self.left_action_idx] = left
        out[..., self.right_action_idx] = right
        return out

    def _merge_state(self, left: Tensor, right: Tensor, state_dim: int) -> Tensor:
        if self._halves["state"] and left.shape[-1] + right.shape[-1] == state_dim:
            return torch.cat([left, right], dim=-1)
        out = left.new_zeros(*left.shape[:-1], state_dim)
        out[..., self.left_state_idx] = left
        out[..., self.right_state_idx] = right
        return out

    @staticmethod
    def _run_conv_stack(stack: nn.Sequential, images: Tensor) -> Tensor:
        """A conv stack in channels-last layout (oneDNN's fast path on CPU). For a few images (inference)
        the 3-channel first convolution is faster on NCHW, so the layout switches after it."""
        if images.shape[0] < 8:
            x = stack[0](images.contiguous()).contiguous(memory_format=torch.channels_last)
            layers = list(stack)[1:]
        else:
            x, layers = images.contiguous(memory_format=torch.channels_last), list(stack)
        for layer in layers:
            x = layer(x)
        return x

    def set_temperature(self, temperature: float) -> None:
        """Set both sides' spatial-softmax temperature (training anneals it; inference uses the config's)."""
        for vision in self.vision.values():
            vision.spatial_softmax.temperature = temperature

    def _encode_points(self, side: str, images: Tensor) -> Tensor:
        """Points (N, k, 2) of images (N, 3, H, W), conv part in bf16 when configured."""
        vision = self.vision[side]
        with self._conv_autocast(images.device, "points"):
            feats = self._run_conv_stack(vision.position_encoder, images)
        points, _ = vision.spatial_softmax(feats)
        return points

    def _predict_images(self, side: str, images: Tensor, points: Tensor) -> Tensor:
        """Next images (N, 3, H, W) decoded from `images` gated by the heatmaps of `points`."""
        vision = self.vision[side]
        with self._conv_autocast(images.device, "codec"):
            feats = self._run_conv_stack(vision.image_encoder, images)
            pred = vision.decode(feats, points)
        return pred.float()

    def _image_sse(self, side: str, images: Tensor, points: Tensor, targets: Tensor) -> Tensor:
        """Sum of squared errors of the predicted next images against `targets`."""
        return ((self._predict_images(side, images, points) - targets) ** 2).sum()

    def _chunked(self, fn, *tensors: Tensor, reduce_sum: bool = False):
        """Apply fn to chunks of `conv_chunk_frames` frames along the leading dim; in training with
        `activation_checkpointing`, each chunk's activations are recomputed in backward, not kept."""
        n = tensors[0].shape[0]
        size = self.config.conv_chunk_frames if self.config.conv_chunk_frames > 0 else n
        ckpt = self.training and torch.is_grad_enabled() and self.config.activation_checkpointing
        outs = []
        for start in range(0, n, size):
            part = [t[start : start + size] for t in tensors]
            outs.append(checkpoint(fn, *part, use_reentrant=False) if ckpt else fn(*part))
        return torch.stack(outs).sum() if reduce_sum else torch.cat(outs)

    def _filter_side_state(self, side: str, measured: Tensor, predicted: Tensor, weight: float,
                           motion_weight: float) -> Tensor:
        """One side's filtered state: its motion entries (the first, one per command entry) mixed at
        `motion_weight`, the rest at `weight`, each as w x measured + (1 - w) x predicted: the input
        filter of `step`, and in training the state feedback of `rollout`."""
        if motion_weight == weight:
            return weight * measured + (1.0 - weight) * predicted
        n_motion = len(getattr(self, f"{side}_action_idx"))
        mix = ((motion_weight, measured[..., :n_motion], predicted[..., :n_motion]),
               (weight, measured[..., n_motion:], predicted[..., n_motion:]))
        return torch.cat([w * m + (1.0 - w) * p for w, m, p in mix], dim=-1)

    # --- training: whole sequences ---------------------------------------------------------------
    def rollout(self, images: dict[str, Tensor], state01: Tensor, state_feedback: float = 0.0,
                measured_state01: Tensor | None = None, state_feedback_motion: float | None = None) -> dict:
        """Run a sequence from the zero state: images[side] (B, T, 3, H, W), state01 (B, T, S) in [0, 1].

        `measured_state01` (default `state01`) is the state the commands are offsets from, with the
        config's `action_offset_from_state`: training passes the clean state, which the hands are at,
        so that the input noise does not reach the command through the offset.

        With `state_feedback` f > 0, the state each step after the first reads is (1 - f) times
        `state01` plus f times the state the model predicted for it at the step before, gradients
        through both (see the config's `state_feedback_weight`). `state_feedback_motion` (None: f) is
        that share for each side's motion entries, as `measured_motion_weight` is at inference.

        Returns {"points": {side: encoded points (B, T, k, 2)}, "outs": {side: (next state, action,
        next points) each (B, T, ...)}, "hidden": {side: (B, T, hidden)}}. Encoders run on all frames at
        once; only the recurrence loops over time."""
        b, t = state01.shape[:2]
        device = state01.device
        flat = {s: x.reshape(b * t, *x.shape[2:]) for s, x in images.items()}
        enc_points = {
            s: self._chunked(lambda x, s=s: self._encode_points(s, x), flat[s]).reshape(b, t, self.k, 2)
            for s in SIDES
        }
        fed_motion = state_feedback if state_feedback_motion is None else state_feedback_motion
        teacher_forced = state_feedback == 0.0 and fed_motion == 0.0
        measured_share, measured_motion_share = 1.0 - state_feedback, 1.0 - fed_motion  # the filter's weights
        with self._no_autocast(device):
            state_sides = self._split_state(state01)
            st = self.initial_state(b, device)
            if teacher_forced:  # teacher forcing: no input depends on an output, project every step at once
                x = {s: torch.cat([enc_points[s].flatten(-2), state_sides[s]], dim=-1) for s in SIDES}
                proj = self.project_inputs(x["left"], x["right"])
            hs = {s: [] for s in SIDES}
            predicted = None
            for step in range(t):
                if teacher_forced:
                    proj_t = {k: v[:, step] for k, v in proj.items()}
                else:  # step t + 1's input needs step t's predicted state: project step by step
                    side_state = {s: state_sides[s][:, step] for s in SIDES}
                    if predicted is not None:
                        side_state = {s: self._filter_side_state(s, side_state[s], predicted[s], measured_share,
                                                                 measured_motion_share) for s in SIDES}
                    x = {s: torch.cat([enc_points[s][:, step].flatten(-2), side_state[s]], dim=-1) for s in SIDES}
                    proj_t = self.project_inputs(x["left"], x["right"])
                h_l, h_r, st, _ = self.recurrent_step(proj_t, st)
                if not teacher_forced:
                    predicted = {"left": self.heads["left"].next_state(h_l), "right": self.heads["right"].next_state(h_r)}
                hs["left"].append(h_l)
                hs["right"].append(h_r)
            hidden = {s: torch.stack(hs[s], dim=1) for s in SIDES}
            measured = state_sides if measured_state01 is None else self._split_state(measured_state01)
            outs = {s: self.heads[s](hidden[s], measured[s]) for s in SIDES}
        return {"points": enc_points, "outs": outs, "hidden": hidden}

    def forward_sequence(
        self,
        images: dict[str, Tensor],
        state: Tensor,
        action: Tensor,
        state_pad: Tensor,
        action_pad: Tensor,
        point_weight: float,
    ) -> tuple[Tensor, dict[str, float]]:
        """Losses over sequences from a zero initial state.

        images[side]: (B, T, 3, H, W) in [0, 1]; state (B, T, S) and action (B, T, A) in [-1, 1];
        state_pad / action_pad: (B, T) bool, True where the frame lies past the episode's end.
        The step at t sees the observation of t and is scored on action t (the command sent at t)
        and on the state, points and image of t + 1.
        """
        cfg = self.config
        b, t = state.shape[:2]
        device = state.device
        state01 = to_unit_range(state.float())
        action01 = to_unit_range(action.float())
        clean = {side: images[side].float().contiguous() for side in SIDES}
        noisy_state, noisy_images = state01, clean
        if self.training and cfg.training_state_noise_std > 0:
            noisy_state = state01 + torch.randn_like(state01) * cfg.training_state_noise_std
        if self.training and cfg.input_noise_std > 0:
            # In place: one extra copy of the image batch, not three.
            noisy_images = {
                s: torch.randn_like(x).mul_(cfg.input_noise_std).add_(x) for s, x in clean.items()
            }

        if self.training:
            feedback, feedback_motion = cfg.state_feedback_weight, cfg.state_feedback_motion_weight
        else:  # evaluation scores the model as select_action runs it: on measured states
            feedback, feedback_motion = 0.0, None
        roll = self.rollout(noisy_images, noisy_state, feedback, state01, state_feedback_motion=feedback_motion)
        enc_points, outs = roll["points"], roll["outs"]

        with self._no_autocast(device):
            valid_next = ~state_pad[:, 1:]  # (B, T-1): t+1 is a real frame
            valid_action = ~action_pad
            target_state = self._split_state(state01)
            losses = {}
            losses["state_loss"] = (
                sum(masked_mse(outs[s][0][:, :-1], target_state[s][:, 1:], valid_next) for s in SIDES) / 2
            )
            pred_action = self._merge_action(outs["left"][1], outs["right"][1])
            losses["action_loss"] = masked_mse(pred_action, action01, valid_action)
            losses["point_loss"] = (
                sum(masked_mse(outs[s][2][:, :-1], enc_points[s][:, 1:], valid_next) for s in SIDES) / 2
            )

        # Image loss on the valid (t, t+1) pairs only; frames are gathered chunk by chunk inside the
        # checkpointed function, so no copy of the selected images outlives its chunk.
        pair_index = torch.nonzero(valid_next.reshape(-1)).squeeze(1)  # over (B, T-1)
        if self.training and cfg.image_loss_pair_fraction < 1.0 and pair_index.numel() > 0:
            # A random subset of the pairs, in time order so that chunks stay contiguous in memory.
            n_keep = max(1, round(cfg.image_loss_pair_fraction * pair_index.numel()))
            keep = torch.randperm(pair_index.numel(), device=pair_index.device)[:n_keep].sort().values
            pair_index = pair_index[keep]
        n_valid = int(pair_index.numel())
        frame_index = pair_index // (t - 1) * t + pair_index % (t - 1)  # frame t of each pair, in (B*T)
        image_sse = state.new_zeros((), dtype=torch.float32)
        if n_valid > 0 and cfg.image_loss_weight > 0:
            for s in SIDES:
                src_all = noisy_images[s].reshape(b * t, *noisy_images[s].shape[2:])
                tgt_all = clean[s].reshape(b * t, *clean[s].shape[2:])
                pts = outs[s][2][:, :-1].reshape(-1, self.k, 2).index_select(0, pair_index)

                def chunk_sse(p, idx, s=s, src_all=src_all, tgt_all=tgt_all):
                    return self._image_sse(
                        s, src_all.index_select(0, idx), p, tgt_all.index_select(0, idx + 1)
                    ).reshape(1)

                image_sse = image_sse + self._chunked(chunk_sse, pts, frame_index, reduce_sum=True).sum()
            losses["image_loss"] = image_sse / (2 * n_valid * clean["left"][0, 0].numel())
        else:
            losses["image_loss"] = image_sse

        loss = (
            cfg.image_loss_weight * losses["image_loss"]
            + cfg.state_loss_weight * losses["state_loss"]
            + cfg.action_loss_weight * losses["action_loss"]
            + point_weight * losses["point_loss"]
        )
        info = {k: float(v.detach()) for k, v in losses.items()}
        info["point_loss_weight"] = float(point_weight)
        return loss, info

    # --- inference: one step ----------------------------------------------------------------------
    @torch.no_grad()
    def step(
        self,
        images: dict[str, Tensor],
        state: Tensor,
        rec_state: dict[str, Tensor] | None,
        predict_images: bool,
        measured_weight: float = 1.0,
        previous: dict[str, Tensor] | None = None,
        measured_point_weight: float | None = None,
        measured_motion_weight: float | None = None,
    ) -> tuple[Tensor, dict[str, Tensor], dict[str, Tensor]]:
        """One 10 Hz step: images[side] (B, 3, H, W) in [0, 1], state (B, S) in [-1, 1].

        With `measured_weight` < 1 and the previous step's trace, the LSTMs read that mix of the
        measured state and points with the ones the model predicted for this step (EIPL's
        input_param). EIPL mixes the images themselves; mixing their attention points filters the
        same input without decoding an image every step. `measured_point_weight` (None: the same
        `measured_weight`) is the points' own weight, the state keeping `measured_weight`;
        `measured_motion_weight` (None: the same) is that of each side's motion entries (its first
        state entries, one per command entry), the other sensors keeping `measured_weight`.

        Returns (action (B, A) in [-1, 1], the recurrent state to carry, the step's trace)."""
        b = state.shape[0]
        if rec_state is None:
            rec_state = self.initial_state(b, state.device)
        enc = {s: self._encode_points(s, images[s].float()) for s in SIDES}
        state01 = to_unit_range(state.float())
        measured = self._split_state(state01)  # an offset command starts where the hand is, not the filtered input
        points_in, sides = enc, measured
        w_points = measured_weight if measured_point_weight is None else measured_point_weight
        w_motion = measured_weight if measured_motion_weight is None else measured_motion_weight
        if previous is not None and w_points < 1.0:
            points_in = {s: w_points * enc[s] + (1.0 - w_points) * previous[f"{s}_points_pred"] for s in SIDES}
        if previous is not None and min(measured_weight, w_motion) < 1.0:
            predicted = self._split_state(previous["state_pred"])
            sides = {s: self._filter_side_state(s, measured[s], predicted[s], measured_weight, w_motion) for s in SIDES}
        x = {s: torch.cat([points_in[s].flatten(-2), sides[s]], dim=-1) for s in SIDES}
        proj = self.project_inputs(x["left"], x["right"])
        h_l, h_r, new_state, extra = self.recurrent_step(proj, rec_state)
        (sl, al, pl), (sr, ar, pr) = (self.heads[s](h, measured[s]) for s, h in (("left", h_l), ("right", h_r)))
        action01 = self._merge_action(al, ar)
        action = from_unit_range(action01)
        trace = dict(new_state)
        trace.update(extra)
        trace.update(
            {
                "left_points": enc["left"],
                "right_points": enc["right"],
                "left_points_pred": pl,
                "right_points_pred": pr,
                "state_pred": self._merge_state(sl, sr, state.shape[-1]),
                "action_pred": action01,
            }
        )
        if predict_images:
            for side, pts in (("left", pl), ("right", pr)):
                trace[f"{side}_image_pred"] = self._predict_images(
                    side, images[side].float(), pts
                ).contiguous()
        return action, new_state, trace
