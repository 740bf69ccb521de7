"""Save and load tabular agents (format ``agent`` version 1 of :mod:`fuzzyrl.savefile`).

Saved: the class (by registered name), the constructor parameters (schedules included),
the Q-table and visit counts, the step counter (so schedules resume where they were), the
episode statistics, the generator's full state and the position inside ``learn()``.  A
loaded agent continues exactly as the saved one would have, given the env in the same
state.

Every entry of ``get_parameters()`` (but ``n_states``/``n_actions``) goes back to the
constructor.  Agents with more state than the tabular core keep JSON state in
``extra_state()``/``set_extra_state()`` (R-learning's ρ) and arrays in ``extra_arrays() ->
dict`` / ``restore_arrays(arrays, path)`` (Dyna's model).  The other learners' formats reuse
:func:`learner_state`, :func:`episode_arrays` and :func:`restore_learner`.

A save file is untrusted input: reading it is bounded (:class:`fuzzyrl.savefile.LoadLimits`,
``limits=``), and every value restored here — sizes, the current state and pending action,
visit counts, Q-values, the step counter, the episode statistics, the generator state — is
checked against the agent's spaces with :class:`fuzzyrl.loadcheck.Loaded` before the agent
is returned; anything wrong is a :class:`~fuzzyrl.errors.SaveFileError`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from fuzzyrl.agents.registry import agent_class
from fuzzyrl.agents.seeding import AgentSeeds
from fuzzyrl.agents.streams import ScriptedStream
from fuzzyrl.errors import ConfigError, SaveFileError
from fuzzyrl.loadcheck import Loaded
from fuzzyrl.savefile import LoadLimits, read_archive, write_archive

KIND = "agent"
VERSION = 1
_META = {"class", "parameters", "state"}
_STATE = {"num_timesteps", "seed_entropy", "rng", "env_seeded", "state", "pending", "ep_return", "ep_len", "extra"}


def _rng_state(rng: Any) -> dict[str, Any]:
    if isinstance(rng, np.random.Generator):
        return {"kind": "generator", "state": rng.bit_generator.state}
    if isinstance(rng, ScriptedStream):
        return {"kind": "scripted", "values": rng.values, "position": rng.position, "cycle": rng.cycle}
    raise ConfigError(f"cannot save an agent whose rng is a {type(rng).__name__}")


def _restore_rng(data: Any, chk: Loaded) -> Any:
    """The agent's random stream; nothing global is touched (only NumPy's bit generators
    are built, from the saved state)."""
    data = chk.table("state.rng", data)
    kind = data.get("kind")
    if kind == "generator":
        return chk.generator(data.get("state"), "state.rng.state")
    if kind == "scripted":
        values = chk.entry(data, "values", "state.rng.")
        if not isinstance(values, list) or not values or len(values) > MAX_SCRIPT:
            raise chk.fail(f"'state.rng.values' must be a list of 1 to {MAX_SCRIPT:,} numbers")
        numbers = [chk.number(f"state.rng.values[{i}]", x, 0.0, 1.0) for i, x in enumerate(values)]
        try:
            stream = ScriptedStream(numbers, cycle=chk.flag("state.rng.cycle", chk.entry(data, "cycle", "state.rng.")))
        except ConfigError as exc:
            raise chk.fail(f"'state.rng' is refused: {exc}") from None
        stream.position = chk.integer("state.rng.position", chk.entry(data, "position", "state.rng."), 0, len(numbers))
        return stream
    raise chk.fail(f"unknown generator kind {kind!r} in 'state.rng' (expected 'generator' or 'scripted')")


#: the longest scripted stream a save file may hold
MAX_SCRIPT = 10_000_000


def learner_state(agent: Any, **extra: Any) -> dict[str, Any]:
    """The bookkeeping every learner's save file carries (step counter, seed, generator state,
    position inside ``learn()``), plus the learner's own ``extra`` entries."""
    return {
        "num_timesteps": agent.num_timesteps,
        "seed_entropy": agent.seeds.entropy,
        "rng": _rng_state(agent.rng),
        "env_seeded": agent._env_seeded,
        "ep_return": agent._ep_return,
        "ep_len": agent._ep_len,
        **extra,
    }


def episode_arrays(agent: Any) -> dict[str, np.ndarray]:
    """The episode statistics as arrays for a save file."""
    return {
        "episode_returns": np.asarray(agent.episode_returns, dtype=np.float64),
        "episode_lengths": np.asarray(agent.episode_lengths, dtype=np.int64),
    }


def checker(path: str | Path | Loaded, limits: LoadLimits | None = None) -> Loaded:
    """The :class:`~fuzzyrl.loadcheck.Loaded` checks for ``path`` (or ``path`` itself)."""
    return path if isinstance(path, Loaded) else Loaded(path, limits)


