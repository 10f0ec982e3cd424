"""SARNN building blocks shared by `hierarchical_sarnn` and `single_sarnn`.

SARNN (Ichiwara et al., "Deep Active Visual Attention for Real-time Robot Motion Generation",
ref. [8] of the seed paper) turns an image into k attention points with a conv stack and a
spatial softmax, and predicts the next image by drawing a Gaussian heatmap around each
*predicted* point, gating the image features with it and decoding them with transposed
convolutions. The definitions below follow the reference SARNN (Ogata lab's EIPL library):
3x3 valid convolutions 3 -> 16 -> 32 -> k, Leaky ReLU (slope 0.3), point coordinates
normalized to [0, 1], softmax temperature 1e-4, heatmap `exp(-d^2 / 0.1)`. Written from
those definitions, not copied.
"""

from __future__ import annotations

import torch
from torch import Tensor, nn

#: Leaky ReLU slope of the reference SARNN.
LEAKY_SLOPE = 0.3
#: Each 3x3 valid convolution shrinks an image side by this many pixels.
_CONV_SHRINK = 2
#: Conv layers in each stack (3 -> 16 -> 32 -> k).
N_CONV_LAYERS = 3


def feature_map_size(image_size: int) -> int:
    """Side of the feature maps the three 3x3 valid convolutions leave of an image side."""
    return image_size - N_CONV_LAYERS * _CONV_SHRINK


def _grid(height: int, width: int) -> tuple[Tensor, Tensor]:
    """Pixel-centre coordinates in [0, 1]: x along the width, y along the height, each (H, W)."""
    ys = torch.linspace(0.0, 1.0, height)
    xs = torch.linspace(0.0, 1.0, width)
    grid_y, grid_x = torch.meshgrid(ys, xs, indexing="ij")
    return grid_x, grid_y


#: Softmax logits more than this below their map's maximum get a weight of exactly zero. Their
#: weights, under exp(-50) = 2e-22, move no keypoint, but left in they reach float32's subnormal
#: range (under 1.2e-38) in the softmax and in the gradients times them, and x86 computes on
#: subnormal floats many times slower: at temperature 0.01 a training step took 14 s instead of 1.7
#: (benchmarks/bench_spatial_softmax_subnormals.py). Flushing them to zero in the CPU instead
#: (torch.set_flush_denormal) reaches only the calling thread, not PyTorch's intra-op threads.
NEGLIGIBLE_LOGIT_GAP = 50.0


class SpatialSoftmax(nn.Module):
    """Spatial softmax (Finn et al., "Deep Spatial Autoencoders for Visuomotor Learning", ICRA 2016).

    A softmax over each feature map's pixels (sharpened by `temperature`) is read as an attention
    map, and its expected pixel position is the keypoint.

    forward(x: (B, K, H, W)) -> (keypoints (B, K, 2) as (x, y) in [0, 1], attention maps (B, K, H, W)).
    x runs along the width (0 = left column, 1 = right column), y along the height (0 = top row).
    """

    def __init__(self, height: int, width: int, temperature: float = 1e-4):
        super().__init__()
        self.height = height
        self.width = width
        self.temperature = temperature
        grid_x, grid_y = _grid(height, width)
        # (H*W, 2) so that the expectation is one matrix product.
        self.register_buffer(
            "grid_xy", torch.stack([grid_x, grid_y], dim=-1).reshape(-1, 2), persistent=False
        )

    def forward(self, x: Tensor) -> tuple[Tensor, Tensor]:
        b, k, h, w = x.shape
        if (h, w) != (self.height, self.width):
            raise ValueError(f"SpatialSoftmax expects {self.height}x{self.width} feature maps, got {h}x{w}")
        # The softmax runs in fp32 even under bf16 autocast: with temperature 1e-4 a bf16 logit
        # would move the attention peak by whole pixels.
        logits = x.float().reshape(b, k, h * w) / self.temperature
        negligible = logits < logits.amax(dim=-1, keepdim=True) - NEGLIGIBLE_LOGIT_GAP
        attention = torch.softmax(logits.masked_fill(negligible, float("-inf")), dim=-1)
        keypoints = attention @ self.grid_xy
        return keypoints, attention.reshape(b, k, h, w)


