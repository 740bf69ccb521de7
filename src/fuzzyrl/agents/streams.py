"""Random streams: scripted ones for verification mode, and blocks of uniforms for the
compiled loops.

:class:`UniformBlock` draws a generator's uniforms ahead, a block at a time, for a compiled
loop to read, and afterwards leaves the generator exactly where the same number of single
``random()`` calls would have left it: ``Generator.random(n)`` fills its output with the
same doubles, in the same order, as ``n`` calls of ``Generator.random()`` (each is one
``next_double`` of the bit generator), so a compiled loop that reads the block gives the
same numbers as a per-step loop that calls the generator (tested).

Scripted streams (Costello 2007 §3.3.2): Costello verified his Q-learner against Poole's by
removing every random draw and feeding both the same fixed sequence.  A
:class:`ScriptedStream` stands in for the agent's generator: each ``random()`` returns the
next number of the script.  Give it to a learner with ``agent.rng = ScriptedStream(values)``
(the per-step path is used: scripted streams do not enter the compiled trainer).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np

from fuzzyrl.errors import ConfigError


class ScriptedStream:
    """Returns the given numbers in ``[0, 1)`` one by one; ``cycle=True`` starts over at the
    end, otherwise running out raises a ConfigError."""

    def __init__(self, values: Iterable[float], cycle: bool = False) -> None:
        arr = np.asarray(list(values), dtype=np.float64)
        if arr.ndim != 1 or arr.size == 0:
            raise ConfigError("ScriptedStream: values must be a non-empty sequence of floats")
        bad = np.flatnonzero(~((arr >= 0.0) & (arr < 1.0)))
        if bad.size:
            raise ConfigError(f"ScriptedStream: value {float(arr[bad[0]])!r} at index {int(bad[0])} is outside [0, 1)")
        self.values = arr.tolist()
        self.cycle = cycle
        self.position = 0

    def random(self) -> float:
        if self.position >= len(self.values):
            if not self.cycle:
                raise ConfigError(
                    f"ScriptedStream ran out after {len(self.values)} draws; pass more values or cycle=True"
                )
            self.position = 0
        v = self.values[self.position]
        self.position += 1
        return v

    @property
    def draws(self) -> int:
        """How many numbers have been taken so far (including wrap-arounds is not counted)."""
        return self.position


# Bit generators whose double costs exactly one 64-bit output, so ``advance(k)`` skips k doubles.
_ONE_WORD_PER_DOUBLE = (np.random.PCG64, np.random.PCG64DXSM)


class UniformBlock:
    """Uniforms drawn ahead from ``rng`` for a compiled loop (see the module docstring).

    :meth:`draw` fills the next ``n`` uniforms (``n ≤ size``) and remembers the generator's
    state; :meth:`settle` puts the generator back as if only the first ``used`` of them had
    been drawn, by ``advance`` on PCG64 (its cached 32-bit word kept) and by drawing the
    ``used`` doubles again on other bit generators.
    """

    def __init__(self, rng: np.random.Generator, size: int) -> None:
        self.rng = rng
        self.buf = np.empty(size)
        self._state: dict[str, Any] = {}
        self._drawn = 0

    def draw(self, n: int, fill: bool = True) -> np.ndarray:
        """The next ``n`` uniforms of the generator (a view of the block's buffer).  With
        ``fill=False`` the caller promises not to look at them (a deterministic world's
        outcome draws): the buffer is not filled and :meth:`settle` only skips ahead."""
        self._state = dict(self.rng.bit_generator.state)
        view = self.buf[:n]
        if fill:
            self.rng.random(out=view)
        self._drawn = n if fill else 0
        return view

    def settle(self, used: int) -> None:
        """Leave the generator after the first ``used`` uniforms of the last :meth:`draw`."""
        if used == self._drawn:
            return
        bg: Any = self.rng.bit_generator
        before = self._state
        bg.state = before
        if type(bg) in _ONE_WORD_PER_DOUBLE:
            bg.advance(used)
            after = dict(bg.state)
            after["has_uint32"], after["uinteger"] = before["has_uint32"], before["uinteger"]
            bg.state = after
        elif used:
            self.rng.random(used)
        self._drawn = used

    def refill(self, used: int, cap: int) -> np.ndarray:
        """:meth:`settle` after ``used``, then the next uniforms in a buffer twice as large
        (at most ``cap``; a new array): a block starts small, so that a call that runs a short
        episode draws (and gives back) few numbers, and grows for long runs."""
        self.settle(used)
        if self.buf.size < cap:
            self.buf = np.empty(min(2 * self.buf.size, cap))
        return self.draw(self.buf.size)
