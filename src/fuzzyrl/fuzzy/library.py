"""The rule bases shipped with fuzzyrl (``fuzzyrl/fuzzy/data/*.fcl``), loadable by name.

========================  ===================================================================
name                      what it is
========================  ===================================================================
kick_reward               Zhai et al. 2009 §III: fuzzy reward of the RoboCup kick state (the ball's
                          distance and angle), center average (eq. 3), three triangular sets
                          per variable; its rule table built from the successful kick plans
kick_reward_hand          ablation: the same sets with fuzzyrl's earlier hand-chosen rule table
kick_reward_outcome       ablation: fuzzyrl's first kick reward, over each kick's outcome
                          (distance, speed error, direction error)
robot_goal_seeking        Cherroun & Boumehraz 2012 §III.A: E_pos (S, M, B) × E_ang (NB, NS, Z, PS, PB) ->
                          steering, zero-order Sugeno
robot_wall_following      Cherroun & Boumehraz 2012 §III.B, Table III (garbled; hand-written): three distances
                          Near/Far -> steering and velocity
robot_obstacle_avoidance  Cherroun & Boumehraz 2012 §III.C: the same premises, conclusions that turn right
                          away from a near obstacle
========================  ===================================================================

Each file's header comment documents the choices made where the papers are garbled.
"""

from __future__ import annotations

from functools import cache
from importlib import resources

from fuzzyrl.errors import ConfigError
from fuzzyrl.fuzzy.fcl import read_fcl
from fuzzyrl.fuzzy.systems import FuzzySystem

__all__ = ["builtin_path", "builtin_text", "list_builtin", "load_builtin"]


def list_builtin() -> list[str]:
    """Names of the shipped rule bases, sorted."""
    files = resources.files("fuzzyrl.fuzzy").joinpath("data")
    return sorted(f.name[:-4] for f in files.iterdir() if f.name.endswith(".fcl"))


def builtin_text(name: str) -> str:
    """The FCL text of builtin rule base ``name``."""
    names = list_builtin()
    if name not in names:
        raise ConfigError(f"no builtin rule base {name!r}; choose one of {', '.join(names)}")
    return resources.files("fuzzyrl.fuzzy").joinpath("data", f"{name}.fcl").read_text("utf-8")


def builtin_path(name: str) -> str:
    """A filesystem path of builtin rule base ``name`` (for the CLI and plotting)."""
    builtin_text(name)
    return str(resources.files("fuzzyrl.fuzzy").joinpath("data", f"{name}.fcl"))


@cache
def load_builtin(name: str) -> FuzzySystem:
    """Load builtin rule base ``name`` (see the module table); cached, definitions are frozen."""
    system = read_fcl(builtin_text(name))
    assert isinstance(system, FuzzySystem)
    return system
