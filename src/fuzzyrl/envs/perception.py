"""A world with perceptual aliasing, its perception function, and a fixed-sensor wrapper.

RL survey §5 (Whitehead & Ballard): the agent's sensory-motor system has a configuration
``C``; its perception ``P: S_e × C → S_i`` maps a world state and a configuration to an
internal representation.  Through a fixed configuration several world states look the same
(perceptual aliasing).  :class:`AliasingWorld` is a small world built so that every
configuration aliases some states, while in every state one configuration gives an
unambiguous representation: the active learner must learn where to look.
"""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from fuzzyrl import validation as v
from fuzzyrl.envs.actions import discrete_action, need_reset
from fuzzyrl.envs.state_checks import Int, Items, Record, Seq, checked
from fuzzyrl.envs.window import WindowedEnv
from fuzzyrl.errors import ConfigError
from fuzzyrl.persistence.loadcheck import Loaded

NORTH, EAST, SOUTH, WEST, GRAB = 0, 1, 2, 3, 4
MOVES = ((-1, 0), (0, 1), (1, 0), (0, -1), (0, 0))
OBJECT_LETTERS = "RBGYCM"
_OBJECT_COLOURS = ((200, 60, 60), (60, 90, 210), (60, 170, 60), (220, 200, 40), (40, 190, 200), (190, 60, 190))


#: the most cells a world may have (each reset draws a permutation of them)
MAX_CELLS = 1_000_000

class MarkerPerception:
    """``P: S_e × C → S_i`` of :class:`AliasingWorld`: a marker on object ``c``.

    Configuration ``c`` puts the sensor's marker on object ``c``; the internal
    representation is what the marker registers: the colour of the signal light and the
    offset from the agent to the marked object on the torus,

        view = light · (H·W) + ((row_c − row_agent) mod H) · W + ((col_c − col_agent) mod W).

    The marked object's identity is not part of the view (the internal states of different
    configurations are kept apart by the learner, which indexes ``(c, view)``).
    """

    def __init__(self, height: int, width: int, n_objects: int) -> None:
        self.height, self.width, self.n_objects = height, width, n_objects

    @property
    def n_configs(self) -> int:
        return self.n_objects

    @property
    def n_views(self) -> int:
        """Views per configuration."""
        return self.n_objects * self.height * self.width

    def perceive(self, obs: Any, config: int) -> int:
        """The internal representation of world state ``obs`` under configuration ``config``."""
        o = [int(x) for x in np.asarray(obs).ravel()]
        c = int(config)
        if not 0 <= c < self.n_objects:
            raise ConfigError(f"MarkerPerception: configuration {config!r} is not in [0, {self.n_objects})")
        dr = (o[2 + 2 * c] - o[0]) % self.height
        dc = (o[3 + 2 * c] - o[1]) % self.width
        return (o[-1] * self.height + dr) * self.width + dc

    def perceive_all(self, obs: Any) -> list[int]:
        """The views of every configuration, in configuration order (the perceptual cycle's
        candidate set)."""
        return [self.perceive(obs, c) for c in range(self.n_objects)]

    def describe(self, view: int) -> tuple[int, int, int]:
        """``(light, d_row, d_col)`` of a view."""
        rest, dc = divmod(int(view), self.width)
        light, dr = divmod(rest, self.height)
        return light, dr, dc


