"""Configuration of `single_sarnn`: the traditional single-LSTM SARNN baseline of the seed paper (Fig. 4)."""

from __future__ import annotations

from dataclasses import dataclass

from lerobot.configs import PreTrainedConfig

from lerobot_hdpl.policies.sarnn.configuration_sarnn_base import SarnnConfigBase


@PreTrainedConfig.register_subclass("single_sarnn")
@dataclass
class SingleSarnnConfig(SarnnConfigBase):
    """Single SARNN: one LSTM over both sides' attention points and states (the paper's Fig. 4).

    Same encoders, heads, losses and training as `hierarchical_sarnn` (fields in `SarnnConfigBase`);
    only the recurrence differs:

        hidden_size: Units of the single LSTM (default 100: as many as the Left- and Right-LSTM together).
    """

    hidden_size: int = 100
