"""Cherroun & Boumehraz 2012 §III.C, Figs. 9–12: obstacle avoidance and goal seeking without prior knowledge.

The learner is fuzzy Q-learning on the premises of the builtin ``robot_obstacle_avoidance``
rule base (three distances, Near/Far: "the same rule-base" as wall following) with, as the
paper says, three proposed conclusions for each rule — turn right, go ahead, turn left
(steering −π/4, 0, +π/4, the same for every rule: no prior knowledge) — and q initialized at
random (Table II, U(0, 0.01)); velocity keeps the rule base's conclusion (with eq. 13 alone,
stopping would be optimal).  Reward eq. 13 (−4 collision, −1 a distance decreasing below
0.5 m, else 0), ε = 0.1, α = 0.1, γ = 0.9.  The goal-seeking behaviour of §III.A steers
when the way it wants to go is free (:class:`~fuzzyrl.envs.robot.GoalSeekingBlend`).
Episodes go on after a collision (the robot stays put), up to 400 steps or the target.

Measured over the seeds (mean and 95 % bootstrap interval): collisions per episode and
target reached over the first episodes in the obstacle field (Fig. 9: collisions in episode
1, good behaviour by episode 20); each rule's learned conclusion, in particular whether a
Near front with free sides turns right (Fig. 10); then every seed's trained controller is
run from seeded starts in the corridor and the wall-to-target world (Figs. 11–12).
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium
import numpy as np

from fuzzyrl.agents import EpsilonGreedy, FuzzyQLearning
from fuzzyrl.agents.callbacks import BaseCallback
from fuzzyrl.agents.fql_compiled import GreedyController
from fuzzyrl.envs.robot import RobotParams
from fuzzyrl.envs.robot.obstacle_avoidance import GoalSeekingBlend, RobotObstacleAvoidance
from fuzzyrl.experiments.plots import plot_curves
from fuzzyrl.reproductions.base import Comparison, Findings, ReproContext, reproduction, seeds_for
from fuzzyrl.reproductions.intervals import above, fmt_ci, mean_ci
from fuzzyrl.reproductions.robot_common import Rollout, path_figure, rollout

MAX_STEPS = 400
SCENES = ("obstacle_field", "corridor", "wall_to_target")
CONCLUSIONS = np.array([-math.pi / 4, 0.0, math.pi / 4])  # turn right, ahead, turn left
TURN_NAMES = ("right", "ahead", "left")
CONE = RobotParams(sensor_rays=5, sensor_cone=math.pi / 4)  # the sensitivity run's sensor
FRONT_NEAR_SIDES_FREE = np.array([0.2, 2.0, 2.0, 5.0, 0.0])  # d_front, d_right, d_left, E_pos, E_ang


class _Episodes(BaseCallback):
    """Collisions, target reached and path of each training episode (it watches episodes
    only, so training runs in FQL's compiled loop)."""

    def __init__(self) -> None:
        super().__init__()
        self.collisions: list[int] = []
        self.reached: list[bool] = []
        self.paths: list[np.ndarray] = []

    def on_episode_end(self, episode_return: float, episode_length: int) -> None:
        u = self.agent.env.unwrapped  # called before the env is reset
        self.collisions.append(int(u.collisions))
        self.reached.append(bool(u.reached))
        self.paths.append(u.path)


def make_env(scene: str, robot: RobotParams | None = None) -> GoalSeekingBlend:
    world = RobotObstacleAvoidance(scene, terminate_on_collision=False, robot=robot)
    return GoalSeekingBlend(gymnasium.wrappers.TimeLimit(world, MAX_STEPS))


def learner(env: Any, seed: int, credit: str | None = "learned_share") -> FuzzyQLearning:
    """FQL on the avoidance premises; ``credit="learned_share"`` (our default) weights each update by
    the learned rules' part ``1 − f`` of the blended action, ``None`` is the unweighted ablation."""
    return FuzzyQLearning(env, "robot_obstacle_avoidance", alpha=0.1, gamma=0.9, exploration=EpsilonGreedy(0.1),
                          candidates={"steering": CONCLUSIONS}, learn_outputs=("steering",), q_init="random",
                          seed=seed, credit=credit)


def learned_turn(agent: FuzzyQLearning, obs: np.ndarray) -> str:
    """The best conclusion of the rule that fires most at ``obs``."""
    rule = int(np.argmax(agent.strengths(obs)))
    return TURN_NAMES[int(np.argmax(agent.q[0][rule]))]


def _greedy(agent: FuzzyQLearning) -> Any:
    return GreedyController(agent)


def study(seeds: list[int], episodes: int, n_after: int, robot: RobotParams | None = None) -> dict[str, Any]:
    """Train one learner per seed in the obstacle field, then run each in the other scenes."""
    coll, reach, blind, total, agents, paths = [], [], 0, 0, [], []
    for s in seeds:
        agent = learner(make_env("obstacle_field", robot), s)
        cb = _Episodes()
        agent.learn(total_episodes=episodes, callback=cb)
        coll.append(cb.collisions[:episodes])
        reach.append(cb.reached[:episodes])
        blind, total = blind + agent.env.full_control_collisions, total + sum(cb.collisions)
        agents.append(agent)
        paths.append((cb.paths[0], cb.paths[episodes - 1]))
    coll_a, reach_a = np.asarray(coll, dtype=np.float64), np.asarray(reach, dtype=np.float64)
    out: dict[str, Any] = {
        "collisions": coll_a, "agents": agents, "paths": paths,
        "collisions_episode_1": list(mean_ci(coll_a[:, 0])),
        "collisions_last_5_episodes": list(mean_ci(coll_a[:, -5:].mean(axis=1))),
        "reached_last_5_episodes": list(mean_ci(reach_a[:, -5:].mean(axis=1))),
        "collision_free_last_5_episodes": float(np.mean(coll_a[:, -5:] == 0)),
        "collisions_with_goal_seeking_in_control": blind / max(total, 1),
        "front_near_sides_free_turn": [learned_turn(a, FRONT_NEAR_SIDES_FREE) for a in agents],
        "rule_conclusions": [[TURN_NAMES[int(j)] for j in a.q[0].argmax(axis=1)] for a in agents],
        "after": {},
    }
    for scene in SCENES[1:]:
        runs = [rollout(make_env(scene, robot), _greedy(a), seed=7 + k, max_steps=MAX_STEPS)
                for a in agents for k in range(n_after)]
        out["after"][scene] = runs
        out[f"{scene}_after_reached"] = float(np.mean([r.reached for r in runs]))
        out[f"{scene}_after_collision_free"] = float(np.mean([r.collisions == 0 for r in runs]))
        out[f"{scene}_after_runs"] = len(runs)
    return out


@reproduction(
    "robot_obstacle_avoidance",
    "Robot obstacle avoidance and goal seeking without prior knowledge (Figs. 9-12)",
    "cherroun2012",
    "Cherroun & Boumehraz 2012, §III.C, eq. 13, Figs. 9-12",
)
def run(ctx: ReproContext) -> Findings:
    seeds = seeds_for(ctx.budget(10, 20))
    episodes = ctx.budget(20, 50)
    n_after = ctx.budget(2, 5)
    main = study(seeds, episodes, n_after)
    cone = study(seeds_for(ctx.budget(5, 10)), episodes, n_after, CONE)
    hidden = ("collisions", "agents", "paths", "after")
    metrics: dict[str, Any] = {"runs": len(seeds), "episodes": episodes,
                               **{k: v for k, v in main.items() if k not in hidden},
                               "cone_sensor": {k: v for k, v in cone.items() if k not in hidden}}
    coll_a = main["collisions"]
    ep = np.arange(1, episodes + 1)
    ctx.write_curve("collisions_per_episode.csv", {"episode": ep, "collisions_mean": coll_a.mean(axis=0),
                                                   "cone_collisions_mean": cone["collisions"].mean(axis=0)})
    plot_curves({"one ray per sensor": coll_a, "5 rays over ±45° per sensor": cone["collisions"]},
                ctx.figure_path("collisions_per_episode.png"), ylabel="collisions (steps pressing on an obstacle)",
                title=f"Obstacle field: collisions per learning episode (Fig. 9), {len(seeds)} seeds")
    base = RobotObstacleAvoidance("obstacle_field")

    def as_rollout(path: np.ndarray) -> Rollout:
        return Rollout(path, 0.0, len(path), 0, False, np.zeros((0, 3)))

    first, last = main["paths"][0]
    panels: list[tuple[Any, list[Rollout], str]] = [
        (base, [as_rollout(first)], "learning, episode 1 (Fig. 9a)"),
        (base, [as_rollout(last)], f"learning, episode {episodes} (Fig. 9b)"),
    ]
    panels += [(make_env(s).unwrapped, main["after"][s][:n_after], f"after learning: {s}") for s in SCENES[1:]]
    path_figure(panels, ctx.figure_path("paths.png"), ncols=4)
    return Findings(metrics, _comparisons(metrics, episodes), _notes(metrics))

def _ci(m: dict[str, Any], key: str) -> tuple[float, float, float]:
    x = m[key]
    return float(x[0]), float(x[1]), float(x[2])


def _comparisons(m: dict[str, Any], episodes: int) -> list[Comparison]:
    c1, cl, rl = _ci(m, "collisions_episode_1"), _ci(m, "collisions_last_5_episodes"), _ci(m, "reached_last_5_episodes")
    right = mean_ci([t == "right" for t in m["front_near_sides_free_turn"]])
    seeds = f"mean [95% interval] over {m['runs']} seeds; a collision is a step pressing on an obstacle"
    why = (f"{m['collisions_with_goal_seeking_in_control']:.0%} of the training collisions came while all three rays "
           "read Far, so the goal-seeking controller had the whole say (see the note)")
    cone = m["cone_sensor"]
    return [
        Comparison("collisions in the first episodes (Fig. 9a)", "yes", f"{fmt_ci(c1)} collisions in episode 1",
                   c1[1] > 0, seeds),
        Comparison(f"collisions fall over the first {episodes} episodes (Fig. 9)", "yes",
                   f"{fmt_ci(c1)} in episode 1 → {fmt_ci(cl)} per episode in the last 5", above(c1, cl),
                   "agrees only when the intervals separate"),
        Comparison(f"good behaviour by episode {episodes} (Fig. 9b)", "no collision, target reached",
                   f"{fmt_ci(cl)} collisions per episode, target reached in {fmt_ci(rl)} of the last 5 episodes; "
                   f"{m['collision_free_last_5_episodes']:.0%} of them collision-free",
                   m["collision_free_last_5_episodes"] == 1.0 and rl[1] >= 0.5,
                   "every one of the last 5 episodes of every seed must be collision-free; " + why),
        Comparison("a near obstacle ahead makes the learned rules turn right (Fig. 10)", "turn right",
                   f"rule (front Near, sides Far) concludes: {', '.join(m['front_near_sides_free_turn'])}; "
                   f"share right {fmt_ci(right)}", right[1] > 0.5,
                   "agrees when the share of seeds choosing right is above one half with 95% confidence"),
        Comparison("corridor navigation after learning (Fig. 11)", "reaches the end without collision",
                   f"target reached in {m['corridor_after_reached']:.0%}, collision-free in "
                   f"{m['corridor_after_collision_free']:.0%} of {m['corridor_after_runs']} runs",
                   m["corridor_after_reached"] == 1.0 and m["corridor_after_collision_free"] == 1.0,
                   "every seed's obstacle-field controller, from seeded starts"),
        Comparison("wall following to the target (Fig. 12)", "reaches the target without collision",
                   f"target reached in {m['wall_to_target_after_reached']:.0%}, collision-free in "
                   f"{m['wall_to_target_after_collision_free']:.0%} of {m['wall_to_target_after_runs']} runs",
                   m["wall_to_target_after_reached"] == 1.0 and m["wall_to_target_after_collision_free"] == 1.0,
                   "every seed's obstacle-field controller, from seeded starts"),
        Comparison("sensitivity: the same with 5 rays over ±45° per sensor", "—",
                   f"collisions {fmt_ci(_ci(cone, 'collisions_episode_1'))} in episode 1 → "
                   f"{fmt_ci(_ci(cone, 'collisions_last_5_episodes'))} in the last 5 "
                   f"({cone['collision_free_last_5_episodes']:.0%} collision-free); corridor reached "
                   f"{cone['corridor_after_reached']:.0%}, wall-to-target {cone['wall_to_target_after_reached']:.0%}; "
                   f"front Near turns {', '.join(cone['front_near_sides_free_turn'])}", None,
                   f"{len(cone['front_near_sides_free_turn'])} seeds; the sensor model is ours", kind="demo"),
    ]


def _notes(m: dict[str, Any]) -> str:
    return ("Eq. 13 rewards nothing about the target, so goal seeking comes from the §III.A controller, fused with "
            "the learned avoidance behaviour by how free the way it wants to go is (GoalSeekingBlend: the front "
            "sensor, and the side sensor it turns towards; our first version multiplied all three Far memberships, "
            "switched goal seeking off between the corridor's walls and the robot circled). Only steering is learned, "
            "among three conclusions per rule (right, ahead, left); with eq. 13 a stopped robot is never punished. "
            "With one ray per direction (the paper's 'three directions') an obstacle off those three lines is "
            "invisible: all rays read Far, the blend hands the robot to goal seeking, and the learned rules cannot "
            f"act ({m['collisions_with_goal_seeking_in_control']:.0%} of the training collisions happened so); this, "
            "not the learner, is why the corridor and wall-to-target runs fail when they do. The sensitivity row "
            "reruns everything with cones of 5 rays. Corridor and wall-to-target use the controllers trained in the "
            "obstacle field.")
