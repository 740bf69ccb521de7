"""Experiment files: TOML in, a validated, fully resolved :class:`ExperimentConfig` out.

The format (every table but ``[env]``, ``[agent]`` and ``[budget]`` is optional)::

    name = "cliff-sarsa"              # the run folder's name: letters, digits, - _ .
    description = "Sarsa on CliffWorld"
    seeds = [0, 1, 2]                 # or seeds = {start = 0, count = 10}

    [env]
    id = "fuzzyrl/CliffWorld-v0"      # any id registered with Gymnasium
    kwargs = {}                       # passed to gymnasium.make (max_episode_steps too)
    # wrappers = [{kind = "discretize", bins = 10}]   # Box → Discrete (experiments.env_wrappers)

    [agent]
    name = "sarsa"                    # a registered agent (q_learning, sarsa, expected_sarsa…)
    alpha = 0.5                       # float, "1/n", or a schedule table
    gamma = 1.0
    exploration = 0.1                 # float ε, "greedy", or a table, e.g.
    # exploration = {kind = "boltzmann",
    #                temperature = {kind = "exponential", start = 5.0, end = 0.1, decay = 0.999}}

    [reward]                          # the reinforcement function R
    kind = "env"                      # "env" (the world's reward) or "fuzzy"
    # fcl = "reward.fcl"              # fuzzy: an FCL file, relative to this file
    # inputs = {distance = "obs[0]"}  # fuzzy: input → obs index or expression over obs, info
    # mode = "replace"                # fuzzy: "replace" the env's reward or "add" weight × fuzzy
    # weight = 1.0                    # fuzzy, mode "add": the fuzzy part's multiplier
    # output = "reward"               # fuzzy: the FCL output variable (default: the only one)

    [budget]
    steps = 20000                     # steps and/or episodes (the first reached ends a run)
    # episodes = 500
    checkpoint_every = 5000           # steps between checkpoints (0: none); an env without
                                      # get_state()/set_state() is saved when the episode ends
    fast_path = "auto"                # "auto", true or false (the compiled loop)

    [eval]
    every = 5000                      # steps between greedy evaluations (0: only at the end)
    episodes = 5
    max_steps = 1000                  # cap per evaluation episode

    [metrics]
    window = 100                      # k of mean_return_last_k
    record = ["mean_return_last_k", "mean_length_last_k", "eval_return"]

    [plot]
    x = "timesteps"                   # or "episodes"
    y = "mean_return_last_k"
    smooth = 1                        # moving-average window over the curve points

    [sweep]                           # `fuzzyrl sweep`: the grid (every combination) × seeds
    "agent.alpha" = [0.1, 0.5]
    "agent.gamma" = [0.9, 1.0]

Every mistake raises :class:`~fuzzyrl.errors.ConfigError` with one line naming the file,
the key, the value and what is allowed.  Everything is checked when the file is read: the
env and the agent are built once, the fuzzy reward's FCL file is read and the reward
wrapper takes one step, so a mistake never surfaces after a run folder was written.

A value's path, e.g. ``agent.alpha``: the TOML table (``--set`` and a sweep point set it
there, before any check) → its section's parser → a read-only, typed section
(:class:`AgentSpec`: ``params["alpha"]``) of the checked :class:`ExperimentConfig` → the
run's task, which holds that same object (pickled as it is to a worker process or a Ray
task) → :func:`fuzzyrl.experiments.build.build_agent`, the one place a learner is made
from a config (the check when the file is read, and each run) → the learner's constructor,
which turns it into its step-size object.

A config is also bounded (:mod:`fuzzyrl.experiments.estimate`): the number of runs is
checked before the seed list or the sweep grid is expanded, then the total steps and an
upper bound of the disk are estimated; past :class:`~fuzzyrl.experiments.estimate.WorkLimits`
the config is refused unless the caller passes ``limits=None`` (the CLI's ``--yes``).
"""

from __future__ import annotations

import collections
import copy
import difflib
import inspect
import itertools
import math
import re
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any

from fuzzyrl.errors import ConfigError
from fuzzyrl.experiments.build import check_buildable
from fuzzyrl.experiments.estimate import (
    DEFAULT_WORK_LIMITS,
    Estimate,
    WorkLimits,
    check_estimate,
    check_runs,
    estimate,
)
from fuzzyrl.experiments.frozen import Frozen, freeze, thaw
from fuzzyrl.persistence.savefile import nesting_depth

TOP_KEYS = (
    "name",
    "description",
    "seeds",
    "env",
    "agent",
    "reward",
    "budget",
    "eval",
    "metrics",
    "plot",
    "sweep",
)
SECTION_KEYS: dict[str, tuple[str, ...]] = {
    "env": ("id", "kwargs", "wrappers"),
    "reward": ("kind", "fcl", "inputs", "mode", "output", "weight"),
    "budget": ("steps", "episodes", "checkpoint_every", "fast_path"),
    "eval": ("every", "episodes", "max_steps"),
    "metrics": ("window", "record", "tensorboard"),
    "plot": ("x", "y", "smooth"),
}
METRICS = ("mean_return_last_k", "mean_length_last_k", "eval_return")
X_AXES = ("timesteps", "episodes")
_NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
_SWEEP_SECTIONS = ("agent", "env", "budget", "reward", "eval", "metrics")


