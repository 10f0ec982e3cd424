"""Configuration of `hierarchical_sarnn`: the seed paper's Left-, Right- and Union-LSTM model (Fig. 1)."""

from __future__ import annotations

from dataclasses import dataclass

from lerobot.configs import PreTrainedConfig

from lerobot_hdpl.policies.sarnn.configuration_sarnn_base import SarnnConfigBase

UNION_MODES = ("replace", "add", "off")


@PreTrainedConfig.register_subclass("hierarchical_sarnn")
@dataclass
class HierarchicalSarnnConfig(SarnnConfigBase):
    """Hierarchical SARNN: one LSTM per arm, their cell states coupled by a Union-LSTM (Eq. 1, Eq. 2).

    All shared fields (features, side split, SARNN, losses, training windows, optimizer) are
    described in `SarnnConfigBase`. This policy adds:

        side_hidden_size: Units of the Left-LSTM and of the Right-LSTM each (paper: 50).
        union_hidden_size: Units of the Union-LSTM (paper: 20).
        union_mode: How the Union-LSTM's predicted cell states enter the next step: "replace" (the
            paper's Eq. 2: the sides continue from the prediction), "add" (added to the sides' own cell
            states), "off" (no coupling; an ablation).
    """

    side_hidden_size: int = 50
    union_hidden_size: int = 20
    union_mode: str = "replace"

    def __post_init__(self):
        super().__post_init__()
        if self.union_mode not in UNION_MODES:
            raise ValueError(f"union_mode must be one of {UNION_MODES}; got {self.union_mode!r}")
