"""One save template for every learner (format ``agent`` version 2 of :mod:`fuzzyrl.persistence.savefile`).

A save file holds

* ``class`` — the learner's registered name (``load`` refuses a class that is not the one
  it was called on, or a subclass);
* ``parameters`` — ``get_parameters()``, everything the constructor needs;
* ``state`` — the loop state every learner has: the step counter (so schedules resume where
  they were), the seed entropy, the generator's full state (``rng``), whether the env's
  first reset has been seeded, the return and length of the episode in progress; plus the
  learner's own entries (:meth:`Persistent.saved_entries`: the position inside
  ``learn()``, such as the current state, and JSON state such as R-learning's ρ);
* arrays — the learner's own (Q-tables, probability vectors, models) and the episode
  statistics (``episode_returns``, ``episode_lengths``).

A loaded learner continues exactly as the saved one would have, given the env in the same
state.  A learner takes part through :class:`Persistent`'s hooks: ``_state_entries`` and
``_state_arrays`` (what it adds), ``_rebuild`` (the constructor call from the saved
parameters; default ``cls(env, seed=seed, **parameters)``) and ``_restore_state`` (put
back what it added, and check what relates two entries).  The arrays it saves are declared
as data (:attr:`Persistent.saved_arrays`: names, dtypes, shapes in terms of
:meth:`Persistent.saved_sizes`, index bounds, finite or counts), and one generic check
(:meth:`fuzzyrl.persistence.loadcheck.Loaded.declared`) reads every learner's file against them before
``_restore_state`` sees the arrays; saving an array the learner does not declare is refused.
Its ``state`` entries are declared the same way (:meth:`Persistent.saved_entries`: the
specs of :mod:`fuzzyrl.envs.state_checks`, the envs' state schemas, with the bounds in its
sizes) and checked as one :class:`~fuzzyrl.envs.state_checks.Record`.

A save file is untrusted input: reading it is bounded (:class:`fuzzyrl.persistence.savefile.LoadLimits`,
``limits=``), and everything restored — here the common state, in each learner's
``_restore_state`` its own — is checked with :class:`fuzzyrl.persistence.loadcheck.Loaded` against the
learner's spaces before the learner is returned; anything wrong is a
:class:`~fuzzyrl.errors.SaveFileError`.  Version 1 files of the tabular learners (the only
kind that was called ``agent``) still load; R-learning's v1 files named its step sizes the
other way round (``alpha`` was ρ's), which loading undoes.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from fuzzyrl.agents.registry import agent_class
from fuzzyrl.envs.state_checks import Custom, Record, Spec
from fuzzyrl.errors import ConfigError
from fuzzyrl.persistence.loadcheck import Loaded, SavedArray, declared_names
from fuzzyrl.persistence.savefile import LoadLimits, read_archive, write_archive
from fuzzyrl.training.seeding import AgentSeeds
from fuzzyrl.training.streams import ScriptedStream

KIND = "agent"
VERSION = 2
_META = {"class", "parameters", "state"}
#: the ``state`` entries every learner's save file has
COMMON_STATE = frozenset({"num_timesteps", "seed_entropy", "rng", "env_seeded", "ep_return", "ep_len"})
#: the longest scripted stream a save file may hold
MAX_SCRIPT = 10_000_000
#: the arrays every learner's save file has (checked by :func:`_restore_common`)
COMMON_ARRAYS = ("episode_returns", "episode_lengths")


class Persistent:
    """Mixin: ``save``/``load`` through the one template; see the module docstring."""

    name: ClassVar[str]
    #: the learner's own arrays, declared (beside :data:`COMMON_ARRAYS`)
    saved_arrays: ClassVar[dict[str, SavedArray]] = {}

    def saved_sizes(self) -> dict[str, int]:
        """The sizes :attr:`saved_arrays`' shapes and bounds are written in (``"S"``, ``"A"``…)."""
        return {}

    def saved_entries(self) -> dict[str, Spec]:
        """The learner's own ``state`` entries (beside :data:`COMMON_STATE`), declared: each
        entry's spec, its bounds in the learner's sizes."""
        return {}

    def save(self, path: str | Path) -> Path:
        """Write the learner to a zip of JSON + ``.npy`` arrays (no pickle); returns the path.
        A path without a suffix gets ``.zip``, as Stable-Baselines3's ``save`` does."""
        p = Path(path)
        return save_learner(self, p.with_suffix(".zip") if p.suffix == "" else p)

    @classmethod
    def load(cls, path: str | Path, env: Any = None, limits: LoadLimits | None = None, **build: Any) -> Any:
        """Rebuild a learner saved by :meth:`save`, attached to ``env`` if given (learning then
        continues the saved episode when ``env`` is in its saved state).  The file is untrusted
        input: every value is checked against the learner's spaces, and reading is bounded by
        ``limits`` (a :class:`fuzzyrl.persistence.savefile.LoadLimits`; default its defaults)."""
        return load_learner(cls, path, env, limits, **build)

    # ------------------------------------------------------------------ hooks
    def _state_entries(self) -> dict[str, Any]:
        """The learner's own ``state`` entries, JSON-ready (keys: :meth:`saved_entries`)."""
        return {}

    def _state_arrays(self) -> dict[str, np.ndarray]:
        """The learner's own arrays."""
        return {}

    @classmethod
    def _rebuild(
        cls, chk: Loaded, params: dict[str, Any], arrays: dict[str, np.ndarray], seed: int, env: Any, version: int,
        **build: Any,
    ) -> Any:
        """The learner built from saved ``params`` (checked by the constructor; a refusal
        becomes a SaveFileError through ``chk.build``)."""
        return chk.build(lambda: cls(env, seed=seed, **params, **build), cls.__name__)  # type: ignore[call-arg]

    def _restore_state(self, chk: Loaded, state: dict[str, Any], arrays: dict[str, np.ndarray], env: Any) -> None:
        """Check and put back what :meth:`_state_entries` and :meth:`_state_arrays` wrote;
        without an ``env`` the position inside ``learn()`` is dropped."""


