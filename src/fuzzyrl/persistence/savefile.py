"""fuzzyrl's save-file container: a zip of one JSON document and ``.npy`` arrays.

No pickle anywhere: arrays are read with their ``.npy`` header checked first (numeric and
boolean dtypes only; object, structured and sub-array dtypes are refused).  Files are
written to a temporary name in the target folder and renamed into place, so a crash never
leaves a half-written file; the file gets the permissions of any new file (``0o666`` less
the user's umask).  Everything wrong with a file (not a zip, truncated, written by
something else, a newer format, unknown or missing entries, arrays of the wrong shape,
malformed JSON) raises :class:`~fuzzyrl.errors.SaveFileError` naming the problem.

Save files are untrusted input, so reading one is bounded (:class:`LoadLimits`, every
``load`` takes ``limits=``): the JSON document and each array may decompress to at most
``member_bytes`` (256 MiB by default) and all members together to ``total_bytes`` (1 GiB);
the sizes an archive *declares* (zip headers, ``.npy`` headers) are checked against these
before anything is read or allocated, and a member that decompresses to more than it
declared is cut off at the limit.  JSON nesting deeper than ``json_depth`` (32),
``NaN``/``Infinity`` and numbers that overflow a float are refused.  The sizes implied by
declared spaces (``n_states × n_actions`` and the like) are capped at ``cells`` (2**24)
table entries before a learner is built (see :mod:`fuzzyrl.persistence.loadcheck`).  A refusal names
the member or entry, the size and the limit; pass ``LoadLimits(member_bytes=...)`` to load
a larger file on purpose.
"""

from __future__ import annotations

import io
import json
import math
import os
import secrets
import stat
import zipfile
import zlib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

import numpy as np

from fuzzyrl.errors import SaveFileError

MAGIC = "fuzzyrl"
META = "fuzzyrl.json"
_MIB = 2**20


@dataclass(frozen=True)
class LoadLimits:
    """What reading one save file may cost (see the module docstring); all in bytes but
    ``members`` (zip entries), ``json_depth`` (nesting levels) and ``cells`` (entries of one
    table implied by declared spaces)."""

    member_bytes: int = 256 * _MIB
    total_bytes: int = 1024 * _MIB
    members: int = 256
    json_depth: int = 32
    cells: int = 2**24


DEFAULT_LIMITS = LoadLimits()


