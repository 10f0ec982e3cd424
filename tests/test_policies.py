"""The two SARNN policies: registration, shapes, side split, Eq. 1 / Eq. 2, masking, reset, save/load, bad input."""

import functools

import pytest
import torch
from lerobot.configs import PreTrainedConfig
from lerobot.datasets import EpisodeAwareSampler
from lerobot.policies.factory import get_policy_class, make_pre_post_processors

import lerobot_hdpl  # noqa: F401  (registers the policy types)
from lerobot_hdpl.policies.sarnn import core as sarnn_core
from lerobot_hdpl.policies.sarnn.core import to_unit_range
from lerobot_hdpl.policies.sarnn.synthetic import make_config, make_policy, sequence_batch, step_batch

KINDS = ["hierarchical_sarnn", "single_sarnn"]
FP32 = {"train_bf16": False, "inference_bf16": False}


@pytest.fixture(autouse=True)
def _one_thread():
    n = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(n)


# --- registration and LeRobot plumbing -------------------------------------------------------------


@pytest.mark.parametrize("kind", KINDS)
def test_lerobot_finds_config_policy_and_processors_by_name(kind):
    assert kind in PreTrainedConfig.get_known_choices()
    cls = get_policy_class(kind)
    assert (
        cls.__name__
        == {"hierarchical_sarnn": "HierarchicalSarnnPolicy", "single_sarnn": "SingleSarnnPolicy"}[kind]
    )
    pre, post = make_pre_post_processors(make_config(kind))
    assert any("normalizer" in type(s).__name__.lower() for s in pre.steps)
    assert any("unnormalizer" in type(s).__name__.lower() for s in post.steps)


def test_sequences_start_only_at_each_episode_first_frame():
    cfg = make_config(sequence_length=180)
    assert cfg.observation_delta_indices == list(range(180)) == cfg.action_delta_indices
    # lerobot-train builds this sampler with the config's drop_n_last_frames.
    sampler = EpisodeAwareSampler([0, 180, 360], [180, 360, 540], drop_n_last_frames=cfg.drop_n_last_frames)
    assert sorted(sampler) == [0, 180, 360]
    windows = make_config(sequence_length=20, start_at_episode_start=False)
    assert windows.drop_n_last_frames == 0


def test_paper_defaults():
    cfg = make_config()
    assert (cfg.side_hidden_size, cfg.union_hidden_size, cfg.union_mode) == (50, 20, "replace")
    assert (cfg.k_points, cfg.temperature, cfg.heatmap_size) == (5, 1e-4, 0.1)
    assert (cfg.image_loss_weight, cfg.state_loss_weight, cfg.action_loss_weight, cfg.point_loss_weight) == (
        0.1,
        1.0,
        1.0,
        0.1,
    )
    assert cfg.input_noise_std == 0.1
    opt = cfg.get_optimizer_preset()
    assert type(opt).__name__ == "AdamConfig" and opt.eps == 1e-7


def test_min_max_range_maps_to_the_papers_unit_range():
    assert to_unit_range(torch.tensor([-1.0, 0.0, 1.0])).tolist() == [0.0, 0.5, 1.0]


# --- shapes and side split ---------------------------------------------------------------------------


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("dims", [(10, 6), (28, 12)])  # TOMM, AIREC
def test_shapes(kind, dims):
    s, a = dims
    policy = make_policy(kind, state_dim=s, action_dim=a, **FP32)
    batch = sequence_batch(b=2, t=5, state_dim=s, action_dim=a)
    policy.train()
    loss, info = policy.forward(batch)
    assert loss.dim() == 0 and torch.isfinite(loss)
    assert {"state_loss", "action_loss", "point_loss", "image_loss"} <= set(info)
    loss.backward()
    policy.reset()
    action = policy.select_action(step_batch(batch, 0))
    assert action.shape == (2, a)
    last = policy.last_step
    assert last["left_points"].shape == (2, 5, 2) and last["right_points_pred"].shape == (2, 5, 2)
    assert last["state_pred"].shape == (2, s) and last["action_pred"].shape == (2, a)
    assert "left_image_pred" not in last  # not computed unless asked for
    assert policy.predict_action_chunk(step_batch(batch, 1)).shape == (2, 1, a)


def test_hierarchical_trace_holds_left_right_union_states_and_images_when_asked():
    policy = make_policy(record_trace=True, predict_images_at_inference=True)
    batch = sequence_batch(b=1, t=4)
    for t in range(4):
        policy.select_action(step_batch(batch, t))
    stacked = policy.stacked_trace()
    for key, n in [
        ("left_h", 50),
        ("left_c", 50),
        ("right_h", 50),
        ("right_c", 50),
        ("union_h", 20),
        ("union_c", 20),
    ]:
        assert stacked[key].shape == (4, 1, n)
    assert stacked["left_image_pred"].shape == (4, 1, 3, 64, 64)
    policy.reset()
    assert policy.trace == [] and policy.last_step is None


def test_default_side_split_is_halves_and_custom_split_is_honoured():
    assert make_config(state_dim=28, action_dim=12).side_split() == {
        "left_state": list(range(14)),
        "right_state": list(range(14, 28)),
        "left_action": list(range(6)),
        "right_action": list(range(6, 12)),
    }
    cfg = make_config(
        left_state_indices=[0, 2, 4, 6, 8],
        right_state_indices=[1, 3, 5, 7, 9],
        left_action_indices=[0, 2, 4],
        right_action_indices=[1, 3, 5],
    )
    policy = make_policy(
        **{
            k: getattr(cfg, k)
            for k in (
                "left_state_indices",
                "right_state_indices",
                "left_action_indices",
                "right_action_indices",
            )
        }
    )
    # The left LSTM's inputs are its 10 point coordinates and the 5 even state entries.
    assert policy.model.left_lstm.input_size == 15
    batch = sequence_batch(b=1, t=3)
    assert policy.select_action(step_batch(batch, 0)).shape == (1, 6)