def _suggest(key: str, allowed: tuple[str, ...] | list[str]) -> str:
    close = difflib.get_close_matches(key, list(allowed), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


class _Checker:
    """Raises ConfigError messages prefixed with the file they came from."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, message: str) -> ConfigError:
        return ConfigError(f"{self.source}: {message}")

    def keys(self, table: Mapping[str, Any], allowed: tuple[str, ...], where: str) -> None:
        for key, value in table.items():
            if key not in allowed:
                raise self.fail(
                    f"key '{where}{key}' = {value!r} is not allowed; allowed keys"
                    f"{' in [' + where.rstrip('.') + ']' if where else ''}: {', '.join(allowed)}"
                    f"{_suggest(key, allowed)}"
                )

    def table(self, data: Mapping[str, Any], key: str, required: bool = False) -> dict[str, Any]:
        if key not in data:
            if required:
                raise self.fail(f"the table [{key}] is missing; it is required")
            return {}
        value = data[key]
        if not isinstance(value, dict):
            raise self.fail(f"'{key}' = {value!r} must be a table ([{key}] or {key} = {{...}})")
        return dict(value)

    def integer(self, key: str, value: Any, low: int) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(f"'{key}' = {value!r} is not an integer; expected an integer ≥ {low}")
        if value < low:
            raise self.fail(f"'{key}' = {value!r} is too small; expected an integer ≥ {low}")
        return value

    def string(self, key: str, value: Any, choices: tuple[str, ...] | None = None) -> str:
        if not isinstance(value, str) or not value:
            raise self.fail(f"'{key}' = {value!r} is not a non-empty string")
        if choices is not None and value not in choices:
            raise self.fail(
                f"'{key}' = {value!r} is not allowed; choose one of {', '.join(choices)}"
                f"{_suggest(value, choices)}"
            )
        return value


class _Section:
    """A checked [table]: typed, read-only attributes; ``section["key"]`` and
    ``section.get("key")`` read it as the table it came from."""

    def to_dict(self) -> dict[str, Any]:
        return {f.name: thaw(getattr(self, f.name)) for f in fields(self)}  # type: ignore[arg-type]

    def __getitem__(self, key: str) -> Any:
        table = self.to_dict()
        if key not in table:
            raise KeyError(key)
        return freeze(table[key])

    def get(self, key: str, default: Any = None) -> Any:
        try:
            return self[key]
        except KeyError:
            return default

    def __contains__(self, key: str) -> bool:
        return key in self.to_dict()


@dataclass(frozen=True)
class EnvSpec(_Section):
    """``[env]``: the Gymnasium id, the ``make`` keyword arguments and the wrappers."""

    id: str
    kwargs: Frozen = field(default_factory=Frozen)
    #: ``None``: none given (the resolved config of other runs stays as it was)
    wrappers: tuple[Frozen, ...] | None = None

    def to_dict(self) -> dict[str, Any]:
        out = {"id": self.id, "kwargs": thaw(self.kwargs)}
        if self.wrappers is not None:
            out["wrappers"] = thaw(self.wrappers)
        return out


@dataclass(frozen=True)
class AgentSpec(_Section):
    """``[agent]``: the registered learner's name and its constructor's keyword arguments,
    as written in the file (a schedule table stays a table: the learner reads it)."""

    name: str
    params: Frozen = field(default_factory=Frozen)

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, **thaw(self.params)}

    def kwargs(self) -> dict[str, Any]:
        """The learner's constructor keyword arguments (plain copies)."""
        return thaw(self.params)


@dataclass(frozen=True)
class RewardSpec(_Section):
    """``[reward]``: the world's reward, or a fuzzy reward from an FCL file."""

    kind: str = "env"
    fcl: str | None = None
    inputs: Frozen = field(default_factory=Frozen)
    mode: str = "replace"
    weight: float = 1.0
    output: str | None = None

    def to_dict(self) -> dict[str, Any]:
        if self.kind == "env":
            return {"kind": "env"}
        return super().to_dict()


@dataclass(frozen=True)
class BudgetSpec(_Section):
    """``[budget]``: the run's steps and/or episodes, the checkpoint spacing, the loop."""

    steps: int | None
    episodes: int | None
    checkpoint_every: int
    fast_path: str | bool = "auto"


@dataclass(frozen=True)
class EvalSpec(_Section):
    """``[eval]``: greedy evaluations every ``every`` steps."""

    every: int = 0
    episodes: int = 5
    max_steps: int = 1000


@dataclass(frozen=True)
class MetricsSpec(_Section):
    """``[metrics]``: the window of the running means and the columns recorded."""

    window: int = 100
    record: tuple[str, ...] = ()
    tensorboard: bool = False

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"window": self.window, "record": list(self.record)}
        if self.tensorboard:  # only when asked: the resolved config of other runs stays as it was
            out["tensorboard"] = True
        return out


