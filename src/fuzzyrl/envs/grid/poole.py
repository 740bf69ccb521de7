"""Poole's GridWorld: David Poole's Java Q-learning demo, as described in Costello 2007 §3.3.1."""

from __future__ import annotations

import numpy as np

from fuzzyrl.envs.grid.grid import GridWorldEnv
from fuzzyrl.envs.tabular import Outcome, TransitionTables
from fuzzyrl.validation import check_range

SIZE = 10
LEFT, UP, RIGHT, DOWN = 0, 1, 2, 3
#: ``(d_row, d_col)`` = ``(d_y, d_x)`` of each action in Poole's coding.
MOVES = ((0, -1), (-1, 0), (0, 1), (1, 0))
#: reward of acting in a cell, keyed by ``(x, y)``; the positive ones teleport to a corner.
CELL_REWARDS: dict[tuple[int, int], float] = {
    (9, 8): 10.0,
    (8, 3): 3.0,
    (4, 5): -5.0,
    (4, 8): -10.0,
}
WALL_REWARD = -1.0
#: the four corners as ``(x, y)``, in the order of their teleport outcomes.
CORNERS = ((0, 0), (SIZE - 1, 0), (0, SIZE - 1), (SIZE - 1, SIZE - 1))


def state_of(x: int, y: int) -> int:
    """The state index of cell ``(x, y)``: ``y * 10 + x``."""
    return int(y) * SIZE + int(x)


def _move_outcomes(x: int, y: int, action: int, noise: float) -> list[Outcome]:
    """The outcomes of trying ``action`` in a non-teleporting cell ``(x, y)``: one per
    direction actually taken (in action order), zero-probability directions left out."""
    base = CELL_REWARDS.get((x, y), 0.0)
    outs: list[Outcome] = []
    for d in range(4):
        p = 1.0 - noise if d == action else noise / 3.0
        if p <= 0.0:
            continue
        dy, dx = MOVES[d]
        nx, ny = x + dx, y + dy
        if 0 <= nx < SIZE and 0 <= ny < SIZE:
            outs.append((p, state_of(nx, ny), base, False))
        else:
            outs.append((p, state_of(x, y), base + WALL_REWARD, False))
    return outs


def _poole_tables(noise: float, random_restarts: bool) -> tuple[TransitionTables, np.ndarray]:
    corners = [state_of(x, y) for x, y in (CORNERS if random_restarts else CORNERS[:1])]
    outcomes: list[list[list[Outcome]]] = []
    for s in range(SIZE * SIZE):
        y, x = divmod(s, SIZE)
        r = CELL_REWARDS.get((x, y), 0.0)
        if r > 0:
            teleport = [(1.0 / len(corners), c, r, False) for c in corners]
            outcomes.append([list(teleport) for _ in range(4)])
        else:
            outcomes.append([_move_outcomes(x, y, a, noise) for a in range(4)])
    initial = np.zeros(SIZE * SIZE)
    initial[corners] = 1.0 / len(corners)
    labels = np.full((SIZE, SIZE), ".", dtype="<U1")
    for (x, y), r in CELL_REWARDS.items():
        labels[y, x] = "+" if r > 0 else "-"
    return TransitionTables.from_outcomes(outcomes, initial), labels


class PooleGridWorld(GridWorldEnv):
    """
    David Poole's GridWorld, the Java Q-learning demonstration that Costello (2007
    §3.3) used to debug and verify his learner.

    ## Description
    A 10 × 10 grid; cells are written `(x, y)`, `x` across (0 at the left) and `y` down
    (0 at the top).  Four cells reward the agent when it *acts* in them (on leaving, not on
    entering):

    | cell `(x, y)` | state | reward | effect |
    |---------------|-------|--------|--------|
    | (9, 8) | 89 | +10 | teleport to a corner, whatever the action |
    | (8, 3) | 38 | +3  | teleport to a corner, whatever the action |
    | (4, 5) | 54 | −5  | the move happens as usual |
    | (4, 8) | 84 | −10 | the move happens as usual |

    Outside the two positive cells the chosen direction is taken with probability
    `1 − noise`, and each of the other three with `noise / 3` (control noise).  A move that
    would leave the grid bumps the outer wall: reward −1 and no move.  The rule is
    additive: acting in a cell gives the cell's reward plus −1 if the move bumps the wall
    (with this layout the two negative cells are not on the wall, so the sum never mixes
    them).  There is no wall penalty in a positive cell: the teleport replaces the move.

    ## Action Space
    `Discrete(4)`, in Poole's coding (Costello made his C++ learner use the same):

    | Num | Action | move `(dx, dy)` |
    |-----|--------|-----------------|
    | 0   | left   | (−1, 0) |
    | 1   | up     | (0, −1) |
    | 2   | right  | (+1, 0) |
    | 3   | down   | (0, +1) |

    ## Observation Space
    `Discrete(100)`: `y * 10 + x` (row `y`, column `x`).

    ## Starting State
    With `random_restarts=True` (the default) a corner chosen uniformly at random,
    `{0, 9, 90, 99}` — the same distribution as the teleport, so a reset looks like a visit
    to a positive cell.  With `random_restarts=False` always the corner (0, 0), state 0, and
    the teleport also always goes to (0, 0).

    ## Rewards
    | event | reward |
    |-------|--------|
    | acting in (9, 8) | +10 (and teleport) |
    | acting in (8, 3) | +3 (and teleport) |
    | acting in (4, 5) | −5 |
    | acting in (4, 8) | −10 |
    | bumping the outer wall (outside a positive cell) | −1, added to the cell's reward |
    | any other step | 0 |

    ## Episode End
    A continuing task: never terminated.  Registered with `max_episode_steps=1000`
    (truncation); the thesis ran for a number of steps (about 10⁷ for the optimal policy).

    ## Information
    `step()` and `reset()` return `{"prob": p}`, the probability of the outcome that
    happened (1.0 at reset).

    ## Arguments
    | argument | default | meaning |
    |----------|---------|---------|
    | `render_mode` | `None` | `"ansi"`, `"rgb_array"` or `"human"` (a pygame window) |
    | `noise` | `0.3` | control noise in [0, 1]; 0 turns it off |
    | `random_restarts` | `True` | teleport to / start in a random corner; `False`: always (0, 0) |

    With `noise=0` and `random_restarts=False` the world is deterministic, the setting of the
    thesis's comparison tests (§3.3.2).

    ## References
    D. Poole, *GridWorld* Java applet (Q-learning demo), University of British Columbia.
    D. Costello, *The Application of Reinforcement Learning to the Simple Soccer Game*,
    MSc thesis, NUI Galway, 2007, §3.3.

    ## Version History
    - v0: initial version.
    """

    action_moves = MOVES
    action_arrows = ("<", "^", ">", "v")

    def __init__(
        self, render_mode: str | None = None, noise: float = 0.3, random_restarts: bool = True
    ) -> None:
        self.noise = check_range("noise", noise, 0.0, 1.0, where="PooleGridWorld")
        self.random_restarts = bool(random_restarts)
        tables, labels = _poole_tables(self.noise, self.random_restarts)
        super().__init__(tables, labels, render_mode)

    @staticmethod
    def xy(state: int) -> tuple[int, int]:
        """``(x, y)`` of ``state``."""
        y, x = divmod(int(state), SIZE)
        return x, y
