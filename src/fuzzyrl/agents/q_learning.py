"""Q-learning (Watkins 1989; RL survey §4.3, Costello 2007 Fig. 1).

Q(s,a) ← Q(s,a) + α [r + γ max_a' Q(s',a') − Q(s,a)]
"""

from __future__ import annotations

from fuzzyrl.agents.compiled import tabular as fast
from fuzzyrl.agents.registry import register_agent
from fuzzyrl.agents.tabular import TabularAgent


@register_agent
class QLearning(TabularAgent):
    """Off-policy TD control: bootstraps from the best next action."""

    name = "q_learning"
    algorithm = fast.Q_LEARNING
