"""Dyna-Q and Dyna-Q+ (Sutton 1990; RL survey §4.3; Sutton & Barto 1998 §9.2–9.3, 2018 §8.2–8.3).

Q-learning plus a learned model of the world used for planning between real steps.  The
survey (§4.3): "the model is a look-up table indexed by the state-action pairs.  It
provides the next state and reinforcement values ... This table is filled incrementally every
time a new transition is executed ... State-action pairs ... previously experienced and
stored in the model are randomly selected and passed as input to the learning algorithm".

After each real transition ``(s, a, r, s', terminated)``:

1. direct RL: the Q-learning update of :class:`~fuzzyrl.agents.tabular.TabularAgent`
   (its step size, visit counts and bootstrap);
2. model learning: ``Model(s, a) ← (s', r, terminated)`` — a deterministic table, the last
   outcome seen wins (so a world that changes overwrites it when the pair is tried again);
   ``last_tried(s, a) ← k``, ``k`` the number of real transitions recorded so far;
3. planning, ``n_planning`` times: draw one ``u = rng.random()`` from the agent's generator,
   take the ``floor(u · n_pairs)``-th pair of the planning list (pairs in the order they
   entered the model), and make the same Q-learning update from the modelled transition
   with reward ``r + κ √τ``, ``τ = k − last_tried(s, a)`` (real steps since the pair was
   last tried; 0 for the pair just tried).

**Dyna-Q+** (:class:`DynaQPlus`) is Dyna-Q with ``κ > 0`` (the survey's "exploration bonus
... a very small fraction of the square root of the elapsed time steps n_sa since action a
was tried") and, as in Sutton & Barto (2018, §8.3 footnote), planning also considers the
actions never tried from a visited state, modelled as leading back to the same state with
reward 0 (``plan_untried=True``): the first time a state is acted from, all its actions
enter the planning list in action order, and an untried one counts as last tried at step 0
(``τ = k``).  The bonus enters planning only; real actions are chosen from Q alone
(Sutton & Barto's Dyna-Q+; their Exercise 8.4 discusses the alternative).

Action selection is the agent's exploration strategy: the survey's Boltzmann selection
(``Boltzmann(T)``) or Sutton & Barto's ε-greedy (``EpsilonGreedy(0.1)``).

Random draws, in order, per real step: the exploration policy's draws (see
:mod:`fuzzyrl.agents.exploration`), then one per planning update.  The env draws from its own
generator.  Planning updates count in ``visits`` (``n(s, a)`` of a ``"1/n"`` step size counts
every update of the pair, real or planned) and use the step counter of the real step they
follow for scheduled step sizes.

``learn()`` takes the compiled loop of :mod:`fuzzyrl.agents.dyna_fast` on the built-in
tabular worlds, and on worlds whose tables change with their step clock (the changing mazes:
any world with the :class:`~fuzzyrl.envs.tabular.ChangingLayouts` attributes), with the
same numbers as the per-step path.
Save files hold the model, ``last_tried`` and the planning list.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np

from fuzzyrl import validation as v
from fuzzyrl.agents import dyna_fast, fast, loops
from fuzzyrl.agents.q_learning import QLearning
from fuzzyrl.agents.registry import register_agent
from fuzzyrl.agents.step_size import VisitCountStepSize
from fuzzyrl.envs.tabular import ChangingLayouts
from fuzzyrl.errors import ConfigError
from fuzzyrl.loadcheck import Loaded

_MODEL_ARRAYS = {
    "model_next": np.int64, "model_reward": np.float64, "model_terminal": np.bool_,
    "last_tried": np.int64, "planning_pairs": np.int64, "model_counters": np.int64,
}  # fmt: skip


@register_agent
class DynaQ(QLearning):
    """Q-learning with a learned table model and ``n_planning`` planning updates per real step.

    Args (beyond :class:`~fuzzyrl.agents.tabular.TabularAgent`'s):
        n_planning: planning updates after each real step (``n`` of Sutton & Barto; 0 is
            plain Q-learning), an int ≥ 0.
        kappa: exploration-bonus weight κ ≥ 0 (0 for Dyna-Q).
        plan_untried: let planning consider untried actions of visited states (Dyna-Q+).
    """

    name = "dyna_q"
    loop_family = "dyna"
    #: defaults of ``kappa`` and ``plan_untried`` (Dyna-Q+ overrides them)
    default_kappa: ClassVar[float] = 0.0
    default_plan_untried: ClassVar[bool] = False

    def __init__(
        self,
        env: Any = None,
        alpha: Any = 0.1,
        gamma: float = 0.95,
        exploration: Any = 0.1,
        q_init: float = 0.0,
        seed: int | None = None,
        n_states: int | None = None,
        n_actions: int | None = None,
        n_planning: int = 10,
        kappa: float | None = None,
        plan_untried: bool | None = None,
    ) -> None:
        where = type(self).__name__
        kappa = self.default_kappa if kappa is None else kappa
        plan_untried = self.default_plan_untried if plan_untried is None else plan_untried
        self.n_planning = v.check_int("n_planning", n_planning, 0, where=where)
        self.kappa = v.check_range("kappa", kappa, 0.0, None, where=where)
        if not isinstance(plan_untried, bool | np.bool_):
            raise ConfigError(f"{where}: plan_untried={plan_untried!r} must be True or False")
        self.plan_untried = bool(plan_untried)
        super().__init__(env, alpha, gamma, exploration, q_init, seed, n_states, n_actions)
        n_s, n_a = self.n_states, self.n_actions
        #: the model: next state (−1: the pair is not in the model), reward, terminated.
        self.model_next = np.full((n_s, n_a), -1, dtype=np.int64)
        self.model_reward = np.zeros((n_s, n_a), dtype=np.float64)
        self.model_terminal = np.zeros((n_s, n_a), dtype=np.bool_)
        #: the real-step number at which each pair was last tried (0: never).
        self.last_tried = np.zeros((n_s, n_a), dtype=np.int64)
        #: the planning list, ``s * n_actions + a`` in the order pairs entered the model.
        self.planning_pairs = np.zeros(n_s * n_a, dtype=np.int64)
        #: ``[pairs in the planning list, real transitions recorded]`` (τ's clock).
        self.model_counters = np.zeros(2, dtype=np.int64)

    @property
    def n_model_pairs(self) -> int:
        """How many pairs planning draws from."""
        return int(self.model_counters[dyna_fast.CT_PAIRS])

    @property
    def model_steps(self) -> int:
        """Real transitions recorded in the model (the clock τ is measured on)."""
        return int(self.model_counters[dyna_fast.CT_MODEL_STEPS])

    def tau(self) -> np.ndarray:
        """``int64[S, A]``: real steps since each pair was last tried (since the start if never)."""
        return self.model_steps - self.last_tried

    # ------------------------------------------------------------------ direct RL + model + planning
    def _update_index(self, s: int, a: int, r: float, s2: int, terminated: bool, next_action: int | None) -> float:
        td = super()._update_index(s, a, r, s2, terminated, next_action)
        self._record(s, a, r, s2, terminated)
        self._plan()
        return td

    def _record(self, s: int, a: int, r: float, s2: int, terminated: bool) -> None:
        counters, n_a = self.model_counters, self.n_actions
        k = int(counters[dyna_fast.CT_MODEL_STEPS]) + 1
        counters[dyna_fast.CT_MODEL_STEPS] = k
        if self.model_next[s, a] < 0:
            n = int(counters[dyna_fast.CT_PAIRS])
            new = range(n_a) if self.plan_untried else (a,)
            for b in new:
                self.planning_pairs[n] = s * n_a + b
                n += 1
                self.model_next[s, b], self.model_reward[s, b], self.model_terminal[s, b] = s, 0.0, False
            counters[dyna_fast.CT_PAIRS] = n
        self.model_next[s, a], self.model_reward[s, a], self.model_terminal[s, a] = s2, r, terminated
        self.last_tried[s, a] = k

    def _plan(self) -> None:
        n_pairs, now, n_a = self.n_model_pairs, self.model_steps, self.n_actions
        if n_pairs == 0:
            return
        pairs, nxt, rew, term, last = (
            self.planning_pairs,
            self.model_next,
            self.model_reward,
            self.model_terminal,
            self.last_tried,
        )
        update, kappa = super()._update_index, self.kappa
        for _ in range(self.n_planning):
            i = min(int(self.rng.random() * n_pairs), n_pairs - 1)
            s, a = divmod(int(pairs[i]), n_a)
            r = float(rew[s, a]) + kappa * math.sqrt(float(now - last[s, a]))
            update(s, a, r, int(nxt[s, a]), bool(term[s, a]), None)

    # ------------------------------------------------------------------ compiled path
    def _learn_fast(self, n_steps: int, max_episodes: int, world: Any, limit: Any) -> None:
        w = dyna_fast.world_arrays(world)
        changing = isinstance(world, ChangingLayouts)
        clock = np.array([world.layout, world.total_steps] if changing else [0, 0], dtype=np.int64)
        loop, ep_ret, out_r, out_l, max_steps = loops.fast_buffers(self, n_steps, max_episodes, limit)
        alpha_kind = 1 if isinstance(self.alpha, VisitCountStepSize) else 0
        chunk = np.zeros(4, dtype=np.int64)
        expl_params, alpha_params = self.exploration.params(), self.alpha.params()
        done = False
        while not done:  # bounded work per call: back in Python (signals handled) every ~10⁶ updates
            done = dyna_fast.run_dyna(
                n_steps, self.q_table, self.visits,
                self.model_next, self.model_reward, self.model_terminal, self.last_tried, self.planning_pairs,
                self.model_counters,
                w.n_out, w.next_state, w.cum_prob, w.reward, w.terminal, w.init_states, w.init_cum,
                w.change_steps, w.walled, clock,
                self.exploration.code, expl_params, alpha_kind, alpha_params, self.gamma,
                self.n_planning, self.kappa, self.plan_untried, max_steps,
                loop, ep_ret, world.np_random, self.rng, out_r, out_l, max_episodes, chunk, dyna_fast.WORK_PER_CALL,
            )  # fmt: skip
        n_done = int(chunk[dyna_fast.CH_EPISODES])
        if changing:
            if int(clock[dyna_fast.CL_LAYOUT]) != world.layout:
                world.set_layout(int(clock[dyna_fast.CL_LAYOUT]))
            world.total_steps = int(clock[dyna_fast.CL_TOTAL])
        loops.fast_done(self, n_done, loop, ep_ret, out_r, out_l, world)
        if limit is not None:  # Gymnasium's private count, as before (the tabular loops no longer write it)
            limit._elapsed_steps = self._ep_len

    # ------------------------------------------------------------------ persistence
    def get_parameters(self) -> dict[str, Any]:
        return {
            **super().get_parameters(),
            "n_planning": self.n_planning,
            "kappa": self.kappa,
            "plan_untried": self.plan_untried,
        }

    def _state_arrays(self) -> dict[str, np.ndarray]:
        """The Q-table and visits, and the model, ``last_tried``, the planning list and the counters."""
        return {**super()._state_arrays(), **{name: getattr(self, name) for name in _MODEL_ARRAYS}}

    def _restore_state(self, chk: Loaded, state: dict[str, Any], arrays: dict[str, np.ndarray], env: Any) -> None:
        """Put back the model too (shapes, dtypes and every index checked)."""
        for name, dtype in _MODEL_ARRAYS.items():
            chk.array(arrays, name, getattr(self, name).shape, dtype)
        _check_model(chk, arrays, self.n_states, self.n_actions)
        super()._restore_state(chk, state, arrays, env)
        for name in _MODEL_ARRAYS:
            getattr(self, name)[...] = arrays[name]


def _check_model(chk: Loaded, arrays: dict[str, np.ndarray], n_s: int, n_a: int) -> None:
    """A saved model the loops can index: next states in ``[-1, S)``, finite rewards, the
    planning list exactly the modelled pairs, ``last_tried`` within the model's clock."""
    n_pairs = chk.integer("model_counters[0]", arrays["model_counters"][dyna_fast.CT_PAIRS], 0, n_s * n_a)
    steps = chk.integer("model_counters[1]", arrays["model_counters"][dyna_fast.CT_MODEL_STEPS])
    modelled = np.flatnonzero(chk.indices("model_next", arrays["model_next"], n_s, minus_one=True).ravel() >= 0)
    chk.finite("model_reward", arrays["model_reward"])
    chk.within("last_tried", arrays["last_tried"], 0, steps)
    listed = chk.indices("planning_pairs", arrays["planning_pairs"], n_s * n_a)[:n_pairs]
    if np.unique(listed).size != n_pairs or not np.array_equal(np.sort(listed), modelled):
        raise chk.fail(f"the planning list's {n_pairs} pairs are not the {modelled.size} pairs in the model")


def _world_refusal(agent: Any, cb: Any, world: Any) -> str | None:
    if world is None:
        return "the env is not a built-in tabular world (or is wrapped by a wrapper that changes its data)"
    if cb is not None:
        return "callbacks run on the per-step loop"
    if not isinstance(agent.rng, np.random.Generator):
        return "the agent's random stream is scripted (verification mode runs per step)"
    if not agent.exploration.compiled:
        return f"the exploration {agent.exploration.to_dict()} (the thesis tie-break) runs per step only"
    return None


def _learn_world(agent: Any, n_steps: int, max_episodes: int, cb: Any, world: Any) -> bool:
    agent._learn_fast(n_steps, max_episodes, *world)
    return True


loops.register_loops("dyna", "tabular_world", loops.Loop(
    _learn_world, _world_refusal, lambda env: fast.compiled_world(env, own_dynamics=(ChangingLayouts,))))
loops.register_loops("dyna", "gymnasium", loops.Loop(loops.learn_generic, lambda agent, cb, world: None))


@register_agent
class DynaQPlus(DynaQ):
    """Dyna-Q+: Dyna-Q with the exploration bonus κ√τ in planning and untried actions planned.

    Defaults ``kappa=1e-3`` and ``plan_untried=True``; see the module docstring.
    """

    name = "dyna_q_plus"
    default_kappa: ClassVar[float] = 1e-3
    default_plan_untried: ClassVar[bool] = True
