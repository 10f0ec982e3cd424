"""`hierarchical_sarnn`: the seed paper's hierarchical model (Fig. 1, Eq. 1 and Eq. 2).

Per 10 Hz step t:

- Eq. 1 (`HierarchicalSarnnCore.eq1_side_lstms`): the Left-LSTM reads s_t^l = [v_t^l, q_t^l,
  f_t^l, p_t^l] (the left image's attention points and the left half of the state) and its own
  previous (h, c); the Right-LSTM, with its own weights, the same on the right. (The seed writes
  LSTM_Left twice in Eq. 1; the text and Fig. 1 give the right side its own Right-LSTM.) Each
  side's heads read its h_t and predict that side's next state, next command and next points.
- Eq. 2 (`HierarchicalSarnnCore.eq2_union`): x_t^union = [c_t^l, c_t^r] enters the Union-LSTM
  (20 units); a linear readout of its h gives x^_{t+1}^union, split into c^_{t+1}^l and
  c^_{t+1}^r: the cell states the side LSTMs continue from at t + 1 (`union_mode="replace"`).

The left side's predictions at step t therefore depend on right-side inputs only through the
Union-LSTM, and only from steps before t. Trace API: see `lerobot_hdpl.policies.sarnn.policy`.
"""

from __future__ import annotations

import torch
from torch import Tensor, nn

from lerobot_hdpl.policies.sarnn.core import SarnnCore, input_projection, lstm_cell
from lerobot_hdpl.policies.sarnn.policy import SarnnPolicyBase

from .configuration_hierarchical_sarnn import HierarchicalSarnnConfig


class HierarchicalSarnnCore(SarnnCore):
    """Tensor model: SARNN vision and heads per side (`SarnnCore`) around Left/Right/Union-LSTMs."""

    config: HierarchicalSarnnConfig

    def build_recurrence(self) -> None:
        cfg = self.config
        hs, hu = cfg.side_hidden_size, cfg.union_hidden_size
        self.left_lstm = nn.LSTMCell(self.side_input_dims["left"], hs)
        self.right_lstm = nn.LSTMCell(self.side_input_dims["right"], hs)
        self.union_lstm = nn.LSTMCell(2 * hs, hu)
        # Readout of the Union-LSTM's h to the predicted cell states of both sides. Linear: cell
        # states are unbounded. The seed's Eq. 2 leaves the readout unspecified.
        self.union_readout = nn.Linear(hu, 2 * hs)

    @property
    def side_hidden_sizes(self) -> tuple[int, int]:
        return self.config.side_hidden_size, self.config.side_hidden_size

    def initial_state(self, batch_size: int, device: torch.device) -> dict[str, Tensor]:
        hs, hu = self.config.side_hidden_size, self.config.union_hidden_size
        z = lambda n: torch.zeros(batch_size, n, device=device)  # noqa: E731
        return {
            "left_h": z(hs),
            "left_c": z(hs),
            "right_h": z(hs),
            "right_c": z(hs),
            "union_h": z(hu),
            "union_c": z(hu),
        }

    def project_inputs(self, x_left: Tensor, x_right: Tensor) -> dict[str, Tensor]:
        # Each side's input projection sees only that side's points and state.
        return {
            "left": input_projection(x_left, self.left_lstm),
            "right": input_projection(x_right, self.right_lstm),
        }

    def eq1_side_lstms(
        self, proj: dict[str, Tensor], state: dict[str, Tensor]
    ) -> tuple[tuple[Tensor, Tensor], tuple[Tensor, Tensor]]:
        """Eq. 1: h_t^l, c_t^l = LSTM_Left(s_t^l, h_{t-1}^l, c_{t-1}^l); the same with LSTM_Right on the right.

        `proj[side]` is s_t^side's precomputed input projection; c_{t-1}^side is the cell state the
        Union-LSTM predicted at t-1 (Eq. 2)."""
        left = lstm_cell(proj["left"], state["left_h"], state["left_c"], self.left_lstm)
        right = lstm_cell(proj["right"], state["right_h"], state["right_c"], self.right_lstm)
        return left, right

    def eq2_union(
        self, c_left: Tensor, c_right: Tensor, union_h: Tensor, union_c: Tensor
    ) -> tuple[Tensor, Tensor, Tensor, Tensor]:
        """Eq. 2: x_t^u = Concatenate(c_t^l, c_t^r); x^_{t+1}^u, h_t^u = LSTM_Union(x_t^u, h_{t-1}^u);
        c^_{t+1}^l, c^_{t+1}^r = Split(x^_{t+1}^u). Returns (c^_{t+1}^l, c^_{t+1}^r, h_t^u, c_t^u)."""
        x_union = torch.cat([c_left, c_right], dim=-1)
        union_h, union_c = lstm_cell(
            input_projection(x_union, self.union_lstm), union_h, union_c, self.union_lstm
        )
        x_hat = self.union_readout(union_h)
        c_hat_left, c_hat_right = x_hat.split(self.config.side_hidden_size, dim=-1)
        return c_hat_left, c_hat_right, union_h, union_c

    def recurrent_step(self, proj, state):
        (h_l, c_l), (h_r, c_r) = self.eq1_side_lstms(proj, state)
        mode = self.config.union_mode
        extra = {"left_c_lstm": c_l, "right_c_lstm": c_r}
        if mode == "off":
            new = {"left_h": h_l, "left_c": c_l, "right_h": h_r, "right_c": c_r}
            new["union_h"], new["union_c"] = state["union_h"], state["union_c"]
            return h_l, h_r, new, extra
        c_hat_l, c_hat_r, u_h, u_c = self.eq2_union(c_l, c_r, state["union_h"], state["union_c"])
        extra.update({"left_c_hat": c_hat_l, "right_c_hat": c_hat_r})
        if mode == "replace":
            next_l, next_r = c_hat_l, c_hat_r
        else:  # "add"
            next_l, next_r = c_l + c_hat_l, c_r + c_hat_r
        new = {
            "left_h": h_l,
            "left_c": next_l,
            "right_h": h_r,
            "right_c": next_r,
            "union_h": u_h,
            "union_c": u_c,
        }
        return h_l, h_r, new, extra


class HierarchicalSarnnPolicy(SarnnPolicyBase):
    """LeRobot policy `hierarchical_sarnn`: Left/Right/Union-LSTM SARNN for bimanual robots."""

    config_class = HierarchicalSarnnConfig
    name = "hierarchical_sarnn"
    core_class = HierarchicalSarnnCore