def restore_learner(agent: Any, state: Any, arrays: dict[str, np.ndarray], path: str | Path | Loaded) -> None:
    """Put back what :func:`learner_state` and :func:`episode_arrays` wrote, checking each
    value first (SaveFileError naming the entry)."""
    chk = checker(path)
    state = chk.table("state", state)
    get = lambda key: chk.entry(state, key, "state.")  # noqa: E731
    rng = _restore_rng(get("rng"), chk)
    num_timesteps = chk.integer("state.num_timesteps", get("num_timesteps"))
    env_seeded = chk.flag("state.env_seeded", get("env_seeded"))
    ep_return = chk.number("state.ep_return", get("ep_return"))
    ep_len = chk.integer("state.ep_len", get("ep_len"))
    returns = chk.finite("episode_returns", chk.array(arrays, "episode_returns", (-1,), np.float64))
    lengths = chk.counts("episode_lengths", chk.array(arrays, "episode_lengths", (-1,), np.int64))
    if returns.shape != lengths.shape:
        raise chk.fail(f"episode_returns holds {returns.size} episodes, episode_lengths {lengths.size}")
    agent.rng = rng
    agent.num_timesteps = num_timesteps
    agent._env_seeded = env_seeded
    agent._ep_return, agent._ep_len = ep_return, ep_len
    agent.episode_returns = returns.tolist()
    agent.episode_lengths = lengths.tolist()


def save_agent(agent: Any, path: str | Path) -> Path:
    meta = {
        "class": agent.name,
        "parameters": agent.get_parameters(),
        "state": learner_state(agent, state=agent._state, pending=agent._pending, extra=agent.extra_state()),
    }
    arrays = {"q_table": agent.q_table, "visits": agent.visits, **episode_arrays(agent)}
    if hasattr(agent, "extra_arrays"):
        arrays.update(agent.extra_arrays())
    return write_archive(path, KIND, VERSION, meta, arrays)


def saved_class(chk: Loaded, meta: dict[str, Any], base: type) -> type:
    """The registered class a save file names, refused unless it is a ``base``."""
    name = chk.text("class", meta["class"])
    try:
        cls = agent_class(name)
    except ConfigError as exc:
        raise chk.fail(str(exc)) from None
    if not (isinstance(cls, type) and issubclass(cls, base)):
        raise chk.fail(f"class {name!r} is not a {base.__name__}")
    return cls


def load_agent(path: str | Path, env: Any = None, limits: LoadLimits | None = None) -> Any:
    """Rebuild a tabular agent from a save file; every value is checked against the
    agent's spaces before the agent is returned (see :mod:`fuzzyrl.loadcheck`)."""
    from fuzzyrl.agents.tabular import TabularAgent

    p = Path(path)
    chk = Loaded(p, limits)
    meta, arrays = read_archive(p, KIND, VERSION, _META, limits)
    cls = saved_class(chk, meta, TabularAgent)
    params = chk.table("parameters", meta["parameters"])
    state = chk.table("state", meta["state"], _STATE)
    n_s = chk.integer("parameters.n_states", chk.entry(params, "n_states", "parameters."), 1)
    n_a = chk.integer("parameters.n_actions", chk.entry(params, "n_actions", "parameters."), 1)
    chk.cells("the Q-table", n_s, n_a)
    seed = chk.seed("state.seed_entropy", state["seed_entropy"])
    kwargs = {k: v for k, v in params.items() if k not in ("n_states", "n_actions")}
    if env is None:
        agent = chk.build(lambda: cls(None, n_states=n_s, n_actions=n_a, seed=seed, **kwargs), cls.__name__)
    else:
        agent = chk.build(lambda: cls(env, seed=seed, **kwargs), cls.__name__)
    if agent.q_table.shape != (n_s, n_a):
        raise SaveFileError(
            f"{p}: saved for {n_s} states × {n_a} actions, the env has "
            f"{agent.q_table.shape[0]} × {agent.q_table.shape[1]}"
        )
    q = chk.finite("q_table", chk.array(arrays, "q_table", (n_s, n_a), np.float64))
    visits = chk.counts("visits", chk.array(arrays, "visits", (n_s, n_a), np.int64))
    current = chk.index("state.state", state["state"], n_s, none=True)
    pending = chk.index("state.pending", state["pending"], n_a, minus_one=True)
    extra = chk.table("state.extra", state["extra"])
    for key, value in extra.items():
        chk.number(f"state.extra.{key}", value)
    agent.q_table[...] = q
    agent.visits[...] = visits
    agent.seeds = AgentSeeds(seed)
    restore_learner(agent, state, arrays, chk)
    agent._state = None if env is None else current
    agent._pending = pending if agent._state is not None else -1
    try:
        agent.set_extra_state(extra)
    except (KeyError, TypeError, ValueError) as exc:
        raise SaveFileError(f"{p}: the learner's extra state is malformed ({exc})") from None
    if hasattr(agent, "restore_arrays"):
        agent.restore_arrays(arrays, p)
    return agent
