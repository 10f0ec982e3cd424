"""The configuration fields both SARNN policies share (features, side split, SARNN, losses, training).

Not registered itself: `HierarchicalSarnnConfig` and `SingleSarnnConfig` extend it. Every field
has a default and one line in the class docstring.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from lerobot.configs import FeatureType, NormalizationMode, PreTrainedConfig
from lerobot.optim import AdamConfig
from lerobot.optim.schedulers import CosineDecayWithWarmupSchedulerConfig
from lerobot.utils.constants import ACTION, OBS_STATE

from lerobot_hdpl.policies.sarnn.layers import N_CONV_LAYERS, feature_map_size

LEFT_IMAGE_KEY = "observation.images.left"
RIGHT_IMAGE_KEY = "observation.images.right"


def _halves(n: int, what: str) -> tuple[list[int], list[int]]:
    if n % 2:
        raise ValueError(
            f"{what} has {n} entries, which cannot be split into a left half and a right half; "
            f"set the config's left_/right_ indices for {what} explicitly"
        )
    return list(range(n // 2)), list(range(n // 2, n))


FILTER_WEIGHT_FIELDS = ("measured_input_weight", "measured_point_weight", "measured_motion_weight")
"""The input filter's weights: inference settings that `reproduce` and `figures` take as flags."""


def check_measured_input_weight(weight: float, name: str = "measured_input_weight") -> None:
    """Refuse a measured-input weight outside [0, 1]; `reproduce` calls it before it trains anything."""
    if not 0.0 <= weight <= 1.0:
        raise ValueError(f"{name} must be in [0, 1] (a mix of measured and predicted inputs); got {weight}")


