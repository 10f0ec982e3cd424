"""SARNN building blocks: spatial softmax, inverse spatial softmax, conv stacks (reference definitions)."""

import math

import pytest
import torch

from lerobot_hdpl.policies.sarnn.layers import (
    InverseSpatialSoftmax,
    SarnnVision,
    SpatialSoftmax,
    feature_map_size,
)


def test_spatial_softmax_finds_the_hot_pixel_as_normalized_xy():
    h, w = 58, 40
    x = torch.zeros(2, 3, h, w)
    spots = [(0, 0), (h - 1, w - 1), (10, 30)]  # (row, col)
    for k, (r, c) in enumerate(spots):
        x[:, k, r, c] = 1.0
    keypoints, attention = SpatialSoftmax(h, w, temperature=1e-4)(x)
    assert keypoints.shape == (2, 3, 2) and attention.shape == (2, 3, h, w)
    for k, (r, c) in enumerate(spots):
        assert keypoints[0, k].tolist() == pytest.approx([c / (w - 1), r / (h - 1)], abs=1e-5)
    assert torch.allclose(attention.sum(dim=(-1, -2)), torch.ones(2, 3))


def test_spatial_softmax_high_temperature_averages_the_grid():
    keypoints, _ = SpatialSoftmax(8, 8, temperature=1e6)(torch.randn(1, 2, 8, 8))
    assert torch.allclose(keypoints, torch.full_like(keypoints, 0.5), atol=1e-4)


def test_spatial_softmax_rejects_other_map_sizes():
    with pytest.raises(ValueError, match="58x58"):
        SpatialSoftmax(58, 58)(torch.zeros(1, 5, 60, 60))


def test_inverse_spatial_softmax_is_the_reference_gaussian():
    h, w = 11, 21
    iss = InverseSpatialSoftmax(h, w, heatmap_size=0.1)
    keypoints = torch.tensor([[[0.5, 0.5], [0.0, 1.0]]])
    heat = iss(keypoints)
    assert heat.shape == (1, 2, h, w)
    assert heat[0, 0, 5, 10] == pytest.approx(1.0)  # centre pixel is (x, y) = (0.5, 0.5)
    assert heat[0, 1, h - 1, 0] == pytest.approx(1.0)  # bottom-left is (0, 1)
    # pixel (row 0, col 0) is (0, 0): d^2 = 0.5 from (0.5, 0.5)
    assert heat[0, 0, 0, 0].item() == pytest.approx(math.exp(-0.5 / 0.1), rel=1e-5)


def test_softmax_then_heatmap_peaks_where_the_feature_was():
    x = torch.zeros(1, 1, 58, 58)
    x[0, 0, 20, 40] = 5.0
    keypoints, _ = SpatialSoftmax(58, 58)(x)
    heat = InverseSpatialSoftmax(58, 58)(keypoints)
    flat = int(heat[0, 0].argmax())
    assert divmod(flat, 58) == (20, 40)


def test_vision_shapes_follow_the_reference_conv_stacks():
    vision = SarnnVision(64, 64, k=5, temperature=1e-4, heatmap_size=0.1)
    images = torch.rand(3, 3, 64, 64)
    points, attention = vision.encode_points(images)
    feats = vision.encode_features(images)
    assert points.shape == (3, 5, 2) and attention.shape == (3, 5, 58, 58)
    assert feats.shape == (3, 5, 58, 58) and feature_map_size(64) == 58
    assert ((points >= 0) & (points <= 1)).all()
    assert vision.decode(feats, points).shape == (3, 3, 64, 64)
    convs = [m for m in vision.position_encoder if isinstance(m, torch.nn.Conv2d)]
    assert [(c.in_channels, c.out_channels, c.kernel_size) for c in convs] == [
        (3, 16, (3, 3)),
        (16, 32, (3, 3)),
        (32, 5, (3, 3)),
    ]


def test_vision_rejects_images_too_small_for_three_convolutions():
    with pytest.raises(ValueError, match="too small"):
        SarnnVision(6, 64, k=5, temperature=1e-4, heatmap_size=0.1)


def test_spatial_softmax_leaves_no_subnormal_floats_for_the_cpu_to_crawl_through():
    from lerobot_hdpl.policies.sarnn.layers import SpatialSoftmax

    side = 58  # AIREC's 64x64 crops after three 3x3 valid convolutions
    maps = torch.linspace(0.0, 3.0, side * side).reshape(1, 1, side, side).requires_grad_(True)
    softmax = SpatialSoftmax(side, side, temperature=0.01)  # logits up to 300 apart
    keypoints, attention = softmax(maps)
    tiny = torch.finfo(torch.float32).tiny
    plain = torch.softmax(maps.detach().reshape(1, 1, -1) / 0.01, dim=-1)
    assert ((plain > 0) & (plain < tiny)).any()  # a plain softmax does leave some here
    assert not ((attention > 0) & (attention < tiny)).any()
    # ... and the weights it drops move no keypoint.
    torch.testing.assert_close(keypoints, plain @ softmax.grid_xy, rtol=0, atol=1e-7)
    keypoints.sum().backward()
    assert not ((maps.grad != 0) & (maps.grad.abs() < tiny)).any()