@dataclass(frozen=True)
class PlotSpec(_Section):
    """``[plot]``: the curve drawn per experiment."""

    x: str = "timesteps"
    y: str = "mean_return_last_k"
    smooth: int = 1


@dataclass(frozen=True)
class ExperimentConfig:
    """A validated experiment: every default filled in, paths absolute, read-only.

    It is checked once, when the file is read (:func:`parse_config`), and then handed as it
    is to the runner and its workers (local processes and Ray pickle it; it holds only
    JSON-able values); nothing rebuilds or re-checks it.  ``sweep`` maps dotted keys
    (``"agent.alpha"``) to the values to try; ``points`` holds one checked config per grid
    point (:func:`expand_sweep`), each naming its point in ``variant``.
    """

    name: str
    description: str
    seeds: tuple[int, ...]
    env: EnvSpec
    agent: AgentSpec
    reward: RewardSpec
    budget: BudgetSpec
    eval: EvalSpec
    metrics: MetricsSpec
    plot: PlotSpec
    sweep: Frozen = field(default_factory=Frozen)
    variant: Frozen = field(default_factory=Frozen)
    source: str = ""
    #: what running it costs (set when the file is read; not part of :meth:`to_dict`)
    estimate: Estimate | None = field(default=None, compare=False)
    #: the number of observation and action values of the world (``None``: continuous), set
    #: when the config is checked (for the estimate; not part of :meth:`to_dict`)
    spaces: tuple[int | None, int | None] = field(default=(None, None), compare=False, repr=False)
    #: the checked grid points of ``sweep`` (empty without a sweep)
    points: tuple[ExperimentConfig, ...] = field(default=(), compare=False, repr=False)

    def to_dict(self) -> dict[str, Any]:
        """The resolved config as JSON-ready data (what ``experiment.json`` records)."""
        return {
            "name": self.name,
            "description": self.description,
            "seeds": list(self.seeds),
            "env": self.env.to_dict(),
            "agent": self.agent.to_dict(),
            "reward": self.reward.to_dict(),
            "budget": self.budget.to_dict(),
            "eval": self.eval.to_dict(),
            "metrics": self.metrics.to_dict(),
            "plot": self.plot.to_dict(),
            "sweep": thaw(self.sweep),
            "variant": thaw(self.variant),
        }

    @property
    def where(self) -> str:
        """Where the config came from, with its grid point (for messages)."""
        return self.source + (f" (sweep point {thaw(self.variant)})" if self.variant else "")

    @property
    def variant_slug(self) -> str:
        """A folder-safe name of the grid point, e.g. ``alpha=0.1,gamma=0.9``; see :func:`value_slug`."""
        return ",".join(f"{key.split('.')[-1]}={value_slug(value)}" for key, value in thaw(self.variant).items())


def _exact(value: Any) -> str:
    """A value's exact text (types told apart: ``1``, ``1.0``, ``true`` and ``"1"`` differ)."""
    import json

    return json.dumps(value, sort_keys=True, ensure_ascii=False, allow_nan=True)


def value_slug(value: Any) -> str:
    """A folder-safe name of one swept value, different for different values: a number or a
    boolean as Python writes it (``0.1``, ``True``); a string of letters, digits and ``_.+-``
    that does not read as a number or a boolean as itself; anything else (``obs % 12``, a
    list, a table, a long string) as a cleaned prefix plus ``~`` and 10 hex digits of the
    SHA-256 of its exact text, so two values never share a folder."""
    import hashlib

    text = str(value)
    clean = re.sub(r"[^A-Za-z0-9_.+-]", "_", text)[:40]
    if isinstance(value, bool | int) or (isinstance(value, float) and math.isfinite(value)):
        plain = len(text) <= 40
    else:
        plain = (isinstance(value, str) and clean == text and text not in ("", ".", "..", "True", "False")
                 and not _is_number(text))  # fmt: skip
    if plain:
        return clean
    return f"{clean}~{hashlib.sha256(_exact(value).encode()).hexdigest()[:10]}"


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def load_config(
    path: str | Path,
    limits: WorkLimits | None = DEFAULT_WORK_LIMITS,
    overrides: Sequence[str] = (),
    seeds: int | None = None,
) -> ExperimentConfig:
    """Read and validate an experiment file; raises ConfigError naming what is wrong.
    ``limits`` bounds the work (``None``: no bound, the CLI's ``--yes``).  ``overrides`` are
    ``KEY=VALUE`` texts (the CLI's ``--set``, see :func:`apply_overrides`) and ``seeds`` a
    seed count (``--seeds N``: seeds 0 … N−1), applied to the file's tables before any check,
    so they are typed by the same checks as the file."""
    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"{p}: no such experiment file")
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{p}: not valid TOML ({exc})") from None
    except RecursionError:
        raise ConfigError(f"{p}: nested deeper than the limit of {MAX_DEPTH} levels") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{p}: cannot be read ({exc})") from None
    _check_depth(data, str(p))
    applied = apply_overrides(data, overrides, str(p))
    if seeds is not None:
        if isinstance(seeds, bool) or not isinstance(seeds, int) or seeds < 1:
            raise ConfigError(f"{p}: --seeds {seeds!r} is not allowed; give an integer ≥ 1")
        data["seeds"] = {"start": 0, "count": seeds}
        applied.append(("--seeds", "seeds", str(seeds)))
    try:
        return parse_config(data, source=str(p), base_dir=p.resolve().parent, limits=limits)
    except ConfigError as exc:
        raise _name_override(exc, applied, str(p)) from None


