"""A small two-team goal-difference game over the kick task (Zhai et al. 2009 §IV, Fig. 5; fuzzyrl's).

The paper plays full Soccer Server matches between a team whose players kick with the
learned policy and a team kicking by expert rules, and plots the average goal difference.
fuzzyrl abstracts the match to what the kick decides: a match is ``possessions`` attacks per
team, alternating.  In each attack the team's player gets the ball in its kickable area
(the kick env's start state), kicks with its kicker until the final kick, a lost ball or
``max_kicks``, and a final kick is a shot on goal that scores with probability

    p = p_max · clip((speed − keeper_speed) / (ball_speed_max − keeper_speed), 0, 1)
              · max(0, 1 − direction_error / aim_tolerance)

(the keeper stops balls slower than ``keeper_speed``; an off-line shot misses).  Defaults:
``p_max = 0.8``, ``keeper_speed = 1.5`` m/cycle, ``aim_tolerance = 20°``, 10 possessions.
A lost ball or no final kick is no shot.  One generator (``seed``) drives the kicks' noise,
the start states, the tie-breaks and the goals.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fuzzyrl import validation as v
from fuzzyrl.envs.kick.env import RoboCupKickEnv
from fuzzyrl.envs.kick.expert import Kicker

__all__ = ["KickGame", "MatchResult"]


@dataclass(frozen=True)
class MatchResult:
    goals_a: int
    goals_b: int

    @property
    def difference(self) -> int:
        return self.goals_a - self.goals_b


class KickGame:
    """Matches of team A against team B; see the module docstring."""

    def __init__(self, possessions: int = 10, p_max: float = 0.8, keeper_speed: float = 1.5,
                 aim_tolerance: float = 20.0, env: RoboCupKickEnv | None = None) -> None:
        where = "KickGame"
        self.possessions = v.check_int("possessions", possessions, 1, where=where)
        self.p_max = v.check_range("p_max", p_max, 0.0, 1.0, where=where)
        self.env = RoboCupKickEnv() if env is None else env
        self.keeper_speed = v.check_range("keeper_speed", keeper_speed, 0.0,
                                          self.env.params.ball_speed_max, high_inclusive=False, where=where)
        self.aim_tolerance = v.check_range("aim_tolerance", aim_tolerance, 0.0, low_inclusive=False, where=where)

    def goal_probability(self, speed: float, direction_error: float) -> float:
        """The chance that a shot with this speed and direction error scores."""
        vmax = self.env.params.ball_speed_max
        s = min(max((speed - self.keeper_speed) / (vmax - self.keeper_speed), 0.0), 1.0)
        return self.p_max * s * max(0.0, 1.0 - direction_error / self.aim_tolerance)

    def attack(self, kicker: Kicker, rng: np.random.Generator) -> bool:
        """One possession: True when it ends in a goal."""
        env = self.env
        obs, _ = env.reset(seed=int(rng.integers(2**63 - 1)))
        while True:
            a = kicker.act(obs, env, rng)
            obs, _, term, trunc, info = env.step(a)
            if term or trunc:
                break
        if a != env.final_action:
            return False
        return bool(rng.random() < self.goal_probability(info["ball_speed"], info["direction_error"]))

    def match(self, team_a: Kicker, team_b: Kicker, rng: np.random.Generator) -> MatchResult:
        ga = gb = 0
        for _ in range(self.possessions):
            ga += self.attack(team_a, rng)
            gb += self.attack(team_b, rng)
        return MatchResult(ga, gb)

    def average_difference(self, team_a: Kicker, team_b: Kicker, matches: int, seed: int) -> float:
        """Mean goal difference (A − B) over ``matches`` seeded matches."""
        rng = np.random.default_rng(seed)
        return float(np.mean([self.match(team_a, team_b, rng).difference for _ in range(matches)]))
