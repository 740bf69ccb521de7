"""The field player's message handler as a decision point (Costello 2007 §4.2.3, Appendix B).

When a field player receives a message other than GoHome (an environment rule: go to the
default home region), its handler reads seven booleans and picks a 7-bit action mask.

State bits, most significant first (the thesis's ``toDec``; state 36 = 0100100 is "not in
SupportAttacker, no receiver, ball not kickable, message SupportAttacker"):

| bit | value | sensor |
|-----|-------|--------|
| 6 | 64 | the player is in SupportAttacker |
| 5 | 32 | its team has no receiver |
| 4 | 16 | the ball is within kicking range |
| 3 | 8  | message = ReceiveBall |
| 2 | 4  | message = SupportAttacker |
| 1 | 2  | message = Wait |
| 0 | 1  | message = PassToMe |

Action bits, most significant first, applied in this order (the thesis's ``act``):

| bit | value | component | valid when |
|-----|-------|-----------|------------|
| 6 | 64 | switch to ReceiveBall | always |
| 5 | 32 | steer to the team's support spot | always |
| 4 | 16 | switch to SupportAttacker | always |
| 3 | 8  | switch to Wait | always |
| 2 | 4  | find support (pick and message the best supporting attacker) | always |
| 1 | 2  | pass to the requester | message = PassToMe and the ball is kickable |
| 0 | 1  | go to the receiving position | message = ReceiveBall |

**Two act semantics** (``SoccerParams.act_semantics``):

* ``"fuzzyrl"`` (ours, the default): the number is read as seven bits; an invalid component
  does nothing, and so does a switch to the state the player is in (the thesis, Table 2:
  action 2 in state A "was identical" to doing nothing); passing needs the ball kickable.
* ``"thesis"``: the thesis's ``act`` as its listing reads (Appendix B).  ``toVect`` writes
  the number in binary *without leading zeros* and ``act`` walks that vector from the first
  component, stopping at its end (``if(i >= len) return;``): the components of number ``a``
  are ``a << (7 − bit_length(a))``, so every action but 0 begins with
  ``ChangeState(ReceiveBall)`` (:func:`thesis_components`).  ``ChangeState`` is called
  whenever its bit is set (Buckland's ``StateMachine::ChangeState`` exits the current state
  and enters the new one, also when they are the same).  The pass component is guarded only
  by the message (``if (telegram.Msg == Msg_PassToMe)``): the ball is kicked at the
  requester with the max passing force from wherever it is, and ReceiveBall is sent to him.
  Going to the receiving position still needs ReceiveBall, as in the listing.

The number a 128-action handler picks is turned into components by :func:`act_components`
with the match's act semantics; the four macro actions (below) are component sets already
and are not read by ``toVect`` (they carry out their components under the semantics' rules).

The scripted default handler (Buckland's GlobalPlayerState::OnMessage) is a function of these
seven bits, so it is a 128-entry table, :data:`DEFAULT_ACTIONS`.  The four-action variant
(thesis §4.2.6 reduces 128 actions "to four" without naming them) offers the default's four
message branches as macro actions: 0 receive (switch to ReceiveBall + go to the receiving
position), 1 support (steer to the support spot + switch to SupportAttacker), 2 wait, 3 accept
the pass request (when the team has no receiver and the ball is kickable: pass + switch to
Wait + find support; else nothing).  The default is then reachable: answer each message with
its own branch.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from fuzzyrl.envs.soccer.params import ACT_SEMANTICS
from fuzzyrl.errors import ConfigError

N_STATES = 128
N_ACTIONS = 128
N_FOUR_ACTIONS = 4

S_IN_SUPPORT, S_NO_RECEIVER, S_KICKABLE = 64, 32, 16
S_MSG_RECEIVE, S_MSG_SUPPORT, S_MSG_WAIT, S_MSG_PASS = 8, 4, 2, 1

A_RECEIVE, A_STEER_SPOT, A_SUPPORT, A_WAIT, A_FIND_SUPPORT, A_PASS, A_GO_RECEIVE = 64, 32, 16, 8, 4, 2, 1
ACTION_NAMES = ("switch_receive_ball", "steer_to_support_spot", "switch_support_attacker", "switch_wait",
                "find_support", "pass_to_requester", "go_to_receiving_position")  # fmt: skip

FOUR_ACTION_MASKS = (A_RECEIVE | A_GO_RECEIVE, A_STEER_SPOT | A_SUPPORT, A_WAIT, A_WAIT | A_FIND_SUPPORT | A_PASS)
FOUR_ACTION_NAMES = ("receive", "support", "wait", "accept_pass_request")

# A policy maps (state, game, player) to a 7-bit action mask; ``game`` is the match
# (:class:`~fuzzyrl.envs.soccer.game.SoccerGame`, which imports this module: typed Any here).
Policy = Callable[[int, Any, int], int]


def encode_state(bits: tuple[bool, bool, bool, bool, bool, bool, bool]) -> int:
    """Seven booleans, first one most significant (the thesis's ``toDec``)."""
    out = 0
    for b in bits:
        out = (out << 1) | int(bool(b))
    return out


def decode_bits(number: int) -> tuple[bool, ...]:
    """The seven bits of a state or action, most significant first (fixed width)."""
    return tuple(bool((number >> (6 - i)) & 1) for i in range(7))


def default_mask(state: int) -> int:
    """What Buckland's scripted handler does in ``state`` (GoHome excluded)."""
    if state & S_MSG_RECEIVE:
        return A_RECEIVE | A_GO_RECEIVE
    if state & S_MSG_SUPPORT:
        return 0 if state & S_IN_SUPPORT else A_STEER_SPOT | A_SUPPORT
    if state & S_MSG_WAIT:
        return A_WAIT
    if state & S_MSG_PASS:
        ok = (state & S_NO_RECEIVER) and (state & S_KICKABLE)
        return A_PASS | A_WAIT | A_FIND_SUPPORT if ok else 0
    return 0


DEFAULT_ACTIONS = np.array([default_mask(s) for s in range(N_STATES)], dtype=np.int64)


def four_action_mask(action: int, state: int) -> int:
    """The 7-bit mask of four-action ``action`` in ``state``."""
    if action == 3 and not ((state & S_MSG_PASS) and (state & S_NO_RECEIVER) and (state & S_KICKABLE)):
        return 0
    return FOUR_ACTION_MASKS[action]


def default_four_action(state: int) -> int:
    """The four-action choice that reproduces the default in ``state``."""
    if state & S_MSG_RECEIVE:
        return 0
    if state & S_MSG_SUPPORT:
        return 1
    if state & S_MSG_WAIT:
        return 2
    return 3


SCRIPTED = -1  # TablePolicy.choose: "answer with Buckland's scripted handler"


def thesis_components(action: int) -> int:
    """The components the thesis's ``act(action)`` carries out, as a 7-bit mask in ``act``'s
    order (64 = the first component): ``toVect`` drops leading zeros, so the binary digits of
    ``action`` fill the first ``bit_length(action)`` components."""
    a = int(action)
    return 0 if a <= 0 else a << (7 - a.bit_length())


def act_components(action: int, semantics: str) -> int:
    """The component mask of a 128-action number under ``semantics`` (``"fuzzyrl"``: the
    number itself; ``"thesis"``: :func:`thesis_components`)."""
    if semantics not in ACT_SEMANTICS:
        raise ConfigError(f"act_semantics={semantics!r}; choose one of {', '.join(ACT_SEMANTICS)}")
    return thesis_components(action) if semantics == "thesis" else int(action)


class TablePolicy:
    """A decision policy the compiled match can run inside its kernel: a state → mask table, or
    Buckland's scripted handler (``masks=None``), with ε-exploration over ``actions`` (128 masks
    or the 4 branches of :func:`four_action_mask`).

    Draws (``rng.random()``, in this order): when ``0 < epsilon < 1`` one ``u`` decides explore
    (``u < epsilon``); exploring (always when ``epsilon >= 1``) draws another and takes action
    ``floor(u · actions)``.  ``epsilon = 0`` draws nothing.
    """

    def __init__(self, masks: np.ndarray | None = None, epsilon: float = 0.0, actions: int = N_ACTIONS) -> None:
        if actions not in (N_ACTIONS, N_FOUR_ACTIONS):
            raise ConfigError(f"TablePolicy: actions={actions!r}; choose {N_ACTIONS} or {N_FOUR_ACTIONS}")
        if not 0.0 <= float(epsilon) <= 1.0:
            raise ConfigError(f"TablePolicy: epsilon={epsilon!r} is outside [0, 1]")
        if masks is not None:
            masks = np.asarray(masks, dtype=np.int64).copy()
            if masks.shape != (N_STATES,) or masks.min() < 0 or masks.max() >= N_ACTIONS:
                raise ConfigError(f"TablePolicy: masks must be {N_STATES} integers in 0…{N_ACTIONS - 1}")
        self.masks = masks
        self.epsilon = float(epsilon)
        self.actions = int(actions)

    @property
    def scripted(self) -> bool:
        return self.masks is None

    def choose(self, state: int, rng: np.random.Generator) -> int:
        """The 7-bit mask for ``state``, or :data:`SCRIPTED`."""
        eps = self.epsilon
        if eps > 0.0 and (eps >= 1.0 or rng.random() < eps):
            a = min(int(rng.random() * self.actions), self.actions - 1)
            return a if self.actions == N_ACTIONS else four_action_mask(a, state)
        return SCRIPTED if self.masks is None else int(self.masks[state])

    def __call__(self, state: int, game: Any, player: int) -> int:
        """As a plain policy: the mask (the scripted handler's as :data:`DEFAULT_ACTIONS`)."""
        mask = self.choose(state, game.rng)
        return int(DEFAULT_ACTIONS[state]) if mask == SCRIPTED else mask

    def __repr__(self) -> str:
        kind = "scripted" if self.masks is None else "table"
        return f"TablePolicy({kind}, epsilon={self.epsilon}, actions={self.actions})"


def masks_from_actions(actions: np.ndarray, n_actions: int) -> np.ndarray:
    """A state → mask table from a state → action table of ``n_actions`` (4 or 128)."""
    acts = np.asarray(actions, dtype=np.int64)
    if n_actions == N_ACTIONS:
        return acts.copy()
    return np.array([four_action_mask(int(acts[s]), s) for s in range(N_STATES)], dtype=np.int64)


default_policy = TablePolicy()
random_policy = TablePolicy(np.zeros(N_STATES, dtype=np.int64), epsilon=1.0)


def table_policy(table: np.ndarray, epsilon: float = 0.0, actions: int = N_ACTIONS) -> TablePolicy:
    """A fixed state → action table (for instance a learned greedy policy): masks when
    ``actions`` = 128, four-action choices when 4; ``epsilon`` explores among ``actions``."""
    return TablePolicy(masks_from_actions(table, actions), epsilon, actions)


def scripted_with_exploration(epsilon: float, actions: int = N_ACTIONS) -> TablePolicy:
    """Buckland's scripted handler with ε random decisions (the thesis's "best possible with
    exploration", simulated)."""
    return TablePolicy(None, epsilon, actions)