#: the deepest nesting a config may have (tables and arrays), so that every later step — the
#: resolved copy in ``experiment.json`` included — reads it back within ``LoadLimits.json_depth``
MAX_DEPTH = 16


def _check_depth(data: Any, source: str) -> None:
    if nesting_depth(data, MAX_DEPTH) > MAX_DEPTH:
        raise ConfigError(f"{source}: nested deeper than the limit of {MAX_DEPTH} levels of tables and arrays")


def parse_value(text: str) -> Any:
    """A ``--set`` value: a TOML value (``20000``, ``0.1``, ``true``, ``"x"``, ``[1, 2]``,
    ``{kind = "linear", …}``), else the text itself as a string (``--set agent.name=sarsa``)."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except (tomllib.TOMLDecodeError, RecursionError):
        if text[:1] in ("[", "{", '"', "'") or "\n" in text:
            raise ConfigError(f"{text!r} is not a TOML value") from None
        return text


def apply_overrides(data: dict[str, Any], overrides: Sequence[str], source: str) -> list[tuple[str, str, str]]:
    """Set each ``KEY=VALUE`` of ``overrides`` in ``data`` (``KEY`` dotted:
    ``budget.steps``, ``env.kwargs.is_slippery``; ``VALUE`` by :func:`parse_value`); returns
    ``(option, key, value text)`` per override for the error messages."""
    applied = []
    for item in overrides:
        key, eq, text = item.partition("=")
        key = key.strip()
        where = f"{source}: --set {item}"
        parts = key.split(".")
        if not eq or not key or any(not p for p in parts):
            raise ConfigError(f"{where}: expected KEY=VALUE with a dotted KEY, e.g. --set budget.steps=20000")
        try:
            value = parse_value(text.strip())
        except ConfigError as exc:
            raise ConfigError(f"{where}: {exc}") from None
        node = data
        for i, part in enumerate(parts[:-1]):
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise ConfigError(f"{where}: '{'.'.join(parts[: i + 1])}' is not a table")
        node[parts[-1]] = value
        _check_depth(data, where)
        applied.append((f"--set {key}", key, text.strip()))
    return applied


def _name_override(exc: ConfigError, applied: list[tuple[str, str, str]], source: str) -> ConfigError:
    """The error, naming the ``--set`` (or ``--seeds``) it came from when it names its key."""
    msg = str(exc)
    for option, key, text in reversed(applied):
        last = key.split(".")[-1]
        if f"'{key}" in msg or f"{key} " in msg or re.search(rf"\b{re.escape(last)}\b", msg):
            body = msg[len(source) + 2 :] if msg.startswith(source + ": ") else msg
            return ConfigError(f"{source}: {option}={text}: {body}")
    return exc


def parse_config(
    data: Mapping[str, Any],
    source: str = "<config>",
    base_dir: Path | None = None,
    limits: WorkLimits | None = DEFAULT_WORK_LIMITS,
) -> ExperimentConfig:
    """Validate a parsed TOML document; see the module docstring for the format."""
    chk = _Checker(source)
    base = base_dir or Path.cwd()
    _check_depth(data, source)
    chk.keys(data, TOP_KEYS, "")
    if "name" not in data:
        raise chk.fail(
            "the key 'name' is missing; give the experiment a name (letters, digits, - _ .)"
        )
    name = chk.string("name", data["name"])
    if not _NAME_RE.match(name):
        raise chk.fail(f"'name' = {name!r} is not allowed; use letters, digits, '-', '_' and '.'")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise chk.fail(f"'description' = {description!r} is not a string")
    sweep = _sweep(chk, chk.table(data, "sweep"))
    points = math.prod(len(v) for v in sweep.values())
    raw_seeds = data.get("seeds", [0])
    key = "'seeds.count'" if isinstance(raw_seeds, dict) else "'seeds'"
    check_runs(points, _seed_count(chk, raw_seeds), limits, source, key if points == 1 else f"[sweep] × {key}")
    head = {"name": name, "description": description, "seeds": tuple(_seeds(chk, raw_seeds)), "source": source}
    cfg = _tables(chk, data, base, head, Frozen(sweep), Frozen())
    size, spaces = check_buildable(cfg)
    grid = _grid(data, base, head, sweep)
    cfg = replace(cfg, spaces=spaces, points=grid, estimate=estimate(list(grid) or [replace(cfg, spaces=spaces)], size))
    check_estimate(cfg.estimate, limits, source)  # type: ignore[arg-type]
    return cfg


def _tables(
    chk: _Checker, data: Mapping[str, Any], base: Path, head: dict[str, Any], sweep: Frozen, variant: Frozen
) -> ExperimentConfig:
    """The config's tables, each checked by its parser (the one path the file and every
    grid point take)."""
    return ExperimentConfig(
        env=_env(chk, chk.table(data, "env", required=True), base),
        agent=_agent(chk, chk.table(data, "agent", required=True), base),
        reward=_reward(chk, chk.table(data, "reward"), base),
        budget=_budget(chk, chk.table(data, "budget", required=True)),
        eval=_eval(chk, chk.table(data, "eval")),
        metrics=_metrics(chk, chk.table(data, "metrics")),
        plot=_plot(chk, chk.table(data, "plot")),
        sweep=sweep,
        variant=variant,
        **head,
    )


def _grid(
    data: Mapping[str, Any], base: Path, head: dict[str, Any], sweep: dict[str, list[Any]]
) -> tuple[ExperimentConfig, ...]:
    """One checked config per grid point of ``sweep``: the file's tables with the point's
    values set, read by the same parsers as the file (a swept value outside its range is
    reported with its grid point) and built once (:func:`check_buildable`)."""
    if not sweep:
        return ()
    keys = list(sweep)
    out = []
    for combo in itertools.product(*(sweep[k] for k in keys)):
        point = dict(zip(keys, combo, strict=True))
        raw = copy.deepcopy({k: v for k, v in data.items() if k != "sweep"})
        for key, value in point.items():
            _set_dotted(raw, key, copy.deepcopy(value))
        chk = _Checker(f"{head['source']} (sweep point {point})")
        variant = _tables(chk, raw, base, head, Frozen(), Frozen(point))
        _, spaces = check_buildable(variant)
        out.append(replace(variant, spaces=spaces))
    return tuple(out)


def _seed_count(chk: _Checker, value: Any) -> int:
    """How many seeds ``seeds`` names, without building the list."""
    if isinstance(value, dict):
        chk.keys(value, ("start", "count"), "seeds.")
        return chk.integer("seeds.count", value.get("count", 1), 1)
    return len(value) if isinstance(value, list) else 1


def _seeds(chk: _Checker, value: Any) -> list[int]:
    if isinstance(value, dict):
        chk.keys(value, ("start", "count"), "seeds.")
        start = chk.integer("seeds.start", value.get("start", 0), 0)
        count = chk.integer("seeds.count", value.get("count", 1), 1)
        return list(range(start, start + count))
    if not isinstance(value, list):
        raise chk.fail(
            f"'seeds' = {value!r} must be a list of non-negative integers or {{start, count}}"
        )
    if not value:
        raise chk.fail("'seeds' = [] is empty; give at least one non-negative integer seed")
    seeds = [chk.integer(f"seeds[{i}]", s, 0) for i, s in enumerate(value)]
    dup = sorted(s for s, n in collections.Counter(seeds).items() if n > 1)
    if dup:
        raise chk.fail(f"'seeds' = {value!r} repeats {dup}; each seed may appear once")
    return seeds


def _env(chk: _Checker, t: dict[str, Any], base: Path | None = None) -> EnvSpec:
    chk.keys(t, SECTION_KEYS["env"], "env.")
    if "id" not in t:
        raise chk.fail("the key 'env.id' is missing; e.g. id = \"fuzzyrl/CliffWorld-v0\"")
    kwargs = t.get("kwargs", {})
    if not isinstance(kwargs, dict):
        raise chk.fail(f"'env.kwargs' = {kwargs!r} must be a table")
    env_id = chk.string("env.id", t["id"])
    check_env_kwargs(chk, env_id, kwargs)
    wrappers = None
    if "wrappers" in t:  # only when given: the resolved config of other runs stays as it was
        from fuzzyrl.experiments.env_wrappers import check_wrappers

        wrappers = freeze(check_wrappers(chk, t["wrappers"], base or Path.cwd()))
    return EnvSpec(env_id, Frozen(kwargs), wrappers)


_SIMPLE = (bool, int, float, str)


def _accepts(expected: tuple[type, ...], value: Any) -> bool:
    """Whether a TOML value fits the types ``expected`` (a bool is not a number, an int is a float)."""
    for t in expected:
        if t is bool and isinstance(value, bool):
            return True
        if t is int and isinstance(value, int) and not isinstance(value, bool):
            return True
        if t is float and isinstance(value, int | float) and not isinstance(value, bool):
            return True
        if t is str and isinstance(value, str):
            return True
    return False


def _expected_types(hint: Any, default: Any) -> tuple[type, ...] | None:
    """The simple types a parameter takes, from its annotation (``X | None`` too) or, when it
    has none, from its default value; ``None`` when neither says (the value is not checked)."""
    import types
    import typing

    if hint is not None and hint is not inspect.Parameter.empty:
        members = typing.get_args(hint) if typing.get_origin(hint) in (typing.Union, types.UnionType) else (hint,)
        members = tuple(m for m in members if m is not type(None))
        if members and all(m in _SIMPLE for m in members):
            return members
        return None
    if isinstance(default, _SIMPLE):
        return (type(default),)
    return None


def _env_parameters(env_id: str) -> tuple[dict[str, tuple[type, ...] | None], bool] | None:
    """``({name: the simple types it takes or None}, takes **kwargs)`` of what
    ``gymnasium.make(env_id, ...)`` passes on: its own keywords and the env constructor's;
    ``None`` when the id or its constructor cannot be looked up (building it reports that)."""
    import typing

    import gymnasium
    from gymnasium.envs.registration import load_env_creator

    import fuzzyrl  # noqa: F401  (registers the worlds)
    from fuzzyrl.envs.registration import NAMESPACE

    for cand in (env_id, f"{NAMESPACE}/{env_id}"):
        if cand in gymnasium.registry:
            spec = gymnasium.registry[cand]
            break
    else:
        return None
    try:
        creator: Any = load_env_creator(spec.entry_point) if isinstance(spec.entry_point, str) else spec.entry_point
        target = getattr(creator, "__init__") if isinstance(creator, type) else creator  # noqa: B009
        sig = inspect.signature(target)
    except (ImportError, AttributeError, ValueError, TypeError, gymnasium.error.Error):
        return None
    try:
        hints = typing.get_type_hints(target)
    except Exception:  # unresolvable annotations: fall back to the defaults' types
        hints = {}
    params: dict[str, tuple[type, ...] | None] = {}
    var_kw = False
    for name, par in sig.parameters.items():
        if name == "self" or par.kind in (inspect.Parameter.POSITIONAL_ONLY, inspect.Parameter.VAR_POSITIONAL):
            continue
        if par.kind is inspect.Parameter.VAR_KEYWORD:
            var_kw = True
            continue
        params[name] = _expected_types(hints.get(name, par.annotation), par.default)
    make_sig = inspect.signature(gymnasium.make)
    make_hints = typing.get_type_hints(gymnasium.make)
    for name, par in make_sig.parameters.items():
        if name != "id" and par.kind is not inspect.Parameter.VAR_KEYWORD:
            params.setdefault(name, _expected_types(make_hints.get(name), par.default))
    params.setdefault("render_mode", (str,))
    return params, var_kw


def check_env_kwargs(chk: _Checker, env_id: str, kwargs: Mapping[str, Any]) -> None:
    """Refuse an ``env.kwargs`` entry the env's constructor (or ``gymnasium.make``) does not
    take, with a did-you-mean, and a value of the wrong type for its annotation or default
    (a string is not a boolean: ``is_slippery = "false"`` would be true)."""
    found = _env_parameters(env_id)
    if found is None:
        return
    params, var_kw = found
    for key, value in kwargs.items():
        if key not in params:
            if var_kw:
                continue
            raise chk.fail(
                f"'env.kwargs.{key}' = {value!r} is not a parameter of {env_id}; it takes "
                f"{', '.join(sorted(params))}{_suggest(key, sorted(params))}"
            )
        expected = params[key]
        if expected is not None and not _accepts(expected, value):
            raise chk.fail(f"'env.kwargs.{key}' = {value!r} is not {_type_names(expected)}")


def agent_keys(agent_name: str) -> tuple[str, ...]:
    """The keys an [agent] table may hold for ``agent_name``: its constructor's parameters."""
    from fuzzyrl.agents.registry import agent_class

    cls = agent_class(agent_name)
    skip = {"self", "env", "seed", "n_states", "n_actions"}
    named = (inspect.Parameter.POSITIONAL_OR_KEYWORD, inspect.Parameter.KEYWORD_ONLY)
    params = [n for n, p in inspect.signature(cls).parameters.items() if n not in skip and p.kind in named]
    return ("name", *params)