# --- Eq. 1 and Eq. 2 -----------------------------------------------------------------------------------


def test_eq1_side_lstms_are_two_lstms_each_on_its_own_side():
    """Eq. 1: h_t^l, c_t^l = LSTM_Left(s_t^l, h_{t-1}^l); the right side with its own LSTM_Right."""
    core = make_policy(**FP32).model
    b = 3
    x_l, x_r = torch.randn(b, 15), torch.randn(b, 15)
    state = {k: torch.randn(b, v.shape[-1]) for k, v in core.initial_state(b, torch.device("cpu")).items()}
    (h_l, c_l), (h_r, c_r) = core.eq1_side_lstms(core.project_inputs(x_l, x_r), state)
    ref_l = core.left_lstm(x_l, (state["left_h"], state["left_c"]))
    ref_r = core.right_lstm(x_r, (state["right_h"], state["right_c"]))
    torch.testing.assert_close((h_l, c_l), ref_l)
    torch.testing.assert_close((h_r, c_r), ref_r)
    assert core.left_lstm.weight_ih.data_ptr() != core.right_lstm.weight_ih.data_ptr()


def test_eq2_union_predicts_the_cell_states_both_sides_continue_from():
    """Eq. 2: x^u = [c^l, c^r]; x^_{t+1}, h^u = LSTM_Union(x^u, h^u_{t-1}); c^_{t+1}^l, c^_{t+1}^r = Split(x^_{t+1})."""
    core = make_policy(**FP32).model
    b = 2
    c_l, c_r, u_h, u_c = torch.randn(b, 50), torch.randn(b, 50), torch.randn(b, 20), torch.randn(b, 20)
    c_hat_l, c_hat_r, new_h, new_c = core.eq2_union(c_l, c_r, u_h, u_c)
    ref_h, ref_c = core.union_lstm(torch.cat([c_l, c_r], -1), (u_h, u_c))
    ref = core.union_readout(ref_h)
    torch.testing.assert_close((new_h, new_c), (ref_h, ref_c))
    torch.testing.assert_close(torch.cat([c_hat_l, c_hat_r], -1), ref)
    # "replace" (default): the next step's side cell states are the Union-LSTM's prediction.
    state = core.initial_state(b, torch.device("cpu"))
    proj = core.project_inputs(torch.randn(b, 15), torch.randn(b, 15))
    _, _, new_state, extra = core.recurrent_step(proj, state)
    torch.testing.assert_close(new_state["left_c"], extra["left_c_hat"])
    torch.testing.assert_close(new_state["right_c"], extra["right_c_hat"])


def _left_output_grads_wrt_right_inputs(policy, t_out: int, t_len: int = 5):
    """Gradient of every left-side prediction at step t_out w.r.t. right images/state at each step."""
    core = policy.model
    policy.eval()
    batch = sequence_batch(b=2, t=t_len, seed=1)
    images = {s: batch[f"observation.images.{s}"].clone().requires_grad_(True) for s in ("left", "right")}
    state01 = to_unit_range(batch["observation.state"]).clone().requires_grad_(True)
    roll = core.rollout(images, state01)
    left_state, left_action, left_points = roll["outs"]["left"]
    total = left_state[:, t_out].sum() + left_action[:, t_out].sum() + left_points[:, t_out].sum()
    g_img, g_state = torch.autograd.grad(total, [images["right"], state01], allow_unused=True)
    g_img = torch.zeros_like(images["right"]) if g_img is None else g_img
    right_idx = core.right_state_idx
    per_step = g_img.abs().flatten(2).sum(-1).sum(0) + g_state[..., right_idx].abs().sum(-1).sum(0)
    left_idx = core.left_state_idx
    own = g_state[..., left_idx].abs().sum(-1).sum(0)
    return per_step, own  # (T,) each


def test_left_lstm_sees_right_inputs_only_through_the_union():
    """Eq. 1 + Eq. 2: right inputs reach the left predictions only via the Union-LSTM, one step later."""
    t_out = 3
    policy = make_policy(**FP32)
    per_step, own = _left_output_grads_wrt_right_inputs(policy, t_out)
    assert (per_step[t_out:] == 0).all()  # nothing from the same or later steps
    assert (per_step[:t_out] > 0).all()  # earlier steps reach it through the union's cell states
    assert own[t_out] > 0

    with torch.no_grad():  # cut the union's readout: no path left at all
        policy.model.union_readout.weight.zero_()
    per_step, _ = _left_output_grads_wrt_right_inputs(policy, t_out)
    assert (per_step == 0).all()

    per_step, _ = _left_output_grads_wrt_right_inputs(make_policy(**FP32, union_mode="off"), t_out)
    assert (per_step == 0).all()


def test_single_lstm_mixes_both_sides_at_once():
    per_step, _ = _left_output_grads_wrt_right_inputs(make_policy("single_sarnn", **FP32), 3)
    assert (per_step[: 3 + 1] > 0).all()


# --- training path vs inference path, reset, masking ------------------------------------------------


