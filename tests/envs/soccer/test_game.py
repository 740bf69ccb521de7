"""The match: state transitions on hand-built situations, kick-off, determinism, no stalls."""

from __future__ import annotations

import numpy as np

from fuzzyrl.envs.soccer import codes
from fuzzyrl.envs.soccer import decision as dp
from fuzzyrl.envs.soccer import game as sg
from fuzzyrl.envs.soccer.compiled import fsm
from fuzzyrl.envs.soccer.game import SoccerGame


def _game(seed: int = 0, handlers=None) -> SoccerGame:
    return SoccerGame(np.random.default_rng(seed), handlers=handlers)


def test_start_positions_and_states() -> None:
    g = _game()
    for i, region in enumerate((16, 9, 11, 12, 14, 1, 6, 8, 3, 5)):
        assert g.home[i] == region and tuple(g.pos[i]) == g.pitch.region_center(region)
    assert list(g.state) == [sg.TEND_GOAL] + [sg.WAIT] * 4 + [sg.TEND_GOAL] + [sg.WAIT] * 4
    assert g.team_state.tolist() == [sg.DEFENDING, sg.DEFENDING] and g.game_on


def test_closest_field_player_chases_and_kicks() -> None:
    g = _game()
    g.ball[:] = (300.0, 200.0)
    g.tick()
    red_chaser = g.closest[0]
    assert red_chaser != 0 and g.state[red_chaser] == sg.CHASE_BALL
    for _ in range(400):
        g.tick()
        if g.in_control(0) or g.in_control(1):
            break
    assert g.in_control(0) or g.in_control(1)
    owner = 0 if g.in_control(0) else 1
    assert g.team_state[owner] == sg.ATTACKING or g.controlling[owner] >= 0


def test_keeper_traps_a_ball_in_range_then_passes() -> None:
    g = _game(1)
    g.ball[:] = g.pos[0] + (5.0, 0.0)
    g.ball_vel[:] = 0
    g.tick()
    assert g.state[0] == sg.PUT_BALL_BACK and g.keeper_has_ball and g.controlling[0] == 0
    for _ in range(int(g.params.keeper_max_hold_seconds * 60) + 5):
        g.tick()
        if not g.keeper_has_ball:
            break
    assert not g.keeper_has_ball and g.state[0] == sg.TEND_GOAL
    assert np.hypot(*g.ball_vel) > 0 or g.ball_dist2(0) > 100


def test_goal_sends_everyone_home_with_defending_regions() -> None:
    g = _game(2)
    g.team_state[0] = sg.ATTACKING
    g.change_team_state(0, sg.ATTACKING)
    g.pos[2] = (600.0, 80.0)  # away from home: the kick-off waits for him
    g.ball[:] = (21.0, 200.0)
    g.ball_vel[:] = (-3.0, 0.0)
    assert g.tick() == sg.BLUE and g.score.tolist() == [0, 1]
    assert not g.game_on and g.team_state.tolist() == [sg.PREPARE_FOR_KICK_OFF] * 2
    assert tuple(g.ball) == g.pitch.center
    assert g.home.tolist() == [16, 9, 11, 12, 14, 1, 6, 8, 3, 5]
    assert g.state[2] == sg.RETURN_HOME  # the others are home already: Wait
    assert all(g.state[i] in (sg.RETURN_HOME, sg.WAIT) for i in g.field_players)
    for _ in range(3000):
        g.tick()
        if g.game_on:
            break
    assert g.game_on and g.team_state.tolist() == [sg.DEFENDING] * 2
    assert g.all_home(0) and g.all_home(1)


def test_pass_request_is_answered_by_the_default_handler() -> None:
    g = _game(3)
    g.ball[:] = g.pos[1] + (4.0, 0.0)
    g.set_controlling(1)
    g.heading[1] = (1.0, 0.0)
    g.send(1, sg.MSG_PASS_TO_ME, 2)
    g.deliver()
    assert np.hypot(*g.ball_vel) == 3.0  # max passing force / ball mass
    # the book's order: the receiver gets ReceiveBall at once and controls the ball, so the
    # passer's FindSupport picks the other attacker, the passer himself
    assert g.state[2] == sg.RECEIVE_BALL and g.receiver[0] == 2 and g.controlling[0] == 2
    assert g.supporting[0] == 1 and g.state[1] == sg.SUPPORT_ATTACKER
    assert g.kicks[0, codes.KICK_REQUESTED_PASS] == 1 and g.last_kicker == 1


