"""Cherroun & Boumehraz 2012 §III.C, Figs. 9–12: obstacle avoidance and goal seeking without prior knowledge.

The learner is fuzzy Q-learning on the premises of the builtin ``robot_obstacle_avoidance``
rule base (three distances, Near/Far: "the same rule-base" as wall following) with, as the
paper says, three proposed conclusions for each rule — turn right, go ahead, turn left
(steering −π/4, 0, +π/4, the same for every rule: no prior knowledge) — and q initialized at
random (Table II, U(0, 0.01)); velocity keeps the rule base's conclusion (with eq. 13 alone,
stopping would be optimal).  Reward eq. 13 (−4 collision, −1 a distance decreasing below
0.5 m, else 0), ε = 0.1, α = 0.1, γ = 0.9.  The goal-seeking behaviour of §III.A steers
when the way it wants to go is free (:class:`~fuzzyrl.envs.robot.GoalSeekingBlend`).
Episodes go on after a collision (the robot stays put; the paper ends only goal seeking
there), up to 400 steps or the target.  Sensors: each a cone (the default beam of
:class:`~fuzzyrl.envs.robot.RobotParams`, chosen by the wall-following reproduction from the
paper's Fig. 7 premises); the claims are rerun for beams of 0° (one ray), 10°, 20°, 30°, 45°.

Credit: the blend steers with ``f·goal + (1 − f)·learned``; our default weights each FQL update
by the learned part ``1 − f`` (``credit="learned_share"``: when goal seeking steered alone the
learned rules are not blamed for the −4); the unweighted update (every fired rule credited in
full) is the ablation.

Measured over the seeds: contact events (entering contact) per episode in episode 1 and in
episodes 16–20 of training in the obstacle field (Fig. 9); the learned conclusion of the rule
(front Near, sides Far) after a longer training, once its best q-value has separated from the
others (Fig. 10); every seed's trained controller from seeded starts in the corridor and the
wall-to-target world (Figs. 11–12).
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium
import numpy as np

from fuzzyrl.agents import EpsilonGreedy, FuzzyQLearning
from fuzzyrl.agents.compiled.fql import GreedyController
from fuzzyrl.envs.robot import RobotParams
from fuzzyrl.envs.robot.obstacle_avoidance import GoalSeekingBlend, RobotObstacleAvoidance
from fuzzyrl.experiments.plots import plot_curves
from fuzzyrl.reproductions import verdicts
from fuzzyrl.reproductions.base import Comparison, Findings, ReproContext, reproduction, seeds_for
from fuzzyrl.reproductions.intervals import fmt_ci, mean_ci
from fuzzyrl.reproductions.robot_common import Rollout, outcomes, path_figure, rollout
from fuzzyrl.reproductions.units import Unit, decode, encode
from fuzzyrl.training.callbacks import BaseCallback

MAX_STEPS = 400
SCENES = ("obstacle_field", "corridor", "wall_to_target")
CONCLUSIONS = np.array([-math.pi / 4, 0.0, math.pi / 4])  # turn right, ahead, turn left
TURN_NAMES = ("right", "ahead", "left")
FRONT_NEAR_SIDES_FREE = np.array([0.2, 2.0, 2.0, 5.0, 0.0])  # d_front, d_right, d_left, E_pos, E_ang
BEAMS_DEG = (0, 10, 20, 30, 45)
FIG9_EPISODES = 20  # Fig. 9: collisions in episode 1, good behaviour by episode 20
LAST = 5  # "by episode 20": episodes 16-20
GOOD = 0.5  # a behaviour the figures show holds when more than half of the runs show it


class _Episodes(BaseCallback):
    """Contact events, target reached and path of each training episode (it watches episodes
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
        if len(self.paths) < FIG9_EPISODES:
            self.paths.append(u.path)


def robot_with_beam(deg: float | None) -> RobotParams | None:
    """The default sensor (``None``) or a beam of ``deg`` degrees (0: one ray)."""
    return None if deg is None else RobotParams(sensor_beam=math.radians(deg))


def make_env(scene: str, robot: RobotParams | None = None) -> GoalSeekingBlend:
    world = RobotObstacleAvoidance(scene, terminate_on_collision=False, robot=robot)
    return GoalSeekingBlend(gymnasium.wrappers.TimeLimit(world, MAX_STEPS))


def learner(env: Any, seed: int, credit: str | None = "learned_share") -> FuzzyQLearning:
    """FQL on the avoidance premises; ``credit="learned_share"`` (our default) weights each update by
    the learned rules' part ``1 − f`` of the blended action, ``None`` is the unweighted ablation."""
    return FuzzyQLearning(env, "robot_obstacle_avoidance", alpha=0.1, gamma=0.9, exploration=EpsilonGreedy(0.1),
                          candidates={"steering": CONCLUSIONS}, learn_outputs=("steering",), q_init="random",
                          seed=seed, credit=credit)


def front_near_rule(agent: FuzzyQLearning) -> int:
    """The rule that fires most when the front is Near and the sides are Far."""
    return int(np.argmax(agent.strengths(FRONT_NEAR_SIDES_FREE)))


def learned_turn(agent: FuzzyQLearning, obs: np.ndarray) -> str:
    """The best conclusion of the rule that fires most at ``obs``."""
    rule = int(np.argmax(agent.strengths(obs)))
    return TURN_NAMES[int(np.argmax(agent.q[0][rule]))]


def q_gap(agent: FuzzyQLearning) -> float:
    """How far the front-Near rule's best q-value leads its second best."""
    q = np.sort(agent.q[0][front_near_rule(agent)])
    return float(q[-1] - q[-2])


def _greedy(agent: FuzzyQLearning) -> Any:
    return GreedyController(agent)


def obstacle_unit(seed: int, episodes: int, n_after: int, beam_deg: float | None = None,
                  credit: str | None = "learned_share") -> dict[str, Any]:
    """One seed (a reproduction unit): FQL trained in the obstacle field for ``episodes``
    episodes (the first :data:`FIG9_EPISODES` recorded), then ``n_after`` greedy runs in each
    other scene; what :func:`study` reads of them."""
    robot = robot_with_beam(beam_deg)
    agent = learner(make_env("obstacle_field", robot), seed, credit)
    cb = _Episodes()
    agent.learn(total_episodes=FIG9_EPISODES, callback=cb)
    fig9 = (list(cb.collisions), list(cb.reached), agent.env.full_control_collisions)
    agent.learn(total_episodes=episodes - FIG9_EPISODES, callback=cb)
    after = {scene: [vars(rollout(make_env(scene, robot), _greedy(agent), seed=7 + k, max_steps=MAX_STEPS))
                     for k in range(n_after)] for scene in SCENES[1:]}  # fmt: skip
    return {"collisions": fig9[0], "reached": fig9[1], "blind": fig9[2],
            "paths": [cb.paths[0], cb.paths[FIG9_EPISODES - 1]],
            "turn": learned_turn(agent, FRONT_NEAR_SIDES_FREE), "q_gap": q_gap(agent),
            "conclusions": [TURN_NAMES[int(j)] for j in agent.q[0].argmax(axis=1)], "after": after}  # fmt: skip


def _rollout_of(d: dict[str, Any]) -> Rollout:
    return Rollout(np.asarray(d["path"], dtype=np.float64), d["ret"], d["steps"], d["collisions"], d["reached"],
                   np.asarray(d["distances"], dtype=np.float64).reshape(-1, 3))  # fmt: skip


def study(seeds: list[int], episodes: int, n_after: int, beam_deg: float | None = None,
          credit: str | None = "learned_share", ctx: ReproContext | None = None) -> dict[str, Any]:
    """Train one learner per seed (one unit each, run by ``ctx``, or here) in the obstacle field
    for ``episodes`` (≥ 20) episodes, then run each in the other scenes."""
    units = [Unit(obstacle_unit, {"seed": s, "episodes": episodes, "n_after": n_after, "beam_deg": beam_deg,
                                  "credit": credit}, ("collisions", "after")) for s in seeds]  # fmt: skip
    done = (ctx.run_units(units, f"seeds, beam {beam_deg}") if ctx is not None
            else [decode(encode(u.fn(**u.kwargs))) for u in units])  # fmt: skip
    coll = [u["collisions"] for u in done]
    reach = [u["reached"] for u in done]
    blind, total = sum(u["blind"] for u in done), sum(sum(u["collisions"]) for u in done)
    paths = [tuple(np.asarray(p, dtype=np.float64) for p in u["paths"]) for u in done]
    coll_a, reach_a = np.asarray(coll, dtype=np.float64), np.asarray(reach, dtype=bool)
    last_c, last_r = coll_a[:, -LAST:], reach_a[:, -LAST:]
    out: dict[str, Any] = {
        "collisions": coll_a, "paths": paths,
        "avoid_collision_rate_first": list(mean_ci(coll_a[:, 0])),
        "avoid_collision_rate_last": list(mean_ci(last_c.mean(axis=1))),
        "collisions_episode_1_per_seed": coll_a[:, 0].tolist(),
        "collisions_last_episodes_per_seed": last_c.mean(axis=1).tolist(),
        "reached_last_episodes": list(mean_ci(last_r.mean(axis=1))),
        "good_last_episodes": int(np.sum((last_c == 0) & last_r)), "last_episodes": int(last_c.size),
        "collisions_with_goal_seeking_in_control": blind / max(total, 1),
        "fig10_episodes": episodes,
        "front_near_sides_free_turn": [u["turn"] for u in done],
        "front_near_q_gap": list(mean_ci([u["q_gap"] for u in done])),
        "rule_conclusions": [u["conclusions"] for u in done],
        "after": {},
    }
    for scene in SCENES[1:]:
        runs = [_rollout_of(r) for u in done for r in u["after"][scene]]
        out["after"][scene] = runs
        out[f"{scene}_after_good"] = int(sum(r.reached and r.collisions == 0 for r in runs))
        out[f"{scene}_after_reached"] = float(np.mean([r.reached for r in runs]))
        out[f"{scene}_after_collision_free"] = float(np.mean([r.collisions == 0 for r in runs]))
        out[f"{scene}_after_runs"] = len(runs)
    return out


HIDDEN = ("collisions", "paths", "after")


def _public(m: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in m.items() if k not in HIDDEN}


@reproduction(
    "robot_obstacle_avoidance",
    "Robot obstacle avoidance and goal seeking without prior knowledge (Figs. 9-12)",
    "cherroun2012",
    "Cherroun & Boumehraz 2012, §III.C, eq. 13, Figs. 9-12",
)
def run(ctx: ReproContext) -> Findings:
    seeds = seeds_for(ctx.budget(10, 20))
    episodes = ctx.budget(100, 400)  # Fig. 10 after the front-Near rule's q-values have separated
    n_after = ctx.budget(2, 5)
    main = study(seeds, episodes, n_after, ctx=ctx)
    sens_seeds = seeds_for(ctx.budget(5, 10))  # the ablation and the beams
    ablation = study(sens_seeds, episodes, n_after, credit=None, ctx=ctx)
    beams = {deg: study(sens_seeds, episodes, n_after, deg, ctx=ctx) for deg in BEAMS_DEG}
    metrics: dict[str, Any] = {"runs": len(seeds), "episodes": episodes, "fig9_episodes": FIG9_EPISODES,
                               "beam_sensitivity_runs": len(sens_seeds),
                               "sensor_beam_deg": round(math.degrees(float(RobotParams().sensor_beam or 0.0)), 6),
                               "credit": "learned_share", **_public(main), "ablation_unweighted": _public(ablation)}
    rows = _comparisons(main)
    metrics["beam_sensitivity"] = {str(deg): outcomes(_comparisons(b)) for deg, b in beams.items()}
    metrics["beam_sensitivity_metrics"] = {str(deg): {k: b[k] for k in ("avoid_collision_rate_first",
                                                                         "avoid_collision_rate_last",
                                                                         "front_near_sides_free_turn")}
                                           for deg, b in beams.items()}
    coll_a = main["collisions"]
    ep = np.arange(1, FIG9_EPISODES + 1)
    ctx.write_curve("collisions_per_episode.csv", {"episode": ep, "collisions_mean": coll_a.mean(axis=0),
                                                   "unweighted_collisions_mean": ablation["collisions"].mean(axis=0),
                                                   **{f"beam_{d}_collisions_mean": b["collisions"].mean(axis=0)
                                                      for d, b in beams.items()}})
    plot_curves({"credit by the learned share (default)": coll_a, "unweighted update": ablation["collisions"],
                 "one ray per sensor": beams[0]["collisions"]},
                ctx.figure_path("collisions_per_episode.png"), x=ep, xlabel="episode",
                ylabel="contact events per episode",
                title=f"Obstacle field: collisions per learning episode (Fig. 9), {len(seeds)} seeds")
    base = RobotObstacleAvoidance("obstacle_field")

    def as_rollout(path: np.ndarray) -> Rollout:
        return Rollout(path, 0.0, len(path), 0, False, np.zeros((0, 3)))

    first, last = main["paths"][0]
    panels: list[tuple[Any, list[Rollout], str]] = [
        (base, [as_rollout(first)], "learning, episode 1 (Fig. 9a)"),
        (base, [as_rollout(last)], f"learning, episode {FIG9_EPISODES} (Fig. 9b)"),
    ]
    panels += [(make_env(s).unwrapped, main["after"][s][:n_after], f"after learning: {s}") for s in SCENES[1:]]
    path_figure(panels, ctx.figure_path("paths.png"), ncols=4)
    rows += _extra_rows(metrics)
    return Findings(metrics, rows, _notes(metrics))


def _comparisons(m: dict[str, Any]) -> list[Comparison]:
    """The claim rows of one study (also judged for every beam)."""
    first = np.asarray(m["collisions_episode_1_per_seed"])
    last = np.asarray(m["collisions_last_episodes_per_seed"])
    n = len(first)
    turns = m["front_near_sides_free_turn"]
    c1, cl = m["avoid_collision_rate_first"], m["avoid_collision_rate_last"]
    rows = [
        Comparison("collisions in the first episode (Fig. 9a)", "yes",
                   f"{int(np.sum(first > 0))} of {n} seeds collide in episode 1 ({fmt_ci(_t(c1))} contact events)",
                   verdict=verdicts.proportion(int(np.sum(first > 0)), n, GOOD),
                   note="a seed counts when its first episode has a contact event; agrees when more than half do"),
        Comparison(f"collisions fall over the first {FIG9_EPISODES} episodes (Fig. 9)", "yes",
                   f"{fmt_ci(_t(c1))} contact events in episode 1 → {fmt_ci(_t(cl))} per episode in episodes "
                   f"{FIG9_EPISODES - LAST + 1}-{FIG9_EPISODES}",
                   verdict=verdicts.trend(np.array([1.0, FIG9_EPISODES - (LAST - 1) / 2]),
                                          np.column_stack([first, last]), claim="falls", kind="first_last"),
                   note="per seed: episode 1 against the mean of the last five of the first 20"),
        Comparison(f"good behaviour by episode {FIG9_EPISODES} (Fig. 9b)", "no collision, target reached",
                   f"{m['good_last_episodes']} of {m['last_episodes']} episodes {FIG9_EPISODES - LAST + 1}-"
                   f"{FIG9_EPISODES} reach the target without a collision",
                   verdict=verdicts.proportion(m["good_last_episodes"], m["last_episodes"], GOOD),
                   note=f"episodes of all seeds; agrees when more than half are good. "
                        f"{m['collisions_with_goal_seeking_in_control']:.0%} of the contact events in these 20 "
                        "episodes came while goal seeking steered alone (f = 1)"),
        Comparison("a near obstacle ahead makes the learned rules turn right (Fig. 10)", "turn right",
                   f"after {m['fig10_episodes']} episodes the rule (front Near, sides Far) concludes: "
                   f"{', '.join(turns)}; its best q-value leads the second by {fmt_ci(_t(m['front_near_q_gap']))}",
                   verdict=verdicts.proportion(sum(t == "right" for t in turns), len(turns), GOOD),
                   note="one conclusion per seed, judged once the rule's best q-value has separated; agrees when "
                        "more than half of the seeds turn right"),
    ]
    for scene, fig, what in (("corridor", "Fig. 11", "corridor navigation after learning"),
                             ("wall_to_target", "Fig. 12", "wall following to the target")):
        k, runs = m[f"{scene}_after_good"], m[f"{scene}_after_runs"]
        rows.append(Comparison(f"{what} ({fig})", "reaches the target without collision",
                               f"{k} of {runs} runs reach the target without a collision (reached "
                               f"{m[f'{scene}_after_reached']:.0%}, collision-free "
                               f"{m[f'{scene}_after_collision_free']:.0%})",
                               verdict=verdicts.proportion(k, runs, GOOD),
                               note="every seed's obstacle-field controller from seeded starts; agrees when more "
                                    "than half of the runs succeed"))
    return rows


def _t(x: Any) -> tuple[float, float, float]:
    return float(x[0]), float(x[1]), float(x[2])


def _extra_rows(m: dict[str, Any]) -> list[Comparison]:
    a = m["ablation_unweighted"]
    sens = m["beam_sensitivity"]
    table = "; ".join(f"{deg}°: " + ", ".join(f"{o}" for o in row.values()) for deg, row in sens.items())
    return [
        Comparison("ablation: every fired rule credited in full (the unweighted update)", "—",
                   f"contact events {fmt_ci(_t(a['avoid_collision_rate_first']))} in episode 1 → "
                   f"{fmt_ci(_t(a['avoid_collision_rate_last']))} per episode in episodes 16-20; front Near turns "
                   f"{', '.join(a['front_near_sides_free_turn'])} (q gap {fmt_ci(_t(a['front_near_q_gap']))}); "
                   f"corridor {a['corridor_after_good']}/{a['corridor_after_runs']}, wall-to-target "
                   f"{a['wall_to_target_after_good']}/{a['wall_to_target_after_runs']} good runs", None,
                   "the learned rules also take the blame for steps goal seeking steered alone", kind="demo"),
        Comparison("sensitivity: the claims above for beams of 0° (one ray), 10°, 20°, 30°, 45°", "—", table, None,
                   f"outcomes in the order of the six claim rows above, {m['beam_sensitivity_runs']} seeds per beam; "
                   "results.json beam_sensitivity; the beam is ours",
                   kind="demo"),
    ]


def _notes(m: dict[str, Any]) -> str:
    return ("Eq. 13 rewards nothing about the target, so goal seeking comes from the §III.A controller, fused with "
            "the learned avoidance behaviour by how free the way it wants to go is (GoalSeekingBlend: the front "
            "sensor, and the side sensor it turns towards). Only steering is learned, among three conclusions per "
            "rule (right, ahead, left); with eq. 13 a stopped robot is never punished. The blend steers with "
            "f·goal + (1 − f)·learned; we weight each FQL update by the learned part 1 − f (when goal seeking "
            "steered alone the learned rules did not act and are not blamed), fuzzyrl's choice: the paper's "
            "Table II has no such weight; the unweighted update is the ablation row. Collisions are contact "
            "events (entering contact); eq. 13's −4 is paid at every blocked step. Sensors are cones of "
            f"{m['sensor_beam_deg']:g}° (chosen from the wall-following premises); the sensitivity row reruns "
            f"every claim for five beams. Fig. 10 is judged after {m['fig10_episodes']} episodes, when the rule's "
            "best q-value leads its second by the interval shown. Corridor and wall-to-target use the controllers "
            "trained in the obstacle field. In the wall-to-target world the beam sensors see the L-shaped wall "
            "early and the robot circles, without a collision, in the pocket under it (the blend's pull towards "
            "the target through the wall against the learned turn away); with one ray it meets the wall late, "
            "slides along it and rounds its end more often.")
