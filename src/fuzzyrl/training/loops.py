"""The loops that run a learner in its env, and the declared choice between them.

A learner holds its state, its hyperparameters and their packed form (``packed_parameters()``);
the loop that feeds it transitions lives here.  Loops are registered per **learner family**
(a learner's ``loop_family``) and **world kind**:

* ``"tabular_world"`` — a built-in :class:`~fuzzyrl.envs.tabular.TabularEnv` behind
  wrappers that do not change its data: the whole loop, world included, compiled
  (:func:`learn_world`, :func:`fuzzyrl.agents.compiled.tabular.tabular_kernel`);
* ``"gymnasium"`` — any Gymnasium env, stepped from Python: the agent's half of each step
  compiled (:func:`learn_steps`), or the per-step loop (:func:`learn_generic`) that runs
  callbacks, scripted random streams and learners whose update is partly Python.

:func:`pick` tries the kinds in that order and, within a kind, the loops in their order of
registration; the first whose :attr:`Loop.refusal` has no objection runs.  Every loop calls
the same compiled selection and update (:mod:`fuzzyrl.agents.exploration`,
:mod:`fuzzyrl.agents.compiled.tabular`), drawing the agent's uniforms in the documented order, so the
numbers of a seed do not depend on the loop.

To add a family (fuzzy Q-learning, Dyna, the automata), give the learner a class attribute
``loop_family = "name"`` and register its loops once, where the learner is defined::

    register_loops("name", "tabular_world", Loop(run=..., refusal=..., world=...))
    register_loops("name", "gymnasium", Loop(run=..., refusal=...))

``run(agent, n_steps, max_episodes, callback, world)`` returns False when training must
stop (an episode budget reached, a callback said so); ``refusal(agent, callback, world)``
says why the loop cannot run (``None``: it can); ``world(env)`` is the loop's view of the
env (``None``: the env is not of its kind).

No private attribute of Gymnasium is written: when a ``TimeLimit`` wraps the world, the
compiled loop stops at an episode's end and the env is reset, and the last partial
episode stepped, through the wrappers (so ``env.step()`` after ``learn()`` truncates at the
right step).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from fuzzyrl.agents.compiled import tabular as fast
from fuzzyrl.agents.exploration import select_from
from fuzzyrl.errors import ConfigError
from fuzzyrl.training.callbacks import BaseCallback
from fuzzyrl.training.streams import UniformBlock

Run = Callable[[Any, int, int, "BaseCallback | None", Any], bool]
Refusal = Callable[[Any, "BaseCallback | None", Any], "str | None"]

#: the world kinds, in the order :func:`pick` tries them
WORLD_KINDS: tuple[str, ...] = ("tabular_world", "gymnasium")


def _any_env(env: Any) -> Any:
    return env


@dataclass(frozen=True)
class Loop:
    """One loop: what runs it, why it cannot run, and its view of the env (see the module docstring)."""

    run: Run
    refusal: Refusal
    world: Callable[[Any], Any] = _any_env


_LOOPS: dict[tuple[str, str], tuple[Loop, ...]] = {}


def register_loops(family: str, world_kind: str, *loops: Loop) -> None:
    """Declare the loops of ``family`` over worlds of ``world_kind`` (appended, in order of preference)."""
    if world_kind not in WORLD_KINDS:
        raise ConfigError(f"register_loops: world kind {world_kind!r} is not one of {', '.join(WORLD_KINDS)}")
    _LOOPS[(family, world_kind)] = _LOOPS.get((family, world_kind), ()) + loops


def has_world_loop(agent: Any) -> bool:
    """Whether the learner's family has a compiled world loop (``learn`` takes ``fast_path``)."""
    return (getattr(agent, "loop_family", None), "tabular_world") in _LOOPS


