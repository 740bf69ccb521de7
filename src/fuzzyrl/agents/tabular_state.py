"""The saved state of the tabular TD learners: parameters, the tables, the loop position.

:class:`TabularState` is mixed into :class:`~fuzzyrl.agents.tabular.TabularAgent`; it
declares what :mod:`fuzzyrl.persistence.learners` writes (``saved_arrays``, ``saved_entries``), which
the generic load checks (every index, count and size, through
:class:`~fuzzyrl.persistence.loadcheck.Loaded`) before :meth:`TabularState._restore_state` puts
the values back.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from fuzzyrl.envs.state_checks import Int, Maybe, Record, Spec
from fuzzyrl.persistence.learners import Persistent
from fuzzyrl.persistence.loadcheck import Loaded, SavedArray


class TabularState(Persistent):
    """Persistence of a tabular TD learner (see the module docstring)."""

    saved_arrays: ClassVar[dict[str, SavedArray]] = {
        "q_table": SavedArray("float64", ("S", "A"), "finite"),
        "visits": SavedArray("int64", ("S", "A"), "counts"),
    }
    q_table: np.ndarray
    visits: np.ndarray
    _state: int | None
    _pending: int
    alpha: Any
    gamma: float
    exploration: Any
    q_init: float

    @property
    def n_states(self) -> int:
        return int(self.q_table.shape[0])

    @property
    def n_actions(self) -> int:
        return int(self.q_table.shape[1])

    def extra_state(self) -> dict[str, Any]:
        """Learner state beyond the tables and counters, JSON numbers (saved as ``state.extra``)."""
        return {}

    def set_extra_state(self, state: dict[str, Any]) -> None:
        """Restore what :meth:`extra_state` returned."""

    def extra_entries(self) -> dict[str, Spec]:
        """The entries of :meth:`extra_state`, declared (see :meth:`saved_entries`)."""
        return {}

    def get_parameters(self) -> dict[str, Any]:
        """The constructor arguments as JSON-ready values (schedules as dicts)."""
        return {
            "alpha": self.alpha.to_dict(),
            "gamma": self.gamma,
            "exploration": self.exploration.to_dict(),
            "q_init": self.q_init,
            "n_states": self.n_states,
            "n_actions": self.n_actions,
        }

    def _state_entries(self) -> dict[str, Any]:
        return {"state": self._state, "pending": self._pending, "extra": self.extra_state()}

    def _state_arrays(self) -> dict[str, np.ndarray]:
        return {"q_table": self.q_table, "visits": self.visits}

    def saved_sizes(self) -> dict[str, int]:
        return {"S": self.n_states, "A": self.n_actions}

    def saved_entries(self) -> dict[str, Spec]:
        """The current state (``None``: between episodes), the pending action (``-1``: none)
        and :meth:`extra_state`."""
        return {"state": Maybe(Int(0, self.n_states - 1)), "pending": Int(-1, self.n_actions - 1),
                "extra": Record(self.extra_entries())}  # fmt: skip

    @classmethod
    def _upgrade_parameters(cls, params: dict[str, Any], version: int) -> dict[str, Any]:
        """Saved parameters in this version's naming (R-learning renamed its step sizes)."""
        return params

    @classmethod
    def _rebuild(
        cls, chk: Loaded, params: dict[str, Any], arrays: dict[str, np.ndarray], seed: int, env: Any, version: int,
        **build: Any,
    ) -> Any:
        params = cls._upgrade_parameters(params, version)
        n_s = chk.integer("parameters.n_states", chk.entry(params, "n_states", "parameters."), 1)
        n_a = chk.integer("parameters.n_actions", chk.entry(params, "n_actions", "parameters."), 1)
        chk.cells("the Q-table", n_s, n_a)
        kwargs = {k: val for k, val in params.items() if k not in ("n_states", "n_actions")}
        sizes = {} if env is not None else {"n_states": n_s, "n_actions": n_a}
        make: Any = cls  # a learner class: its constructor takes the env and the seed
        agent = chk.build(lambda: make(env, seed=seed, **kwargs, **sizes, **build), cls.__name__)
        if agent.q_table.shape != (n_s, n_a):
            raise chk.fail(f"saved for {n_s} states × {n_a} actions, the env has "
                           f"{agent.q_table.shape[0]} × {agent.q_table.shape[1]}")  # fmt: skip
        return agent

    def _restore_state(self, chk: Loaded, state: dict[str, Any], arrays: dict[str, np.ndarray], env: Any) -> None:
        q, visits = arrays["q_table"], arrays["visits"]  # checked against saved_arrays
        current, pending, extra = state["state"], state["pending"], state["extra"]  # checked: saved_entries
        self.q_table[...] = q
        self.visits[...] = visits
        self._state = None if env is None else current
        self._pending = pending if self._state is not None and pending is not None else -1
        try:
            self.set_extra_state(extra)
        except (KeyError, TypeError, ValueError) as exc:
            raise chk.fail(f"the learner's extra state is malformed ({exc})") from None
