"""A soccer learner's Q-tables in a file, with the act semantics it was trained under.

The file (a :mod:`fuzzyrl.persistence.savefile` archive of kind ``soccer_learner``, no pickle) holds the
Q-tables, shape (tables, 128 states, actions): one table shared by the team's four field
players, or one per field player (1–4, attackers then defenders); the action set (4 or 128),
the four macro actions when they are not ours, the act semantics the tables were learned
under (``"fuzzyrl"`` or ``"thesis"``, see :mod:`.decision`: the same table plays differently
under the other one), the side it learned on and a note.  :func:`load_learner_tables` checks
every entry before anything is built (:func:`save_agent_tables` writes an agent trained on
:class:`.SimpleSoccerEnv`, reading these from the env); :meth:`SoccerLearner.handlers` turns the tables into
greedy :class:`~.decision.TablePolicy` handlers (argmax, the lowest action among ties) for
:func:`.recording.record_match` or a :class:`.CompiledMatch`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from fuzzyrl.envs.soccer import decision as dp
from fuzzyrl.envs.soccer.params import ACT_SEMANTICS
from fuzzyrl.errors import ConfigError
from fuzzyrl.persistence.loadcheck import Loaded
from fuzzyrl.persistence.savefile import LoadLimits, read_archive, write_archive

KIND = "soccer_learner"
VERSION = 1
_META = {"actions", "act_semantics", "team", "macro_actions", "note"}


@dataclass(frozen=True)
class SoccerLearner:
    """Q-tables of a soccer learner and how they were learned (see the module docstring)."""

    q_tables: np.ndarray  # (1 or 4, 128, actions)
    actions: int
    act_semantics: str
    team: int = 0
    macro_actions: tuple[int, int, int, int] | None = None
    note: str = ""

    def greedy_masks(self, k: int) -> np.ndarray:
        """Table ``k``'s greedy choice in each state as component masks."""
        greedy = np.argmax(self.q_tables[k], axis=1)
        if self.macro_actions is not None:
            return np.array([self.macro_actions[int(a)] for a in greedy], dtype=np.int64)
        return dp.masks_from_actions(greedy, self.actions)

    def handlers(self, epsilon: float = 0.0) -> list[dp.TablePolicy]:
        """The four field players' greedy handlers (players 1–4 of the team), ``epsilon``
        exploring among the actions.  Macro actions other than ours play greedily only."""
        n = self.q_tables.shape[0]
        if self.macro_actions is not None and epsilon > 0:
            raise ConfigError("SoccerLearner.handlers: exploration is only offered with our four macro actions")
        out = []
        for p in range(4):
            masks = self.greedy_masks(0 if n == 1 else p)
            # four-action component masks are carried out as they are (TablePolicy actions=4)
            out.append(dp.TablePolicy(masks, epsilon, self.actions if self.macro_actions is None else 4))
        return out


def save_learner_tables(path: str | Path, q_tables: np.ndarray, *, actions: int, act_semantics: str, team: int = 0,
                        macro_actions: tuple[int, int, int, int] | None = None, note: str = "") -> Path:  # fmt: skip
    """Write a learner's Q-tables (shape (1 or 4, 128, actions)) and how they were learned."""
    q = np.asarray(q_tables, dtype=np.float64)
    if q.ndim == 2:
        q = q[None]
    if actions not in (4, 128) or q.shape[0] not in (1, 4) or q.shape[1:] != (dp.N_STATES, actions):
        raise ConfigError(f"save_learner_tables: tables of shape {q.shape} with actions={actions!r}; expected "
                          f"(1 or 4, {dp.N_STATES}, 4 or 128)")  # fmt: skip
    if act_semantics not in ACT_SEMANTICS:
        raise ConfigError(f"save_learner_tables: act_semantics={act_semantics!r}; choose {', '.join(ACT_SEMANTICS)}")
    meta = {"actions": int(actions), "act_semantics": act_semantics, "team": int(team),
            "macro_actions": None if macro_actions is None else [int(m) for m in macro_actions], "note": str(note)}
    return write_archive(path, KIND, VERSION, meta, {"q_tables": q})


def save_agent_tables(agent: Any, path: str | Path, note: str = "") -> Path:
    """Write a tabular agent's Q-table (``agent.q_table``, e.g. :class:`~fuzzyrl.agents.QLearning`)
    trained on a :class:`.SimpleSoccerEnv` with the env's action set, macro actions, side and
    act semantics."""
    env = getattr(getattr(agent, "env", None), "unwrapped", None)
    if env is None or type(env).__name__ != "SimpleSoccerEnv":  # (by name: env.py imports this module)
        raise ConfigError(f"save_agent_tables: {type(agent).__name__}'s env is not a SimpleSoccerEnv")
    return save_learner_tables(path, np.asarray(agent.q_table, dtype=np.float64), actions=env.n_actions,
                               act_semantics=env.params.act_semantics, team=env.team,
                               macro_actions=env.macro_actions, note=note)  # fmt: skip


def load_learner_tables(path: str | Path, limits: LoadLimits | None = None) -> SoccerLearner:
    """Read a file of :func:`save_learner_tables`; anything wrong is a SaveFileError naming it."""
    p = Path(path)
    chk = Loaded(p, limits)
    meta, arrays = read_archive(p, KIND, VERSION, _META, limits)
    for key in _META:
        chk.entry(meta, key)
    actions = chk.integer("actions", meta["actions"], 4, 128)
    if actions not in (4, 128):
        raise chk.fail(f"'actions' is {actions}; expected 4 or 128")
    semantics = chk.text("act_semantics", meta["act_semantics"])
    if semantics not in ACT_SEMANTICS:
        raise chk.fail(f"'act_semantics' is {semantics!r}; expected one of {', '.join(ACT_SEMANTICS)}")
    team = chk.integer("team", meta["team"], 0, 1)
    macros: Any = meta["macro_actions"]
    macro_actions: tuple[int, int, int, int] | None = None
    if macros is not None:
        if actions != 4 or not isinstance(macros, list) or len(macros) != 4:
            raise chk.fail("'macro_actions' must be null or a list of four masks (with actions = 4)")
        m = [chk.integer(f"macro_actions[{i}]", v, 0, dp.N_ACTIONS - 1) for i, v in enumerate(macros)]
        macro_actions = (m[0], m[1], m[2], m[3])
    q = chk.array(arrays, "q_tables", (-1, dp.N_STATES, actions), np.float64)
    if q.shape[0] not in (1, 4):
        raise chk.fail(f"q_tables holds {q.shape[0]} tables; expected 1 (shared) or 4 (one per field player)")
    q = chk.finite("q_tables", q)
    return SoccerLearner(q.copy(), actions, semantics, team, macro_actions, chk.text("note", meta["note"]))
