"""The plotting helpers: what a reader sees in the legend matches the lines it names."""

import numpy as np

from lerobot_hdpl.experiments.plots import PALETTE, line_plot


def _swatch_columns(image, colour):
    """Columns of the legend's swatch row drawn in `colour` (the legend sits top right)."""
    legend = image[30:60, image.shape[1] // 2:]
    hits = np.all(np.abs(legend.astype(int) - np.array(colour)) < 40, axis=-1)
    row = hits.sum(axis=1).argmax()
    return np.flatnonzero(hits[row])


def test_a_dashed_series_gets_a_dashed_swatch_and_a_solid_one_a_solid_swatch():
    x = np.arange(100.0)
    image = line_plot([(x, np.sin(x / 10), "measured", PALETTE[0], False),
                       (x, -5 + 0 * x, "commanded", PALETTE[1], True)], "gaps", y_range=(-6.0, 2.0))
    solid, dashed = _swatch_columns(image, PALETTE[0]), _swatch_columns(image, PALETTE[1])
    assert solid.size >= 18 and np.all(np.diff(solid) == 1)  # one unbroken stroke
    assert dashed.size >= 10 and np.diff(dashed).max() >= 4  # two strokes with a gap between
