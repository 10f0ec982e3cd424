"""Small OpenCV plotting helpers for the paper's figures (no plotting library needed)."""

from __future__ import annotations

import cv2
import numpy as np

WHITE = (255, 255, 255)
BLACK = (0, 0, 0)
GREY = (180, 180, 180)
# Colours per series (RGB): blue, orange, green, red, purple, brown.
PALETTE = [(31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40), (148, 103, 189), (140, 86, 75)]
OUTCOME_COLOURS = {"success": (44, 160, 44), "force_error": (255, 127, 14), "fall": (255, 127, 14), "fail": (190, 190, 190)}
"""One colour per episode outcome (envs/task.py), in every chart: a robot's failure class (force
error on TOMM, fall on AIREC) in orange, a plain fail in grey."""


def text(img: np.ndarray, s: str, org: tuple[int, int], scale: float = 0.45, color=BLACK) -> None:
    cv2.putText(img, s, org, cv2.FONT_HERSHEY_SIMPLEX, scale, color, 1, cv2.LINE_AA)


def line_plot(series: list[tuple[np.ndarray, np.ndarray, str, tuple, bool]], title: str,
              size: tuple[int, int] = (360, 560), xlabel: str = "step", ylabel: str = "",
              y_range: tuple[float, float] | None = None) -> np.ndarray:
    """One panel: each series is (x, y, label, rgb colour, dashed); y_range fixes the y axis.

    A solid series of few points (a learning curve) gets a dot on each.
    """
    h, w = size
    img = np.full((h, w, 3), 255, np.uint8)
    left, right, top, bottom = 56, 12, 30, 40
    xs = np.concatenate([s[0] for s in series])
    ys = np.concatenate([s[1] for s in series])
    x0, x1 = float(xs.min()), float(xs.max()) or 1.0
    y0, y1 = (float(np.nanmin(ys)), float(np.nanmax(ys))) if y_range is None else y_range
    if y1 - y0 < 1e-9:
        y0, y1 = y0 - 0.5, y1 + 0.5
    tick_lo, tick_hi = y0, y1  # ticks at the data's (or the asked) range, not at the padded frame
    pad = 0.05 * (y1 - y0)
    y0, y1 = y0 - pad, y1 + pad

    def to_px(x, y):
        px = left + (np.asarray(x) - x0) / max(x1 - x0, 1e-9) * (w - left - right)
        py = top + (1 - (np.asarray(y) - y0) / (y1 - y0)) * (h - top - bottom)
        return np.stack([px, py], -1).astype(np.int32)

    cv2.rectangle(img, (left, top), (w - right, h - bottom), GREY, 1)
    for frac in (0.0, 0.5, 1.0):
        yv = tick_lo + frac * (tick_hi - tick_lo)
        py = int(to_px(x0, yv)[1])
        text(img, f"{yv:.2f}", (4, py + 4), 0.35)
        xv = x0 + frac * (x1 - x0)
        px = int(to_px(xv, y0)[0])
        label_w = cv2.getTextSize(f"{xv:.0f}", cv2.FONT_HERSHEY_SIMPLEX, 0.35, 1)[0][0]
        text(img, f"{xv:.0f}", (min(px - label_w // 2, w - 2 - label_w), h - bottom + 14), 0.35)
    text(img, f"{title} [{ylabel}]" if ylabel else title, (left, 20), 0.5)
    text(img, xlabel, (w // 2 - 10, h - 8), 0.4)
    # The legend sits top right, as far left as its longest label needs to stay inside the image;
    # a series with an empty label (one of many alike) has no entry.
    longest = max((cv2.getTextSize(s[2], cv2.FONT_HERSHEY_SIMPLEX, 0.38, 1)[0][0] for s in series if s[2]), default=0)
    legend_x = max(left + 4, w - right - 30 - longest)
    row = 0
    for x, y, label, color, dashed in series:
        pts = to_px(x, y)
        bgr = color[::-1]
        for j in range(len(pts) - 1):
            if dashed and j % 4 >= 2:
                continue
            cv2.line(img, tuple(map(int, pts[j])), tuple(map(int, pts[j + 1])), bgr, 2 if not dashed else 1, cv2.LINE_AA)
        if not dashed and len(pts) <= 20:
            for point in pts:
                cv2.circle(img, tuple(map(int, point)), 4, bgr, -1, cv2.LINE_AA)
        if label:
            ly = top + 14 + 14 * row
            row += 1
            # The swatch is drawn as its line is: two short dashes for a dashed series.
            swatch = [(0, 7), (13, 20)] if dashed else [(0, 20)]
            for x_from, x_to in swatch:
                cv2.line(img, (legend_x + x_from, ly - 4), (legend_x + x_to, ly - 4), bgr, 1 if dashed else 2)
            text(img, label, (legend_x + 25, ly), 0.38)
    return img[:, :, ::-1].copy()  # BGR drawing -> RGB image


def trajectory_plot(groups: list[tuple[list[np.ndarray], str, tuple]], title: str,
                    size: tuple[int, int] = (360, 360)) -> np.ndarray:
    """2-D trajectories (e.g. PCA of internal states): groups of (list of (T, 2) arrays, label, rgb)."""
    h, w = size
    img = np.full((h, w, 3), 255, np.uint8)
    margin, top = 20, 30
    allpts = np.concatenate([t for trajs, _, _ in groups for t in trajs])
    lo, hi = allpts.min(0), allpts.max(0)
    span = np.maximum(hi - lo, 1e-9)

    def to_px(p):
        q = (p - lo) / span
        return np.stack([margin + q[:, 0] * (w - 2 * margin), top + (1 - q[:, 1]) * (h - top - margin)], -1).astype(np.int32)

    cv2.rectangle(img, (margin, top), (w - margin, h - margin), GREY, 1)
    text(img, title, (margin, 20), 0.5)
    for i, (trajs, label, color) in enumerate(groups):
        bgr = color[::-1]
        for traj in trajs:
            pts = to_px(traj)
            cv2.polylines(img, [pts.reshape(-1, 1, 2)], False, bgr, 1, cv2.LINE_AA)
            cv2.circle(img, tuple(map(int, pts[0])), 3, bgr, -1)
        text(img, label, (margin + 6, top + 16 + 14 * i), 0.4, bgr)
    return img[:, :, ::-1].copy()


def stacked_bars(categories: list[str], bars: list[tuple[str, str]], fractions: list[list[list[float]]],
                 segments: list[tuple[str, tuple]], title: str, size: tuple[int, int] = (340, 720)) -> np.ndarray:
    """Grouped, stacked bars: per category one bar per (short tag, name) in `bars`, split into the
    `segments` (label, rgb) by `fractions[category][bar]` (summing to at most 1), bottom up."""
    h, w = size
    img = np.full((h, w, 3), 255, np.uint8)
    left, right, top, bottom = 44, 190, 30, 46
    plot_w, plot_h = w - left - right, h - top - bottom
    cv2.rectangle(img, (left, top), (left + plot_w, top + plot_h), GREY, 1)
    for frac in (0.0, 0.5, 1.0):
        text(img, f"{frac:.1f}", (6, int(top + (1 - frac) * plot_h) + 4), 0.35)
    text(img, title, (left, 20), 0.5)
    group_w = plot_w / max(1, len(categories))
    bar_w = group_w * 0.8 / max(1, len(bars))
    for c, category in enumerate(categories):
        x0 = left + c * group_w + group_w * 0.1
        text(img, category, (int(x0), h - 10), 0.4)
        for b, (tag, _) in enumerate(bars):
            bx0, bx1 = int(x0 + b * bar_w), int(x0 + (b + 1) * bar_w) - 2
            text(img, tag, (bx0 + max(0, (bx1 - bx0) // 2 - 4), top + plot_h + 16), 0.38)
            base = 0
            for fraction, (_, color) in zip(fractions[c][b], segments, strict=True):
                height = int(round(min(max(fraction, 0.0), 1.0) * plot_h))
                if height > 0:
                    y1 = top + plot_h - base
                    cv2.rectangle(img, (bx0, y1 - height), (bx1, y1 - 1), color[::-1], -1)
                base += height
    legend = [(f"{tag}: {name}", None) for tag, name in bars] + [(label, color) for label, color in segments]
    for k, (label, color) in enumerate(legend):
        ly = top + 14 + 16 * k
        if color is not None:
            cv2.rectangle(img, (w - right + 8, ly - 9), (w - right + 20, ly + 1), color[::-1], -1)
        text(img, label, (w - right + (26 if color is not None else 8), ly), 0.38)
    return img[:, :, ::-1].copy()  # BGR drawing -> RGB image


def hstack(panels: list[np.ndarray], gap: int = 8) -> np.ndarray:
    h = max(p.shape[0] for p in panels)
    padded = [np.pad(p, ((0, h - p.shape[0]), (0, gap), (0, 0)), constant_values=255) for p in panels]
    return np.concatenate(padded, 1)


def vstack(panels: list[np.ndarray], gap: int = 8) -> np.ndarray:
    w = max(p.shape[1] for p in panels)
    padded = [np.pad(p, ((0, gap), (0, w - p.shape[1]), (0, 0)), constant_values=255) for p in panels]
    return np.concatenate(padded, 0)


def pca_2d(samples: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(mean, components (2, D)) of the first two principal components of samples (N, D)."""
    mean = samples.mean(0)
    _, _, vt = np.linalg.svd(samples - mean, full_matrices=False)
    return mean, vt[:2]


def save_png(path, rgb: np.ndarray) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(path), rgb[:, :, ::-1]):
        raise OSError(f"could not write {path}")
