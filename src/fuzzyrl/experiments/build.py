"""Building what an experiment config names: its env (with the fuzzy reward wrapper), its
learner, and the options ``learn()`` is driven with.

:func:`check_buildable` builds them once when a config is read
(:func:`fuzzyrl.experiments.config.parse_config`), so a mistake — an unknown env id, a bad
env or agent parameter, a learner given a world it cannot handle (checked against the
learner's :attr:`~fuzzyrl.agents.contract.Learner.accepts` before it is built), a fuzzy
reward whose FCL file does not fit — is reported with the key it came from, never inside a
worker.  The runner (:mod:`fuzzyrl.experiments.runner`) builds the same way for every run.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from fuzzyrl.errors import ConfigError, FuzzyRLError
from fuzzyrl.experiments.estimate import agent_bytes
from fuzzyrl.experiments.frozen import thaw
from fuzzyrl.persistence.savefile import DEFAULT_LIMITS

if TYPE_CHECKING:
    from fuzzyrl.experiments.config import ExperimentConfig, RewardSpec


def build_env(cfg: ExperimentConfig, with_reward: bool = True) -> Any:
    """The training env of ``cfg``: the fuzzy reward wrapper when configured, then the
    ``env.wrappers``, and :class:`~fuzzyrl.persistence.gym_checkpoint.EpisodeStart` around an
    env that can only be checkpointed between episodes."""
    import fuzzyrl
    from fuzzyrl.experiments.env_wrappers import apply_wrappers
    from fuzzyrl.persistence.gym_checkpoint import EpisodeStart, needs_episode_start

    env = fuzzyrl.make(cfg.env.id, **thaw(cfg.env.kwargs))
    if with_reward and cfg.reward.kind == "fuzzy":
        env = _fuzzy_reward(env, cfg.reward)  # inside the wrappers: it reads the env's own observation
    env = apply_wrappers(env, thaw(cfg.env.wrappers or ()))
    return EpisodeStart(env) if needs_episode_start(env) else env  # checkpoints between episodes


def _fuzzy_reward(env: Any, reward: RewardSpec) -> Any:
    """Wrap ``env`` with ``fuzzyrl.rewards.FuzzyRewardWrapper`` over the FCL system; the
    FCL file's inputs must be exactly the keys of ``reward.inputs``."""
    from fuzzyrl.experiments.expressions import compile_expression
    from fuzzyrl.fuzzy.fll import read_system_file
    from fuzzyrl.rewards import FuzzyRewardWrapper

    fcl = str(reward.fcl)
    system = read_system_file(Path(fcl))  # an .fll file is read as FLL
    if isinstance(system, dict):
        if len(system) != 1:
            raise ConfigError(
                f"reward.fcl = {fcl!r} holds {len(system)} function blocks; "
                "use a file with one"
            )
        system = next(iter(system.values()))
    spec = reward.inputs
    missing = [n for n in system.input_names if n not in spec]
    unknown = [k for k in spec if k not in system.input_names]
    if missing or unknown:
        raise ConfigError(
            f"reward.inputs names {sorted(spec)}; the FCL file {fcl} has the inputs "
            f"{list(system.input_names)}" + (f" (missing: {', '.join(missing)})" if missing else "")
        )
    exprs = {k: compile_expression(v if isinstance(v, str) else f"obs[{int(v)}]") for k, v in spec.items()}

    def features(obs: Any, info: Any = None) -> dict[str, Any]:
        o = np.asarray(obs)
        values = {}
        for k, f in exprs.items():
            try:
                values[k] = f(o, info)
            except ConfigError as exc:
                raise ConfigError(f"reward.inputs.{k}: {exc}") from None
        return values

    kwargs: dict[str, Any] = {"mode": reward.mode, "weight": reward.weight, "source": Path(fcl).name}
    if reward.output is not None:
        kwargs["output"] = reward.output
    return FuzzyRewardWrapper(env, system, features=features, **kwargs)


def build_agent(cfg: ExperimentConfig, env: Any, seed: int) -> Any:
    """A fresh agent of ``cfg`` on ``env`` seeded with ``seed``: the one place a config's
    [agent] table becomes a learner (the config check, a run and a resumed run all come
    here)."""
    from fuzzyrl.agents.registry import make_agent

    return make_agent(cfg.agent.name, env, seed=seed, **cfg.agent.kwargs())


def learn_options(agent: Any, cfg: ExperimentConfig) -> dict[str, Any]:
    """``learn()``'s ``fast_path`` for learners that have a compiled world loop (declared in
    :mod:`fuzzyrl.training.loops`; fuzzy Q-learning's until it registers there);
    ``budget.fast_path = true/false`` with any other learner is a ConfigError."""
    from fuzzyrl.training import loops
    from fuzzyrl.training.interaction import CompiledLoopAgent

    value = cfg.budget["fast_path"]
    if loops.has_world_loop(agent) or isinstance(agent, CompiledLoopAgent):
        return {"fast_path": None if value == "auto" else bool(value)}
    if value != "auto":
        raise ConfigError(
            f"'budget.fast_path' = {str(value).lower()}: {type(agent).__name__} has no compiled loop; "
            'leave it "auto"'
        )
    return {}


