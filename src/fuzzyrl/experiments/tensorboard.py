"""Metrics as TensorBoard event files, written without TensorFlow or any other dependency.

With ``[metrics] tensorboard = true`` a run streams every metric row (``timesteps`` as the
step; ``episodes`` and each recorded metric as a scalar under ``fuzzyrl/``) to
``RUN/tensorboard/events.out.tfevents.*`` as it learns, like Stable-Baselines3's
``tensorboard_log``; ``tensorboard --logdir runs/NAME`` shows the seeds side by side (the
``tensorboard`` extra installs the viewer).  A resumed run opens a new file that starts with
a ``SessionLog.START`` at the checkpoint's step, which tells TensorBoard to drop what the
killed session wrote past it.  The event files hold wall times, so they are not among the
files a resume reproduces byte for byte.

The format: a file of TFRecords (``uint64 length``, masked CRC-32C of the length, the bytes,
their masked CRC-32C), each an ``Event`` protocol buffer — ``wall_time`` (1, double),
``step`` (2, int64), ``file_version`` (3, string, the first record), ``summary`` (5: ``value``
(1) entries of ``tag`` (1, string) and ``simple_value`` (2, float)), ``session_log`` (7:
``status`` (1), START = 1).
"""

from __future__ import annotations

import math
import os
import socket
import struct
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any, BinaryIO

from fuzzyrl.safefs import open_nofollow

__all__ = ["FOLDER", "EventWriter", "crc32c"]

FOLDER = "tensorboard"


def _crc_table() -> list[int]:
    table = []
    for i in range(256):
        c = i
        for _ in range(8):
            c = (c >> 1) ^ 0x82F63B78 if c & 1 else c >> 1
        table.append(c)
    return table


_TABLE = _crc_table()


def crc32c(data: bytes) -> int:
    """CRC-32C (Castagnoli), the checksum of TFRecords."""
    c = 0xFFFFFFFF
    for b in data:
        c = _TABLE[(c ^ b) & 0xFF] ^ (c >> 8)
    return c ^ 0xFFFFFFFF


def _masked(data: bytes) -> bytes:
    c = crc32c(data)
    return struct.pack("<I", (((c >> 15) | (c << 17)) + 0xA282EAD8) & 0xFFFFFFFF)


def _varint(n: int) -> bytes:
    n &= (1 << 64) - 1  # int64 as protobuf writes it (two's complement)
    out = bytearray()
    while True:
        byte, n = n & 0x7F, n >> 7
        out.append(byte | (0x80 if n else 0))
        if not n:
            return bytes(out)


def _field(number: int, wire: int, payload: bytes) -> bytes:
    key = _varint((number << 3) | wire)
    return key + (_varint(len(payload)) + payload if wire == 2 else payload)


def _event(step: int, wall_time: float, **parts: bytes) -> bytes:
    msg = _field(1, 1, struct.pack("<d", wall_time)) + _field(2, 0, _varint(step))
    for number, key in ((3, "file_version"), (5, "summary"), (7, "session_log")):
        if key in parts:
            msg += _field(number, 2, parts[key])
    return msg


def _scalar(tag: str, value: float) -> bytes:
    return _field(1, 2, _field(1, 2, tag.encode()) + _field(2, 5, struct.pack("<f", value)))


class EventWriter:
    """Append scalars to a new event file in ``folder`` (see the module docstring)."""

    def __init__(self, folder: str | Path, start_step: int | None = None) -> None:
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        now = time.time()
        name = f"events.out.tfevents.{int(now):010d}.{socket.gethostname()}.{time.time_ns() % 10**9}"
        self.path = self.folder / name
        self._file: BinaryIO = os.fdopen(open_nofollow(self.path, os.O_WRONLY | os.O_CREAT | os.O_EXCL), "wb")
        self._write(_event(0, now, file_version=b"brain.Event:2"))
        if start_step is not None:  # a resumed run: TensorBoard drops the old file's later steps
            self._write(_event(start_step, now, session_log=_field(1, 0, _varint(1))))
        self._file.flush()

    def _write(self, record: bytes) -> None:
        head = struct.pack("<Q", len(record))
        self._file.write(head + _masked(head) + record + _masked(record))

    def scalars(self, step: int, values: Mapping[str, Any]) -> None:
        """One event at ``step`` holding every finite number of ``values`` (others skipped)."""
        summary = b"".join(
            _scalar(tag, float(v)) for tag, v in values.items()
            if isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
        )  # fmt: skip
        if summary:
            self._write(_event(int(step), time.time(), summary=summary))
            self._file.flush()

    def close(self) -> None:
        self._file.close()

    def __enter__(self) -> EventWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
