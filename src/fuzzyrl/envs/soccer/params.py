"""Simple Soccer's parameters (Buckland 2005, ch. 4).

Units are pixels and ticks; the game runs at 60 ticks per second.  Every number below is the
book's, except where a comment says *ours* (a choice the sources leave open).

**Switches.**  The boolean fields turn behaviours of the book's own code on or off (the chapter-4
source that accompanies the book); the defaults are the book's, the other setting is the first version of this
game (:meth:`SoccerParams.first_version`).  Our fixes of the book's two defects (shot targets
sampled across the goal mouth; no stalls, see ``loose_ball_seconds``) are not switches.

* ``keeper_window_y`` — the keeper's rear interpose point: y = pitch centre y − goal width/2
  + ball y × goal width / pitch height, with the ball's y from the window's top edge (≈ 5.6 px
  lower than from the pitch's); ``False``: from the pitch's top edge, clamped to the goal.
* ``keeper_separation`` — keepers keep apart from the players near them too; ``False``: field
  players only.
* ``cumulative_steering`` — each steering step adds the running sum of the behaviours so far
  (separation weighs again in every later step) within the force budget; ``False``: each
  behaviour's own force.
* ``hot_region_y`` — InHotRegion compares the y distance to the opponents' goal centre with a
  third of the pitch length (true everywhere); ``False``: the x distance.
* ``spot_distance_needs_supporter`` — the support-spot distance score counts only when the
  team has a supporting player; ``False``: whenever it has a controlling player.
* ``keeper_counts_as_closest`` — the keeper counts when finding a team's player closest to the
  ball; ``False``: field players only.
* ``wait_chases_off_spot`` — ``False`` (the book): a waiting player pushed off its spot goes
  back to it before anything else; ``True``: it may go for the ball from anywhere.
* ``immediate_messages`` — a message is delivered as soon as the step that sends it is done;
  ``False``: at the end of the tick.
* ``keeper_intercepts_unless_in_control`` — the keeper leaves his line for a ball within range
  whenever his team is not in control; ``False``: only when the opponents are in control.

**Act semantics.**  ``act_semantics`` says how a decision's action is carried out (Costello
2007, Appendix B ``act``; :mod:`.decision`): ``"fuzzyrl"`` (default) reads seven bits, skips a
switch to the current state and passes only with the ball kickable; ``"thesis"`` follows the
listing: ``toVect`` without leading zeros, ``ChangeState`` whenever its bit is set, the pass
guarded only by the PassToMe message.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from typing import Any

from fuzzyrl.errors import ConfigError
from fuzzyrl.validation import check_range

TICKS_PER_SECOND = 60
SWITCHES = ("keeper_window_y", "keeper_separation", "cumulative_steering", "hot_region_y",
            "spot_distance_needs_supporter", "keeper_counts_as_closest", "wait_chases_off_spot",
            "immediate_messages", "keeper_intercepts_unless_in_control")  # fmt: skip
ACT_SEMANTICS = ("fuzzyrl", "thesis")


@dataclass(frozen=True)
class SoccerParams:
    """All the numbers of the game.  Build with keyword overrides: ``SoccerParams(friction=0.02)``."""

    window_width: float = 700.0
    window_height: float = 400.0
    inset: float = 20.0  # playing area 660 × 360
    goal_width: float = 100.0
    ball_radius: float = 5.0
    ball_mass: float = 1.0
    friction: float = 0.015  # constant deceleration, px/tick²
    player_radius: float = 10.0  # Buckland's player scale 1 × bounding radius 10
    player_mass: float = 3.0
    player_max_force: float = 1.0
    max_speed_with_ball: float = 1.2
    max_speed_without_ball: float = 1.6
    max_turn_rate: float = 0.4
    braking_rate: float = 0.8  # velocity factor when no steering force acts
    kicking_distance: float = 6.0  # plus the ball radius: kickable when centres < 11 apart
    kick_frequency: float = 8.0  # kicks per second per player
    kicking_accuracy: float = 0.99
    max_shooting_force: float = 6.0
    max_passing_force: float = 3.0
    max_dribble_force: float = 1.5
    turn_dribble_force: float = 0.8
    pot_shot_chance: float = 0.005
    keeper_in_ball_range: float = 10.0
    player_in_target_range: float = 10.0
    comfort_zone: float = 60.0
    ball_within_receiving_range: float = 10.0
    pass_threat_radius: float = 70.0
    min_pass_distance: float = 120.0
    keeper_min_pass_distance: float = 50.0
    keeper_tending_distance: float = 20.0
    keeper_intercept_range: float = 100.0
    shot_attempts: int = 5
    arrive_receive_chance: float = 0.5
    request_pass_chance: float = 0.1
    pass_intercept_scale: float = 0.3  # radius of the receiver's reachable circle, × time × speed
    support_spots_x: int = 13
    support_spots_y: int = 6
    support_spot_width_fraction: float = 0.9
    support_spot_height_fraction: float = 0.8
    spot_pass_safe_score: float = 2.0
    spot_can_shoot_score: float = 1.0
    spot_distance_score: float = 2.0
    spot_optimal_distance: float = 200.0
    support_update_seconds: float = 1.0
    separation_coefficient: float = 10.0
    view_distance: float = 30.0
    arrive_tweaker: float = 0.3
    keeper_max_hold_seconds: float = 5.0  # ours: anti-stall, the keeper clears after 5 s
    pitch_margin: float = 0.0  # ours: how far outside the playing area a player may go
    loose_ball_seconds: float = 2.0  # ours: anti-stall, a ball at rest (or that nobody goes for) this long
    # belongs to nobody (a kick-off ball is first kicked 69–81 ticks after the game goes on: 2 s never touch it)
    # the book's behaviours (module docstring); defaults are the book's
    keeper_window_y: bool = True
    keeper_separation: bool = True
    cumulative_steering: bool = True
    hot_region_y: bool = True
    spot_distance_needs_supporter: bool = True
    keeper_counts_as_closest: bool = True
    wait_chases_off_spot: bool = False
    immediate_messages: bool = True
    keeper_intercepts_unless_in_control: bool = True
    act_semantics: str = "fuzzyrl"  # how a decision is carried out: "fuzzyrl" or "thesis" (module docstring)

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "act_semantics":
                if value not in ACT_SEMANTICS:
                    choices = ", ".join(ACT_SEMANTICS)
                    raise ConfigError(f"SoccerParams: act_semantics={value!r}; choose one of {choices}")
            elif f.name in SWITCHES:
                if not isinstance(value, bool):
                    raise ConfigError(f"SoccerParams: {f.name}={value!r} must be True or False")
            elif f.name in ("pitch_margin",):
                check_range(f.name, value, 0.0, where="SoccerParams")
            elif f.name in ("shot_attempts", "support_spots_x", "support_spots_y"):
                if not isinstance(value, int) or value < 1:
                    raise ConfigError(f"SoccerParams: {f.name}={value!r} must be an integer ≥ 1")
            elif f.name in ("kicking_accuracy", "pot_shot_chance", "arrive_receive_chance",
                            "request_pass_chance", "braking_rate", "support_spot_width_fraction",
                            "support_spot_height_fraction"):  # fmt: skip
                check_range(f.name, value, 0.0, 1.0, where="SoccerParams")
            else:
                check_range(f.name, value, 0.0, low_inclusive=False, where="SoccerParams")
        if self.goal_width >= self.window_height - 2 * self.inset:
            raise ConfigError(f"SoccerParams: goal_width={self.goal_width} must be below the pitch height")

    @property
    def kick_range(self) -> float:
        """Centre distance within which a player can kick: kicking distance + ball radius."""
        return self.kicking_distance + self.ball_radius

    @property
    def kick_interval_ticks(self) -> float:
        return TICKS_PER_SECOND / self.kick_frequency

    @property
    def cos_max_turn(self) -> float:
        return math.cos(self.max_turn_rate)

    @property
    def sin_max_turn(self) -> float:
        return math.sin(self.max_turn_rate)

    @property
    def thesis_act(self) -> bool:
        """True under the thesis's act semantics."""
        return self.act_semantics == "thesis"

    @property
    def loose_ball_ticks(self) -> int:
        return max(1, int(round(self.loose_ball_seconds * TICKS_PER_SECOND)))

    @classmethod
    def first_version(cls, **overrides: Any) -> SoccerParams:
        """Every switch at the first version's (non-book) setting."""
        off = {k: False for k in SWITCHES}
        off["wait_chases_off_spot"] = True
        return cls(**{**off, **overrides})

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)
