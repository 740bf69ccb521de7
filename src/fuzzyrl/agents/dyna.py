"""Dyna-Q and Dyna-Q+ (Sutton 1990; RL survey §4.3; Sutton & Barto 1998 §9.2–9.3, 2018 §8.2–8.3).

Q-learning plus a learned model of the world used for planning between real steps.  The
survey (§4.3): "the model is a look-up table indexed by the state-action pairs.  It
provides the next state and reinforcement values ... This table is filled incrementally every
time a new transition is executed ... State-action pairs ... previously experienced and
stored in the model are randomly selected and passed as input to the learning algorithm".

After each real transition ``(s, a, r, s', terminated)``:

1. direct RL: the tabular learners' Q-learning update (the step size, visit counts and
   ``max`` bootstrap of :func:`fuzzyrl.agents.compiled.tabular.td_learn`);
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

The arithmetic of steps 1–3 is written once, compiled, in :mod:`fuzzyrl.agents.compiled.dyna`:
``update()`` and ``learn()`` on any env call it from Python after each real step, and
``learn()`` on the built-in tabular worlds, and on worlds whose tables change with their
step clock (the changing mazes: any world with the
:class:`~fuzzyrl.envs.tabular.ChangingLayouts` attributes), runs the whole loop compiled,
with the same numbers.  So a subclass cannot replace the bootstrap (refused), and the step
size is a float, a built-in schedule or ``"1/n"``; a subclass that overrides
``_update_index`` runs per step with its own update.
Save files hold the model, ``last_tried`` and the planning list.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from fuzzyrl import validation as v
from fuzzyrl.agents.compiled import dyna as dyna_fast
from fuzzyrl.agents.compiled import tabular as fast
from fuzzyrl.agents.exploration import UNIFORM
from fuzzyrl.agents.q_learning import QLearning
from fuzzyrl.agents.registry import register_agent
from fuzzyrl.agents.schedules import Constant, Exponential, Linear
from fuzzyrl.agents.step_size import ConstantStepSize, VisitCountStepSize
from fuzzyrl.envs.tabular import ChangingLayouts
from fuzzyrl.errors import ConfigError
from fuzzyrl.persistence.loadcheck import Loaded, SavedArray
from fuzzyrl.training import loops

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
        refusal = _compiled_update_refusal(self)
        if refusal is not None:
            raise ConfigError(f"{where}: {refusal}")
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
        """The real step's update, model entry and planning: the compiled functions of
        :mod:`fuzzyrl.agents.compiled.dyna` (the loop's own), called from Python."""
        self._contiguous()  # the tables contiguous, of the compiled functions' types
        arrays = (self.q_table, self.visits, self.model_next, self.model_reward, self.model_terminal,
                  self.last_tried, self.planning_pairs, self.model_counters)  # fmt: skip
        p, t, kappa = self.packed_parameters(), self.num_timesteps, self.kappa
        first = min(self.n_planning, dyna_fast.WORK_PER_CALL)  # then back in Python (signals handled)
        td = dyna_fast.update(*arrays, s, a, r, s2, terminated, p, self.plan_untried, t, first, kappa,
                              self._uniforms(first))  # fmt: skip
        for done in range(first, self.n_planning, dyna_fast.WORK_PER_CALL):
            k = min(dyna_fast.WORK_PER_CALL, self.n_planning - done)
            dyna_fast.plan(*arrays, k, kappa, p, t, self._uniforms(k))
        return float(td)

    def _uniforms(self, n: int) -> Any:
        """The source of ``n`` planning draws: the agent's NumPy generator itself (the compiled
        code draws from it), or ``n`` numbers taken now from a scripted stream."""
        if isinstance(self.rng, np.random.Generator):
            return self.rng
        return np.array([self.rng.random() for _ in range(n)], dtype=np.float64)

    # ------------------------------------------------------------------ compiled path
    def _learn_fast(self, n_steps: int, max_episodes: int, world: Any, limit: Any) -> tuple[int, int, bool]:
        """The compiled Dyna loop (:func:`fuzzyrl.agents.compiled.dyna.run_dyna`); returns the
        real steps and episodes done and whether it stopped at an episode's end for the
        wrappers' reset (behind a ``TimeLimit``, see :func:`_learn_world`)."""
        w = dyna_fast.world_arrays(world)
        changing = isinstance(world, ChangingLayouts)
        clock = np.array([world.layout, world.total_steps] if changing else [0, 0], dtype=np.int64)
        loop, ep_ret, out_r, out_l, max_steps = loops.fast_buffers(self, n_steps, max_episodes, limit)
        stop_at = -1 if limit is None else max(self.num_timesteps + n_steps - int(max_steps), 0)
        chunk = np.zeros(4, dtype=np.int64)
        expl_params, params = self.exploration.params(), self.packed_parameters()
        done = False
        while not done:  # bounded work per call: back in Python (signals handled) every ~10⁶ updates
            done = dyna_fast.run_dyna(
                n_steps, self.q_table, self.visits,
                self.model_next, self.model_reward, self.model_terminal, self.last_tried, self.planning_pairs,
                self.model_counters,
                w.n_out, w.next_state, w.cum_prob, w.reward, w.terminal, w.init_states, w.init_cum,
                w.change_steps, w.walled, clock,
                self.exploration.code, expl_params, params,
                self.n_planning, self.kappa, self.plan_untried, max_steps,
                loop, ep_ret, world.np_random, self.rng, out_r, out_l, max_episodes, chunk, dyna_fast.WORK_PER_CALL,
                stop_at,
            )  # fmt: skip
        n_done = int(chunk[dyna_fast.CH_EPISODES])
        if changing:
            if int(clock[dyna_fast.CL_LAYOUT]) != world.layout:
                world.set_layout(int(clock[dyna_fast.CL_LAYOUT]))
            world.total_steps = int(clock[dyna_fast.CL_TOTAL])
        loops.fast_done(self, n_done, loop, ep_ret, out_r, out_l, world)
        return int(chunk[dyna_fast.CH_STEPS]), n_done, bool(loop[fast.ST_AT_END])

    # ------------------------------------------------------------------ persistence
    def get_parameters(self) -> dict[str, Any]:
        return {
            **super().get_parameters(),
            "n_planning": self.n_planning,
            "kappa": self.kappa,
            "plan_untried": self.plan_untried,
        }

    saved_arrays: ClassVar[dict[str, SavedArray]] = {
        **QLearning.saved_arrays,
        "model_next": SavedArray("int64", ("S", "A"), "indices", bound="S", none=True),  # -1: not modelled
        "model_reward": SavedArray("float64", ("S", "A"), "finite"),
        "model_terminal": SavedArray("bool", ("S", "A")),
        "last_tried": SavedArray("int64", ("S", "A"), "counts"),
        "planning_pairs": SavedArray("int64", ("SA",), "indices", bound="SA"),
        "model_counters": SavedArray("int64", (2,), "counts"),
    }

    def _state_arrays(self) -> dict[str, np.ndarray]:
        """The Q-table and visits, and the model, ``last_tried``, the planning list and the counters."""
        return {**super()._state_arrays(), **{name: getattr(self, name) for name in _MODEL_ARRAYS}}

    def saved_sizes(self) -> dict[str, int]:
        return {**super().saved_sizes(), "SA": self.n_states * self.n_actions}

    def _restore_state(self, chk: Loaded, state: dict[str, Any], arrays: dict[str, np.ndarray], env: Any) -> None:
        """Put back the model too (its arrays checked against saved_arrays, their relations here)."""
        _check_model(chk, arrays, self.n_states, self.n_actions)
        super()._restore_state(chk, state, arrays, env)
        for name in _MODEL_ARRAYS:
            getattr(self, name)[...] = arrays[name]


def _defined_in(cls: type, name: str) -> type:
    """The class of ``cls``'s method resolution order whose body defines ``name``."""
    return next(c for c in cls.__mro__ if name in c.__dict__)


def _world_refusal(agent: Any, cb: Any, world: Any) -> str | None:
    """Why the compiled Dyna world loop cannot run (``None``: it can)."""
    if world is None:
        return "the env is not a built-in tabular world (or is wrapped by a wrapper that changes its data)"
    if _defined_in(type(agent), "_update_index") is not DynaQ:
        return f"{type(agent).__name__} overrides _update_index (the compiled loop makes DynaQ's updates)"
    if cb is not None:
        return "callbacks run on the per-step loop"
    if not isinstance(agent.rng, np.random.Generator):
        return "the agent's random stream is scripted (verification mode runs per step)"
    if agent.exploration.tie != UNIFORM:
        return "the compiled Dyna loop breaks ties uniformly (tie_break='random_start' runs per step)"
    return None


def _learn_world(agent: Any, n_steps: int, max_episodes: int, cb: Any, world: Any) -> bool:
    """The compiled loop; behind a ``TimeLimit`` it stops at an episode's end at most
    ``max_episode_steps`` before the budget's end, and the reset and the rest run per step
    through the wrappers (so ``env.step()`` after ``learn()`` truncates where it should)."""
    steps, episodes, at_end = agent._learn_fast(n_steps, max_episodes, *world)
    if not at_end:
        return episodes != max_episodes
    agent._reset_env()
    if episodes == max_episodes or steps == n_steps:
        return episodes != max_episodes
    return loops.learn_generic(agent, n_steps - steps, max_episodes - episodes if max_episodes >= 0 else -1, None)


def _compiled_update_refusal(agent: DynaQ) -> str | None:
    """Why the compiled update of :mod:`fuzzyrl.agents.compiled.dyna` cannot make ``agent``'s
    updates (``None``: it can): it is Q-learning's, with a built-in step size."""
    if _defined_in(type(agent), "_bootstrap") is not _defined_in(QLearning, "_bootstrap"):
        return ("overrides _bootstrap, but Dyna's updates are its compiled Q-learning update "
                "(max over the next actions); override _update_index to change the whole step")  # fmt: skip
    alpha = agent.alpha
    scheduled = type(alpha) is ConstantStepSize and type(alpha.schedule) in (Constant, Linear, Exponential)
    if not (scheduled or type(alpha) is VisitCountStepSize):
        return (f"alpha={alpha!r} is not a step size the compiled update evaluates "
                "(a float, a Constant, Linear or Exponential schedule, or '1/n')")  # fmt: skip
    return None


def _check_model(chk: Loaded, arrays: dict[str, np.ndarray], n_s: int, n_a: int) -> None:
    """The relations of a saved model's arrays (each checked against ``saved_arrays``): the
    planning list exactly the modelled pairs, ``last_tried`` within the model's clock."""
    n_pairs = chk.integer("model_counters[0]", arrays["model_counters"][dyna_fast.CT_PAIRS], 0, n_s * n_a)
    steps = chk.integer("model_counters[1]", arrays["model_counters"][dyna_fast.CT_MODEL_STEPS])
    modelled = np.flatnonzero(arrays["model_next"].ravel() >= 0)
    chk.within("last_tried", arrays["last_tried"], 0, steps)
    listed = arrays["planning_pairs"][:n_pairs]
    if np.unique(listed).size != n_pairs or not np.array_equal(np.sort(listed), modelled):
        raise chk.fail(f"the planning list's {n_pairs} pairs are not the {modelled.size} pairs in the model")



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