@dataclass
class SarnnConfigBase(PreTrainedConfig):
    """Fields shared by the hierarchical and the single SARNN policy.

    Features and side split:
        normalization_mapping: LeRobot normalization per feature type: images as they come (float [0, 1]), state and action MIN_MAX ([-1, 1], mapped by the model to the paper's [0, 1]).
        left_image_key: Batch key of the left side's camera image (float [0, 1], CHW).
        right_image_key: Batch key of the right side's camera image.
        left_state_indices: Entries of `observation.state` that belong to the left side (None: the first half).
        right_state_indices: Entries of `observation.state` of the right side (None: the second half).
        left_action_indices: Entries of `action` the left side predicts (None: the first half).
        right_action_indices: Entries of `action` the right side predicts (None: the second half).
        action_offset_from_state: Read each side's command out as an offset from that side's measured state (its first entries, one per command entry: TOMM hand xyz, AIREC joints), carried into the command's units by the fixed map between their min-max ranges (off: the readout is the command itself, the reference).
        action_offset_entries: With `action_offset_from_state`, which entries of each side's command are offsets (indices within the side's command: TOMM [1] is the sideways y, the closing axis); the others are read out as positions (None: all of them).

    SARNN (reference values of the EIPL SARNN):
        k_points: Attention points per image (k).
        temperature: Spatial-softmax temperature; smaller gives sharper attention.
        temperature_anneal_from: Spatial-softmax temperature of the first training steps, annealed geometrically to `temperature` (None: `temperature` throughout, the reference); inference always uses `temperature`.
        temperature_hold_steps: Optimizer steps trained at `temperature_anneal_from` before the anneal starts.
        temperature_anneal_steps: Optimizer steps of the geometric anneal from `temperature_anneal_from` to `temperature`.
        heatmap_size: Width of the Gaussian heatmap `exp(-d^2 / heatmap_size)` drawn around a predicted point.

    Losses (all masked by `*_is_pad`, computed in the paper's [0, 1] range):
        image_loss_weight: Weight of the next-image MSE.
        image_loss_pair_fraction: Share of each batch's valid (t, t+1) frame pairs, drawn at random every step, that the next-image MSE is computed on (1.0: all of them, the reference; less: an unbiased estimate of the same loss at that share of the image codec's cost).
        state_loss_weight: Weight of the next-sensor-state MSE (motor signal, force, proximity ...).
        action_loss_weight: Weight of the action (next motor command) MSE.
        point_loss_weight: Final weight of the MSE between predicted points and the next step's encoded points.
        point_loss_ramp_steps: Optimizer steps over which the point-loss weight ramps linearly from 0 to its final value.
        input_noise_std: Std of the Gaussian noise added in training to the images and states (fraction of the [0, 1] range).
        state_noise_std: Std of the training noise on the states alone, in the same units (None: input_noise_std, the reference's one noise for both).
        state_feedback_weight: Share of the model's own predicted state in the state input of each training step after the first, the rest the (noised) measured one, gradients through both (0: teacher forcing, the reference); select_action always reads the measured state.
        state_feedback_motion_weight: That share for each side's motion entries alone (its first state entries, one per command entry), touch and the other sensors keeping state_feedback_weight (None: state_feedback_weight).

    Training windows:
        sequence_length: Frames per training sequence; the episode length (TOMM 180, AIREC 151) gives the paper's full BPTT.
        start_at_episode_start: Start sequences only at each episode's first frame, from a zero state (False: at any frame, padded past the end). Exact when episodes have sequence_length frames; LeRobot's sampler skips shorter episodes (with a warning) and starts longer ones at each of their first L - sequence_length + 1 frames.
        conv_chunk_frames: Images per chunk of the conv encoders/decoders in training (small chunks stay in the CPU's cache).
        activation_checkpointing: Recompute each chunk's conv activations in backward instead of keeping them (a 24 x 180 batch then fits in a few GB).
        train_bf16: In training, run the image encoder and decoder under bf16 autocast on a CPU with fast bf16 (AVX-512, AMX; elsewhere fp32, which is faster there); the position encoder, softmax, LSTMs and losses stay fp32.

    Inference:
        inference_bf16: In select_action, run the position encoder (and the image codec, when asked for images) under bf16 autocast on a CPU with fast bf16 (as train_bf16): about 2x faster, but attention points can jump between near-equal peaks (off: the fp32 the position encoder was trained in).
        predict_images_at_inference: Decode the predicted next images in `select_action` (off: only points and sensors).
        record_trace: Append every `select_action` step's internal states to `policy.trace` (cleared by reset()).
        measured_input_weight: Weight of the measured sensors and attention points in each select_action input; the rest is the model's own prediction of them from the step before (EIPL's input_param, a low-pass filter; 1.0: measured only).
        measured_point_weight: The same weight for the attention points alone (None: measured_input_weight), the sensors keeping measured_input_weight.
        measured_motion_weight: The same weight for the motion entries of the state alone (each side's first entries, one per command entry: TOMM hand xyz, AIREC joints; None: measured_input_weight), touch and the other sensors keeping measured_input_weight.

    Optimizer (Adam, as in the paper; eps as in the reference):
        optimizer_lr: Adam learning rate.
        optimizer_betas: Adam betas.
        optimizer_eps: Adam epsilon.
        optimizer_weight_decay: Adam weight decay (L2).
        optimizer_grad_clip_norm: Gradient-norm clip that lerobot-train applies (0: none).
        scheduler_decay_steps: Cosine decay of the learning rate from optimizer_lr over this many steps (0: constant, as the paper).
        scheduler_final_lr_ratio: Learning rate at the end of the cosine decay, as a fraction of optimizer_lr.
    """

    normalization_mapping: dict[str, NormalizationMode] = field(
        default_factory=lambda: {
            # Images arrive as float [0, 1] already: the paper's range.
            "VISUAL": NormalizationMode.IDENTITY,
            # LeRobot's MIN_MAX maps to [-1, 1]; the model maps that affinely to the paper's
            # [0, 1] on entry and back on exit (see `to_unit_range`), so stock processors do the scaling.
            "STATE": NormalizationMode.MIN_MAX,
            "ACTION": NormalizationMode.MIN_MAX,
        }
    )

    left_image_key: str = LEFT_IMAGE_KEY
    right_image_key: str = RIGHT_IMAGE_KEY
    left_state_indices: list[int] | None = None
    right_state_indices: list[int] | None = None
    left_action_indices: list[int] | None = None
    right_action_indices: list[int] | None = None
    # Read out as an absolute position, the squeeze on an untaught width stops between where the
    # touch says to press and where the taught boxes' faces were (TOMM 22 cm, guarded close: the
    # hands' gap 0.7-2.3 cm wider than the demonstrator's squeeze), so the grip stays light
    # (docs/investigations.md, "Commands as offsets from the hand"). An offset from the measured
    # hand is the same motion at every width and position. Off by default: the paper reads out the command.
    action_offset_from_state: bool = False
    # Offsets on every axis also integrate their own errors where no sensor pulls back: on TOMM the
    # hands drift fore-aft during the carry (docs/investigations.md). Offsets on the closing axis
    # alone keep the squeeze following the touch and the other axes on the taught path.
    action_offset_entries: list[int] | None = None

    k_points: int = 5
    temperature: float = 1e-4
    # At 1e-4 the softmax is one-hot from the first step, so almost no gradient reaches the position
    # encoder and its points never learn where the box is (docs/investigations.md); a softer start
    # lets the encoder find the box before the points sharpen to the reference's temperature.
    temperature_anneal_from: float | None = None
    temperature_hold_steps: int = 0
    temperature_anneal_steps: int = 0
    heatmap_size: float = 0.1

    image_loss_weight: float = 0.1
    image_loss_pair_fraction: float = 1.0
    state_loss_weight: float = 1.0
    action_loss_weight: float = 1.0
    point_loss_weight: float = 0.1
    # The reference ramps the point loss in along an S-curve over epochs; a linear ramp over optimizer
    # steps is simpler to resume and to reason about with LeRobot's step-based training loop.
    point_loss_ramp_steps: int = 1000
    input_noise_std: float = 0.1
    # Noisy states teach the model to shrink its next command towards the demonstrations' mean path
    # (it cannot trust where the hand is); in closed loop that shrinkage compounds. A separate,
    # smaller state noise tests that: 0.02 halves the shrinkage, and closed loop the arms then stay
    # near their start pose (docs/investigations.md, "Open loop, by box position").
    state_noise_std: float | None = None
    # Teacher-forced, the measured hand already follows the box, so a command that follows it comes
    # free and the model's own steps may pull back to the mean path (docs/investigations.md, "Open
    # loop, by box position"); closed loop, those steps add up. Fed its own predicted states, the
    # training loss sees that drift (scheduled sampling, Bengio et al. 2015, as a fixed mix). At 0.5
    # on TOMM (blind points, seed 1000) the pull back stayed and the arms stayed home closed loop.
    state_feedback_weight: float = 0.0
    # At inference AIREC's best filter measures the joints and keeps touch 85% predicted (the split,
    # `measured_motion_weight`); teacher-forced, the model only ever read touch measured. Feeding
    # back touch alone at 1 - its inference weight trains it on the input it will be given.
    state_feedback_motion_weight: float | None = None

    sequence_length: int = 180
    start_at_episode_start: bool = True
    conv_chunk_frames: int = 64
    activation_checkpointing: bool = True
    # The position encoder trains in fp32: with temperature 1e-4, bf16 rounding of its feature maps
    # moves the attention peaks and its gradients then agree with fp32 only to cosine ~0.1 (the image
    # codec's agree to > 0.9999; benchmarks/bench_policy_train.py measures both).
    train_bf16: bool = True
    inference_bf16: bool = False

    predict_images_at_inference: bool = False
    record_trace: bool = False
    # EIPL offers input_param against real sensor noise: below 1 a glitch moves the command less,
    # at the price of following a moved object more slowly.
    measured_input_weight: float = 1.0
    # On AIREC's frozen guarded-close policy the freeze follows the attention points: filtering the
    # sensors alone leaves it, the points alone undo it (docs/investigations.md). Kept apart to tell which.
    measured_point_weight: float | None = None
    # Filtered, AIREC's joints are mostly the model's own prediction, which knows the mean carry and
    # not where the hands are: every box went back to one place. Measured joints with filtered touch
    # put boxes back left of centre too (docs/investigations.md, "The filter split").
    measured_motion_weight: float | None = None

    optimizer_lr: float = 1e-3
    optimizer_betas: tuple[float, float] = (0.9, 0.999)
    optimizer_eps: float = 1e-7
    optimizer_weight_decay: float = 0.0
    optimizer_grad_clip_norm: float = 0.0  # the reference SARNN does not clip
    scheduler_decay_steps: int = 0
    scheduler_final_lr_ratio: float = 0.1

    def __post_init__(self):
        super().__post_init__()
        if self.n_obs_steps != 1:
            raise ValueError(
                f"SARNN policies read one observation per step; got n_obs_steps={self.n_obs_steps}"
            )
        if self.sequence_length < 2:
            raise ValueError(
                f"sequence_length must be >= 2 (a step and its successor); got {self.sequence_length}"
            )
        if not 0.0 < self.image_loss_pair_fraction <= 1.0:
            raise ValueError(
                f"image_loss_pair_fraction must be in (0, 1]; got {self.image_loss_pair_fraction}"
            )
        check_measured_input_weight(self.measured_input_weight)
        for name in ("measured_point_weight", "measured_motion_weight"):
            if getattr(self, name) is not None:
                check_measured_input_weight(getattr(self, name), name)
        for name in ("input_noise_std", "state_noise_std"):
            value = getattr(self, name)
            if value is not None and not value >= 0.0:  # also refuses NaN
                raise ValueError(f"{name} must be >= 0 (a noise std); got {value}")
        for name in ("state_feedback_weight", "state_feedback_motion_weight"):
            value = getattr(self, name)
            if value is not None and not 0.0 <= value <= 1.0:  # also refuses NaN
                raise ValueError(f"{name} must be in [0, 1] (a mix of measured and predicted states); got {value}")
        if self.action_offset_entries is not None:
            entries = list(self.action_offset_entries)
            if not self.action_offset_from_state:
                raise ValueError(
                    f"action_offset_entries={entries} names offset entries, but action_offset_from_state is off: turn it on"
                )
            if not entries or len(set(entries)) != len(entries) or min(entries) < 0:
                raise ValueError(
                    f"action_offset_entries must be distinct non-negative indices into a side's command; got {entries}"
                )
        if self.k_points < 1:
            raise ValueError(f"k_points must be >= 1; got {self.k_points}")
        if not self.temperature > 0.0:  # also refuses NaN
            raise ValueError(f"temperature must be > 0 (it divides the spatial-softmax logits); got {self.temperature}")
        if self.temperature_anneal_from is not None and not self.temperature_anneal_from > 0.0:
            raise ValueError(
                f"temperature_anneal_from must be > 0 (it divides the spatial-softmax logits); got {self.temperature_anneal_from}"
            )
        if self.temperature_hold_steps < 0 or self.temperature_anneal_steps < 0:
            raise ValueError(
                "temperature_hold_steps and temperature_anneal_steps must be >= 0; got "
                f"{self.temperature_hold_steps} and {self.temperature_anneal_steps}"
            )

    def training_temperature(self, step: int) -> float:
        """The spatial-softmax temperature at optimizer step `step` of training: `temperature_anneal_from`
        for the hold, then geometrically to `temperature` over the anneal, then `temperature`."""
        if self.temperature_anneal_from is None:
            return self.temperature
        into_anneal = step - self.temperature_hold_steps
        if into_anneal <= 0:
            return self.temperature_anneal_from
        frac = min(1.0, into_anneal / max(1, self.temperature_anneal_steps))
        return self.temperature_anneal_from * (self.temperature / self.temperature_anneal_from) ** frac

    # --- LeRobot hooks --------------------------------------------------------------------------

    @property
    def observation_delta_indices(self) -> list[int]:
        return list(range(self.sequence_length))

    @property
    def action_delta_indices(self) -> list[int]:
        return list(range(self.sequence_length))

    @property
    def reward_delta_indices(self) -> None:
        return None

    @property
    def drop_n_last_frames(self) -> int:
        """Read by lerobot-train's EpisodeAwareSampler: with `sequence_length - 1` frames dropped at each
        episode's end, an episode of exactly `sequence_length` frames yields one start, its first frame."""
        return self.sequence_length - 1 if self.start_at_episode_start else 0

    def get_optimizer_preset(self) -> AdamConfig:
        return AdamConfig(
            lr=self.optimizer_lr,
            betas=self.optimizer_betas,
            eps=self.optimizer_eps,
            weight_decay=self.optimizer_weight_decay,
            grad_clip_norm=self.optimizer_grad_clip_norm,
        )

    def get_scheduler_preset(self) -> CosineDecayWithWarmupSchedulerConfig | None:
        if self.scheduler_decay_steps <= 0:
            return None
        return CosineDecayWithWarmupSchedulerConfig(
            num_warmup_steps=0,
            num_decay_steps=self.scheduler_decay_steps,
            peak_lr=self.optimizer_lr,
            decay_lr=self.optimizer_lr * self.scheduler_final_lr_ratio,
        )

    @property
    def training_state_noise_std(self) -> float:
        """The noise std training adds to the states: `state_noise_std`, or `input_noise_std` unset."""
        return self.input_noise_std if self.state_noise_std is None else self.state_noise_std

    def validate_features(self) -> None:
        """Clear errors for a feature set the SARNN policies cannot use."""
        inputs = self.input_features or {}
        for side, key in (("left", self.left_image_key), ("right", self.right_image_key)):
            if key not in inputs:
                raise ValueError(
                    f"the {side} image key '{key}' is not among the policy's input features "
                    f"{sorted(inputs)}; set `{side}_image_key` or rename the dataset/env feature"
                )
            if inputs[key].type is not FeatureType.VISUAL:
                raise ValueError(f"'{key}' is a {inputs[key].type} feature, not an image")
        shapes = {key: tuple(inputs[key].shape) for key in (self.left_image_key, self.right_image_key)}
        for key, shape in shapes.items():
            if len(shape) != 3 or shape[0] != 3:
                raise ValueError(f"'{key}' must be a 3-channel CHW image; its shape is {shape}")
            if feature_map_size(shape[1]) < 1 or feature_map_size(shape[2]) < 1:
                minimum = N_CONV_LAYERS * 2 + 1
                raise ValueError(
                    f"'{key}' is {shape[1]}x{shape[2]}, too small for SARNN's three 3x3 convolutions "
                    f"(at least {minimum}x{minimum})"
                )
        if shapes[self.left_image_key] != shapes[self.right_image_key]:
            raise ValueError(f"left and right images must have the same shape; got {shapes}")
        if self.robot_state_feature is None:
            raise ValueError(f"'{OBS_STATE}' is required among the input features; got {sorted(inputs)}")
        if self.action_feature is None:
            raise ValueError(
                f"'{ACTION}' is required among the output features; got {sorted(self.output_features or {})}"
            )
        self.side_split()  # raises on a split that does not fit

    # --- side split -----------------------------------------------------------------------------

    @property
    def image_shape(self) -> tuple[int, int, int]:
        return tuple(self.input_features[self.left_image_key].shape)

    @property
    def state_dim(self) -> int:
        return int(self.robot_state_feature.shape[0])

    @property
    def action_dim(self) -> int:
        return int(self.action_feature.shape[0])

    def side_split(self) -> dict[str, list[int]]:
        """{"left_state", "right_state", "left_action", "right_action"} -> indices, validated."""
        split = {}
        for what, dim, left, right in (
            ("state", self.state_dim, self.left_state_indices, self.right_state_indices),
            ("action", self.action_dim, self.left_action_indices, self.right_action_indices),
        ):
            name = OBS_STATE if what == "state" else ACTION
            if left is None and right is None:
                left, right = _halves(dim, f"'{name}'")
            elif left is None or right is None:
                raise ValueError(f"set both left_{what}_indices and right_{what}_indices, or neither")
            left, right = list(left), list(right)
            for idx in left + right:
                if not 0 <= idx < dim:
                    raise ValueError(f"{what} index {idx} is out of range for '{name}' of size {dim}")
            if set(left) & set(right):
                raise ValueError(f"left and right {what} indices overlap: {sorted(set(left) & set(right))}")
            if what == "action" and sorted(left + right) != list(range(dim)):
                raise ValueError(
                    f"left and right action indices must cover all {dim} action entries exactly once"
                )
            if not left or not right:
                raise ValueError(f"each side needs at least one {what} entry; got left={left}, right={right}")
            split[f"left_{what}"], split[f"right_{what}"] = left, right
        if self.action_offset_from_state:
            for side in ("left", "right"):
                if len(split[f"{side}_state"]) < len(split[f"{side}_action"]):
                    raise ValueError(
                        f"action_offset_from_state reads the {side} commands as offsets from the first "
                        f"{len(split[f'{side}_action'])} {side} state entries, but the {side} side has only "
                        f"{len(split[f'{side}_state'])}"
                    )
                if self.action_offset_entries is not None and max(self.action_offset_entries) >= len(split[f"{side}_action"]):
                    raise ValueError(
                        f"action_offset_entries {list(self.action_offset_entries)} is out of range for the "
                        f"{side} side's {len(split[f'{side}_action'])} command entries"
                    )
        return split