def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` through a temporary file and an atomic rename.

    The temporary file ``.NAME.<random>.tmp`` is created with mode ``0o666`` so the kernel
    applies the user's umask, like any other new file."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = target.parent / f".{target.name}.{secrets.token_hex(6)}.tmp"
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0)
    fd = os.open(tmp, flags, 0o666)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return target


def _refuse_constant(name: str) -> Any:
    raise ValueError(f"{name} is not a number JSON allows")


def _finite_float(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise ValueError(f"{text} overflows a float")
    return value


def _depth(doc: Any, limit: int) -> int:
    """The nesting depth of a parsed JSON value (iterative; stops past ``limit``)."""
    deepest = 0
    stack = [(doc, 1)]
    while stack:
        node, d = stack.pop()
        if isinstance(node, dict | list):
            deepest = max(deepest, d)
            if deepest > limit:
                return deepest
            stack.extend((v, d + 1) for v in (node.values() if isinstance(node, dict) else node))
    return deepest


def nesting_depth(doc: Any, limit: int) -> int:
    """The nesting depth of parsed JSON or TOML data (dicts and lists), counted without
    recursion; stops counting past ``limit``."""
    return _depth(doc, limit)


def parse_json(data: bytes, where: str, limits: LoadLimits = DEFAULT_LIMITS) -> Any:
    """Parse an untrusted JSON document: ``NaN``/``Infinity``, overflowing numbers, nesting
    deeper than ``limits.json_depth`` and bad UTF-8 raise SaveFileError naming ``where``."""
    try:
        doc = json.loads(data.decode("utf-8"), parse_constant=_refuse_constant, parse_float=_finite_float)
    except RecursionError:
        raise SaveFileError(f"{where} is nested deeper than the limit of {limits.json_depth} levels") from None
    except (ValueError, UnicodeDecodeError) as exc:
        raise SaveFileError(f"{where} is not valid JSON ({exc})") from None
    if _depth(doc, limits.json_depth) > limits.json_depth:
        raise SaveFileError(
            f"{where} is nested deeper than the limit of {limits.json_depth} levels (LoadLimits.json_depth)"
        )
    return doc


def read_regular_file(path: str | Path, limit: int, what: str = "file") -> bytes:
    """The bytes of ``path`` if it is a regular file of at most ``limit`` bytes.

    A FIFO, a device (``/dev/zero``), a socket or a folder is refused before anything is
    read (the file is opened non-blocking, so a FIFO cannot hang the reader), and so is a
    file larger than ``limit``; both are SaveFileError naming the path.  A missing or
    unreadable file is an OSError as usual."""
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
    fd = os.open(path, flags)
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise SaveFileError(f"{path}: the {what} is not a regular file (a folder, FIFO or device)")
        if st.st_size > limit:
            raise SaveFileError(f"{path}: the {what} is {st.st_size:,} bytes, more than the limit of {limit:,}")
        chunks, size = [], 0
        while size <= limit:
            chunk = os.read(fd, min(1 << 20, limit + 1 - size))
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
        if size > limit:  # it grew while being read
            raise SaveFileError(f"{path}: the {what} is more than the limit of {limit:,} bytes")
        return b"".join(chunks)
    finally:
        os.close(fd)


def _member(name: str) -> zipfile.ZipInfo:
    """A zip entry with a fixed timestamp, so the same content gives the same bytes."""
    info = zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0))
    info.compress_type = zipfile.ZIP_DEFLATED
    return info


def write_archive(
    path: str | Path, kind: str, version: int, meta: Mapping[str, Any], arrays: Mapping[str, np.ndarray]
) -> Path:
    """Write ``meta`` (JSON-ready) and ``arrays`` as a fuzzyrl archive of ``kind``."""
    from fuzzyrl import __version__

    doc = {
        "format": MAGIC,
        "kind": kind,
        "format_version": version,
        "fuzzyrl_version": __version__,
        "arrays": {k: {"shape": list(a.shape), "dtype": str(a.dtype)} for k, a in arrays.items()},
        **meta,
    }
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        zf.writestr(_member(META), json.dumps(doc, indent=1, sort_keys=True))
        for name, arr in arrays.items():
            if arr.dtype == object:
                raise SaveFileError(f"array {name!r} has dtype object; only numeric arrays are saved")
            ab = io.BytesIO()
            np.save(ab, np.ascontiguousarray(arr), allow_pickle=False)
            zf.writestr(_member(f"{name}.npy"), ab.getvalue())
    return atomic_write_bytes(path, buf.getvalue())


class _Budget:
    """The decompressed bytes an archive may still use (``LoadLimits.total_bytes``)."""

    def __init__(self, path: Path, limits: LoadLimits) -> None:
        self.path, self.limits, self.left = path, limits, limits.total_bytes

    def take(self, member: str, size: int) -> None:
        if size > self.limits.member_bytes:
            raise SaveFileError(
                f"{self.path}: member {member!r} decompresses to {size:,} bytes, over the limit of "
                f"{self.limits.member_bytes:,} bytes per member (LoadLimits.member_bytes)"
            )
        if size > self.left:
            raise SaveFileError(
                f"{self.path}: the members up to {member!r} decompress to more than the limit of "
                f"{self.limits.total_bytes:,} bytes per file (LoadLimits.total_bytes)"
            )
        self.left -= size


_ARRAY_KINDS = "biuf"  # bool, signed and unsigned integers, floats
_READ_ERRORS = (zipfile.BadZipFile, zipfile.LargeZipFile, zlib.error, OSError, EOFError, ValueError,
                NotImplementedError, RuntimeError)  # fmt: skip


def _read_bytes(zf: zipfile.ZipFile, info: zipfile.ZipInfo, budget: _Budget) -> bytes:
    """A member's bytes, never more than its declared size and the limits allow."""
    budget.take(info.filename, info.file_size)
    with zf.open(info) as fh:
        data = fh.read(info.file_size + 1)
    if len(data) != info.file_size:
        raise SaveFileError(f"{budget.path}: member {info.filename!r} does not hold the {info.file_size:,} bytes "
                            "its header declares")  # fmt: skip
    return data


def _read_npy(zf: zipfile.ZipFile, info: zipfile.ZipInfo, budget: _Budget) -> np.ndarray:
    """An ``.npy`` member: its header is checked (dtype, shape, size against the member's
    declared size and the limits) before the array is allocated."""
    budget.take(info.filename, info.file_size)
    fmt = np.lib.format
    with zf.open(info) as fh:
        major, _ = fmt.read_magic(fh)
        if major == 1:
            shape, fortran, dtype = fmt.read_array_header_1_0(fh)
        elif major in (2, 3):
            shape, fortran, dtype = fmt.read_array_header_2_0(fh)
        else:
            raise ValueError(f"unknown .npy version {major}")
        if dtype.hasobject or dtype.fields is not None or dtype.subdtype is not None or dtype.kind not in _ARRAY_KINDS:
            raise SaveFileError(f"{budget.path}: member {info.filename!r} has dtype {dtype}; only boolean, integer "
                                "and float arrays are read (no pickled objects)")  # fmt: skip
        if len(shape) > 8 or any(not isinstance(n, int) or n < 0 for n in shape):
            raise SaveFileError(f"{budget.path}: member {info.filename!r} declares the shape {shape!r}")
        count = math.prod(shape)
        nbytes = count * dtype.itemsize
        if nbytes > info.file_size:
            raise SaveFileError(f"{budget.path}: member {info.filename!r} declares a {shape} {dtype} array "
                                f"({nbytes:,} bytes) in {info.file_size:,} bytes")  # fmt: skip
        arr = np.empty(count, dtype=dtype)
        view = arr.data.cast("B")
        reader = cast(io.BufferedIOBase, fh)
        filled = 0
        while filled < nbytes:
            n = reader.readinto(view[filled:])
            if not n:
                raise EOFError(f"the array data ends after {filled:,} of {nbytes:,} bytes")
            filled += n
        if fh.read(1):
            raise SaveFileError(f"{budget.path}: member {info.filename!r} holds more than its {shape} array")
    return arr.reshape(shape, order="F" if fortran else "C")


def read_archive(
    path: str | Path, kind: str, max_version: int, allowed_meta: set[str], limits: LoadLimits | None = None
) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Read a fuzzyrl archive of ``kind``; returns ``(meta, arrays)`` or raises SaveFileError.
    ``meta`` holds the ``allowed_meta`` entries and the file's ``format_version``.

    ``limits`` bounds what reading may cost (default :data:`DEFAULT_LIMITS`)."""
    p = Path(path)
    lim = DEFAULT_LIMITS if limits is None else limits
    if not p.is_file():
        raise SaveFileError(f"{p}: no such save file")
    try:
        zf = zipfile.ZipFile(p)
    except (zipfile.BadZipFile, OSError, ValueError, EOFError, NotImplementedError):
        raise SaveFileError(f"{p}: not a fuzzyrl save file (not a zip archive, or truncated)") from None
    with zf:
        infos = zf.infolist()
        if len(infos) > lim.members:
            raise SaveFileError(
                f"{p}: holds {len(infos):,} members, over the limit of {lim.members} (LoadLimits.members)"
            )
        by_name = {i.filename: i for i in infos}
        if len(by_name) != len(infos):
            raise SaveFileError(f"{p}: the archive names a member twice")
        names = set(by_name)
        if META not in names:
            raise SaveFileError(f"{p}: not a fuzzyrl save file (no {META} inside)")
        budget = _Budget(p, lim)
        try:
            raw = _read_bytes(zf, by_name[META], budget)
        except _READ_ERRORS as exc:
            raise SaveFileError(f"{p}: {META} is damaged or truncated ({exc})") from None
        doc = parse_json(raw, f"{p}: {META}", lim)
        if not isinstance(doc, dict) or doc.get("format") != MAGIC:
            raise SaveFileError(
                f"{p}: not written by fuzzyrl (format={doc.get('format')!r})"
                if isinstance(doc, dict)
                else f"{p}: {META} is not an object"
            )
        if doc.get("kind") != kind:
            raise SaveFileError(f"{p}: holds a {doc.get('kind')!r}, expected a {kind!r}")
        ver = doc.get("format_version")
        if isinstance(ver, bool) or not isinstance(ver, int) or not 1 <= ver <= max_version:
            raise SaveFileError(f"{p}: format_version {ver!r} is not supported (this fuzzyrl reads 1..{max_version})")
        base = {"format", "kind", "format_version", "fuzzyrl_version", "arrays"}
        unknown = set(doc) - base - allowed_meta
        if unknown:
            raise SaveFileError(f"{p}: unknown entries {sorted(unknown)} in {META}")
        missing = allowed_meta - set(doc)
        if missing:
            raise SaveFileError(f"{p}: missing entries {sorted(missing)} in {META}")
        declared = doc.get("arrays")
        if not isinstance(declared, dict):
            raise SaveFileError(f"{p}: 'arrays' in {META} is not an object")
        extra = names - {META} - {f"{k}.npy" for k in declared}
        if extra:
            raise SaveFileError(f"{p}: unknown members {sorted(extra)} in the archive")
        arrays: dict[str, np.ndarray] = {}
        for name, spec in declared.items():
            member = f"{name}.npy"
            if member not in names:
                raise SaveFileError(f"{p}: array {name!r} is declared but missing")
            if not isinstance(spec, dict):
                raise SaveFileError(f"{p}: the declaration of array {name!r} is not an object")
            try:
                arr = _read_npy(zf, by_name[member], budget)
            except _READ_ERRORS as exc:
                raise SaveFileError(f"{p}: array {name!r} is damaged or truncated ({exc})") from None
            if list(arr.shape) != spec.get("shape") or str(arr.dtype) != spec.get("dtype"):
                raise SaveFileError(
                    f"{p}: array {name!r} has shape {list(arr.shape)} dtype {arr.dtype}, "
                    f"declared {spec.get('shape')} {spec.get('dtype')}"
                )
            arrays[name] = arr
    meta = {k: doc[k] for k in allowed_meta}
    meta["format_version"] = ver
    return meta, arrays