@pytest.mark.parametrize("kind", KINDS)
def test_select_action_steps_match_the_batched_training_rollout(kind):
    policy = make_policy(kind, **FP32)
    policy.eval()
    batch = sequence_batch(b=2, t=6)
    with torch.no_grad():
        roll = policy.model.rollout(
            {s: batch[f"observation.images.{s}"] for s in ("left", "right")},
            to_unit_range(batch["observation.state"]),
        )
    policy.reset()
    for t in range(6):
        policy.select_action(step_batch(batch, t))
        torch.testing.assert_close(
            policy.last_step["left_points_pred"], roll["outs"]["left"][2][:, t], atol=1e-5, rtol=1e-4
        )
        torch.testing.assert_close(
            policy.last_step["state_pred"][:, 5:], roll["outs"]["right"][0][:, t], atol=1e-5, rtol=1e-4
        )


@pytest.mark.parametrize("kind", KINDS)
def test_reset_reproduces_an_episode(kind):
    policy = make_policy(kind)
    batch = sequence_batch(b=1, t=8)

    def episode():
        policy.reset()
        return torch.stack([policy.select_action(step_batch(batch, t)) for t in range(8)])

    first = episode()
    torch.testing.assert_close(episode(), first, rtol=0, atol=0)
    # Without reset the state carries over and the same observations give other actions.
    carried = torch.stack([policy.select_action(step_batch(batch, t)) for t in range(8)])
    assert not torch.equal(carried, first)


@pytest.mark.parametrize("kind", KINDS)
def test_measured_input_weight_mixes_the_models_own_predictions_into_its_input(kind):
    seq_a = sequence_batch(b=1, t=6, seed=1)
    seq_b = sequence_batch(b=1, t=6, seed=2)
    for key in ("observation.images.left", "observation.images.right", "observation.state"):
        seq_b[key][:, 0] = seq_a[key][:, 0]  # the same first observation, then different ones

    def actions(weight, seq):
        torch.manual_seed(0)
        policy = make_policy(kind, measured_input_weight=weight, **FP32)
        policy.reset()
        return torch.stack([policy.select_action(step_batch(seq, t)) for t in range(6)])

    measured, mixed, predicted = actions(1.0, seq_a), actions(0.5, seq_a), actions(0.0, seq_a)
    # The first step has no prediction to mix in.
    torch.testing.assert_close(mixed[0], measured[0], rtol=0, atol=0)
    assert not torch.allclose(mixed[1:], measured[1:], atol=1e-6)
    assert not torch.allclose(mixed[1:], predicted[1:], atol=1e-6)
    # At weight 0 the model runs on its own predictions: later observations change nothing.
    torch.testing.assert_close(actions(0.0, seq_b), predicted, rtol=0, atol=0)
    assert not torch.allclose(actions(1.0, seq_b)[1:], measured[1:], atol=1e-6)


def filtered_actions(kind, batch, **weights):
    """Six select_action steps of a fresh fp32 policy built with the filter `weights`, seeded alike."""
    torch.manual_seed(0)
    policy = make_policy(kind, **weights, **FP32)
    policy.reset()
    return torch.stack([policy.select_action(step_batch(batch, t)) for t in range(6)])


@pytest.mark.parametrize("kind", KINDS)
def test_measured_point_weight_filters_the_attention_points_apart_from_the_sensors(kind):
    actions = functools.partial(filtered_actions, kind)
    seq = sequence_batch(b=1, t=6, seed=1)
    other = sequence_batch(b=1, t=6, seed=2)
    new_images, new_state = dict(seq), dict(seq)
    for key in ("observation.images.left", "observation.images.right"):
        new_images[key] = torch.cat([seq[key][:, :1], other[key][:, 1:]], dim=1)  # other images after step 0
    new_state["observation.state"] = torch.cat([seq["observation.state"][:, :1], other["observation.state"][:, 1:]], dim=1)

    # Points from the model's own predictions alone, the sensors measured: later images change nothing,
    # later states do.
    points_predicted = {"measured_input_weight": 1.0, "measured_point_weight": 0.0}
    torch.testing.assert_close(actions(new_images, **points_predicted), actions(seq, **points_predicted), rtol=0, atol=0)
    assert not torch.allclose(actions(new_state, **points_predicted)[1:], actions(seq, **points_predicted)[1:], atol=1e-6)
    # The other way round: measured points, predicted sensors.
    sensors_predicted = {"measured_input_weight": 0.0, "measured_point_weight": 1.0}
    torch.testing.assert_close(actions(new_state, **sensors_predicted), actions(seq, **sensors_predicted), rtol=0, atol=0)
    assert not torch.allclose(actions(new_images, **sensors_predicted)[1:], actions(seq, **sensors_predicted)[1:], atol=1e-6)
    # Unset, the points follow measured_input_weight.
    torch.testing.assert_close(actions(seq, measured_input_weight=0.5),
                               actions(seq, measured_input_weight=0.5, measured_point_weight=0.5), rtol=0, atol=0)
    with pytest.raises(ValueError, match="measured_point_weight"):
        make_config(measured_point_weight=-0.1)