def check_world(cfg: ExperimentConfig, env: Any, where: str) -> None:
    """Refuse a learner given a world it cannot handle, naming the learner, the space and
    what the learner accepts (before the learner is built)."""
    from fuzzyrl.agents.registry import agent_class

    name = cfg.agent.name
    cls: Any = agent_class(name)
    check = getattr(cls, "check_spaces", None)
    if check is not None:
        try:
            check(env.observation_space, env.action_space,
                  f"{where}: [agent] name = {name!r} with env.id = {cfg.env.id!r}")  # fmt: skip
        except ConfigError as exc:
            from gymnasium import spaces

            refusal = getattr(cls, "_space_refusal", None)
            if not isinstance(env.observation_space, spaces.Box) or refusal is None or (
                refusal(spaces.Discrete(2), env.action_space) is not None  # a Discrete state would not do either
            ):
                raise
            raise ConfigError(f'{exc}; to discretise the Box, add [[env.wrappers]] kind = "discretize" with '
                              "bins (or kind = \"fuzzy_partition\" with an FCL file)") from None  # fmt: skip


def check_buildable(cfg: ExperimentConfig) -> tuple[int, tuple[int | None, int | None]]:
    """Build the env and the agent once, so a bad env id, env kwarg or agent parameter is
    reported now, with the key it came from, rather than inside a worker; with a fuzzy
    reward also read the FCL file and take one step through the reward wrapper (inputs,
    output, weight).  Returns the agent's array bytes (for the disk estimate) and the number
    of observation and action values of the world (``None``: continuous)."""
    where = cfg.where
    try:
        env = build_env(cfg, with_reward=False)
    except FuzzyRLError as exc:
        raise ConfigError(f"{where}: env.id = {cfg.env.id!r}: {exc}") from None
    except Exception as exc:  # gymnasium raises TypeError etc. for bad kwargs
        raise ConfigError(
            f"{where}: env = {cfg.env.to_dict()!r} cannot be built: {type(exc).__name__}: {exc}"
        ) from None
    spaces = (space_cells(env.observation_space), space_cells(env.action_space))
    try:
        check_world(cfg, env, where)
        size = _agent_size(cfg, env, where)
    finally:
        env.close()
    if cfg.reward.kind == "fuzzy":
        _check_reward(cfg, where)
    return size, spaces


def space_cells(space: Any) -> int | None:
    """The number of values of a finite space (Discrete, MultiDiscrete, MultiBinary, a Tuple of
    those); ``None`` for a continuous one."""
    from gymnasium import spaces

    if isinstance(space, spaces.Discrete):
        return int(space.n)
    if isinstance(space, spaces.MultiDiscrete):
        return int(np.prod(np.asarray(space.nvec, dtype=object)))
    if isinstance(space, spaces.MultiBinary):
        return 2 ** int(np.prod(space.shape))
    if isinstance(space, spaces.Tuple):
        sizes = [space_cells(s) for s in space.spaces]
        return None if any(n is None for n in sizes) else int(np.prod(np.asarray(sizes, dtype=object)))
    return None


def check_table_size(env: Any, where: str, cells: int = DEFAULT_LIMITS.cells) -> None:
    """Refuse a world whose state-action table (observation values × action values) is over
    ``cells`` entries, before any learner allocates it: the limit is the one a checkpoint's
    tables are read back with (``LoadLimits.cells``), so every run the config check accepts
    can be resumed."""
    n_s, n_a = space_cells(env.observation_space), space_cells(env.action_space)
    if n_s is not None and n_a is not None and n_s * n_a > cells:
        raise ConfigError(
            f"{where}: the world's table would hold {n_s:,} states × {n_a:,} actions = {n_s * n_a:,} entries, "
            f"over the limit of {cells:,} entries a checkpoint may hold (LoadLimits.cells)"
        )


def check_agent_arrays(agent: Any, where: str, cells: int = DEFAULT_LIMITS.cells) -> None:
    """Refuse a learner holding an array of more than ``cells`` entries (its checkpoints could
    not be read back; see :func:`check_table_size`)."""
    for name, value in vars(agent).items():
        if isinstance(value, np.ndarray) and value.size > cells:
            raise ConfigError(
                f"{where}: the learner's {name} holds {value.size:,} entries {value.shape}, over the limit of "
                f"{cells:,} entries a checkpoint may hold (LoadLimits.cells)"
            )


def _agent_size(cfg: ExperimentConfig, env: Any, where: str) -> int:
    """Build the agent once (its parameters and ``budget.fast_path`` checked); its array bytes."""
    check_table_size(env, f"{where}: [agent] name = {cfg.agent.name!r} on env.id = {cfg.env.id!r}")
    try:
        agent = build_agent(cfg, env, seed=cfg.seeds[0])
        learn_options(agent, cfg)
    except FuzzyRLError as exc:
        raise ConfigError(f"{where}: [agent] {cfg.agent.to_dict()!r}: {exc}") from None
    except Exception as exc:  # a learner's own check that is not a FuzzyRLError: still one line
        raise ConfigError(f"{where}: [agent] {cfg.agent.to_dict()!r}: {type(exc).__name__}: {exc}") from None
    check_agent_arrays(agent, f"{where}: [agent] name = {cfg.agent.name!r}")
    return agent_bytes(agent)


def _check_reward(cfg: ExperimentConfig, where: str) -> None:
    """Build the fuzzy reward wrapper and take one step with it (a seeded random action)."""
    try:
        env = build_env(cfg)
    except FuzzyRLError as exc:
        raise ConfigError(f"{where}: [reward]: {exc}") from None
    except Exception as exc:  # still one line
        raise ConfigError(f"{where}: [reward]: {type(exc).__name__}: {exc}") from None
    try:
        env.action_space.seed(0)
        env.reset(seed=0)
        env.step(env.action_space.sample())
    except FuzzyRLError as exc:
        raise ConfigError(f"{where}: [reward] at the first step: {exc}") from None
    except Exception as exc:  # still one line
        raise ConfigError(f"{where}: [reward] at the first step: {type(exc).__name__}: {exc}") from None
    finally:
        env.close()