def _check_agent_types(chk: _Checker, name: str, t: Mapping[str, Any]) -> None:
    """Each [agent] value against the learner constructor's annotation when it names only
    booleans, integers, numbers or strings (``bias = "false"`` is not a boolean)."""
    import typing

    from fuzzyrl.agents.registry import agent_class

    cls: Any = agent_class(name)
    try:
        hints = typing.get_type_hints(cls.__init__)
    except Exception:  # unresolvable annotations: the constructor's own checks remain
        return
    params = inspect.signature(cls).parameters
    for key, value in t.items():
        if key == "name" or key not in params:
            continue
        expected = _expected_types(hints.get(key), inspect.Parameter.empty)
        if expected is not None and not _accepts(expected, value):
            raise chk.fail(f"'agent.{key}' = {value!r} is not {_type_names(expected)}")


def _type_names(expected: tuple[type, ...]) -> str:
    names = {bool: "a boolean (true/false)", int: "an integer", float: "a number", str: "a string"}
    return " or ".join(names[t] for t in expected)


def _agent(chk: _Checker, t: dict[str, Any], base: Path) -> AgentSpec:
    import fuzzyrl.agents  # noqa: F401  (registers the agents)
    from fuzzyrl.agents.registry import AGENTS

    if "name" not in t:
        raise chk.fail(
            f"the key 'agent.name' is missing; registered agents: {', '.join(sorted(AGENTS))}"
        )
    name = chk.string("agent.name", t["name"], tuple(sorted(AGENTS)))
    chk.keys(t, agent_keys(name), "agent.")
    _check_agent_types(chk, name, t)
    params = {k: v for k, v in t.items() if k != "name"}
    system = params.get("system")
    if isinstance(system, str) and system.endswith((".fcl", ".fll")):  # a rule base file, relative to the config
        path = Path(system) if Path(system).is_absolute() else base / system
        if not path.is_file():
            raise chk.fail(f"'agent.system' = {system!r}: no such FCL file ({path})")
        params["system"] = str(path.resolve())
    return AgentSpec(name, Frozen(params))


