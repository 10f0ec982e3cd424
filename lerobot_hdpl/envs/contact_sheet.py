"""Contact sheets for `lerobot-hdpl demo`: one scripted expert episode per robot, as PNG (and mp4).

Each tile is the head camera frame the policy sees (the 64x128 render before it is cropped into the
left and right 64x64 images), scaled up; every `EVERY_N_STEPS`-th step of the episode is shown.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from lerobot_hdpl.envs.registry import ENVS
from lerobot_hdpl.envs.rollout import run_expert_episode

EVERY_N_STEPS = 10
SCALE = 2
COLUMNS = 6
HEADER_PX = 28
VIDEO_FPS = 10


def _label(tile: np.ndarray, text: str) -> None:
    cv2.putText(tile, text, (4, 14), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (255, 255, 255), 1, cv2.LINE_AA)


def contact_sheet(frames: list[np.ndarray], title: str) -> np.ndarray:
    """RGB grid of every EVERY_N_STEPS-th frame with its step number, under a title bar."""
    picks = list(range(0, len(frames), EVERY_N_STEPS))
    if picks[-1] != len(frames) - 1:
        picks.append(len(frames) - 1)
    tiles = []
    for i in picks:
        tile = cv2.resize(frames[i], None, fx=SCALE, fy=SCALE, interpolation=cv2.INTER_NEAREST)
        tile = np.ascontiguousarray(tile)
        _label(tile, f"t={i}")
        tiles.append(tile)
    h, w = tiles[0].shape[:2]
    rows = -(-len(tiles) // COLUMNS)
    sheet = np.zeros((HEADER_PX + rows * h, COLUMNS * w, 3), dtype=np.uint8)
    for k, tile in enumerate(tiles):
        r, c = divmod(k, COLUMNS)
        sheet[HEADER_PX + r * h : HEADER_PX + (r + 1) * h, c * w : (c + 1) * w] = tile
    cv2.putText(sheet, title, (6, 19), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1, cv2.LINE_AA)
    return sheet


def render_contact_sheets(out_dir: Path, robots: list[str] | None = None, seed: int = 0) -> list[Path]:
    """Render one expert episode of each robot (default: all registered) to `<robot>_expert.png` and,
    when OpenCV can encode it, `<robot>_expert.mp4`. Returns the paths written."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    for name in robots or sorted(ENVS):
        env = ENVS[name]()
        try:
            ep = run_expert_episode(env, seed=seed, keep_frames=True)
        finally:
            env.close()
        cond = ep.info["condition"]
        title = f"{name}: {cond['object']} position {cond['position_index']} seed {seed} -> {ep.outcome}"
        png = out_dir / f"{name}_expert.png"
        cv2.imwrite(str(png), cv2.cvtColor(contact_sheet(ep.frames, title), cv2.COLOR_RGB2BGR))
        written.append(png)
        mp4 = out_dir / f"{name}_expert.mp4"
        h, w = ep.frames[0].shape[:2]
        writer = cv2.VideoWriter(str(mp4), cv2.VideoWriter_fourcc(*"mp4v"), VIDEO_FPS, (w * SCALE, h * SCALE))
        if writer.isOpened():
            for frame in ep.frames:
                big = cv2.resize(frame, None, fx=SCALE, fy=SCALE, interpolation=cv2.INTER_NEAREST)
                writer.write(cv2.cvtColor(big, cv2.COLOR_RGB2BGR))
            writer.release()
            if mp4.exists() and mp4.stat().st_size > 0:
                written.append(mp4)
        else:
            writer.release()
    return written