class AliasingWorld(WindowedEnv[np.ndarray, int]):
    """
    A small torus with coloured objects and a signal light naming the one to grab; any fixed
    sensor configuration aliases world states (RL survey §5, Whitehead & Ballard 1991).

    ## Description
    A `height × width` grid whose edges wrap (a torus: every cell looks alike from inside,
    so an offset to an object is a complete description of where it is).  `n_objects`
    objects (R, B, …) lie on distinct cells; a signal light shows the colour of the target.
    Grabbing the target earns 1 and ends the episode; grabbing another object ends it with
    nothing.  The world state is fully observed; the agent's perception
    (`env.perception`, a `MarkerPerception`) registers only the light and the offset to the
    object its marker is on.  With the marker on the target the view is unambiguous (its
    value depends on nothing else); on another object it aliases every placement of the
    target.  No single configuration works in every episode.

    ## Action Space
    `Discrete(5)`:

    | Num | Action |
    |-----|--------|
    | 0 | north (row − 1) |
    | 1 | east (col + 1) |
    | 2 | south |
    | 3 | west |
    | 4 | grab the object in the agent's cell (nothing if none) |

    ## Observation Space
    `MultiDiscrete([H, W, H, W, …, n_objects])`: the agent's row and column, each object's
    row and column, and the light (the index of the target object).

    ## Starting State
    The agent and the objects on distinct uniformly drawn cells, the light uniform.
    `reset(options={"agent": (r, c), "objects": [(r, c), …], "target": k})` fixes them.

    ## Rewards
    1 for grabbing the target, 0 otherwise.

    ## Episode End
    Terminated on any grab of an object.  Registered with `max_episode_steps=50`.

    ## Information
    `step()` and `reset()` return `{"target": k, "grabbed": j}`, `j` the object grabbed at
    this step or −1.

    ## Arguments
    | argument | default | meaning |
    |----------|---------|---------|
    | `height`, `width` | 5, 5 | the torus |
    | `n_objects` | 2 | objects (and light colours), 2 … 6 |
    | `render_mode` | `None` | `"ansi"`, `"rgb_array"` or `"human"` (a pygame window) |

    Random draws: each reset draws one permutation of the cells and one integer (the light);
    steps draw nothing (the world is deterministic, as the Lion algorithm assumes).

    ## References
    S. Whitehead and D. Ballard, *Learning to perceive and act by trial and error*, Machine
    Learning 7, 1991.  RL survey §5 (Fig. 6).  The world is ours: a coloured-marker task in
    the spirit of their blocks world, small enough for a quick run.

    ## Version History
    - v0: initial version.
    """

    metadata: dict[str, Any] = {"render_modes": ["ansi", "rgb_array", "human"], "render_fps": 4}

    def __init__(self, height: int = 5, width: int = 5, n_objects: int = 2, render_mode: str | None = None) -> None:
        where = "AliasingWorld"
        self.height = v.check_int("height", height, 2, where=where)
        self.width = v.check_int("width", width, 2, where=where)
        self.n_objects = v.check_int("n_objects", n_objects, 2, len(OBJECT_LETTERS), where=where)
        if self.height * self.width > MAX_CELLS:  # every reset draws a permutation of the cells
            raise ConfigError(f"{where}: {height}×{width} = {self.height * self.width:,} cells; at most "
                              f"{MAX_CELLS:,} are allowed")  # fmt: skip
        if self.n_objects + 1 > self.height * self.width:
            raise ConfigError(f"{where}: {self.n_objects} objects and the agent do not fit on {height}×{width} cells")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ConfigError(
                f"{where}: render_mode={render_mode!r} is not supported; choose one of "
                f"{self.metadata['render_modes']} or None"
            )
        self.render_mode = render_mode
        nvec = [self.height, self.width] * (self.n_objects + 1) + [self.n_objects]
        self.observation_space = spaces.MultiDiscrete(nvec)
        self.action_space = spaces.Discrete(len(MOVES))  # type: ignore[assignment]
        self.perception = MarkerPerception(self.height, self.width, self.n_objects)
        self.agent = (0, 0)
        self.objects: list[tuple[int, int]] = [(0, 1 + k) for k in range(self.n_objects)]
        self.target = 0

    def _obs(self) -> np.ndarray:
        flat = [*self.agent, *(x for rc in self.objects for x in rc), self.target]
        return np.asarray(flat, dtype=np.int64)

    def _cell(self, value: Any, name: str) -> tuple[int, int]:
        try:
            r, c = (int(x) for x in value)
        except (TypeError, ValueError):
            raise ConfigError(f"AliasingWorld.reset: {name}={value!r} is not a (row, col) pair") from None
        if not (0 <= r < self.height and 0 <= c < self.width):
            raise ConfigError(f"AliasingWorld.reset: {name}={value!r} is off the {self.height}×{self.width} grid")
        return r, c

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        cells = self.np_random.permutation(self.height * self.width)[: self.n_objects + 1]
        self.agent = divmod(int(cells[0]), self.width)
        self.objects = [divmod(int(x), self.width) for x in cells[1:]]
        self.target = int(self.np_random.integers(self.n_objects))
        self._apply_options(options or {})
        self.render_if_human()
        return self._obs(), {"target": self.target, "grabbed": -1}

    def _apply_options(self, opts: dict[str, Any], where: str = "AliasingWorld.reset",
                       agent_on_object: bool = False) -> None:  # fmt: skip
        """Place the agent, the objects and the light (all checked before any is set).  The
        objects need cells of their own; the agent may stand on an object only in a saved state
        (``set_state``): play puts it there before a grab, a reset never does."""
        agent = self._cell(opts["agent"], "agent") if "agent" in opts else self.agent
        objects = self.objects
        if "objects" in opts:
            objects = [self._cell(o, f"objects[{i}]") for i, o in enumerate(opts["objects"])]
            if len(objects) != self.n_objects:
                raise ConfigError(f"{where}: objects needs {self.n_objects} cells, got {len(objects)}")
            if len(set(objects)) != self.n_objects:
                raise ConfigError(f"{where}: objects {objects} share a cell")
        target = self.target
        if "target" in opts:
            target = v.check_int("target", opts["target"], 0, self.n_objects - 1, where=where)
        if not agent_on_object and agent in objects:
            raise ConfigError(f"{where}: agent {agent} and objects {objects} share a cell")
        self.agent, self.objects, self.target = agent, objects, target

    def step(self, action: int) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if not self._was_reset:
            raise need_reset("AliasingWorld")
        a = discrete_action("AliasingWorld", action, len(MOVES))
        grabbed = -1
        if a == GRAB:
            if self.agent in self.objects:
                grabbed = self.objects.index(self.agent)
        else:
            dr, dc = MOVES[a]
            self.agent = ((self.agent[0] + dr) % self.height, (self.agent[1] + dc) % self.width)
        reward = 1.0 if grabbed == self.target else 0.0
        self.render_if_human()
        return self._obs(), reward, grabbed >= 0, False, {"target": self.target, "grabbed": grabbed}

    # ------------------------------------------------------------------ checkpoints
    def get_state(self) -> dict[str, Any]:
        """The world state as JSON-ready values (the generator is checkpointed apart)."""
        return {"agent": list(self.agent), "objects": [list(o) for o in self.objects], "target": self.target}

    def set_state(self, state: dict[str, Any]) -> None:
        """Restore :meth:`get_state` (every value checked first: a SaveFileError naming it); the
        agent may stand on an object (play puts it there before a grab), objects have cells
        of their own."""
        where = "AliasingWorld state"
        cell = Items((Int(0, self.height - 1), Int(0, self.width - 1)))
        d = checked(where, state, Record({"agent": cell, "objects": Seq(cell, length=self.n_objects),
                                          "target": Int(0, self.n_objects - 1)}))  # fmt: skip
        objects = [tuple(o) for o in d["objects"]]
        if len(set(objects)) != len(objects):
            raise Loaded(where).fail(f"'objects' = {d['objects']} share a cell")
        self.agent, self.objects, self.target = tuple(d["agent"]), objects, d["target"]

    # ------------------------------------------------------------------ pictures
    def render(self) -> Any:
        if self.render_mode is None:
            return None
        if self.render_mode == "ansi":
            grid = [["." for _ in range(self.width)] for _ in range(self.height)]
            for k, (r, c) in enumerate(self.objects):
                grid[r][c] = OBJECT_LETTERS[k]
            r, c = self.agent
            grid[r][c] = "@"
            text = "\n".join(" ".join(row) for row in grid)
            return f"{text}\nlight: {OBJECT_LETTERS[self.target]}\n"
        cell = 24
        img = np.full((self.height * cell, self.width * cell, 3), 245, dtype=np.uint8)
        for k, (r, c) in enumerate(self.objects):
            img[r * cell + 4 : (r + 1) * cell - 4, c * cell + 4 : (c + 1) * cell - 4] = _OBJECT_COLOURS[k]
        r, c = self.agent
        img[r * cell + 8 : (r + 1) * cell - 8, c * cell + 8 : (c + 1) * cell - 8] = (30, 30, 30)
        img[:3, :] = _OBJECT_COLOURS[self.target]  # the light, as a stripe along the top
        img[::cell, :] = 150
        img[:, ::cell] = 150
        return self.present(img)


class FixedPerception(gymnasium.ObservationWrapper[int, int, np.ndarray]):
    """The input function of a learner that cannot choose what it perceives: the world seen
    through one fixed configuration, ``obs ↦ P(obs, config)``, as ``Discrete(n_views)``."""

    def __init__(self, env: gymnasium.Env[Any, Any], config: int = 0) -> None:
        super().__init__(env)
        perception = getattr(env.unwrapped, "perception", None)
        if perception is None:
            raise ConfigError(f"FixedPerception: {env.unwrapped!r} has no 'perception' (P: S_e × C → S_i)")
        self.perception = perception
        self.config = v.check_int("config", config, 0, perception.n_configs - 1, where="FixedPerception")
        self.observation_space = spaces.Discrete(perception.n_views)  # type: ignore[assignment]

    def observation(self, observation: np.ndarray) -> int:
        return int(self.perception.perceive(observation, self.config))
