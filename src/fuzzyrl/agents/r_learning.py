"""R-learning: average-reward TD control (Schwartz 1993; Mahadevan 1996; Zhai et al. 2009 eqs. 5–6).

    R(s,a) ← (1 − α) R(s,a) + α (r − ρ + max_a' R(s',a'))
    ρ      ← (1 − β) ρ + β (r + max_a' R(s',a') − max_a R(s,a))   only after a greedy action

R(s,a) are relative (bias) values and ρ estimates the average reward per step; a policy
greedy in R is gain-optimal (it maximizes ρ) and, among those, bias-optimal.  ρ is updated
after R, from the updated row of ``s``, and only when the action taken was greedy with
respect to R before the update (Mahadevan's "non-exploratory" condition).  A terminal
transition bootstraps from 0.  Both updates are written ``x + step·(target − x)``, once,
compiled (:func:`fuzzyrl.agents.compiled.tabular.td_learn`).  Zhai et al. 2009 uses Boltzmann exploration with a
temperature schedule, the default here.

The names follow MushroomRL's ``RLearning(learning_rate, beta)``: ``alpha`` is the step size
of the values R(s,a) (the shared core's ``alpha``, as for every tabular learner) and ``beta``
ρ's.  Zhai et al. 2009 and Mahadevan 1996 write them the other way round (their β is the
values' step); fuzzyrl 0.1 followed them, so its save files are read with the names swapped,
and passing the step sizes by position is refused (give them by keyword).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from fuzzyrl.agents.compiled import tabular as fast
from fuzzyrl.agents.exploration import Boltzmann
from fuzzyrl.agents.registry import register_agent
from fuzzyrl.agents.schedules import Schedule, as_schedule
from fuzzyrl.agents.tabular import TabularAgent
from fuzzyrl.envs.state_checks import FINITE, Spec
from fuzzyrl.errors import ConfigError


@register_agent
class RLearning(TabularAgent):
    """Average-reward TD control: relative values R(s,a) and the average reward ρ.

    Args:
        env: as for the other tabular learners.
        alpha: the step size α of R(s,a): a float in (0, 1], a schedule, ``"1/n"``.
        beta: ρ's step size β in (0, 1] (a float or a schedule).
        exploration: default ``Boltzmann(1.0)``; any exploration strategy works.
        rho_init: the initial average-reward estimate.
    """

    name = "r_learning"
    algorithm = fast.R_LEARNING

    def __init__(
        self,
        env: Any = None,
        *by_position: Any,
        alpha: Any = 0.1,
        beta: Any = 0.01,
        exploration: Any = None,
        q_init: float = 0.0,
        rho_init: float = 0.0,
        seed: int | None = None,
        n_states: int | None = None,
        n_actions: int | None = None,
    ) -> None:
        if by_position:
            raise ConfigError(
                f"RLearning: step sizes given by position ({', '.join(map(repr, by_position))}); give them by "
                "keyword: alpha is the step size of R(s,a), beta the step size of ρ (fuzzyrl 0.1 had them the "
                "other way round)"
            )
        super().__init__(
            env, alpha=alpha, gamma=1.0, exploration=Boltzmann(1.0) if exploration is None else exploration,
            q_init=q_init, seed=seed, n_states=n_states, n_actions=n_actions,
        )  # fmt: skip
        self.rho_step: Schedule = as_schedule(beta, "beta", "RLearning")
        self.rho_step.check_within("beta", 0.0, 1.0, "RLearning", low_open=True)
        self.rho_init = float(rho_init)
        if not np.isfinite(self.rho_init):
            raise ConfigError(f"RLearning: rho_init={rho_init!r} is not finite")
        self.rho = self.rho_init

    @property
    def beta(self) -> Schedule:
        """ρ's step size (also :attr:`rho_step`)."""
        return self.rho_step

    def _rho_value(self) -> float:
        return self.rho

    def _set_rho_value(self, value: float) -> None:
        self.rho = value

    def _rho_params(self) -> np.ndarray:
        return np.concatenate([[float(self.rho_step.code)], self.rho_step.params()])

    def _rho_key(self) -> tuple[Any, ...]:
        return (self.rho_step,)

    @classmethod
    def _upgrade_parameters(cls, params: dict[str, Any], version: int) -> dict[str, Any]:
        """Format 1 (fuzzyrl 0.1) saved ρ's step size as ``alpha`` and the values' as ``beta``."""
        if version == 1 and "alpha" in params and "beta" in params:
            return {**params, "alpha": params["beta"], "beta": params["alpha"]}
        return params

    def extra_state(self) -> dict[str, Any]:
        return {"rho": self.rho}

    def set_extra_state(self, state: dict[str, Any]) -> None:
        self.rho = float(state["rho"])

    def extra_entries(self) -> dict[str, Spec]:
        return {"rho": FINITE}

    def get_parameters(self) -> dict[str, Any]:
        return {
            "alpha": self.alpha.to_dict(),
            "beta": self.rho_step.to_dict(),
            "exploration": self.exploration.to_dict(),
            "q_init": self.q_init,
            "rho_init": self.rho_init,
            "n_states": self.n_states,
            "n_actions": self.n_actions,
        }