def pick(agent: Any, cb: BaseCallback | None, fast_path: bool | None) -> tuple[Loop, Any]:
    """The loop of a ``learn()`` call and its world: ``fast_path=None`` the first that applies,
    ``True`` a compiled world loop or a ConfigError saying why not, ``False`` no world loop."""
    family, where = agent.loop_family, f"{type(agent).__name__}.learn"
    reasons: list[str] = []
    for kind in WORLD_KINDS:
        if fast_path is False and kind == "tabular_world":
            continue
        for loop in _LOOPS.get((family, kind), ()):
            world = loop.world(agent.env)
            reason = loop.refusal(agent, cb, world)
            if reason is None:
                return loop, world
            if kind == "tabular_world":
                reasons.append(reason)
        if fast_path and kind == "tabular_world":
            raise ConfigError(f"{where}: fast_path=True is not possible: {'; '.join(reasons) or 'no compiled loop'}")
    raise ConfigError(f"{where}: no loop of the {family!r} family runs this env")


# ---------------------------------------------------------------------------- the tabular TD loops
def python_parts(agent: Any) -> str | None:
    """Why the compiled update is not this learner's (``None``: it is): a subclass writing a
    piece of the update in Python (``python_hooks``) or a random stream that is not a Generator."""
    if agent.python_hooks:
        names = ", ".join(agent.python_hooks)
        return f"{type(agent).__name__} writes {names} in Python (the compiled loops run the built-in update)"
    if not isinstance(agent.rng, np.random.Generator):
        return "the agent's random stream is not a numpy Generator (a scripted stream runs per step)"
    return None


def _steps_refusal(agent: Any, cb: BaseCallback | None, world: Any) -> str | None:
    return "callbacks run on the per-step loop" if cb is not None else python_parts(agent)


def _world_refusal(agent: Any, cb: BaseCallback | None, world: Any) -> str | None:
    if world is None:
        return "the env is not a built-in tabular world (or is wrapped by a wrapper that changes its data)"
    return _steps_refusal(agent, cb, world)


def learn_generic(agent: Any, n_steps: int, max_episodes: int, cb: BaseCallback | None, world: Any = None) -> bool:
    """The per-step loop, for any env: the compiled choice (drawing one ``rng.random()`` at a
    time, :func:`~fuzzyrl.agents.exploration.select_from`) and the learner's ``_update_index``;
    callbacks see every step.  Order of draws per step: the action at ``s`` (unless Sarsa's
    pending one), then, for an on-policy learner and a non-terminal step, the action at ``s'``."""
    env, on_policy, index = agent.env, agent.on_policy, agent._obs_indexer
    s_off = index.starts[0] if len(index.radices) == 1 else None
    a_off = agent._act_indexer.starts[0]
    expl, update = agent.exploration, agent._update_index
    s, episodes = agent._state, 0
    for _ in range(n_steps):
        if episodes == max_episodes:
            return False
        t = agent.num_timesteps
        q = agent.q_table
        a = agent._pending if agent._pending >= 0 else select_from(q, s, expl.code, expl.param(t), expl.tie, agent.rng)
        obs2, r, term, trunc, info = env.step(a + a_off)
        s2 = int(obs2) - s_off if s_off is not None else index(obs2)
        a2 = None
        if on_policy and not term:
            a2 = select_from(q, s2, expl.code, expl.param(t + 1), expl.tie, agent.rng)
        r = float(r)
        update(s, a, r, s2, bool(term), a2)
        agent.num_timesteps = t + 1
        agent._ep_return += r
        agent._ep_len += 1
        if term or trunc:
            episodes += 1
            agent._end_episode(cb)
            obs, _ = env.reset()
            s = index(obs)
            agent._reset_obs = obs
            agent._pending = -1
        else:
            s = s2
            agent._pending = -1 if a2 is None else a2
        agent._state = s
        if cb is not None and not agent._callback_step(cb, obs2, a, r, info):
            return False
    return True