@pytest.mark.parametrize("kind", KINDS)
def test_measured_motion_weight_filters_each_sides_motion_apart_from_its_touch(kind):
    actions = functools.partial(filtered_actions, kind)
    seq = sequence_batch(b=1, t=6, seed=1)
    other = sequence_batch(b=1, t=6, seed=2)["observation.state"]
    motion = torch.tensor([0, 1, 2, 5, 6, 7])  # TOMM-shaped state: per side hand xyz, then force and proximity
    touch = torch.tensor([3, 4, 8, 9])

    def with_new(entries):
        state = seq["observation.state"].clone()
        state[:, 1:, entries] = other[:, 1:, entries]  # other values after step 0
        return {**seq, "observation.state": state}

    # Motion measured, touch (and, following the sensors' weight, the points) the model's own:
    # later touch readings change nothing, later hand positions do.
    motion_measured = {"measured_input_weight": 0.0, "measured_motion_weight": 1.0}
    torch.testing.assert_close(actions(with_new(touch), **motion_measured), actions(seq, **motion_measured), rtol=0, atol=0)
    assert not torch.allclose(actions(with_new(motion), **motion_measured)[1:], actions(seq, **motion_measured)[1:], atol=1e-6)
    # The other way round.
    touch_measured = {"measured_input_weight": 1.0, "measured_motion_weight": 0.0}
    torch.testing.assert_close(actions(with_new(motion), **touch_measured), actions(seq, **touch_measured), rtol=0, atol=0)
    assert not torch.allclose(actions(with_new(touch), **touch_measured)[1:], actions(seq, **touch_measured)[1:], atol=1e-6)
    # Unset, the motion follows measured_input_weight.
    torch.testing.assert_close(actions(seq, measured_input_weight=0.5),
                               actions(seq, measured_input_weight=0.5, measured_motion_weight=0.5), rtol=0, atol=0)
    with pytest.raises(ValueError, match="measured_motion_weight"):
        make_config(measured_motion_weight=1.5)


def test_measured_input_weight_outside_0_1_is_refused():
    with pytest.raises(ValueError, match="measured_input_weight"):
        make_config(measured_input_weight=1.5)


@pytest.mark.parametrize("temperature", [0.0, -1e-4, float("nan")])
def test_a_temperature_that_is_not_positive_is_refused(temperature):
    with pytest.raises(ValueError, match="temperature must be > 0"):
        make_config(temperature=temperature)


def test_the_temperature_anneal_holds_then_falls_geometrically_to_the_final_temperature():
    cfg = make_config(temperature=1e-4, temperature_anneal_from=1e-2, temperature_hold_steps=10, temperature_anneal_steps=20)
    assert cfg.training_temperature(0) == cfg.training_temperature(10) == 1e-2
    assert cfg.training_temperature(20) == pytest.approx(1e-3)  # half way, in log space
    assert cfg.training_temperature(30) == pytest.approx(1e-4) == cfg.training_temperature(500)
    assert make_config(temperature=1e-4).training_temperature(0) == 1e-4  # no anneal: the reference


@pytest.mark.parametrize("fields", [{"temperature_anneal_from": 0.0}, {"temperature_anneal_from": float("nan")},
                                    {"temperature_anneal_from": 1e-2, "temperature_hold_steps": -1},
                                    {"temperature_anneal_from": 1e-2, "temperature_anneal_steps": -5}])
def test_a_bad_temperature_anneal_is_refused(fields):
    with pytest.raises(ValueError, match="temperature_(anneal_from|hold_steps)"):
        make_config(**fields)


@pytest.mark.parametrize("kind", KINDS)
def test_training_softmax_follows_the_anneal_and_inference_uses_the_final_temperature(kind):
    torch.manual_seed(0)
    policy = make_policy(kind, temperature=1e-4, temperature_anneal_from=1.0, temperature_hold_steps=2,
                         temperature_anneal_steps=2, **FP32)
    batch = sequence_batch(b=1, t=3)
    softmax = policy.model.vision["left"].spatial_softmax

    def train_points() -> tuple[torch.Tensor, float]:
        _, info = policy.forward(batch)
        points = policy.model._encode_points("left", batch[policy.config.left_image_key][:, 0])
        return points, info["temperature"]

    soft, soft_t = train_points()
    policy.train_steps += 4  # past the hold and the anneal
    sharp, sharp_t = train_points()
    assert (soft_t, sharp_t) == (1.0, pytest.approx(1e-4)) and softmax.temperature == pytest.approx(1e-4)
    # At temperature 1 the softmax over the feature maps is nearly flat: the points sit near the image
    # centre; at 1e-4 they sit on the maps' peaks.
    assert (soft - 0.5).abs().max() < (sharp - 0.5).abs().max()
    policy.train_steps.zero_()
    policy.forward(batch)
    assert softmax.temperature == 1.0
    policy.reset()
    policy.select_action(step_batch(batch, 0))
    assert softmax.temperature == pytest.approx(1e-4)


@pytest.mark.parametrize("kind", KINDS)
def test_losses_ignore_padded_frames(kind):
    policy = make_policy(kind, **FP32)
    policy.eval()  # no input noise: the loss is a function of the batch
    batch = sequence_batch(b=2, t=6)
    for key in ("observation.state_is_pad", "action_is_pad"):
        batch[key][0, 4:] = True
    loss, info = policy.forward(batch)
    perturbed = {k: v.clone() for k, v in batch.items()}
    for key in ("observation.images.left", "observation.images.right", "observation.state", "action"):
        perturbed[key][0, 4:] = perturbed[key][0, 4:].flip(-1) * 0.5
    loss2, info2 = policy.forward(perturbed)
    assert info2 == pytest.approx(info, abs=1e-6)
    # ... while the same change on real frames does change it.
    perturbed["observation.state"][0, 2] += 0.5
    assert policy.forward(perturbed)[0].item() != pytest.approx(loss.item(), abs=1e-6)
    # All frames padded: the loss is zero, never NaN.
    for key in ("observation.state_is_pad", "action_is_pad"):
        batch[key][:] = True
    assert policy.forward(batch)[0].item() == 0.0