# ---------------------------------------------------------------------- writing
def _rng_state(rng: Any) -> dict[str, Any]:
    if isinstance(rng, np.random.Generator):
        return {"kind": "generator", "state": rng.bit_generator.state}
    if isinstance(rng, ScriptedStream):
        return {"kind": "scripted", "values": rng.values, "position": rng.position, "cycle": rng.cycle}
    raise ConfigError(f"cannot save an agent whose rng is a {type(rng).__name__}")


def save_learner(agent: Any, path: str | Path) -> Path:
    """Write ``agent`` (a :class:`Persistent` learner) in the template's format."""
    own = agent._state_entries()
    if set(own) != set(agent.saved_entries()):  # a learner's own mistake, not the user's
        raise AssertionError(f"{type(agent).__name__}: state entries {sorted(own)} != {sorted(agent.saved_entries())}")
    state = {
        "num_timesteps": agent.num_timesteps,
        "seed_entropy": agent.seeds.entropy,
        "rng": _rng_state(agent.rng),
        "env_seeded": agent._env_seeded,
        "ep_return": agent._ep_return,
        "ep_len": agent._ep_len,
        **own,
    }
    own_arrays = agent._state_arrays()
    undeclared = sorted(set(own_arrays) - declared_names(agent.saved_arrays, agent.saved_sizes()))
    if undeclared:  # a learner's own mistake: its file could not be read back
        raise AssertionError(f"{type(agent).__name__} saves the arrays {undeclared}, which its saved_arrays "
                             "do not declare")
    arrays = {
        **own_arrays,
        "episode_returns": np.asarray(agent.episode_returns, dtype=np.float64),
        "episode_lengths": np.asarray(agent.episode_lengths, dtype=np.int64),
    }
    meta = {"class": agent.name, "parameters": agent.get_parameters(), "state": state}
    return write_archive(path, KIND, VERSION, meta, arrays)


# ---------------------------------------------------------------------- reading
def load_learner(cls: type, path: str | Path, env: Any = None, limits: LoadLimits | None = None, **build: Any) -> Any:
    """Rebuild a learner of class ``cls`` (or a registered subclass, as the file names)."""
    p = Path(path)
    if p.suffix == "" and not p.exists() and p.with_suffix(".zip").is_file():  # SB3's load("name") habit
        p = p.with_suffix(".zip")
    chk = Loaded(p, limits)
    meta, arrays = read_archive(p, KIND, VERSION, _META, limits)
    version = int(meta.pop("format_version"))
    saved: Any = saved_class(chk, meta, cls)
    params = dict(chk.table("parameters", meta["parameters"]))
    state = chk.table("state", meta["state"])
    missing = sorted(COMMON_STATE - set(state))
    if missing:
        raise chk.fail(f"entry 'state.{missing[0]}' is missing")
    seed = chk.seed("state.seed_entropy", state["seed_entropy"])
    agent = saved._rebuild(chk, params, arrays, seed, env, version, **build)
    agent.seeds = AgentSeeds(seed)
    own = chk.declared(arrays, saved.saved_arrays, agent.saved_sizes(), COMMON_ARRAYS)
    own_state = {k: v for k, v in state.items() if k not in COMMON_STATE}
    entries = Record(agent.saved_entries()).check(chk, "state", own_state)
    _restore_common(agent, state, arrays, chk)
    agent._restore_state(chk, entries, own, env)
    if env is None:
        agent._leave()
    return agent


def saved_class(chk: Loaded, meta: dict[str, Any], base: type) -> type:
    """The registered class a save file names, refused unless it is a ``base``."""
    name = chk.text("class", meta["class"])
    try:
        cls = agent_class(name)
    except ConfigError as exc:
        raise chk.fail(str(exc)) from None
    if not (isinstance(cls, type) and issubclass(cls, base)):
        raise chk.fail(f"holds a {cls.__name__}, not a {base.__name__}")
    return cls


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


def _restore_common(agent: Any, state: dict[str, Any], arrays: dict[str, np.ndarray], chk: Loaded) -> None:
    """Put back the common state and the episode statistics, each value checked first."""
    rng = _restore_rng(state["rng"], chk)
    num_timesteps = chk.integer("state.num_timesteps", state["num_timesteps"])
    env_seeded = chk.flag("state.env_seeded", state["env_seeded"])
    ep_return = chk.number("state.ep_return", state["ep_return"])
    ep_len = chk.integer("state.ep_len", state["ep_len"])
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


def one_of(*choices: str) -> Spec:
    """A spec: one of the strings ``choices``."""

    def check(chk: Loaded, name: str, value: Any) -> str:
        if not isinstance(value, str) or value not in choices:
            raise chk.fail(f"{name!r} = {value!r:.40} is not one of {', '.join(map(repr, choices))}")
        return value

    return Custom(check)


#: a spec for an entry checked later, against the env (a saved observation)
ANY = Custom(lambda chk, name, value: value)


def restored_observation(chk: Loaded, name: str, value: Any, env: Any) -> Any:
    """A saved current observation, checked against ``env``'s observation space (``None``
    without an env or without a saved observation)."""
    if value is None or env is None:
        return None
    return chk.observation(name, value, env.observation_space)

