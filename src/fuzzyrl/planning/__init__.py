"""Dynamic programming over a known model (Sutton & Barto, ch. 4; Mahadevan 1996 for the
average-reward case): value iteration, policy iteration and relative value iteration."""

from __future__ import annotations

from fuzzyrl.planning.policy_iteration import policy_iteration, value_loss
from fuzzyrl.planning.relative_value_iteration import relative_value_iteration
from fuzzyrl.planning.value_iteration import value_iteration

__all__ = ["policy_iteration", "relative_value_iteration", "value_iteration", "value_loss"]
