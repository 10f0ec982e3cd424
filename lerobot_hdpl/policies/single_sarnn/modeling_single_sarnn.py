"""`single_sarnn`: the traditional model of the seed paper's Fig. 4, one LSTM for both arms.

The same SARNN vision per camera and the same per-side heads as `hierarchical_sarnn`
(`lerobot_hdpl.policies.sarnn.core`), but one LSTM reads both sides' attention points and
states, and both sides' heads read its h. Trace API: see `lerobot_hdpl.policies.sarnn.policy`
(recurrent state keys `h`, `c`).
"""

from __future__ import annotations

import torch
from torch import Tensor, nn

from lerobot_hdpl.policies.sarnn.core import SarnnCore, input_projection, lstm_cell
from lerobot_hdpl.policies.sarnn.policy import SarnnPolicyBase

from .configuration_single_sarnn import SingleSarnnConfig


class SingleSarnnCore(SarnnCore):
    """Tensor model: SARNN vision and heads per side around one LSTM."""

    config: SingleSarnnConfig

    def build_recurrence(self) -> None:
        self.lstm = nn.LSTMCell(
            self.side_input_dims["left"] + self.side_input_dims["right"], self.config.hidden_size
        )

    @property
    def side_hidden_sizes(self) -> tuple[int, int]:
        return self.config.hidden_size, self.config.hidden_size

    def initial_state(self, batch_size: int, device: torch.device) -> dict[str, Tensor]:
        n = self.config.hidden_size
        return {
            "h": torch.zeros(batch_size, n, device=device),
            "c": torch.zeros(batch_size, n, device=device),
        }

    def project_inputs(self, x_left: Tensor, x_right: Tensor) -> dict[str, Tensor]:
        return {"both": input_projection(torch.cat([x_left, x_right], dim=-1), self.lstm)}

    def recurrent_step(self, proj, state):
        h, c = lstm_cell(proj["both"], state["h"], state["c"], self.lstm)
        return h, h, {"h": h, "c": c}, {}


class SingleSarnnPolicy(SarnnPolicyBase):
    """LeRobot policy `single_sarnn`: one LSTM over both arms (baseline)."""

    config_class = SingleSarnnConfig
    name = "single_sarnn"
    core_class = SingleSarnnCore
