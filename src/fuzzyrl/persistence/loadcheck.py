"""Checks of what a save file or a checkpoint holds, before a learner or an env uses it.

A save file is untrusted input: its JSON and arrays reach compiled loops that index tables
without bounds checks, so one bad state index reads or writes outside a table.  Every
learner's ``load`` therefore checks each value it restores against the learner's own spaces
*before anything runs*, through a :class:`Loaded` bound to the file:

* indices (current state, pending action, model entries, working block) lie in their range;
* counts (visits, trials, step counters, episode lengths) are non-negative integers;
* probabilities lie in [0, 1] and sum to 1;
* values (Q-tables, weights, returns) are finite;
* the sizes declared spaces imply (``n_states × n_actions``...) stay within
  ``LoadLimits.cells`` before anything is allocated.

Every failure is a :class:`~fuzzyrl.errors.SaveFileError` naming the file, the entry, the
value and what is allowed.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from fuzzyrl.errors import ConfigError, SaveFileError
from fuzzyrl.persistence.savefile import DEFAULT_LIMITS, LoadLimits

#: the largest step counter, episode length or count a save file may hold
MAX_COUNT = 2**62
#: the largest seed entropy a save file may hold (fresh entropy is 128 bits)
MAX_SEED = 2**256
_BIT_GENERATORS = ("PCG64", "PCG64DXSM", "MT19937", "Philox", "SFC64")


class Loaded:
    """Checks values read from ``path``; each returns the value checked (as a plain type)."""

    def __init__(self, path: str | Path, limits: LoadLimits | None = None) -> None:
        self.path = Path(path)
        self.limits = DEFAULT_LIMITS if limits is None else limits

    def fail(self, message: str) -> SaveFileError:
        return SaveFileError(f"{self.path}: {message}")

    # ------------------------------------------------------------------ JSON values
    def table(self, name: str, value: Any, keys: set[str] | None = None) -> dict[str, Any]:
        """An object (with exactly ``keys`` when given)."""
        if not isinstance(value, dict):
            raise self.fail(f"{name!r} is {brief(value)}, not an object")
        if keys is not None and set(value) != keys:
            raise self.fail(f"{name!r} has the entries {sorted(value)}; expected {sorted(keys)}")
        return value

    def entry(self, table: Mapping[str, Any], key: str, where: str = "") -> Any:
        if key not in table:
            raise self.fail(f"entry {where}{key!r} is missing")
        return table[key]

    def integer(self, name: str, value: Any, low: int = 0, high: int = MAX_COUNT) -> int:
        """An integer (JSON int or integral ndarray value; never a bool) in ``[low, high]``."""
        if isinstance(value, bool | np.bool_) or not isinstance(value, int | np.integer):
            raise self.fail(f"{name!r} is {brief(value)}, not an integer")
        out = int(value)
        if not low <= out <= high:
            raise self.fail(f"{name!r} = {out} is outside [{low}, {high}]")
        return out

    def index(self, name: str, value: Any, n: int, *, none: bool = False, minus_one: bool = False) -> int | None:
        """An index into ``range(n)``; ``None`` or ``-1`` (meaning "none") where allowed."""
        if value is None and none:
            return None
        out = self.integer(name, value, -1 if minus_one else 0, n - 1)
        return out

    def number(self, name: str, value: Any, low: float = -math.inf, high: float = math.inf) -> float:
        """A finite number in ``[low, high]``."""
        if isinstance(value, bool | np.bool_) or not isinstance(value, int | float | np.integer | np.floating):
            raise self.fail(f"{name!r} is {brief(value)}, not a number")
        out = float(value)
        if not math.isfinite(out) or not low <= out <= high:
            raise self.fail(f"{name!r} = {out!r} is not a finite number in [{low}, {high}]")
        return out

    def flag(self, name: str, value: Any) -> bool:
        if not isinstance(value, bool):
            raise self.fail(f"{name!r} is {brief(value)}, not true or false")
        return value

    def text(self, name: str, value: Any) -> str:
        if not isinstance(value, str):
            raise self.fail(f"{name!r} is {brief(value)}, not a string")
        return value

    def seed(self, name: str, value: Any) -> int:
        return self.integer(name, value, 0, MAX_SEED)

    def cells(self, what: str, *dims: int) -> None:
        """Refuse sizes whose product (the entries of one table) exceeds ``limits.cells``."""
        total = math.prod(dims)
        if total > self.limits.cells:
            size = f"{' × '.join(f'{d:,}' for d in dims)} = {total:,}" if len(dims) > 1 else f"{total:,}"
            raise self.fail(
                f"{what} ({size} entries) is over the limit of {self.limits.cells:,} entries (LoadLimits.cells)"
            )

    # ------------------------------------------------------------------ arrays
    def array(
        self, arrays: Mapping[str, np.ndarray], name: str, shape: tuple[int, ...] | None = None, dtype: Any = None
    ) -> np.ndarray:
        """The array ``name``, of ``shape`` (``-1``: any length on that axis) and ``dtype``."""
        if name not in arrays:
            raise self.fail(f"array {name!r} is missing")
        arr = arrays[name]
        if shape is not None and (
            arr.ndim != len(shape) or any(w not in (-1, n) for n, w in zip(arr.shape, shape, strict=True))
        ):
            want = "(" + ", ".join("any" if w == -1 else str(w) for w in shape) + (",)" if len(shape) == 1 else ")")
            raise self.fail(f"{name} has shape {arr.shape}, expected {want}")
        if dtype is not None and arr.dtype != np.dtype(dtype):
            raise self.fail(f"{name} has dtype {arr.dtype}, expected {np.dtype(dtype)}")
        return arr

    def finite(self, name: str, arr: np.ndarray) -> np.ndarray:
        """Every value finite (NaN and ±inf refused)."""
        bad = np.flatnonzero(~np.isfinite(np.asarray(arr, dtype=np.float64)))
        if bad.size:
            raise self.fail(f"{name} holds {_at(arr, bad[0])}; values must be finite")
        return arr

    def within(self, name: str, arr: np.ndarray, low: float, high: float) -> np.ndarray:
        """Every value in ``[low, high]`` (NaN refused)."""
        a = np.asarray(arr)
        bad = np.flatnonzero(~((a >= low) & (a <= high)))
        if bad.size:
            raise self.fail(f"{name} holds {_at(a, bad[0])}; values must lie in [{low}, {high}]")
        return arr

    def counts(self, name: str, arr: np.ndarray) -> np.ndarray:
        """Non-negative integer counts (an integer dtype, every value ≥ 0)."""
        if arr.dtype.kind not in "iu":
            raise self.fail(f"{name} has dtype {arr.dtype}; counts are integers")
        return self.within(name, arr, 0, MAX_COUNT)

    def indices(self, name: str, arr: np.ndarray, n: int, *, minus_one: bool = False) -> np.ndarray:
        """Integer indices into ``range(n)`` (``-1`` too where it means "none")."""
        if arr.dtype.kind not in "iu":
            raise self.fail(f"{name} has dtype {arr.dtype}; indices are integers")
        return self.within(name, arr, -1 if minus_one else 0, n - 1)

    def probabilities(self, name: str, arr: np.ndarray, tol: float = 1e-9) -> np.ndarray:
        """A probability vector: each value in [0, 1], the sum 1 (within ``tol``)."""
        self.within(name, arr, 0.0, 1.0)
        total = float(np.sum(arr))
        if abs(total - 1.0) > tol:
            raise self.fail(f"{name} sums to {total!r}; probabilities must sum to 1")
        return arr

    def observation(self, name: str, value: Any, space: Any) -> Any:
        """An observation the env's observation space contains."""
        try:
            ok = bool(space.contains(value))
        except (TypeError, ValueError, OverflowError):
            ok = False
        if not ok:
            raise self.fail(f"{name} = {brief(value)} is not in the observation space {space}")
        return value

    def declared(
        self, arrays: Mapping[str, np.ndarray], schema: Mapping[str, SavedArray], sizes: Mapping[str, int],
        common: tuple[str, ...] = (),
    ) -> dict[str, np.ndarray]:
        """The arrays of a file checked against a learner's declarations (:class:`SavedArray`):
        a declared array missing (unless optional) or an array nobody declared (beside
        ``common``) is refused, and each is checked in the declared order."""
        bound = dict(sizes)
        unknown = sorted(set(arrays) - declared_names(schema, bound) - set(common))
        if unknown:
            raise self.fail(f"holds the arrays {unknown}, which this learner does not save")
        out: dict[str, np.ndarray] = {}
        for key, spec in schema.items():
            for name in spec.names(key, bound):
                if name not in arrays:
                    if spec.optional:
                        continue
                    raise self.fail(f"array {name!r} is missing")
                out[name] = spec.check(self, name, arrays[name], bound)
        return out

    # ------------------------------------------------------------------ building
    def build(self, make: Callable[[], Any], what: str) -> Any:
        """Call ``make()`` (a learner's constructor with the saved parameters), turning the
        constructor's refusals into SaveFileErrors."""
        try:
            return make()
        except ConfigError as exc:
            raise self.fail(f"the saved {what} parameters are refused: {exc}") from None
        except (TypeError, ValueError, KeyError, OverflowError) as exc:
            raise self.fail(f"the saved {what} parameters do not fit: {type(exc).__name__}: {exc}") from None

    def generator(self, data: Any, name: str = "rng state") -> np.random.Generator:
        """A NumPy generator from a saved ``bit_generator.state``; only NumPy's own bit
        generators are built (nothing global is touched)."""
        state = self.table(name, data)
        kind = state.get("bit_generator")
        if kind not in _BIT_GENERATORS:
            raise self.fail(f"{name}: bit generator {kind!r} is not one of {', '.join(_BIT_GENERATORS)}")
        bitgen = getattr(np.random, kind)(0)
        if kind == "MT19937" and isinstance(state.get("state"), dict):  # its key is an array; JSON made it a list
            inner = state["state"]
            try:
                key = np.asarray(inner.get("key"))
            except (ValueError, TypeError, OverflowError):
                raise self.fail(f"{name}: the MT19937 key is malformed") from None
            if key.shape != (624,) or key.dtype.kind not in "iu" or ((key < 0) | (key >= 2**32)).any():
                raise self.fail(f"{name}: the MT19937 key is malformed")
            state = {**state, "state": {**inner, "key": key.astype(np.uint32)}}
        try:
            bitgen.state = state
        except (TypeError, ValueError, KeyError, OverflowError, AttributeError) as exc:
            raise self.fail(f"{name} is malformed ({type(exc).__name__}: {exc})") from None
        return np.random.Generator(bitgen)