def learn_steps(agent: Any, n_steps: int, max_episodes: int, cb: BaseCallback | None = None, world: Any = None) -> bool:
    """:func:`learn_generic` without a callback, the agent's half of each step one compiled
    call (``fast.choose_step``/``learn_step``) reading the agent's uniforms from a block
    (:class:`~fuzzyrl.training.streams.UniformBlock`, the generator left as single draws
    would leave it); the env is stepped by Python, any Gymnasium env."""
    env, index = agent.env, agent._obs_indexer
    s_off = index.starts[0] if len(index.radices) == 1 else None
    a_off = agent._act_indexer.starts[0]
    agent._contiguous()
    q, vis, p = agent.q_table, agent.visits, agent.packed_parameters()
    block = UniformBlock(agent.rng, min(fast.BLOCK, fast.AGENT_DRAWS * n_steps, fast.AGENT_DRAWS * fast.FIRST_STEPS))
    u = block.draw(block.buf.size)
    upos = np.zeros(1, dtype=np.int64)
    choose, learn = fast.step_entry_points(q, vis, p, u, upos)
    alg, expl = agent.algorithm, agent.exploration.code
    s, a, t = agent._state, agent._pending, agent.num_timesteps
    ep_ret, ep_len = agent._ep_return, agent._ep_len
    returns, lengths = agent.episode_returns, agent.episode_lengths
    left = block.buf.size // fast.AGENT_DRAWS  # steps before the block must be looked at
    episodes, last = 0, n_steps - 1
    try:
        for i in range(n_steps):
            if left == 0:
                u = block.refill(int(upos[0]), fast.BLOCK)
                upos[0] = 0
                left = u.size // fast.AGENT_DRAWS
            left -= 1
            if a < 0:
                a = choose(q, p, u, upos, expl, s, t)
            obs2, r, term, trunc, _ = env.step(a + a_off)
            s2 = int(obs2) - s_off if s_off is not None else index(obs2)
            r, term = float(r), bool(term)
            end = term or bool(trunc)
            a = learn(q, vis, p, u, upos, alg, expl, s, a, r, s2, term, end, t, i != last)
            t += 1
            ep_ret += r
            ep_len += 1
            if end:
                returns.append(ep_ret)
                lengths.append(ep_len)
                ep_ret, ep_len = 0.0, 0
                episodes += 1
                obs, _ = env.reset()
                s = index(obs)
                if episodes == max_episodes:
                    break
            else:
                s = s2
    finally:  # the learner's state as the per-step loop leaves it, even if the env raised
        block.settle(int(upos[0]))
        agent._state, agent._pending, agent.num_timesteps = s, a if agent.on_policy else -1, t
        agent._ep_return, agent._ep_len = ep_ret, ep_len
        agent._set_rho_value(float(p[fast.P_RHO]))
    return episodes != max_episodes


def fast_buffers(agent: Any, n_steps: int, max_episodes: int, limit: Any) -> tuple[Any, ...]:
    """The loop-state vector (``fast.ST_*``), ``[episode return, ρ]``, the output buffers
    and the episode step limit a compiled world loop starts from."""
    assert agent._state is not None
    loop = np.array([agent._state, agent._pending, agent._ep_len, agent.num_timesteps, 0, 0], dtype=np.int64)
    ep_ret = np.array([agent._ep_return, agent._rho_value()])
    max_steps = -1 if limit is None else step_limit(limit)
    cap = min(n_steps, max_episodes if max_episodes > 0 else n_steps) + 1
    return loop, ep_ret, np.empty(cap), np.empty(cap, dtype=np.int64), max_steps


def step_limit(limit: Any) -> int:
    """A ``TimeLimit``'s ``max_episode_steps`` (its spec's when it has one)."""
    spec = getattr(limit, "spec", None)
    value = getattr(spec, "max_episode_steps", None) if spec is not None else None
    return int(value if value is not None else limit._max_episode_steps)