def _reward(chk: _Checker, t: dict[str, Any], base: Path) -> RewardSpec:
    chk.keys(t, SECTION_KEYS["reward"], "reward.")
    kind = chk.string("reward.kind", t.get("kind", "env"), ("env", "fuzzy"))
    if kind == "env":
        extra = sorted(set(t) - {"kind"})
        if extra:
            raise chk.fail(f"'reward.{extra[0]}' is only allowed with reward.kind = \"fuzzy\"")
        return RewardSpec()
    if "fcl" not in t:
        raise chk.fail("the key 'reward.fcl' is missing; a fuzzy reward needs an FCL file")
    fcl = Path(chk.string("reward.fcl", t["fcl"]))
    fcl = fcl if fcl.is_absolute() else (base / fcl)
    if not fcl.is_file():
        raise chk.fail(f"'reward.fcl' = {t['fcl']!r}: no such FCL file ({fcl})")
    inputs = t.get("inputs", {})
    if not isinstance(inputs, dict) or not inputs:
        raise chk.fail(
            f"'reward.inputs' = {inputs!r} must be a non-empty table of "
            'variable = index or "expression"'
        )
    from fuzzyrl.experiments.expressions import compile_expression

    for var, expr in inputs.items():
        if isinstance(expr, bool) or not isinstance(expr, int | str):
            raise chk.fail(
                f"'reward.inputs.{var}' = {expr!r} must be an obs index or an expression string"
            )
        if isinstance(expr, str):
            try:
                compile_expression(expr)
            except ConfigError as exc:
                raise chk.fail(f"'reward.inputs.{var}' = {expr!r}: {exc}") from None
    mode = chk.string("reward.mode", t.get("mode", "replace"), ("replace", "add"))
    weight = t.get("weight", 1.0)
    if isinstance(weight, bool) or not isinstance(weight, int | float):
        raise chk.fail(f"'reward.weight' = {weight!r} is not a number")
    output = t.get("output")
    if output is not None:
        chk.string("reward.output", output)
    return RewardSpec("fuzzy", str(fcl.resolve()), Frozen(inputs), mode, float(weight), output)


