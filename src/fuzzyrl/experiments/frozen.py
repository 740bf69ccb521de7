"""Read-only TOML values: what a checked experiment config holds.

A checked config (:mod:`fuzzyrl.experiments.config`) is handed as it is to the runner and
its workers; its tables are :class:`Frozen` and its arrays tuples, so nothing downstream can
change a value after it was checked, and :func:`thaw` gives the plain JSON-able form (what
``experiment.json`` records and what a constructor is called with).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Any


class Frozen(Mapping[str, Any]):
    """A read-only table of a checked config: its tables are :class:`Frozen` too and its
    arrays tuples, so nothing downstream can change a value after it was checked.  It
    travels to worker processes and Ray as plain JSON-able values (:func:`thaw`)."""

    __slots__ = ("_items",)
    _items: dict[str, Any]

    def __init__(self, items: Mapping[str, Any] | None = None) -> None:
        object.__setattr__(self, "_items", {str(k): freeze(v) for k, v in (items or {}).items()})

    def __getitem__(self, key: str) -> Any:
        return self._items[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._items)

    def __len__(self) -> int:
        return len(self._items)

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"a checked config is read-only (setting {name!r})")

    def __hash__(self) -> int:
        return hash(tuple(self._items.items()))

    def __repr__(self) -> str:
        return repr(self._items)

    def __reduce__(self) -> tuple[Any, ...]:
        return (Frozen, (thaw(self),))


def freeze(value: Any) -> Any:
    """A TOML value made read-only: tables → :class:`Frozen`, arrays → tuples."""
    if isinstance(value, Mapping) and not isinstance(value, Frozen):
        return Frozen(value)
    if isinstance(value, list | tuple):
        return tuple(freeze(v) for v in value)
    return value


def thaw(value: Any) -> Any:
    """The plain, JSON-able form of a frozen value (tables → dicts, tuples → lists)."""
    if isinstance(value, Mapping):
        return {k: thaw(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [thaw(v) for v in value]
    return value
