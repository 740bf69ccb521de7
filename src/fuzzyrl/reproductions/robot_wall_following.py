"""Cherroun & Boumehraz 2012 §III.B, Figs. 7–8: wall following with imprecise knowledge, improved by FQL.

The hand-written controller is the builtin ``robot_wall_following`` rule base, transcribed
from Table III (it follows a wall on the robot's left; see the FCL header for the cells we
could read), run as it is.  Fuzzy Q-learning then proposes three interpretations of each
rule's steering label (the label's value and ±π/16; velocity kept), q initialized at random
(Table II), and learns with eq. 12 (−2 collision, −1 closer than d_min = 0.25 m, else 0),
ε = 0.1, α = 0.1, γ = 0.9, cycling episode by episode over the five wall shapes (episodes
end at a collision or after 300 steps).  Both controllers are then run greedily on every
shape from seeded random starts beside the wall (up to 400 steps, a collision ends the run):
the runs that collide, and the share of steps with a wall within 1 m on the left
(following).

Sensors: one ray per direction by default, as the paper ("distances in three directions");
the hand rules are also run with cones of 3 rays over ±22.5° and 5 rays over ±45° (our first
sensor), to show how much the verdicts depend on that choice of ours.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium
import numpy as np

from fuzzyrl.agents import EpsilonGreedy, FuzzyQLearning
from fuzzyrl.agents.fql_compiled import GreedyController
from fuzzyrl.envs.robot import RobotParams
from fuzzyrl.envs.robot.wall_following import RobotWallFollowing
from fuzzyrl.experiments.plots import plot_curves
from fuzzyrl.reproductions.base import Comparison, Findings, ReproContext, reproduction, seeds_for, stack_curves
from fuzzyrl.reproductions.intervals import fmt_ci, mean_ci
from fuzzyrl.reproductions.robot_common import Rollout, path_figure, rollout

SHAPES = ("wall_straight", "wall_corner", "wall_room", "wall_curved", "wall_polygon")
CORNERS = ("wall_corner", "wall_room", "wall_polygon")
SENSORS = {"one ray": RobotParams(), "3 rays ±22.5°": RobotParams(sensor_rays=3, sensor_cone=math.pi / 8),
           "5 rays ±45°": RobotParams(sensor_rays=5, sensor_cone=math.pi / 4)}
EPISODE_STEPS, TEST_STEPS = 300, 400
FOLLOWING = 1.0  # m: a wall this close on the left counts as followed


class ShapeCycle(gymnasium.Env[Any, Any]):
    """The wall-following task on several shapes, the next shape at every reset."""

    def __init__(self, shapes: tuple[str, ...], robot: RobotParams | None = None) -> None:
        self.envs = [RobotWallFollowing(s, robot=robot) for s in shapes]
        self.observation_space, self.action_space = self.envs[0].observation_space, self.envs[0].action_space
        self.current = -1

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        super().reset(seed=seed)
        self.current = (self.current + 1) % len(self.envs)
        return self.envs[self.current].reset(seed=int(self.np_random.integers(2**31)), options=options)

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        return self.envs[self.current].step(action)

    @property
    def robot_env(self) -> RobotWallFollowing:
        """The shape stepped now (``step`` forwards to it unchanged: FQL's compiled loop steps it)."""
        return self.envs[self.current]


def controller(seed: int, q_init: float | str = 0.0, env: Any = None) -> FuzzyQLearning:
    """Table III with three steering interpretations per rule; with ``q_init=0`` its greedy
    controller is the rule base itself (each rule's own label comes first)."""
    return FuzzyQLearning(env, "robot_wall_following", alpha=0.1, gamma=0.9, exploration=EpsilonGreedy(0.1),
                          learn_outputs=("steering",), spread=math.pi / 16, q_init=q_init, seed=seed)


def train(seed: int, episodes: int) -> FuzzyQLearning:
    env = gymnasium.wrappers.TimeLimit(ShapeCycle(SHAPES), EPISODE_STEPS)
    return controller(seed, "random", env).learn(total_episodes=episodes)


def evaluate(agent: FuzzyQLearning, n: int, robot: RobotParams | None = None) -> dict[str, list[Rollout]]:
    """``n`` greedy runs per shape from seeded random starts."""
    return {shape: [rollout(RobotWallFollowing(shape, robot=robot), GreedyController(agent), seed=1000 + k,
                            max_steps=TEST_STEPS) for k in range(n)] for shape in SHAPES}


def _summary(runs: dict[str, list[Rollout]]) -> dict[str, Any]:
    return {shape: {"collided_runs": int(sum(r.collisions > 0 for r in rs)), "runs": len(rs),
                    "steps": float(np.mean([r.steps for r in rs])),
                    "following": float(np.mean([np.mean(r.distances[:, 2] < FOLLOWING) for r in rs]))}
            for shape, rs in runs.items()}


def _collided(summary: dict[str, Any], shapes: tuple[str, ...] = SHAPES) -> int:
    return sum(summary[s]["collided_runs"] for s in shapes)


@reproduction(
    "robot_wall_following",
    "Robot wall following: hand-written fuzzy rules vs fuzzy Q-learning (Figs. 7-8)",
    "cherroun2012",
    "Cherroun & Boumehraz 2012, §III.B, eq. 12, Table III, Figs. 6-8",
)
def run(ctx: ReproContext) -> Findings:
    seeds = seeds_for(ctx.budget(5, 10))
    episodes = ctx.budget(40, 300)
    n_eval = ctx.budget(6, 20)
    hand_rules = controller(0)
    hand = {label: _summary(evaluate(hand_rules, n_eval, robot)) for label, robot in SENSORS.items()}
    trained, after = [], []
    for s in ctx.track(seeds, "seeds"):
        agent = train(s, episodes)
        trained.append(agent)
        after.append(_summary(evaluate(agent, n_eval)))
    h = hand["one ray"]
    metrics: dict[str, Any] = {
        "runs": len(seeds), "training_episodes": episodes, "test_runs_per_shape": n_eval,
        "hand_rules": hand, "fql": after,
        "wall_hand_rules_straight_collisions": h["wall_straight"]["collided_runs"],
        "wall_hand_rules_corner_collisions": _collided(h, CORNERS),
        "wall_hand_rules_collisions": _collided(h),
        "wall_fql_collisions_after": sum(_collided(a) for a in after),
        "wall_fql_collisions_after_per_seed": [_collided(a) for a in after],
        "wall_fql_straight_collisions_after": sum(a["wall_straight"]["collided_runs"] for a in after),
    }
    hand_follow = float(np.mean([h[s]["following"] for s in SHAPES]))
    fql_follow = mean_ci([np.mean([a[s]["following"] for s in SHAPES]) for a in after])
    metrics["hand_rules_following"], metrics["fql_following"] = hand_follow, list(fql_follow)
    curves = stack_curves([np.asarray(a.episode_returns) / np.maximum(np.asarray(a.episode_lengths), 1)
                           for a in trained], episodes)
    ctx.write_curve("training_reward_per_step.csv", {"episode": np.arange(1, episodes + 1),
                                                     "fql_mean": curves.mean(axis=0)})
    plot_curves({"FQL (eq. 12)": curves}, ctx.figure_path("training_reward_per_step.png"), smooth=5,
                ylabel="mean reward per step", title="Wall following: learning with eq. 12 (shapes in turn)")
    ctx.write_curve("evaluation.csv", {
        "shape": list(SHAPES), **{f"hand_{k}_collided": [hand[k][s]["collided_runs"] for s in SHAPES] for k in SENSORS},
        "fql_collided": [sum(a[s]["collided_runs"] for a in after) for s in SHAPES],
        "hand_following": [h[s]["following"] for s in SHAPES],
        "fql_following": [float(np.mean([a[s]["following"] for a in after])) for s in SHAPES],
    })
    shown_hand, shown_fql = evaluate(hand_rules, 1), evaluate(trained[0], 1)
    panels = [(RobotWallFollowing(s), shown_hand[s], f"Table III rules: {s}") for s in SHAPES] + \
             [(RobotWallFollowing(s), shown_fql[s], f"after FQL: {s}") for s in SHAPES]
    path_figure(panels, ctx.figure_path("paths.png"), ncols=5)
    return Findings(metrics, _comparisons(metrics, hand, fql_follow, len(seeds), n_eval), _notes(metrics))


def _comparisons(m: dict[str, Any], hand: dict[str, Any], fql_follow: tuple[float, float, float], seeds: int,
                 n: int) -> list[Comparison]:
    hand_failed = m["wall_hand_rules_collisions"] > 0
    per = f"{n} runs per shape"
    rows = [
        Comparison("hand-written rules follow a straight wall without collision (Fig. 7a)", "yes",
                   f"{m['wall_hand_rules_straight_collisions']} of {n} runs collide", m[
                       "wall_hand_rules_straight_collisions"] == 0, "Table III as transcribed, one ray per sensor"),
        Comparison("hand-written rules collide at corners (Fig. 7b)", "yes",
                   f"{m['wall_hand_rules_corner_collisions']} of {len(CORNERS) * n} runs collide on the block, room "
                   "and L-shaped walls", m["wall_hand_rules_corner_collisions"] > 0,
                   "a run counts wherever on those walls it collides, a straight stretch included"),
        Comparison("after FQL no collision on walls of any shape (Fig. 8)", "yes",
                   f"{m['wall_fql_collisions_after']} of {seeds * len(SHAPES) * n} runs collide ({seeds} seeds × "
                   f"{len(SHAPES)} shapes × {n} runs; per seed {m['wall_fql_collisions_after_per_seed']})",
                   (m["wall_fql_collisions_after"] == 0) if hand_failed else None,
                   "strict: no run may collide" if hand_failed else "no verdict when the hand rules never collided"),
        Comparison("FQL keeps following the wall", "— (Fig. 8 shows it)",
                   f"share of steps with a wall within {FOLLOWING:g} m on the left: rules "
                   f"{m['hand_rules_following']:.2f}, after FQL {fmt_ci(fql_follow)}", None,
                   "eq. 12 pays nothing for staying near the wall; runs end at a collision", kind="demo"),
    ]
    for label, summary in hand.items():
        if label != "one ray":
            rows.append(Comparison(f"sensitivity: hand-written rules with {label} per sensor", "—",
                                   f"runs colliding: straight {summary['wall_straight']['collided_runs']}, corners "
                                   f"{_collided(summary, CORNERS)}, all shapes {_collided(summary)} ({per})", None,
                                   "the sensor model is ours; the paper says 'three directions'", kind="demo"))
    return rows


def _notes(m: dict[str, Any]) -> str:
    return ("Table III of the paper is garbled; robot_wall_following.fcl is its transcription (a left-wall follower; "
            "two cells are our readings, see its header). With one ray per direction, as the paper describes its "
            "sensors, the rules have nothing that turns the robot back from a wall it approaches at a shallow angle "
            "(Near on the left concludes 'straight', Far turns towards the wall, and the front ray sees the wall only "
            "when nearly facing it). With wider sensors the same rules avoid every wall we built (the sensitivity "
            "rows). "
            "FQL chooses among three interpretations of each label with eq. 12 and keeps Table III's velocities. "
            f"Hand rules: {m['wall_hand_rules_collisions']} colliding runs over all shapes; after FQL: "
            f"{m['wall_fql_collisions_after']}.")
