"""Atomic writers for results: JSON, CSV and PNG files that are never half-written.

Every file goes to a temporary name in its folder and is renamed into place
(:func:`fuzzyrl.persistence.savefile.atomic_write_bytes`), so a crash leaves the old file or the new
one, never a torn one.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from fuzzyrl.errors import NonFiniteError
from fuzzyrl.persistence.savefile import atomic_write_bytes


def _nonfinite_as_text(x: float) -> Any:
    return None if math.isnan(x) else ("inf" if x > 0 else "-inf")


def _path_as_text(obj: Any) -> Any:
    if isinstance(obj, Path):
        return str(obj)
    return obj


def jsonable(
    obj: Any,
    nonfinite: Callable[[float], Any] = _nonfinite_as_text,
    other: Callable[[Any], Any] = _path_as_text,
) -> Any:
    """``obj`` as JSON data: mappings with string keys, lists for tuples and arrays, Python
    numbers for NumPy scalars; a non-finite float becomes ``nonfinite(x)`` (by default
    ``null``, ``"inf"`` or ``"-inf"``) and any other value ``other(value)`` (by default paths
    become strings, the rest is kept)."""

    def convert(o: Any) -> Any:
        t = type(o)  # the common exact types first: an ABC check costs more than a list's item
        if t is float:
            return o if math.isfinite(o) else nonfinite(o)
        if t is int or t is str or t is bool or o is None:
            return o
        if t is list or t is tuple:
            return [convert(v) for v in o]
        if t is dict:
            return {str(k): convert(v) for k, v in o.items()}
        if isinstance(o, Mapping):
            return {str(k): convert(v) for k, v in o.items()}
        if isinstance(o, list | tuple):
            return [convert(v) for v in o]
        if isinstance(o, np.ndarray):
            if o.dtype.kind in "biu" or (o.dtype.kind == "f" and bool(np.isfinite(o).all())):
                return o.tolist()  # Python numbers already, none of them needing a look
            return convert(o.tolist())
        if isinstance(o, np.generic):
            return convert(o.item())
        if isinstance(o, float) and not math.isfinite(o):
            return nonfinite(o)
        if o is None or isinstance(o, bool | int | float | str):
            return o
        return other(o)

    return convert(obj)


def _first_non_finite(obj: Any, where: str = "") -> tuple[str, float] | None:
    """The key path and value of the first NaN or infinite float in ``obj`` (iterative)."""
    stack = [(where, obj)]
    while stack:
        key, node = stack.pop()
        if isinstance(node, Mapping):
            stack.extend((f"{key}.{k}" if key else str(k), v) for k, v in reversed(list(node.items())))
        elif isinstance(node, list | tuple):
            stack.extend((f"{key}[{i}]", v) for i, v in reversed(list(enumerate(node))))
        elif isinstance(node, np.ndarray) and node.dtype.kind in "fc" and not np.isfinite(node).all():
            i = int(np.flatnonzero(~np.isfinite(node))[0])
            return f"{key}[{i}]", float(node.flat[i])
        elif isinstance(node, float | np.floating) and not math.isfinite(float(node)):
            return key, float(node)
    return None


def write_json(path: str | Path, obj: Any, non_finite: str = "refuse") -> Path:
    """Write ``obj`` as indented JSON (NumPy values and paths converted).

    JSON has no NaN or infinity: by default (``non_finite="refuse"``) a NaN or infinite
    float anywhere in ``obj`` raises :class:`~fuzzyrl.errors.NonFiniteError` naming the file
    and the entry, and nothing is written.  ``non_finite="encode"`` writes NaN as ``null``
    and infinities as the strings ``"inf"``/``"-inf"`` (a reproduction's censored times)."""
    if non_finite not in ("refuse", "encode"):
        raise ValueError(f"non_finite={non_finite!r}: use 'refuse' or 'encode'")
    if non_finite == "refuse":
        bad = _first_non_finite(obj)
        if bad is not None:
            raise NonFiniteError(f"{path}: {bad[0] or 'the value'} is {bad[1]}; "
                                 "JSON holds finite numbers only, nothing was written")
    text = json.dumps(jsonable(obj), indent=2, sort_keys=False, allow_nan=False)
    return atomic_write_bytes(path, (text + "\n").encode("utf-8"))


def write_csv(path: str | Path, columns: Mapping[str, Sequence[Any] | np.ndarray]) -> Path:
    """Write equal-length ``columns`` (name → values) as CSV with a header row."""
    return atomic_write_bytes(path, csv_bytes(columns))


def write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` as UTF-8."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def write_bytes(path: str | Path, data: bytes) -> Path:
    """Write raw bytes."""
    return atomic_write_bytes(path, data)


def parquet_available() -> bool:
    """Whether pyarrow is importable (Parquet files are written only then)."""
    try:
        import pyarrow  # noqa: F401
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        return False
    return True


def parquet_bytes(columns: Mapping[str, Sequence[Any] | np.ndarray]) -> bytes:
    """``columns`` as the bytes of a Parquet file (needs pyarrow)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.table({k: list(np.asarray(v).tolist()) for k, v in columns.items()})
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink)
    return bytes(sink.getvalue().to_pybytes())


def write_parquet(
    path: str | Path, columns: Mapping[str, Sequence[Any] | np.ndarray]
) -> Path | None:
    """Write ``columns`` as Parquet when pyarrow is importable; returns ``None`` otherwise."""
    if not parquet_available():
        return None
    return atomic_write_bytes(path, parquet_bytes(columns))


def csv_bytes(columns: Mapping[str, Sequence[Any] | np.ndarray]) -> bytes:
    """``columns`` as CSV bytes, as :func:`write_csv` writes them."""
    names = list(columns)
    cols = [
        np.asarray(c).tolist() if isinstance(c, np.ndarray) else list(c)
        for c in (columns[n] for n in names)
    ]
    lengths = {len(c) for c in cols}
    if len(lengths) > 1:
        raise ValueError(f"write_csv: columns have different lengths {sorted(lengths)}")
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(names)
    w.writerows(zip(*cols, strict=True))
    return buf.getvalue().encode("utf-8")


def save_figure(fig: Any, path: str | Path, dpi: int = 110) -> Path:
    """Save a matplotlib figure as PNG atomically and close it."""
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return atomic_write_bytes(path, buf.getvalue())