def _budget(chk: _Checker, t: dict[str, Any]) -> BudgetSpec:
    chk.keys(t, SECTION_KEYS["budget"], "budget.")
    if "steps" not in t and "episodes" not in t:
        raise chk.fail("[budget] needs 'steps' or 'episodes' (or both); neither is given")
    steps = None if "steps" not in t else chk.integer("budget.steps", t["steps"], 1)
    episodes = None if "episodes" not in t else chk.integer("budget.episodes", t["episodes"], 1)
    default_every = min(steps, 10_000) if steps is not None else 10_000
    every = chk.integer("budget.checkpoint_every", t.get("checkpoint_every", default_every), 0)  # 0: none
    fast = t.get("fast_path", "auto")
    if fast not in ("auto", True, False):
        raise chk.fail(f"'budget.fast_path' = {fast!r} is not allowed; use \"auto\", true or false")
    return BudgetSpec(steps, episodes, every, fast)


def _eval(chk: _Checker, t: dict[str, Any]) -> EvalSpec:
    chk.keys(t, SECTION_KEYS["eval"], "eval.")
    return EvalSpec(
        every=chk.integer("eval.every", t.get("every", 0), 0),
        episodes=chk.integer("eval.episodes", t.get("episodes", 5), 1),
        max_steps=chk.integer("eval.max_steps", t.get("max_steps", 1000), 1),
    )