class InverseSpatialSoftmax(nn.Module):
    """Inverse spatial softmax (Ichiwara et al., "Spatial Attention Point Network", arXiv:2103.01598).

    Draws a Gaussian heatmap `exp(-|p - keypoint|^2 / heatmap_size)` over the [0, 1] pixel grid
    around each keypoint.

    forward(keypoints: (B, K, 2) as (x, y)) -> heatmaps (B, K, H, W).
    """

    def __init__(self, height: int, width: int, heatmap_size: float = 0.1):
        super().__init__()
        self.height = height
        self.width = width
        self.heatmap_size = heatmap_size
        grid_x, grid_y = _grid(height, width)
        self.register_buffer("grid_x", grid_x, persistent=False)
        self.register_buffer("grid_y", grid_y, persistent=False)

    def forward(self, keypoints: Tensor) -> Tensor:
        kx = keypoints[..., 0, None, None]
        ky = keypoints[..., 1, None, None]
        squared_distance = (self.grid_x - kx) ** 2 + (self.grid_y - ky) ** 2
        return torch.exp(-squared_distance / self.heatmap_size)


def conv_stack(k: int) -> nn.Sequential:
    """Three 3x3 valid convolutions 3 -> 16 -> 32 -> k, each followed by Leaky ReLU."""
    act = nn.LeakyReLU(LEAKY_SLOPE, inplace=True)
    return nn.Sequential(nn.Conv2d(3, 16, 3), act, nn.Conv2d(16, 32, 3), act, nn.Conv2d(32, k, 3), act)


def deconv_stack(k: int) -> nn.Sequential:
    """Three 3x3 transposed convolutions k -> 32 -> 16 -> 3 (the image decoder), Leaky ReLU after each."""
    act = nn.LeakyReLU(LEAKY_SLOPE, inplace=True)
    return nn.Sequential(
        nn.ConvTranspose2d(k, 32, 3),
        act,
        nn.ConvTranspose2d(32, 16, 3),
        act,
        nn.ConvTranspose2d(16, 3, 3),
        act,
    )


class SarnnVision(nn.Module):
    """One camera's SARNN vision: position encoder, image encoder and image decoder.

    - `encode_points(images (N, 3, H, W))` -> keypoints (N, k, 2) in [0, 1];
    - `encode_features(images)` -> image features (N, k, H-6, W-6);
    - `decode(features, predicted keypoints (N, k, 2))` -> next image (N, 3, H, W): the features
      gated by the Gaussian heatmaps of the predicted points, through the transposed convs.
    None of these depends on the recurrent state, so training runs them on all time steps at once.
    """

    def __init__(self, image_height: int, image_width: int, k: int, temperature: float, heatmap_size: float):
        super().__init__()
        fh, fw = feature_map_size(image_height), feature_map_size(image_width)
        if fh < 1 or fw < 1:
            raise ValueError(
                f"images of {image_height}x{image_width} are too small for SARNN's three 3x3 convolutions "
                f"(at least {N_CONV_LAYERS * _CONV_SHRINK + 1}x{N_CONV_LAYERS * _CONV_SHRINK + 1} needed)"
            )
        self.k = k
        self.position_encoder = conv_stack(k)
        self.spatial_softmax = SpatialSoftmax(fh, fw, temperature)
        self.image_encoder = conv_stack(k)
        self.inverse_spatial_softmax = InverseSpatialSoftmax(fh, fw, heatmap_size)
        self.image_decoder = deconv_stack(k)

    def encode_points(self, images: Tensor) -> tuple[Tensor, Tensor]:
        """Keypoints (N, k, 2) and attention maps (N, k, H-6, W-6) of images (N, 3, H, W)."""
        return self.spatial_softmax(self.position_encoder(images))

    def encode_features(self, images: Tensor) -> Tensor:
        """Image features (N, k, H-6, W-6) that the decoder gates with the heatmaps."""
        return self.image_encoder(images)

    def decode(self, features: Tensor, keypoints: Tensor) -> Tensor:
        """Next image (N, 3, H, W) from image features and the predicted keypoints (N, k, 2)."""
        heatmaps = self.inverse_spatial_softmax(keypoints.float()).to(features.dtype)
        return self.image_decoder(features * heatmaps)


def init_weights_like_keras(module: nn.Module) -> None:
    """The reference SARNN's initialization: Xavier-uniform weights, orthogonal recurrent weights, zero biases."""
    if isinstance(module, nn.LSTMCell):
        nn.init.xavier_uniform_(module.weight_ih)
        nn.init.orthogonal_(module.weight_hh)
        nn.init.zeros_(module.bias_ih)
        nn.init.zeros_(module.bias_hh)
    elif isinstance(module, (nn.Conv2d, nn.ConvTranspose2d, nn.Linear)):
        nn.init.xavier_uniform_(module.weight)
        if module.bias is not None:
            nn.init.zeros_(module.bias)
