"""The integer codes of Simple Soccer, shared by the Python match (:mod:`.game`) and the
compiled one (:mod:`.compiled`): players, roles, states, messages, kick kinds, scorer roles.

Players are rows 0–9: 0–4 red (defends the left goal), 5–9 blue; within a team row 0 is the
keeper, 1–2 the attackers, 3–4 the defenders (Buckland 2005, ch. 4).
"""

from __future__ import annotations

import numpy as np

N_PLAYERS, TEAM_SIZE = 10, 5
RED, BLUE = 0, 1
KEEPER, ATTACKER, DEFENDER = 0, 1, 2
ROLES = (KEEPER, ATTACKER, ATTACKER, DEFENDER, DEFENDER)

# field-player states
WAIT, RETURN_HOME, CHASE_BALL, KICK_BALL, DRIBBLE, RECEIVE_BALL, SUPPORT_ATTACKER = range(7)
# keeper states
TEND_GOAL, KEEPER_RETURN_HOME, INTERCEPT_BALL, PUT_BALL_BACK = range(10, 14)
STATE_NAMES = {
    WAIT: "Wait", RETURN_HOME: "ReturnToHomeRegion", CHASE_BALL: "ChaseBall", KICK_BALL: "KickBall",
    DRIBBLE: "Dribble", RECEIVE_BALL: "ReceiveBall", SUPPORT_ATTACKER: "SupportAttacker",
    TEND_GOAL: "TendGoal", KEEPER_RETURN_HOME: "ReturnHome", INTERCEPT_BALL: "InterceptBall",
    PUT_BALL_BACK: "PutBallBackInPlay",
}  # fmt: skip
# the states of a player going for the ball (the loose-ball rule counts the ticks without one)
GOING_FOR_BALL = (CHASE_BALL, KICK_BALL, DRIBBLE, RECEIVE_BALL, INTERCEPT_BALL, PUT_BALL_BACK)
# team states
DEFENDING, ATTACKING, PREPARE_FOR_KICK_OFF = range(3)
TEAM_STATE_NAMES = ("Defending", "Attacking", "PrepareForKickOff")
# messages
MSG_RECEIVE_BALL, MSG_PASS_TO_ME, MSG_SUPPORT_ATTACKER, MSG_GO_HOME, MSG_WAIT = range(1, 6)
MESSAGE_NAMES = {1: "ReceiveBall", 2: "PassToMe", 3: "SupportAttacker", 4: "GoHome", 5: "Wait"}

# home regions [keeper, attacker, attacker, defender, defender] (Buckland 2005, ch. 4)
HOME_REGIONS = {
    (RED, DEFENDING): (16, 9, 11, 12, 14),
    (RED, ATTACKING): (16, 3, 5, 9, 13),
    (BLUE, DEFENDING): (1, 6, 8, 3, 5),
    (BLUE, ATTACKING): (1, 12, 14, 6, 4),
}
# the same as an array: [team, team state (Defending 0 / Attacking 1), member]
HOME_REGION_TABLE = np.array([[HOME_REGIONS[(t, s)] for s in (DEFENDING, ATTACKING)] for t in (RED, BLUE)],
                             dtype=np.int64)  # fmt: skip

# kicks, by kind (counted per team)
KICK_SHOT, KICK_POT_SHOT, KICK_PASS, KICK_REQUESTED_PASS, KICK_DRIBBLE, KICK_KEEPER_PASS, KICK_KEEPER_CLEAR = range(7)
KICK_NAMES = ("shot", "pot_shot", "pass", "requested_pass", "dribble", "keeper_pass", "keeper_clearance")
# who scored: the role of the last player to kick the ball, or an own goal
SCORER_ATTACKER, SCORER_DEFENDER, SCORER_KEEPER, SCORER_OWN_GOAL = range(4)
SCORER_NAMES = ("attacker", "defender", "keeper", "own_goal")
SCORER_OF_ROLE = {ATTACKER: SCORER_ATTACKER, DEFENDER: SCORER_DEFENDER, KEEPER: SCORER_KEEPER}

# a stretch of open play this long without a kick is a stall (the watchdog's bound)
STALL_TICKS = 600
MAX_MESSAGES_PER_TICK = 200


def team_of(player: int) -> int:
    return player // TEAM_SIZE


def scorer_role(last_kicker: int, scoring_team: int) -> int:
    """The scorer code of a goal by ``scoring_team`` whose last kick was ``last_kicker`` (−1: none)."""
    if last_kicker < 0 or team_of(last_kicker) != scoring_team:
        return SCORER_OWN_GOAL
    return SCORER_OF_ROLE[ROLES[last_kicker % TEAM_SIZE]]

#: a field player's handler that leaves its decisions to the caller (``SoccerGame.decide``)
EXTERNAL = "external"
