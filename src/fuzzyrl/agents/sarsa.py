"""Sarsa (Rummery & Niranjan 1994; Sutton & Barto 1998 §6.4; Costello 2007 §3.2).

    Q(s,a) ← Q(s,a) + α [r + γ Q(s',a') − Q(s,a)]

``a'`` is the action the behaviour will take at ``s'``: pass it to :meth:`update` as
``next_action`` (``learn`` chooses it before the update and then takes it).
"""

from __future__ import annotations

from fuzzyrl.agents.compiled import tabular as fast
from fuzzyrl.agents.registry import register_agent
from fuzzyrl.agents.tabular import TabularAgent


@register_agent
class Sarsa(TabularAgent):
    """On-policy TD control: bootstraps from the action actually taken next."""

    name = "sarsa"
    algorithm = fast.SARSA
    on_policy = True