def _metrics(chk: _Checker, t: dict[str, Any]) -> MetricsSpec:
    chk.keys(t, SECTION_KEYS["metrics"], "metrics.")
    record = t.get("record", list(METRICS))
    if not isinstance(record, list) or not record:
        raise chk.fail(
            f"'metrics.record' = {record!r} must be a non-empty list drawn from "
            f"{', '.join(METRICS)}"
        )
    for i, m in enumerate(record):
        chk.string(f"metrics.record[{i}]", m, METRICS)
    tensorboard = t.get("tensorboard", False)
    if not isinstance(tensorboard, bool):
        raise chk.fail(f"'metrics.tensorboard' = {tensorboard!r} must be true or false")
    return MetricsSpec(chk.integer("metrics.window", t.get("window", 100), 1), tuple(record), tensorboard)


def _plot(chk: _Checker, t: dict[str, Any]) -> PlotSpec:
    chk.keys(t, SECTION_KEYS["plot"], "plot.")
    return PlotSpec(
        x=chk.string("plot.x", t.get("x", "timesteps"), X_AXES),
        y=chk.string("plot.y", t.get("y", "mean_return_last_k"), METRICS),
        smooth=chk.integer("plot.smooth", t.get("smooth", 1), 1),
    )


def _sweep(chk: _Checker, t: dict[str, Any]) -> dict[str, list[Any]]:
    out: dict[str, list[Any]] = {}
    for key, values in t.items():
        section, _, rest = key.partition(".")
        if section not in _SWEEP_SECTIONS or not rest:
            raise chk.fail(
                f"sweep key {key!r} is not allowed; use 'SECTION.KEY' with SECTION one of "
                f'{", ".join(_SWEEP_SECTIONS)} (e.g. "agent.alpha")'
            )
        if not isinstance(values, list) or not values:
            raise chk.fail(f"sweep '{key}' = {values!r} must be a non-empty list of values")
        exact = [_exact(v) for v in values]
        dup = [v for v, e in zip(values, exact, strict=True) if exact.count(e) > 1]
        if dup:
            raise chk.fail(f"sweep '{key}' = {values!r} repeats {dup[0]!r}; each value may appear once")
        out[key] = list(values)
    return out


def _set_dotted(data: dict[str, Any], key: str, value: Any) -> None:
    parts = key.split(".")
    node = data
    for part in parts[:-1]:
        node = node.setdefault(part, {})
        if not isinstance(node, dict):
            raise ConfigError(f"sweep key {key!r}: {part!r} is not a table")
    node[parts[-1]] = value


def expand_sweep(cfg: ExperimentConfig) -> list[ExperimentConfig]:
    """One config per grid point of ``cfg.sweep`` (just ``cfg`` when there is no sweep),
    each checked when the file was read."""
    return list(cfg.points) if cfg.sweep else [cfg]


# --------------------------------------------------------------------------- writing TOML
_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


_ESCAPES = {'"': '\\"', "\\": "\\\\", "\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f", "\r": "\\r"}


def _toml_string(text: str) -> str:
    """A TOML basic string: quotes, backslashes and control characters (U+0000–U+001F, U+007F)
    escaped, everything else as it is."""
    out = []
    for ch in text:
        if ch in _ESCAPES:
            out.append(_ESCAPES[ch])
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04X}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def _toml_key(key: str) -> str:
    return key if _BARE_KEY.match(key) else _toml_string(key)


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return _toml_string(value)
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, Mapping):
        items = [f"{_toml_key(str(k))} = {_toml_value(v)}" for k, v in value.items() if v is not None]
        return "{" + ", ".join(items) + "}"
    raise ConfigError(f"{value!r} cannot be written as TOML")


def to_toml(cfg: ExperimentConfig) -> str:
    """The resolved config as an experiment file (``fuzzyrl run --dry-run`` prints it; read
    back it gives the same config).  Keys whose value is unset (``None``) are left out."""
    data = cfg.to_dict()
    data.pop("variant")
    lines = []
    for key, value in data.items():
        if not isinstance(value, dict) and value is not None:
            lines.append(f"{_toml_key(key)} = {_toml_value(value)}")
    for key, value in data.items():
        if isinstance(value, dict) and (value or key in ("env", "agent", "budget")):
            lines.append(f"\n[{key}]")
            lines += [f"{_toml_key(k)} = {_toml_value(v)}" for k, v in value.items() if v is not None]
    return "\n".join(lines) + "\n"