#: what a saved array's values must be (see :class:`SavedArray`)
VALUES = ("any", "finite", "counts", "nonnegative", "probabilities", "indices")


@dataclass(frozen=True)
class SavedArray:
    """One array a learner saves, declared as data: its dtype, its shape in terms of the
    learner's sizes and what its values must be.  :meth:`Loaded.declared` checks every
    array of a file against its learner's declarations, before anything is restored.

    ``shape`` entries are integers, ``-1`` (any length) or size names: a name the learner's
    sizes give (``"S"``: its states) must match; any other name is bound by the first array
    that uses it (``"K"``: the blocks of a database) and must match in the later ones.
    ``values``: ``"finite"`` (no NaN, no ±inf), ``"counts"`` (integers ≥ 0),
    ``"nonnegative"`` (numbers ≥ 0), ``"probabilities"`` (in [0, 1], summing to 1),
    ``"indices"`` (integers in ``range(sizes[bound])``; ``-1`` too with ``none``).
    ``each``: the name holds ``{k}`` and stands for one array per ``k`` in
    ``range(sizes[each])``.  ``optional``: saved only sometimes (an episode in progress).
    """

    dtype: str | None = None
    shape: tuple[int | str, ...] | None = None
    values: str = "any"
    bound: str | None = None
    none: bool = False
    each: str | None = None
    optional: bool = False

    def __post_init__(self) -> None:  # a declaration's own mistake, not a file's
        if self.values not in VALUES or (self.values == "indices") != (self.bound is not None):
            raise ValueError(f"SavedArray: values={self.values!r}, bound={self.bound!r}")

    def names(self, name: str, sizes: Mapping[str, int]) -> list[str]:
        """The saved names it stands for."""
        return [name] if self.each is None else [name.format(k=k) for k in range(sizes[self.each])]

    def check(self, chk: Loaded, name: str, arr: np.ndarray, sizes: dict[str, int]) -> np.ndarray:
        """``arr`` checked (``sizes`` gains the sizes it binds)."""
        if self.dtype is not None and arr.dtype != np.dtype(self.dtype):
            raise chk.fail(f"{name} has dtype {arr.dtype}, expected {np.dtype(self.dtype)}")
        if self.shape is not None:
            want = [d if isinstance(d, int) else sizes.get(d, -1) for d in self.shape]
            chk.array({name: arr}, name, tuple(want))
            for d, n in zip(self.shape, arr.shape, strict=True):
                if isinstance(d, str):
                    sizes.setdefault(d, int(n))
        if self.values == "finite":
            chk.finite(name, arr)
        elif self.values == "counts":
            chk.counts(name, arr)
        elif self.values == "nonnegative":
            chk.within(name, arr, 0.0, math.inf)
        elif self.values == "probabilities":
            chk.probabilities(name, arr)
        elif self.values == "indices":
            chk.indices(name, arr, sizes[str(self.bound)], minus_one=self.none)
        return arr


def declared_names(schema: Mapping[str, SavedArray], sizes: Mapping[str, int]) -> set[str]:
    """Every array name ``schema`` declares, for a learner of ``sizes``."""
    return {n for key, spec in schema.items() for n in spec.names(key, sizes)}


def brief(value: Any) -> str:
    """``repr(value)``, cut to 60 characters: how error messages show an untrusted value."""
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _at(arr: np.ndarray, flat: int) -> str:
    a = np.asarray(arr)
    where = np.unravel_index(int(flat), a.shape) if a.ndim > 1 else (int(flat),)
    return f"{a.reshape(-1)[int(flat)]!r} at {tuple(int(i) for i in where)}"