def fast_done(agent: Any, n_done: int, loop: np.ndarray, ep_ret: np.ndarray, out_r: np.ndarray,
              out_l: np.ndarray, world: Any) -> None:  # fmt: skip
    """Take the agent's state back from a compiled world loop's buffers; the world object
    is put in the loop's state (our own env's attribute)."""
    agent.episode_returns.extend(out_r[:n_done].tolist())
    agent.episode_lengths.extend(out_l[:n_done].tolist())
    agent._state, agent._pending, agent._ep_len = int(loop[0]), int(loop[1]), int(loop[2])
    agent.num_timesteps = int(loop[3])
    agent._ep_return = float(ep_ret[0])
    agent._set_rho_value(float(ep_ret[1]))
    world.s = agent._state


def learn_world(agent: Any, n_steps: int, max_episodes: int, cb: BaseCallback | None, world: Any) -> bool:
    """The whole loop compiled (:func:`fuzzyrl.agents.compiled.tabular.tabular_kernel`), one block of
    uniforms per stream and round.  Behind a ``TimeLimit`` the kernel stops at the end of an
    episode, at the latest the one running ``max_episode_steps`` before the budget's end,
    and the rest (a reset and at most that many steps) runs through the env's wrappers."""
    env_world, limit = world
    t = env_world.tables
    t0_all = agent.num_timesteps
    chunk = min(n_steps, fast.BLOCK)  # steps per kernel call at most: bounds the episode buffers
    loop, ep_ret, out_r, out_l, max_steps = fast_buffers(agent, chunk, max_episodes, limit)
    stop_at = -1 if limit is None else max(t0_all + n_steps - int(max_steps), 0)
    p = agent.packed_parameters()
    p[fast.P_RETURN] = ep_ret[0]
    det = bool(t.n_out.max() == 1 and t.init_states.size == 1)  # its generator only skips ahead
    kernel = fast.tabular_kernel(agent.algorithm, det, agent.exploration.code, agent.exploration.tie)
    env_u = UniformBlock(env_world.np_random, min(fast.BLOCK, fast.ENV_DRAWS * chunk))
    agent_u = UniformBlock(agent.rng, min(fast.BLOCK, fast.AGENT_DRAWS * chunk))
    upos = np.zeros(2, dtype=np.int64)
    n_done, left = 0, n_steps
    while left > 0 and n_done != max_episodes and not loop[fast.ST_AT_END]:  # one block per round
        upos[:] = 0
        t0 = int(loop[fast.ST_T])
        m = min(left, chunk)
        done = kernel(
            m, agent.q_table, agent.visits,
            t.n_out, t.next_state, t.cum_prob, t.reward, t.terminal, t.init_states, t.init_cum,
            p, max_steps, loop, env_u.draw(min(env_u.buf.size, fast.ENV_DRAWS * m), not det),
            agent_u.draw(min(agent_u.buf.size, fast.AGENT_DRAWS * m)),
            upos, out_r, out_l, max_episodes - n_done if max_episodes >= 0 else -1, stop_at,
        )  # fmt: skip
        env_u.settle(int(upos[0]))
        agent_u.settle(int(upos[1]))
        agent.episode_returns.extend(out_r[:done].tolist())
        agent.episode_lengths.extend(out_l[:done].tolist())
        n_done += done
        left -= int(loop[fast.ST_T]) - t0
    ep_ret[:] = p[fast.P_RETURN], p[fast.P_RHO]
    fast_done(agent, 0, loop, ep_ret, out_r, out_l, env_world)
    if not loop[fast.ST_AT_END]:
        return n_done != max_episodes
    agent._reset_env()  # the reset the kernel left to the wrappers
    if n_done == max_episodes or left == 0:
        return n_done != max_episodes
    return learn_steps(agent, left, max_episodes - n_done if max_episodes >= 0 else -1)


register_loops("tabular_td", "tabular_world", Loop(learn_world, _world_refusal, fast.compiled_world))
register_loops("tabular_td", "gymnasium", Loop(learn_steps, _steps_refusal),
               Loop(learn_generic, lambda agent, cb, world: None))  # fmt: skip
