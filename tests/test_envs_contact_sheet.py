"""`lerobot-hdpl demo`'s contact sheets (envs/contact_sheet.py)."""

import cv2

import lerobot_hdpl  # noqa: F401
from lerobot_hdpl.envs.contact_sheet import COLUMNS, EVERY_N_STEPS, HEADER_PX, SCALE, render_contact_sheets


def test_tomm_contact_sheet_png_and_mp4(tmp_path):
    paths = render_contact_sheets(tmp_path / "demo", robots=["tomm"])
    png = tmp_path / "demo" / "tomm_expert.png"
    assert paths[0] == png and png.stat().st_size > 10_000
    img = cv2.imread(str(png))
    tiles = 180 // EVERY_N_STEPS + 1  # steps 0, 10, ..., 180
    rows = -(-tiles // COLUMNS)
    assert img.shape == (HEADER_PX + rows * 64 * SCALE, COLUMNS * 128 * SCALE, 3)
    assert img[HEADER_PX:].std() > 10
    mp4 = [p for p in paths if p.suffix == ".mp4"]
    if mp4:  # OpenCV's mp4v encoder is optional
        cap = cv2.VideoCapture(str(mp4[0]))
        assert int(cap.get(cv2.CAP_PROP_FRAME_COUNT)) == 181
        cap.release()
