"""Expected Sarsa (van Seijen et al. 2009; Sutton & Barto 2018 §6.6).

    Q(s,a) ← Q(s,a) + α [r + γ Σ_a' π(a'|s') Q(s',a') − Q(s,a)]

π is the agent's exploration policy at the current step (the greedy share split evenly
over tied maxima, or as the thesis's tie-break rule splits it).
"""

from __future__ import annotations

from fuzzyrl.agents.compiled import tabular as fast
from fuzzyrl.agents.registry import register_agent
from fuzzyrl.agents.tabular import TabularAgent


@register_agent
class ExpectedSarsa(TabularAgent):
    """TD control bootstrapping from the expectation of Q under the behaviour policy."""

    name = "expected_sarsa"
    algorithm = fast.EXPECTED_SARSA