def test_decision_state_encoding() -> None:
    g = _game(4)
    g.ball[:] = g.pos[3] + (3.0, 0.0)
    s = g.decision_state(3, sg.MSG_PASS_TO_ME)
    assert s == 0b0110001 == 49  # no receiver, kickable, PassToMe (thesis Table 1 state M)
    g.change_state(3, sg.SUPPORT_ATTACKER)
    g.receiver[0] = 1
    assert g.decision_state(3, sg.MSG_SUPPORT_ATTACKER) == 0b1010100
    assert dp.decode_bits(36) == (False, True, False, False, True, False, False)
    assert all(dp.encode_state(dp.decode_bits(s)) == s for s in range(128))


def test_default_table_matches_buckland_handler() -> None:
    assert dp.DEFAULT_ACTIONS[36] == dp.A_STEER_SPOT | dp.A_SUPPORT  # state A: become an attacker
    assert dp.DEFAULT_ACTIONS[36 | 64] == 0  # already supporting: nothing
    assert dp.DEFAULT_ACTIONS[0b0110001] == dp.A_PASS | dp.A_WAIT | dp.A_FIND_SUPPORT
    assert dp.DEFAULT_ACTIONS[0b0100001] == 0  # not kickable: ignore the request
    assert dp.DEFAULT_ACTIONS[8] == dp.A_RECEIVE | dp.A_GO_RECEIVE
    for s in range(128):
        a = dp.default_four_action(s)
        if s & 15 and not (s & dp.S_IN_SUPPORT and s & dp.S_MSG_SUPPORT):
            assert dp.four_action_mask(a, s) == dp.DEFAULT_ACTIONS[s]
    # already supporting: "support" re-aims at the spot the state aims at anyway (same effect)
    assert dp.four_action_mask(1, 64 | 4) == dp.A_STEER_SPOT | dp.A_SUPPORT


def test_invalid_actions_do_nothing() -> None:
    g = _game(5)
    before = g.get_state()
    # pass without a PassToMe message, go-to-position without ReceiveBall: nothing happens
    g.apply_action(3, sg.MSG_WAIT, None, dp.A_PASS | dp.A_GO_RECEIVE)
    g.deliver()
    assert g.get_state() == before
    # switching to the state the player is in does nothing
    g.apply_action(3, sg.MSG_WAIT, None, dp.A_WAIT)
    assert g.get_state() == before
    # a pass request when the ball is out of reach: nothing
    g.apply_action(3, sg.MSG_PASS_TO_ME, 4, dp.A_PASS)
    assert g.get_state() == before


def test_external_handler_pauses_the_game() -> None:
    handlers = [None] * 10
    handlers[1] = sg.EXTERNAL
    g = _game(6, handlers)
    for _ in range(5000):
        g.tick()
        if g.pending:
            break
    assert g.pending and g.pending[0][0] == 1
    try:
        g.tick()
        raise AssertionError("tick while pending must be refused")
    except RuntimeError:
        pass
    player, msg, state = g.decide(0)
    assert player == 1 and state & 15 and msg != sg.MSG_GO_HOME


def _run(seed: int, ticks: int) -> tuple[list[int], np.ndarray]:
    g = _game(seed)
    goals = g.run(ticks)
    return goals, g.pos.copy()


def test_same_seed_same_match() -> None:
    a, b, c = _run(11, 1500), _run(11, 1500), _run(12, 1500)
    assert a[0] == b[0] and np.array_equal(a[1], b[1])
    assert not np.array_equal(a[1], c[1])


def test_get_state_set_state_round_trip() -> None:
    g = _game(7)
    g.run(700)
    saved, rng_state = g.get_state(), g.rng.bit_generator.state
    g.run(500)
    end = g.pos.copy()
    h = _game(99)
    h.set_state(saved)
    h.rng.bit_generator.state = rng_state
    h.run(500)
    assert np.array_equal(h.pos, end)


def test_watchdog_no_stall_long_run() -> None:
    """A long seeded match: a loose ball is always chased within a second, nobody leaves the
    pitch, the keeper never holds the ball for long, goals keep coming."""
    g = _game(2024)
    chasing = {sg.CHASE_BALL, sg.KICK_BALL, sg.DRIBBLE, sg.RECEIVE_BALL, sg.INTERCEPT_BALL, sg.PUT_BALL_BACK}
    unchased = longest_unchased = since_goal = longest_without_goal = 0
    goals = 0
    pt = g.pitch
    for _ in range(20_000):
        s = g.tick()
        since_goal = 0 if s >= 0 else since_goal + 1
        goals += s >= 0
        longest_without_goal = max(longest_without_goal, since_goal)
        loose = g.game_on and not g.keeper_has_ball
        unchased = unchased + 1 if loose and not any(int(x) in chasing for x in g.state) else 0
        longest_unchased = max(longest_unchased, unchased)
        assert pt.left - 1 <= g.pos[:, 0].min() and g.pos[:, 0].max() <= pt.right + 1
        assert pt.top - 1 <= g.pos[:, 1].min() and g.pos[:, 1].max() <= pt.bottom + 1
        assert pt.left - 10 < g.ball[0] < pt.right + 10 and pt.top <= g.ball[1] <= pt.bottom
    assert longest_unchased <= 60, longest_unchased
    assert goals >= 3, goals
    assert longest_without_goal < 12_000, longest_without_goal


