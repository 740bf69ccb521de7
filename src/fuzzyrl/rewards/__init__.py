"""Reinforcement functions (the agent's R in the survey's agent architecture), including the fuzzy
reward function (Zhai et al. 2009)."""

from __future__ import annotations

from fuzzyrl.rewards.fuzzy_reward import (
    FuzzyReward,
    FuzzyRewardVectorWrapper,
    FuzzyRewardWrapper,
)

__all__ = ["FuzzyReward", "FuzzyRewardVectorWrapper", "FuzzyRewardWrapper"]