def test_point_loss_ramps_in_with_optimizer_steps():
    policy = make_policy(point_loss_ramp_steps=4)
    assert policy.point_loss_weight() == 0.0
    for _ in range(2):
        policy.update()
    assert policy.point_loss_weight() == pytest.approx(0.05)
    for _ in range(10):
        policy.update()
    assert policy.point_loss_weight() == pytest.approx(0.1)


def test_image_loss_on_a_random_share_of_pairs_estimates_the_full_image_loss():
    batch = sequence_batch(b=2, t=8)
    full = make_policy(input_noise_std=0.0, **FP32)
    half = make_policy(input_noise_std=0.0, image_loss_pair_fraction=0.25, **FP32)
    half.load_state_dict(full.state_dict())
    full.train()
    half.train()
    with torch.no_grad():
        reference = full.forward(batch)[1]["image_loss"]
        torch.manual_seed(0)
        draws = torch.tensor([half.forward(batch)[1]["image_loss"] for _ in range(200)])
    assert draws.std() > 1e-3 * reference  # a different subset each step ...
    assert draws.mean() == pytest.approx(reference, rel=0.005)  # ... whose mean is the full loss
    half.eval()  # evaluation scores every pair
    with torch.no_grad():
        assert half.forward(batch)[1]["image_loss"] == pytest.approx(reference, rel=1e-6)
    with pytest.raises(ValueError, match="image_loss_pair_fraction"):
        make_config(image_loss_pair_fraction=0.0)


def test_state_noise_can_differ_from_the_image_noise():
    batch = sequence_batch(b=2, t=5)
    state01 = to_unit_range(batch["observation.state"])
    images = batch["observation.images.left"]

    def training_inputs(**kw):
        policy = make_policy(**kw, **FP32)
        policy.train()
        seen = {}
        rollout = policy.model.rollout

        def spy(noisy_images, noisy_state, *rest, **kwargs):
            seen["images"], seen["state"] = noisy_images["left"], noisy_state
            return rollout(noisy_images, noisy_state, *rest, **kwargs)

        policy.model.rollout = spy
        torch.manual_seed(0)
        with torch.no_grad():
            policy.forward(batch)
        return (seen["state"] - state01).std().item(), (seen["images"] - images).std().item()

    # The reference: one noise for both (state_noise_std None follows input_noise_std).
    state_std, image_std = training_inputs(input_noise_std=0.1)
    assert state_std == pytest.approx(0.1, rel=0.35) and image_std == pytest.approx(0.1, rel=0.05)
    state_std, image_std = training_inputs(input_noise_std=0.1, state_noise_std=0.0)
    assert state_std == 0.0 and image_std == pytest.approx(0.1, rel=0.05)
    state_std, image_std = training_inputs(input_noise_std=0.0, state_noise_std=0.05)
    assert state_std == pytest.approx(0.05, rel=0.35) and image_std == 0.0
    for name in ("input_noise_std", "state_noise_std"):
        with pytest.raises(ValueError, match=name):
            make_config(**{name: -0.1})
        with pytest.raises(ValueError, match=name):
            make_config(**{name: float("nan")})


def spied_rollout(kind, **rollout_kwargs):
    """A fresh fp32 core's rollout of 4 random steps (batch 2) with the inputs each projection saw:
    (core, measured state split by side, the rollout, [(x_left, x_right) per projection], (images, state01))."""
    torch.manual_seed(0)
    core = make_policy(kind, **FP32).model
    state_dim = core.config.input_features["observation.state"].shape[0]
    images = {s: torch.rand(2, 4, 3, 64, 64) for s in ("left", "right")}
    state01 = torch.rand(2, 4, state_dim)
    seen = []
    project = core.project_inputs

    def spy(x_left, x_right):
        seen.append((x_left, x_right))
        return project(x_left, x_right)

    core.project_inputs = spy
    roll = core.rollout(images, state01, **rollout_kwargs)
    core.project_inputs = project
    return core, core._split_state(state01), roll, seen, (images, state01)


@pytest.mark.parametrize("kind", KINDS)
def test_state_feedback_feeds_each_step_the_state_its_model_predicted_at_the_step_before(kind):
    feedback, t = 0.25, 4
    core, measured, roll, seen, (images, state01) = spied_rollout(kind, state_feedback=feedback)
    assert len(seen) == t  # one projection per step: each step's input needs the step before's output
    n_pt = 2 * core.k
    for step, (x_left, x_right) in enumerate(seen):
        for side, x in (("left", x_left), ("right", x_right)):
            expected = measured[side][:, step]
            if step > 0:
                expected = (1 - feedback) * expected + feedback * roll["outs"][side][0][:, step - 1]
            torch.testing.assert_close(x[:, n_pt:], expected)
            torch.testing.assert_close(x[:, :n_pt], roll["points"][side][:, step].flatten(-2))

    # Gradients run through the fed-back prediction: the state head now shapes the later actions.
    def state_head_grad(fb):
        core.zero_grad(set_to_none=True)
        out = core.rollout(images, state01, state_feedback=fb)["outs"]
        (out["left"][1][:, -1].sum() + out["right"][1][:, -1].sum()).backward()
        grads = [core.heads[s].state.weight.grad for s in ("left", "right")]
        return sum(0.0 if g is None else g.abs().sum().item() for g in grads)  # None: no path from it

    assert state_head_grad(0.0) == 0.0 and state_head_grad(feedback) > 0.0


