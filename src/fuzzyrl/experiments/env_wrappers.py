"""``[env] wrappers = [...]`` of an experiment file: observation wrappers put around the env,
in the order listed (:mod:`fuzzyrl.envs.wrappers`)::

    [env]
    id = "CartPole-v1"
    wrappers = [{kind = "discretize", bins = [6, 6, 12, 12],
                 low = [-2.4, -3.0, -0.21, -3.5], high = [2.4, 3.0, 0.21, 3.5]}]
    # or: wrappers = [{kind = "fuzzy_partition", fcl = "partition.fcl"}]

``discretize``: ``bins`` (an integer or one per observation dimension), optional ``low`` and
``high`` (one number per dimension; default: the observation space's bounds, which must then
be finite).  ``fuzzy_partition``: ``fcl``, an FCL file (relative to the experiment file) whose
inputs, in order, read the observation's dimensions.

A fuzzy reward (``[reward] kind = "fuzzy"``) sits inside these wrappers: its inputs read the
env's own observation, not the discretised state.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from fuzzyrl.errors import ConfigError

KINDS: dict[str, tuple[str, ...]] = {
    "discretize": ("kind", "bins", "low", "high"),
    "fuzzy_partition": ("kind", "fcl"),
}


def check_wrappers(chk: Any, value: Any, base: Path) -> list[dict[str, Any]]:
    """The validated ``env.wrappers`` list (``chk``: the config module's checker; FCL paths
    made absolute).  Each entry's values are checked against the env when it is built."""
    if not isinstance(value, list):
        raise chk.fail(f"'env.wrappers' = {value!r} must be a list of tables, e.g. "
                       '[{kind = "discretize", bins = 10}]')  # fmt: skip
    out = []
    for i, spec in enumerate(value):
        where = f"env.wrappers[{i}]"
        if not isinstance(spec, dict):
            raise chk.fail(f"'{where}' = {spec!r} must be a table, e.g. {{kind = \"discretize\", bins = 10}}")
        if "kind" not in spec:
            raise chk.fail(f"the key '{where}.kind' is missing; choose one of {', '.join(KINDS)}")
        kind = chk.string(f"{where}.kind", spec["kind"], tuple(KINDS))
        chk.keys(spec, KINDS[kind], f"{where}.")
        entry = dict(spec)
        if kind == "discretize":
            if "bins" not in spec:
                raise chk.fail(f"the key '{where}.bins' is missing; give an integer or one per observation dimension")
            bins = spec["bins"]
            items = bins if isinstance(bins, list) else [bins]
            if not items or any(isinstance(b, bool) or not isinstance(b, int) or b < 1 for b in items):
                raise chk.fail(f"'{where}.bins' = {bins!r} must be an integer ≥ 1 or a list of them")
            for key in ("low", "high"):
                if key in spec:
                    bound = spec[key]
                    if not isinstance(bound, list) or not bound or any(
                        isinstance(x, bool) or not isinstance(x, int | float) for x in bound
                    ):
                        raise chk.fail(f"'{where}.{key}' = {bound!r} must be a list of numbers (one per dimension)")
        else:
            if "fcl" not in spec:
                raise chk.fail(f"the key '{where}.fcl' is missing; a fuzzy partition needs an FCL file")
            fcl = Path(chk.string(f"{where}.fcl", spec["fcl"]))
            fcl = fcl if fcl.is_absolute() else base / fcl
            if not fcl.is_file():
                raise chk.fail(f"'{where}.fcl' = {spec['fcl']!r}: no such FCL file ({fcl})")
            entry["fcl"] = str(fcl.resolve())
        out.append(entry)
    return out


def apply_wrappers(env: Any, specs: list[dict[str, Any]]) -> Any:
    """``env`` inside the wrappers ``specs`` names (innermost first); a value that does not
    fit the env is a ConfigError naming the entry."""
    from fuzzyrl.envs.wrappers import DiscretizeObservation, FuzzyPartitionObservation

    for i, spec in enumerate(specs):
        try:
            if spec["kind"] == "discretize":
                env = DiscretizeObservation(env, spec["bins"], spec.get("low"), spec.get("high"))
            else:
                env = FuzzyPartitionObservation(env, spec["fcl"])
        except ConfigError as exc:
            raise ConfigError(f"env.wrappers[{i}] ({spec['kind']}): {exc}") from None
    return env
