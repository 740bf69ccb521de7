"""A plant whose dynamics switch between behaviours: the world of RL survey §4.4.

The survey's multiple non-parametric model learner (§4.4, its reference 9) controls
"the value of an output variable of a plant which undergoes structural changes in its
behavior".  The survey gives no plant; this is ours: a first-order lag whose gain, offset
and time constant switch between a few behaviours on a schedule or at random.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium import spaces

from fuzzyrl import validation as v
from fuzzyrl.envs.actions import discrete_action, need_reset
from fuzzyrl.envs.state_checks import COUNT, Int, Real, Record, checked
from fuzzyrl.envs.window import WindowedEnv
from fuzzyrl.errors import ConfigError


@dataclass(frozen=True)
class Behaviour:
    """One qualitative behaviour: ``y' = y + (gain·u + offset − y) / time_constant``.

    Its steady output under a constant control ``u`` is ``gain·u + offset``.
    """

    name: str
    gain: float
    offset: float
    time_constant: float

    def __post_init__(self) -> None:
        where = f"Behaviour {self.name!r}"
        object.__setattr__(self, "gain", v.as_finite_float("gain", self.gain, where))
        object.__setattr__(self, "offset", v.as_finite_float("offset", self.offset, where))
        object.__setattr__(
            self, "time_constant", v.check_range("time_constant", self.time_constant, 1.0, None, where=where)
        )

    def next_output(self, y: float, u: float) -> float:
        return y + (self.gain * u + self.offset - y) / self.time_constant


#: The default behaviours: each holds the set point 5 with a different control level, and the
#: third reverses the actuator (more control gives less output).
BEHAVIOURS: tuple[Behaviour, ...] = (
    Behaviour("nominal", gain=2.5, offset=0.0, time_constant=2.0),
    Behaviour("weak actuator", gain=1.25, offset=0.0, time_constant=3.0),
    Behaviour("reversed actuator", gain=-2.5, offset=10.0, time_constant=1.5),
)
SWITCHING = ("schedule", "random")


def _behaviours(value: Any) -> tuple[Behaviour, ...]:
    if value is None:
        return BEHAVIOURS
    out = []
    for i, b in enumerate(value):
        if isinstance(b, Behaviour):
            out.append(b)
        elif isinstance(b, dict):
            try:
                out.append(Behaviour(**b))
            except TypeError as exc:
                raise ConfigError(f"SwitchingPlant: behaviours[{i}]={b!r}: {exc}") from None
        else:
            raise ConfigError(
                f"SwitchingPlant: behaviours[{i}]={b!r} is not a Behaviour or a dict with name, gain, "
                "offset, time_constant"
            )
    if not out:
        raise ConfigError("SwitchingPlant: behaviours is empty; give at least one")
    return tuple(out)


class SwitchingPlant(WindowedEnv[int, int]):
    """
    A first-order plant whose dynamics switch between behaviours; drive its output to a set
    point (RL survey §4.4: restructurable control, multiple non-parametric models).

    ## Description
    The output `y ∈ [0, y_max]` follows, under control level `u` (the action index),

        y' = clip(y + (gain_i·u + offset_i − y) / T_i + ε, 0, y_max),   ε ~ N(0, noise²)

    where `i` is the current behaviour.  Default behaviours (`BEHAVIOURS`):

    | i | name | gain | offset | T | u holding y = 5 |
    |---|------|------|--------|---|-----------------|
    | 0 | nominal | 2.5 | 0 | 2 | 2 |
    | 1 | weak actuator | 1.25 | 0 | 3 | 4 |
    | 2 | reversed actuator | −2.5 | 10 | 1.5 | 2 (more u, less y) |

    With `switching="schedule"` the behaviour changes every `switch_every` steps, cycling
    through the behaviours in order (0, 1, 2, 0, 1, 2, … from the starting one), so each
    behaviour returns.  With
    `switching="random"` each step switches with probability `switch_prob` to one of the
    other behaviours, uniformly.  The learner is not told the behaviour.

    ## Action Space
    `Discrete(n_actions)`: the control level `u = action` (0 … n_actions − 1).

    ## Observation Space
    `Discrete(n_levels)`: the output level `round(y / y_max · (n_levels − 1))`.

    ## Starting State
    `y` uniform on `[0, y_max]`; behaviour 0 (`"schedule"`) or a uniform one (`"random"`).
    `reset(options={"output": y, "behaviour": i})` sets either.

    ## Rewards
    `−|y' − set_point|`, the set-point error after the step.

    ## Episode End
    Never terminates (a continuing control task).  Registered with
    `max_episode_steps=1000` (truncation).

    ## Information
    `step()` and `reset()` return `{"behaviour": i, "output": y, "error": y - set_point}`
    for plots and tests; a learner must not read them.

    ## Arguments
    | argument | default | meaning |
    |----------|---------|---------|
    | `behaviours` | `BEHAVIOURS` | `Behaviour`s or dicts (name, gain, offset, time_constant) |
    | `switching` | `"schedule"` | `"schedule"` or `"random"` |
    | `switch_every` | 200 | steps between switches (`"schedule"`) |
    | `switch_prob` | 0.005 | switch probability per step (`"random"`) |
    | `set_point` | 5.0 | the target output |
    | `y_max` | 10.0 | the output range is `[0, y_max]` |
    | `n_levels` | 11 | observation levels |
    | `n_actions` | 5 | control levels |
    | `noise` | 0.1 | standard deviation of the output noise |
    | `render_mode` | `None` | `"ansi"`, `"rgb_array"` or `"human"` (a pygame window) |

    Random draws, in order: reset draws `y` (one `random()`), then the behaviour when
    `"random"` (one `random()`); each step draws one `normal()` when `noise > 0`, and one
    `random()` (plus one to pick the new behaviour on a switch) when `"random"`.  The
    behaviour clock `t` counts steps since reset.

    ## References
    RL survey §4.4 (a multiple non-parametric model RL architecture, Fig. 5, and its reference
    9 on restructurable control).  The plant's equations are ours: the survey gives none.

    ## Version History
    - v0: initial version.
    """

    metadata: dict[str, Any] = {"render_modes": ["ansi", "rgb_array", "human"], "render_fps": 10}

    def __init__(
        self,
        behaviours: Sequence[Behaviour | dict[str, Any]] | None = None,
        switching: str = "schedule",
        switch_every: int = 200,
        switch_prob: float = 0.005,
        set_point: float = 5.0,
        y_max: float = 10.0,
        n_levels: int = 11,
        n_actions: int = 5,
        noise: float = 0.1,
        render_mode: str | None = None,
    ) -> None:
        where = "SwitchingPlant"
        self.behaviours = _behaviours(behaviours)
        self.switching = v.check_choice("switching", switching, SWITCHING, where)
        self.switch_every = v.check_int("switch_every", switch_every, 1, where=where)
        self.switch_prob = v.check_range("switch_prob", switch_prob, 0.0, 1.0, where=where)
        self.y_max = v.check_range("y_max", y_max, 0.0, None, low_inclusive=False, where=where)
        self.set_point = v.check_range("set_point", set_point, 0.0, self.y_max, where=where)
        self.n_levels = v.check_int("n_levels", n_levels, 2, where=where)
        self.n_actions = v.check_int("n_actions", n_actions, 2, where=where)
        self.noise = v.check_range("noise", noise, 0.0, None, where=where)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ConfigError(
                f"{where}: render_mode={render_mode!r} is not supported; choose one of "
                f"{self.metadata['render_modes']} or None"
            )
        self.render_mode = render_mode
        self.observation_space = spaces.Discrete(self.n_levels)  # type: ignore[assignment]
        self.action_space = spaces.Discrete(self.n_actions)  # type: ignore[assignment]
        self.y = 0.0
        self.behaviour = 0
        self.t = 0

    # ------------------------------------------------------------------ dynamics
    def level(self, y: float) -> int:
        """The observation level of output ``y``."""
        return int(round(y / self.y_max * (self.n_levels - 1)))

    @property
    def set_level(self) -> int:
        """The observation level of the set point."""
        return self.level(self.set_point)

    def _info(self) -> dict[str, Any]:
        return {"behaviour": self.behaviour, "output": self.y, "error": self.y - self.set_point}

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[int, dict[str, Any]]:
        super().reset(seed=seed)
        rng = self.np_random
        self.y = float(rng.random()) * self.y_max
        if self.switching == "random":
            self.behaviour = min(int(rng.random() * len(self.behaviours)), len(self.behaviours) - 1)
        else:
            self.behaviour = 0
        self.t = 0
        opts = options or {}
        if "output" in opts:
            self.y = v.check_range("options['output']", opts["output"], 0.0, self.y_max, where="SwitchingPlant.reset")
        if "behaviour" in opts:
            self.behaviour = v.check_int(
                "options['behaviour']", opts["behaviour"], 0, len(self.behaviours) - 1, where="SwitchingPlant.reset"
            )
        self.render_if_human()
        return self.level(self.y), self._info()

    def _switch(self) -> None:
        n = len(self.behaviours)
        if self.switching == "schedule":
            if self.t % self.switch_every == 0:
                self.behaviour = (self.behaviour + 1) % n
        elif n > 1 and self.np_random.random() < self.switch_prob:
            k = min(int(self.np_random.random() * (n - 1)), n - 2)
            self.behaviour = k if k < self.behaviour else k + 1

    def step(self, action: int) -> tuple[int, float, bool, bool, dict[str, Any]]:
        if not self._was_reset:
            raise need_reset("SwitchingPlant")
        u = discrete_action("SwitchingPlant", action, self.n_actions)
        y = self.behaviours[self.behaviour].next_output(self.y, float(u))
        if self.noise > 0:
            y += self.noise * float(self.np_random.normal())
        self.y = min(max(y, 0.0), self.y_max)
        self.t += 1
        self._switch()
        self.render_if_human()
        return self.level(self.y), -abs(self.y - self.set_point), False, False, self._info()

    # ------------------------------------------------------------------ checkpoints
    def get_state(self) -> dict[str, Any]:
        """The plant's state as JSON-ready values (the generator is checkpointed apart)."""
        return {"y": self.y, "behaviour": self.behaviour, "t": self.t}

    def set_state(self, state: dict[str, Any]) -> None:
        """Restore :meth:`get_state` (every value checked first: a SaveFileError naming it)."""
        d = checked("SwitchingPlant state", state, Record({
            "y": Real(0.0, self.y_max), "behaviour": Int(0, len(self.behaviours) - 1), "t": COUNT}))  # fmt: skip
        self.y, self.behaviour, self.t = d["y"], d["behaviour"], d["t"]

    # ------------------------------------------------------------------ pictures
    def render(self) -> Any:
        if self.render_mode is None:
            return None
        if self.render_mode == "ansi":
            cells = ["-"] * self.n_levels
            cells[self.set_level] = "|"
            cells[self.level(self.y)] = "*"
            name = self.behaviours[self.behaviour].name
            return f"[{''.join(cells)}] y={self.y:.2f} set={self.set_point:g} behaviour={self.behaviour} ({name})\n"
        cell = 16
        img = np.full((cell, self.n_levels * cell, 3), 245, dtype=np.uint8)
        img[:, self.set_level * cell : (self.set_level + 1) * cell] = (90, 190, 90)
        x = int(self.y / self.y_max * (self.n_levels * cell - 1))
        img[:, max(x - 1, 0) : x + 2] = (30, 30, 110)
        return self.present(img)
