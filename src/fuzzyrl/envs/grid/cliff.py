"""CliffWorld: Sutton & Barto's cliff-walking task (Example 6.6), as in Costello 2007 §3.2."""

from __future__ import annotations

from typing import Any

import numpy as np

from fuzzyrl.envs.grid.grid import GridWorldEnv
from fuzzyrl.envs.tabular import Outcome, TransitionTables

ROWS, COLS = 4, 12
START = (3, 0)
GOAL = (3, 11)
STEP_REWARD = -1.0
CLIFF_REWARD = -100.0
UP, RIGHT, DOWN, LEFT = 0, 1, 2, 3
MOVES = ((-1, 0), (0, 1), (1, 0), (0, -1))


def _cliff_tables(is_slippery: bool) -> tuple[TransitionTables, np.ndarray]:
    labels = np.full((ROWS, COLS), ".", dtype="<U1")
    labels[3, 1:-1] = "C"
    labels[START] = "S"
    labels[GOAL] = "G"
    start = START[0] * COLS + START[1]
    outcomes: list[list[list[Outcome]]] = []
    for s in range(ROWS * COLS):
        r, c = divmod(s, COLS)
        row: list[list[Outcome]] = []
        for a in range(4):
            tried = [(a - 1) % 4, a, (a + 1) % 4] if is_slippery else [a]
            outs: list[Outcome] = []
            for m in tried:
                nr = min(max(r + MOVES[m][0], 0), ROWS - 1)
                nc = min(max(c + MOVES[m][1], 0), COLS - 1)
                p = 1.0 / len(tried)
                if labels[nr, nc] == "C":
                    outs.append((p, start, CLIFF_REWARD, False))
                else:
                    outs.append((p, nr * COLS + nc, STEP_REWARD, (nr, nc) == GOAL))
            row.append(outs)
        outcomes.append(row)
    initial = np.zeros(ROWS * COLS)
    initial[start] = 1.0
    return TransitionTables.from_outcomes(outcomes, initial), labels


class CliffWorld(GridWorldEnv):
    """
    The cliff-walking grid world of Sutton & Barto (1998, Example 6.6), used by Costello
    (2007 §3.2) to verify a Q-learner before the soccer game.

    ## Description
    A 4 × 12 grid.  The agent starts in the bottom-left cell and must reach the bottom-right
    cell.  The ten cells between them on the bottom row are the cliff: stepping into one costs
    −100 and sends the agent back to the start (the episode goes on).  With ε-greedy
    exploration (ε = 0.1) Sarsa learns the safe path along the top and Q-learning the
    cliff-edge path, which does worse online.

    ## Action Space
    `Discrete(4)`:

    | Num | Action |
    |-----|--------|
    | 0   | up     |
    | 1   | right  |
    | 2   | down   |
    | 3   | left   |

    A move off the grid leaves the agent where it is.

    ## Observation Space
    `Discrete(48)`: `row * 12 + col`, row 0 at the top.  The start is 36, the goal 47.

    ## Starting State
    Always 36, the bottom-left cell.

    ## Rewards
    | event | reward |
    |-------|--------|
    | each step not into the cliff | −1 |
    | a step into the cliff (back to start) | −100 |

    ## Episode End
    Terminated when the agent enters the goal (47).  Registered with
    `max_episode_steps=1000` (truncation).

    ## Information
    `step()` and `reset()` return `{"prob": p}`, the probability of the outcome that
    happened (1.0 unless `is_slippery`).

    ## Arguments
    | argument | default | meaning |
    |----------|---------|---------|
    | `render_mode` | `None` | `"ansi"`, `"rgb_array"` or `"human"` (a pygame window) |
    | `is_slippery` | `False` | move in the chosen or a perpendicular direction, 1/3 each |

    The transition model `P[s][a]` equals Gymnasium's `CliffWalking-v1` for every state and
    action, and so do the random draws: the same seed gives the same trajectory.

    ## References
    R. Sutton and A. Barto, *Reinforcement Learning: An Introduction*, 1998, Example 6.6.
    D. Costello, *The Application of Reinforcement Learning to the Simple Soccer Game*,
    MSc thesis, NUI Galway, 2007, §3.2.

    ## Version History
    - v0: initial version.
    """

    action_moves = MOVES

    def __init__(self, render_mode: str | None = None, is_slippery: bool = False) -> None:
        tables, labels = _cliff_tables(bool(is_slippery))
        super().__init__(tables, labels, render_mode)
        self.is_slippery = bool(is_slippery)
        self.start_state_index = START[0] * COLS + START[1]
        self.goal_state_index = GOAL[0] * COLS + GOAL[1]

    def greedy_path(self, q_table: Any, max_steps: int = 200) -> list[int]:
        """The states visited by the greedy policy of ``q_table`` from the start (lowest
        index among tied actions), stopping at the goal, the cliff or ``max_steps``."""
        q = np.asarray(q_table)
        s, path = self.start_state_index, [self.start_state_index]
        for _ in range(max_steps):
            a = int(np.argmax(q[s]))
            k = 0
            s2 = int(self.tables.next_state[s, a, k])
            if self.tables.reward[s, a, k] == CLIFF_REWARD:
                path.append(-1)
                break
            s = s2
            path.append(s)
            if s == self.goal_state_index:
                break
        return path
