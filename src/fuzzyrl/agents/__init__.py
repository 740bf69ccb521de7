"""Learners: one small module per algorithm over a shared core.

``QLearning``, ``Sarsa``, ``ExpectedSarsa``, ``RLearning`` (and ``DynaQ``/``DynaQPlus``,
Q-learning with a model and planning) share :class:`~fuzzyrl.agents.tabular.TabularAgent`;
exploration strategies, step sizes and schedules are separate pieces.  Importing the
package registers every learner (``fuzzyrl agents`` lists them all).  The dynamic-programming
solvers are functions here too: ``value_iteration(env, gamma)``, ``policy_iteration(env, gamma)``,
``value_loss(env, q, gamma)`` and ``relative_value_iteration(env)`` (their modules keep the
helpers).
"""

from __future__ import annotations

from fuzzyrl.agents.active_perception import ActivePerception
from fuzzyrl.agents.automata import IntervalEstimation, LinearRewardInaction, LinearRewardPenalty
from fuzzyrl.agents.dyna import DynaQ, DynaQPlus
from fuzzyrl.agents.expected_sarsa import ExpectedSarsa
from fuzzyrl.agents.exploration import Boltzmann, EpsilonGreedy, Greedy
from fuzzyrl.agents.fuzzy_q_learning import FuzzyQLearning
from fuzzyrl.agents.larc import LARC
from fuzzyrl.agents.multiple_models import MultipleModels
from fuzzyrl.agents.q_learning import QLearning
from fuzzyrl.agents.r_learning import RLearning
from fuzzyrl.agents.registry import AGENTS, agent_class, describe_agents, make_agent
from fuzzyrl.agents.sarsa import Sarsa
from fuzzyrl.agents.schedules import Constant, Exponential, Linear
from fuzzyrl.agents.step_size import ConstantStepSize, VisitCountStepSize
from fuzzyrl.agents.tabular import TabularAgent
from fuzzyrl.planning.policy_iteration import policy_iteration, value_loss
from fuzzyrl.planning.relative_value_iteration import relative_value_iteration
from fuzzyrl.planning.value_iteration import value_iteration
from fuzzyrl.training.batch import train_batch
from fuzzyrl.training.callbacks import BaseCallback, CallbackList
from fuzzyrl.training.streams import ScriptedStream

__all__ = [
    "AGENTS",
    "ActivePerception",
    "BaseCallback",
    "Boltzmann",
    "CallbackList",
    "Constant",
    "ConstantStepSize",
    "DynaQ",
    "DynaQPlus",
    "EpsilonGreedy",
    "ExpectedSarsa",
    "FuzzyQLearning",
    "Exponential",
    "Greedy",
    "IntervalEstimation",
    "LARC",
    "LinearRewardInaction",
    "LinearRewardPenalty",
    "Linear",
    "MultipleModels",
    "QLearning",
    "RLearning",
    "Sarsa",
    "ScriptedStream",
    "TabularAgent",
    "VisitCountStepSize",
    "agent_class",
    "describe_agents",
    "make_agent",
    "policy_iteration",
    "relative_value_iteration",
    "train_batch",
    "value_iteration",
    "value_loss",
]
