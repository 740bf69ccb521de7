"""Metrics as TensorBoard event files, written with tensorboardX (the ``tensorboard`` extra).

With ``[metrics] tensorboard = true`` a run streams every metric row (``timesteps`` as the
step; ``episodes`` and each recorded metric as a scalar under ``fuzzyrl/``) to
``RUN/tensorboard/events.out.tfevents.*`` as it learns, like Stable-Baselines3's
``tensorboard_log``; ``tensorboard --logdir runs/NAME`` shows the seeds side by side.  A
resumed run opens a new file that starts with a ``SessionLog.START`` at the checkpoint's step
(as tensorboardX's ``purge_step`` writes it), which tells TensorBoard to drop what the killed session wrote
past it.  The event files hold wall times, so they are not among the files a resume
reproduces byte for byte.

Values: event files hold scalars as float32.  A finite value beyond float32's range
(``|v| > 3.4028235e38``) is written as ``±3.4028235e38`` (float32's largest, so the curve keeps
its sign) and counted in :attr:`EventWriter.clipped`; NaN, ±inf and anything that is not a
number (``None``, booleans) are skipped.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from fuzzyrl.errors import ConfigError

__all__ = ["FLOAT32_MAX", "FOLDER", "EventWriter"]

FOLDER = "tensorboard"
FLOAT32_MAX = float(np.finfo(np.float32).max)


class EventWriter:
    """Append scalars to a new event file in ``folder`` (see the module docstring);
    ``start_step``: the first step of a resumed session (earlier files' later steps are dropped)."""

    def __init__(self, folder: str | Path, start_step: int | None = None) -> None:
        try:
            from tensorboardX.event_file_writer import EventsWriter
            from tensorboardX.proto.event_pb2 import Event, SessionLog
            from tensorboardX.summary import scalar
        except ImportError:
            raise ConfigError(
                f"TensorBoard logging to {folder} needs tensorboardX: pip install 'fuzzyrl[tensorboard]'"
            ) from None
        self._event, self._scalar = Event, scalar
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.clipped = 0
        # tensorboardX's synchronous writer (its SummaryWriter queues events in a thread, and
        # flush() does not wait for the queue: a run killed after a checkpoint lost its last
        # rows); a suffix of its own, so two sessions started in one second get two files: the
        # clock in nanoseconds, zero-padded, so that TensorBoard, which reads a folder's files in
        # name order, reads them in the order they were started (the sub-second part unpadded,
        # .95000000 sorted after .120000000 and a later session's steps came first)
        self._w = EventsWriter(str(self.folder / "events"), f".{time.time_ns():020d}")
        if start_step is not None:  # a resumed run: TensorBoard drops the old files' later steps
            self._w.write_event(Event(wall_time=time.time(), step=int(start_step),
                                      session_log=SessionLog(status=SessionLog.START)))  # fmt: skip
        self._w.flush()

    def _value(self, v: Any) -> float | None:
        if not isinstance(v, int | float | np.integer | np.floating) or isinstance(v, bool | np.bool_):
            return None
        x = float(v)
        if not math.isfinite(x):
            return None
        if abs(x) > FLOAT32_MAX:
            self.clipped += 1
            return math.copysign(FLOAT32_MAX, x)
        return x

    def scalars(self, step: int, values: Mapping[str, Any]) -> None:
        """One event at ``step`` holding every number of ``values`` (see the module docstring
        for the rule), written and flushed at once."""
        summaries = [self._scalar(tag, x) for tag, v in values.items() if (x := self._value(v)) is not None]
        if summaries:
            event = self._event(wall_time=time.time(), step=int(step))
            for summary in summaries:
                event.summary.value.extend(summary.value)
            self._w.write_event(event)
            self._w.flush()

    def close(self) -> None:
        self._w.close()

    def __enter__(self) -> EventWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