@pytest.mark.parametrize("kind", KINDS)
def test_state_feedback_motion_weight_keeps_each_sides_motion_measured_and_feeds_back_its_touch(kind):
    feedback, t = 0.85, 4
    core, measured, roll, seen, _ = spied_rollout(kind, state_feedback=feedback, state_feedback_motion=0.0)
    assert len(seen) == t  # touch fed back: projected step by step, though the motion is teacher-forced
    n_pt = 2 * core.k
    for side, idx in (("left", 0), ("right", 1)):
        n_motion = len(getattr(core, f"{side}_action_idx"))
        assert 0 < n_motion < measured[side].shape[-1]  # the split needs motion and touch on each side
        for step, xs in enumerate(seen):
            motion, touch = xs[idx][:, n_pt:n_pt + n_motion], xs[idx][:, n_pt + n_motion:]
            torch.testing.assert_close(motion, measured[side][:, step, :n_motion])
            expected = measured[side][:, step, n_motion:]
            if step > 0:
                expected = (1 - feedback) * expected + feedback * roll["outs"][side][0][:, step - 1, n_motion:]
            torch.testing.assert_close(touch, expected)

    # Both at 0 is teacher forcing: one projection for all steps.
    assert len(spied_rollout(kind, state_feedback=0.0, state_feedback_motion=0.0)[3]) == 1


def test_state_feedback_is_training_only_and_checked():
    batch = sequence_batch(b=2, t=5)
    teacher = make_policy(**FP32, input_noise_std=0.0)
    fed = make_policy(**FP32, input_noise_std=0.0, state_feedback_weight=0.5)
    fed.load_state_dict(teacher.state_dict())
    with torch.no_grad():
        teacher.train(), fed.train()
        assert fed.forward(batch)[0] != pytest.approx(teacher.forward(batch)[0].item(), rel=1e-6)
        teacher.eval(), fed.eval()  # evaluation scores the model as select_action runs it: measured states
        assert fed.forward(batch)[0] == pytest.approx(teacher.forward(batch)[0].item(), rel=1e-6)
    for bad in (-0.1, 1.5, float("nan")):
        for name in ("state_feedback_weight", "state_feedback_motion_weight"):
            with pytest.raises(ValueError, match=name):
                make_config(**{name: bad})


@pytest.mark.parametrize("kind", KINDS)
def test_action_offset_from_state_commands_the_measured_hand_plus_the_readout(kind):
    batch = sequence_batch(b=2, t=5)
    policy = make_policy(kind, **FP32, input_noise_std=0.2, action_offset_from_state=True)
    for head in policy.model.heads.values():  # readout zero: the command is where the hand is
        torch.nn.init.zeros_(head.action.weight)
        torch.nn.init.zeros_(head.action.bias)
    held = torch.cat([batch["observation.state"][..., 0:3], batch["observation.state"][..., 5:8]], dim=-1)
    policy.eval()
    policy.reset()
    for t in range(5):
        torch.testing.assert_close(policy.select_action(step_batch(batch, t)), held[:, t], atol=1e-6, rtol=0)
    # Training offsets the command from the clean state, so the input noise does not reach it.
    policy.train()
    torch.manual_seed(0)
    _, info = policy.forward(batch)
    clean_loss = ((to_unit_range(held) - to_unit_range(batch["action"])) ** 2).mean().item()
    assert info["action_loss"] == pytest.approx(clean_loss, rel=1e-5)
    # The state-to-command map is fixed (saved with the weights, not trained); the readout's output
    # is signed (no Leaky ReLU).
    head = policy.model.heads["left"]
    assert not any("state_to_command" in name for name, _ in policy.named_parameters())
    assert "model.heads.left.state_to_command_scale" in policy.state_dict()
    torch.nn.init.constant_(head.action.bias, -0.5)
    policy.eval()
    policy.reset()
    torch.testing.assert_close(policy.select_action(step_batch(batch, 0))[:, :3], held[:, 0, :3] - 1.0, atol=1e-6, rtol=0)


def test_action_offset_from_state_needs_a_state_entry_per_command_entry():
    make_policy(action_offset_from_state=True)  # 5 state entries per side for 3 command entries
    with pytest.raises(ValueError, match="action_offset_from_state.*left side has only 2"):
        make_policy(action_offset_from_state=True, left_state_indices=[0, 1], right_state_indices=[5, 6, 7])
    # The default reads the command out directly: the paper's model, with no extra parameters.
    assert not any("state_to_command" in name for name, _ in make_policy(**FP32).named_parameters())


