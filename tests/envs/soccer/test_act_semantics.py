"""One decision under each act semantics against Costello's ``act()`` as the thesis lists it
(2007, Appendix B): the states entered, the support spot, find support, the pass and its
ReceiveBall, and the receiving position, for every one of the 128 actions."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzyrl.envs.soccer import codes
from fuzzyrl.envs.soccer import decision as dp
from fuzzyrl.envs.soccer.game import SoccerGame
from fuzzyrl.envs.soccer.params import SoccerParams

PLAYER, REQUESTER = 1, 2  # red's attackers
STEPS = ("receive", "spot", "support", "wait", "find_support", "pass", "go_receive")


def to_vect(num: int) -> list[bool]:
    """The listing's toVect: binary digits, most significant first, no leading zeros."""
    v = []
    while num > 0:
        v.append(num % 2 != 0)
        num = num // 2
    v.reverse()
    return v


def thesis_act(action: int, msg: int) -> list[str]:
    """The listing's act(): the calls it makes, in order (the repeated ``if(i >= len) return;``,
    ChangeState whenever its bit is set, the pass guarded by the message only)."""
    v = to_vect(action)
    calls = []
    for i, step in enumerate(STEPS):
        if i >= len(v):
            return calls
        if not v[i]:
            continue
        if step == "pass" and msg != codes.MSG_PASS_TO_ME:
            continue
        if step == "go_receive" and msg != codes.MSG_RECEIVE_BALL:
            continue
        calls.append(step)
    return calls


def fuzzyrl_act(action: int, msg: int, state: int, kickable: bool) -> list[str]:
    """Ours: seven bits, no switch to the current state, the pass only with the ball kickable."""
    calls = []
    switch = {"receive": codes.RECEIVE_BALL, "support": codes.SUPPORT_ATTACKER, "wait": codes.WAIT}
    for k, step in enumerate(STEPS):
        if not action & (64 >> k):
            continue
        if step in switch:
            if switch[step] == state:
                continue
            state = switch[step]
        if step == "pass" and not (msg == codes.MSG_PASS_TO_ME and kickable):
            continue
        if step == "go_receive" and msg != codes.MSG_RECEIVE_BALL:
            continue
        calls.append(step)
    return calls


def _situation(params: SoccerParams, state: int = codes.SUPPORT_ATTACKER) -> SoccerGame:
    """Open play; red's attacker 1 in ``state`` (SupportAttacker: the team's supporting player;
    ReceiveBall: its receiver), the ball well away from him, attacker 2 the requester."""
    g = SoccerGame(np.random.default_rng(4), params)
    g.run(400)
    g.receiver[0] = g.supporting[0] = -1
    g.change_state(PLAYER, state)
    if state == codes.SUPPORT_ATTACKER:
        g.supporting[0] = PLAYER
    g.ball[:] = g.pos[PLAYER] + (80.0, 0.0)
    g.ball_vel[:] = 0.0
    g.clear_queue()
    assert g.game_on and not g.kickable(PLAYER)
    return g


@pytest.mark.parametrize("msg", [codes.MSG_PASS_TO_ME, codes.MSG_SUPPORT_ATTACKER, codes.MSG_RECEIVE_BALL])
@pytest.mark.parametrize("semantics", dp.ACT_SEMANTICS)
@pytest.mark.parametrize("state", [codes.SUPPORT_ATTACKER, codes.RECEIVE_BALL])
def test_one_decision_follows_the_thesis_act_or_ours(state: int, semantics: str, msg: int) -> None:
    params = SoccerParams(act_semantics=semantics)
    start = _situation(params, state)
    saved, rng_state = start.get_state(), start.rng.bit_generator.state
    extra = REQUESTER if msg == codes.MSG_PASS_TO_ME else (123.0, 234.0) if msg == codes.MSG_RECEIVE_BALL else None
    for action in range(dp.N_ACTIONS):
        g = SoccerGame(np.random.default_rng(0), params)
        g.set_state(saved)
        g.rng.bit_generator.state = rng_state
        spot = tuple(g.get_support_spot(0))
        kicks = int(g.kicks[0, codes.KICK_REQUESTED_PASS])
        mask = g.components(dp.random_policy, action)
        g.apply_action(PLAYER, msg, extra, mask)
        want = thesis_act(action, msg) if semantics == "thesis" else fuzzyrl_act(
            action, msg, state, False)  # fmt: skip
        support_msgs = [q for q in g.queue if q[1] == codes.MSG_SUPPORT_ATTACKER]
        if "find_support" not in want:  # only finding support messages a supporting attacker
            assert not support_msgs, f"action {action}"
        passed = "pass" in want
        assert int(g.kicks[0, codes.KICK_REQUESTED_PASS]) == kicks + passed, f"action {action}"
        receive_msgs = [q for q in g.queue if q[1] == codes.MSG_RECEIVE_BALL]
        if passed:  # kicked at the requester with the max passing force, ReceiveBall sent to him
            to_req = start.pos[REQUESTER] - start.ball
            v = g.ball_vel
            assert np.isclose(np.hypot(*v), params.max_passing_force / params.ball_mass)
            assert np.isclose(v[0] * to_req[1] - v[1] * to_req[0], 0.0, atol=1e-9) and v @ to_req > 0
            assert receive_msgs == [(REQUESTER, codes.MSG_RECEIVE_BALL, tuple(start.pos[REQUESTER]))]
        else:
            assert not receive_msgs and not g.ball_vel.any(), f"action {action}"
        # the last state entered is the player's state; the targets
        entered = [c for c in want if c in ("receive", "support", "wait")]
        final = {"receive": codes.RECEIVE_BALL, "support": codes.SUPPORT_ATTACKER, "wait": codes.WAIT}
        assert g.state[PLAYER] == (final[entered[-1]] if entered else state), f"action {action}"
        targets = {"spot": spot, "support": spot, "go_receive": extra}  # SupportAttacker's Enter aims at the spot
        aims = [targets[c] for c in want if c in targets]
        assert tuple(g.target[PLAYER]) == (aims[-1] if aims else tuple(start.target[PLAYER])), f"action {action}"
        # leaving a state (also to re-enter it) runs its Exit: SupportAttacker clears the team's
        # supporting player, ReceiveBall its receiver (which entering ReceiveBall sets again)
        if entered and state == codes.SUPPORT_ATTACKER:
            assert g.supporting[0] != PLAYER or "find_support" in want
        assert (g.receiver[0] == PLAYER) == (g.state[PLAYER] == codes.RECEIVE_BALL), f"action {action}"


def test_the_two_semantics_differ_where_the_thesis_listing_says() -> None:
    assert [dp.thesis_components(a) for a in (0, 1, 2, 3, 5, 36, 64, 127)] == [0, 64, 64, 96, 80, 72, 64, 127]
    assert all(dp.thesis_components(a) & dp.A_RECEIVE for a in range(1, 128))  # every action but 0
    assert dp.act_components(36, "fuzzyrl") == 36
    # the thesis's pass needs only the message: action 33 (100001) = ReceiveBall + pass
    assert thesis_act(33, codes.MSG_PASS_TO_ME) == ["receive", "pass"]
    assert fuzzyrl_act(33, codes.MSG_PASS_TO_ME, codes.SUPPORT_ATTACKER, False) == ["spot"]