def test_a_receiver_gives_up_a_ball_at_rest() -> None:
    """The deadlock the learner found: a receiver waiting at its spot for a ball that has
    stopped kept its team's chaser from kicking (KickBall refuses while a receiver is set)."""
    g = _game(5)
    g.tick()
    g.change_state(2, sg.RECEIVE_BALL)  # red attacker 2 waits far away for a pass that never comes
    g.target[2] = g.pos[2]
    g.ball[:] = g.pos[3] + (3.0, 0.0)  # ball at rest at red defender 3's feet
    g.ball_vel[:] = 0.0
    g.tick()
    assert g.receiver[0] == -1 and g.state[2] != sg.RECEIVE_BALL
    start = g.ball.copy()
    for _ in range(300):  # red's defender walks back to his spot first (the book's Wait); blue's chaser comes
        g.tick()
    assert np.hypot(*(g.ball - start)) > 20  # somebody kicked it


def test_random_decisions_never_freeze_the_ball() -> None:
    """Random 7-bit masks at red's decision point (the thesis's random player): the ball is
    never left at rest in open play for more than 3 s."""
    g = _game(8, handlers=[dp.random_policy] * 5 + [None] * 5)
    resting = longest = 0
    for _ in range(12_000):
        g.tick()
        still = g.game_on and not g.keeper_has_ball and not g.ball_vel.any()
        resting = resting + 1 if still else 0
        longest = max(longest, resting)
    assert longest <= 180, longest


def _concede(g: SoccerGame) -> None:
    g.pos[2] = (600.0, 80.0)  # a red attacker far from home: the kick-off waits for him
    g.team_state[0] = sg.ATTACKING
    g.change_team_state(0, sg.ATTACKING)  # red's players are away from their defending regions
    g.ball[:] = (21.0, 200.0)
    g.ball_vel[:] = (-3.0, 0.0)
    assert g.tick() == sg.BLUE and not g.game_on


def test_no_decisions_before_the_kick_off() -> None:
    """The second freeze the learner found: a decision during PrepareForKickOff (say, switch to
    SupportAttacker) took a player away from home and the kick-off never came."""
    g = _game(2, handlers=[lambda s, game, i: dp.A_STEER_SPOT | dp.A_SUPPORT] * 10)
    g.pos[2] = (600.0, 80.0)
    _concede(g)
    g.send(2, sg.MSG_SUPPORT_ATTACKER, None)
    g.send(0, sg.MSG_RECEIVE_BALL, None)
    g.deliver()
    assert g.state[2] == sg.RETURN_HOME and g.state[0] != sg.INTERCEPT_BALL
    for _ in range(3000):
        g.tick()
        if g.game_on:
            break
    assert g.game_on


def test_kick_off_watchdog_sends_stragglers_home() -> None:
    g = _game(2)
    _concede(g)
    g.pos[2] = (600.0, 80.0)  # the frozen match: a supporter far upfield that thinks it controls the ball
    g.change_state(2, sg.SUPPORT_ATTACKER)
    g.target[2] = g.pos[2]
    g.controlling[0] = 2
    waited = 0
    while not g.game_on and waited < 3000:
        g.tick()
        waited += 1
    assert g.game_on and waited > sg.KICKOFF_RESEND_TICKS - 5  # came home after the watchdog's GoHome


def test_kick_off_after_a_goal_scored_while_a_keeper_had_the_ball() -> None:
    """The third freeze (a 4-action learner, goal 63): blue's keeper was still in
    PutBallBackInPlay when a goal came, kicked the ball away from the centre during the
    preparation and tended after it out of his region.  Now he tends his goal and the ball
    waits on the centre spot."""
    g = _game(4)
    g.change_state(5, sg.PUT_BALL_BACK)
    g.pos[2] = (600.0, 80.0)
    _concede(g)
    assert g.state[5] == sg.TEND_GOAL and g.state[0] == sg.TEND_GOAL
    for _ in range(3000):
        g.tick()
        assert g.game_on or tuple(g.ball) == g.pitch.center
        if g.game_on:
            break
    assert g.game_on


def test_dribble_leaves_a_ball_the_keeper_holds() -> None:
    g = _game(1)
    g.ball[:] = g.pos[1] + (4.0, 0.0)
    g.keeper_has_ball = True
    g.change_state(1, sg.DRIBBLE)
    fsm.dribble(g.S, 1)  # the Dribble state's step
    assert g.state[1] == sg.CHASE_BALL and not g.ball_vel.any()