def test_the_offset_map_from_the_dataset_statistics_commands_the_measured_position():
    # State and command with their own min-max ranges, as recorded: the same position in metres
    # normalizes to different values; a zero readout must command the measured one.
    stats = {"observation.state": {"min": torch.linspace(-0.3, 0.1, 10), "max": torch.linspace(0.2, 1.0, 10)},
             "action": {"min": torch.linspace(-0.35, 0.0, 6), "max": torch.linspace(0.25, 1.1, 6)}}
    policy = make_policy(**FP32, action_offset_from_state=True, action_offset_entries=[1])
    policy.model.map_states_to_commands(stats)
    for head in policy.model.heads.values():
        torch.nn.init.zeros_(head.action.weight)
        torch.nn.init.zeros_(head.action.bias)
    batch = sequence_batch(b=3, t=2)
    policy.eval()
    policy.reset()
    command = policy.select_action(step_batch(batch, 0))
    state, low, high = batch["observation.state"][:, 0], stats["observation.state"]["min"], stats["observation.state"]["max"]
    metres = (state + 1) / 2 * (high - low) + low
    a_low, a_high = stats["action"]["min"], stats["action"]["max"]
    expected = 2 * (metres[:, [1, 6]] - a_low[[1, 4]]) / (a_high[[1, 4]] - a_low[[1, 4]]) - 1
    torch.testing.assert_close(command[:, [1, 4]], expected, atol=1e-5, rtol=0)
    # lerobot-train hands the statistics to the policy; a checkpoint keeps the map they gave.
    from lerobot_hdpl.policies.hierarchical_sarnn.modeling_hierarchical_sarnn import HierarchicalSarnnPolicy
    trained = HierarchicalSarnnPolicy(policy.config, dataset_stats=stats)
    torch.testing.assert_close(trained.model.heads["right"].state_to_command_scale,
                               policy.model.heads["right"].state_to_command_scale)
    assert trained.model.heads["right"].state_to_command_scale.item() != pytest.approx(1.0)
    with pytest.raises(ValueError, match="min and max statistics of 'action'"):
        policy.model.map_states_to_commands({"observation.state": stats["observation.state"], "action": {"mean": 0}})


@pytest.mark.parametrize("kind", KINDS)
def test_action_offset_entries_offsets_those_entries_and_reads_the_others_as_positions(kind):
    batch = sequence_batch(b=2, t=4)
    policy = make_policy(kind, **FP32, action_offset_from_state=True, action_offset_entries=[1])
    for head in policy.model.heads.values():  # readout zero: offsets give the hand, positions the range's bottom
        torch.nn.init.zeros_(head.action.weight)
        torch.nn.init.zeros_(head.action.bias)
        assert head.state_to_command_scale.shape == (1,)
    policy.eval()
    policy.reset()
    for t in range(4):
        command = policy.select_action(step_batch(batch, t))
        torch.testing.assert_close(command[:, [1, 4]], batch["observation.state"][:, t, [1, 6]], atol=1e-6, rtol=0)
        torch.testing.assert_close(command[:, [0, 2, 3, 5]], torch.full((2, 4), -1.0), atol=1e-6, rtol=0)


def test_action_offset_entries_are_checked_against_the_flag_and_the_command_size():
    with pytest.raises(ValueError, match="action_offset_entries.*action_offset_from_state is off"):
        make_config(action_offset_entries=[1])
    for bad in ([], [1, 1], [-1]):
        with pytest.raises(ValueError, match="action_offset_entries must be distinct"):
            make_config(action_offset_from_state=True, action_offset_entries=bad)
    with pytest.raises(ValueError, match="action_offset_entries \\[3\\] is out of range for the left side's 3"):
        make_policy(action_offset_from_state=True, action_offset_entries=[3])


def test_learning_rate_is_constant_by_default_and_decays_by_cosine_when_asked():
    assert make_config().get_scheduler_preset() is None  # the paper: constant Adam
    cfg = make_config(optimizer_lr=3e-3, scheduler_decay_steps=10, scheduler_final_lr_ratio=0.1)
    policy = make_policy(optimizer_lr=3e-3, scheduler_decay_steps=10)
    optimizer = cfg.get_optimizer_preset().build(policy.parameters())
    scheduler = cfg.get_scheduler_preset().build(optimizer, num_training_steps=10)
    lrs = []
    for _ in range(10):
        lrs.append(optimizer.param_groups[0]["lr"])
        optimizer.step()
        scheduler.step()
    assert lrs[0] == pytest.approx(3e-3)
    assert all(a > b for a, b in zip(lrs, lrs[1:], strict=False))
    assert optimizer.param_groups[0]["lr"] == pytest.approx(3e-4)


# --- checkpoints -----------------------------------------------------------------------------------------


@pytest.mark.parametrize("kind", KINDS)
def test_save_pretrained_from_pretrained_equality(kind, tmp_path):
    policy = (
        make_policy(kind, sequence_length=7, union_mode="add")
        if kind == "hierarchical_sarnn"
        else make_policy(kind, hidden_size=64)
    )
    policy.train_steps += 3
    policy.save_pretrained(tmp_path)
    loaded = get_policy_class(kind).from_pretrained(tmp_path)
    assert loaded.config == policy.config
    sd, sd2 = policy.state_dict(), loaded.state_dict()
    assert sd.keys() == sd2.keys()
    for k in sd:
        assert torch.equal(sd[k], sd2[k]), k
    batch = sequence_batch(b=1, t=3)
    policy.reset()
    loaded.reset()
    for t in range(3):
        assert torch.equal(
            policy.select_action(step_batch(batch, t)), loaded.select_action(step_batch(batch, t))
        )


# --- bad input -----------------------------------------------------------------------------------------


def test_missing_image_key_is_named():
    policy = make_policy()
    obs = step_batch(sequence_batch(b=1, t=1), 0)
    del obs["observation.images.right"]
    with pytest.raises(KeyError, match="right image 'observation.images.right'"):
        policy.select_action(obs)
    inputs = dict(make_config().input_features)
    del inputs["observation.images.left"]
    with pytest.raises(ValueError, match="left image key 'observation.images.left'"):
        make_config(input_features=inputs).validate_features()


