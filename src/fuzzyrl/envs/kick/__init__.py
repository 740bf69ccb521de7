"""The RoboCup 2D kick task (Zhai et al. 2009 §III): Soccer Server ball and kick model, the kick
task env, an expert-rule kicker and a small goal-difference game."""

from __future__ import annotations

from fuzzyrl.envs.kick.env import KickFeatures, RoboCupKickEnv, kick_features, kick_outcome_features
from fuzzyrl.envs.kick.expert import ExpertKicker
from fuzzyrl.envs.kick.game import KickGame, MatchResult
from fuzzyrl.envs.kick.grid import KickGrid
from fuzzyrl.envs.kick.server import RCSSSERVER_VERSION, ServerParams, ball_step, kick_acceleration, kick_factor
from fuzzyrl.policies import TablePolicy  # a learned table as a player (fuzzyrl.policies)

__all__ = [
    "RCSSSERVER_VERSION", "ExpertKicker", "KickFeatures", "KickGame", "KickGrid", "MatchResult", "RoboCupKickEnv",
    "ServerParams", "TablePolicy", "ball_step", "kick_acceleration", "kick_factor", "kick_features",
    "kick_outcome_features",
]