def test_state_size_must_fit_the_side_split():
    with pytest.raises(ValueError, match="cannot be split"):
        make_policy(state_dim=9)
    with pytest.raises(ValueError, match="out of range"):
        make_policy(left_state_indices=[0, 1, 2, 3, 4], right_state_indices=[5, 6, 7, 8, 10])
    policy = make_policy()
    obs = step_batch(sequence_batch(b=1, t=1, state_dim=12), 0)
    with pytest.raises(ValueError, match="observation.state"):
        policy.select_action(obs)


def test_image_size_the_encoders_cannot_take():
    with pytest.raises(ValueError, match="too small"):
        make_policy(image=(3, 5, 5))
    policy = make_policy()
    obs = step_batch(sequence_batch(b=1, t=1, image=(3, 48, 48)), 0)
    with pytest.raises(ValueError, match="built for"):
        policy.select_action(obs)


def test_nan_observation_is_refused_and_no_nan_action_is_ever_returned():
    policy = make_policy()
    obs = step_batch(sequence_batch(b=1, t=1), 0)
    bad = dict(obs, **{"observation.state": obs["observation.state"].clone()})
    bad["observation.state"][0, 3] = float("nan")
    with pytest.raises(ValueError, match="observation.state.*NaN"):
        policy.select_action(bad)
    bad = dict(obs, **{"observation.images.left": obs["observation.images.left"].clone()})
    bad["observation.images.left"][0, 0, 0, 0] = float("nan")
    with pytest.raises(ValueError, match="observation.images.left.*NaN"):
        policy.select_action(bad)
    with torch.no_grad():
        policy.model.heads["left"].action.bias.fill_(float("nan"))
    with pytest.raises(RuntimeError, match="non-finite action"):
        policy.select_action(obs)


# --- configs/ -------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "path", sorted(__import__("pathlib").Path(__file__).parents[1].joinpath("configs").glob("*_sarnn_*.json"))
)
def test_config_files_parse_as_lerobot_train_configs(path):
    import draccus
    from lerobot.configs.train import TrainPipelineConfig

    cfg = draccus.parse(TrainPipelineConfig, config_path=str(path), args=[])
    kind, robot = path.stem.split("_sarnn_")[0] + "_sarnn", path.stem.split("_")[-2]
    assert cfg.policy.type == kind
    assert cfg.dataset.repo_id == f"hdpl/{robot}_box_lift"
    assert cfg.policy.sequence_length == {"tomm": 180, "airec": 151}[robot]
    assert cfg.policy.drop_n_last_frames == cfg.policy.sequence_length - 1  # whole episodes from frame 0


def test_push_model_to_hub_uploads_a_loadable_checkpoint_offline(tmp_path, monkeypatch):
    """PreTrainedPolicy.push_model_to_hub with the Hub replaced by a folder copy (no network)."""
    import shutil
    import types

    import draccus
    import lerobot.policies.pretrained as pretrained
    from lerobot.configs.train import TrainPipelineConfig

    uploaded = tmp_path / "hub"

    class FakeApi:
        def create_repo(self, repo_id, private=None, exist_ok=False):
            return types.SimpleNamespace(repo_id=repo_id)

        def upload_folder(self, repo_id, folder_path, **kw):
            shutil.copytree(folder_path, uploaded / repo_id)
            return types.SimpleNamespace(repo_url=types.SimpleNamespace(url=f"https://hub.invalid/{repo_id}"))

    monkeypatch.setattr(pretrained, "HfApi", FakeApi)
    root = __import__("pathlib").Path(__file__).parents[1] / "configs" / "hierarchical_sarnn_tomm_cpu.json"
    cfg = draccus.parse(TrainPipelineConfig, config_path=str(root), args=[])
    policy = make_policy(repo_id="someone/hsarnn_tomm")
    cfg.policy = policy.config
    # LeRobot's card template is fetched from the Hub; a local card keeps the test offline.
    from huggingface_hub import ModelCard

    monkeypatch.setattr(
        policy, "generate_model_card", lambda *a, **k: ModelCard("---\nlicense: apache-2.0\n---\n# test")
    )
    policy.push_model_to_hub(cfg)
    folder = uploaded / "someone/hsarnn_tomm"
    assert (folder / "model.safetensors").exists() and (folder / "README.md").exists()
    loaded = get_policy_class("hierarchical_sarnn").from_pretrained(folder)
    for k, v in policy.state_dict().items():
        assert torch.equal(v, loaded.state_dict()[k])


@pytest.mark.parametrize("fast_bf16", [True, False])
def test_bf16_is_used_only_on_a_cpu_with_fast_bf16_convolutions(monkeypatch, fast_bf16):
    # On an AVX2-only CPU a bf16 convolution takes PyTorch's reference loop, slower than fp32.
    monkeypatch.setattr(sarnn_core, "cpu_runs_bf16", lambda: fast_bf16)
    core = make_policy(train_bf16=True, inference_bf16=True).model
    cpu = torch.device("cpu")

    def autocast_on(part: str) -> bool:
        with core._conv_autocast(cpu, part):
            return torch.is_autocast_enabled("cpu")

    core.train()
    assert (autocast_on("codec"), autocast_on("points")) == (fast_bf16, False)  # the points train in fp32
    core.eval()
    with torch.no_grad():
        assert autocast_on("points") == fast_bf16
