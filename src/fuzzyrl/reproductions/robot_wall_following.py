"""Cherroun & Boumehraz 2012 §III.B, Figs. 7–8: wall following with imprecise knowledge, improved by FQL.

The hand-written controller is the builtin ``robot_wall_following`` rule base, transcribed
from Table III (it follows a wall on the robot's left; see the FCL header for the cells we
could read), run as it is.  Fuzzy Q-learning then proposes three interpretations of each
rule's steering label (the label's value and ±π/16; velocity kept), q initialized at random
(Table II), and learns with eq. 12 (−2 collision, −1 closer than d_min = 0.25 m, else 0),
ε = 0.1, α = 0.1, γ = 0.9, cycling episode by episode over the five wall shapes (episodes of
300 steps).  Both controllers are then run greedily on every shape from seeded random starts
beside the wall (400 steps): contact events (entering contact) per run, the runs with one,
and the share of steps with a wall within 1 m on the left (following).

Episodes do not end at a collision (the paper ends only goal seeking there): the robot stays
put and is penalized at every blocked step.  Ending training episodes at a collision (our
earlier set-up, the ablation row) makes crashing attractive: eq. 12's rewards are all ≤ 0 and a
terminal step has value 0, so −2 then nothing beats three more −1 steps at γ = 0.9.

Sensors: each a cone of the default beam (:data:`~fuzzyrl.envs.robot.robot.DEFAULT_SENSOR_BEAM`).
The paper gives no width; it is chosen from the paper's own premises, measured here on the hand
rules for beams of 0° (one ray), 10°, 20°, 30°, 45°: the narrowest beam at which both hold
(Fig. 7a: a straight wall followed without collision; Fig. 7b: a collision at the corners),
else the narrowest at which Fig. 7a holds (a rule base that cannot follow a straight wall is not
the paper's starting point).  Every claim is judged for every beam (``beam_sensitivity``).
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium
import numpy as np

from fuzzyrl.agents import EpsilonGreedy, FuzzyQLearning
from fuzzyrl.agents.compiled.fql import GreedyController
from fuzzyrl.envs.robot import RobotParams
from fuzzyrl.envs.robot.wall_following import RobotWallFollowing
from fuzzyrl.experiments.plots import plot_curves
from fuzzyrl.reproductions import verdicts
from fuzzyrl.reproductions.base import Comparison, Findings, ReproContext, reproduction, seeds_for, stack_curves
from fuzzyrl.reproductions.intervals import fmt_ci, mean_ci
from fuzzyrl.reproductions.robot_common import Rollout, outcomes, path_figure, rollout
from fuzzyrl.reproductions.units import Unit

SHAPES = ("wall_straight", "wall_corner", "wall_room", "wall_curved", "wall_polygon")
CORNERS = ("wall_corner", "wall_room", "wall_polygon")
BEAMS_DEG = (0, 10, 20, 30, 45)
EPISODE_STEPS, TEST_STEPS = 300, 400
FOLLOWING = 1.0  # m: a wall this close on the left counts as followed
REMOVED = 0.05  # "no collision after FQL": at most this share of the test runs has a contact event


def beam_params(deg: float) -> RobotParams:
    """Sensors with a beam of ``deg`` degrees (0: one ray)."""
    return RobotParams(sensor_beam=math.radians(deg))


def default_beam_deg() -> float:
    """The default sensor's beam in degrees."""
    return round(math.degrees(float(RobotParams().sensor_beam or 0.0)), 6)


class ShapeCycle(gymnasium.Env[Any, Any]):
    """The wall-following task on several shapes, the next shape at every reset."""

    def __init__(self, shapes: tuple[str, ...], robot: RobotParams | None = None,
                 terminate_on_collision: bool = False) -> None:
        self.envs = [RobotWallFollowing(s, robot=robot, terminate_on_collision=terminate_on_collision)
                     for s in shapes]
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


def train(seed: int, episodes: int, robot: RobotParams | None = None,
          terminate_on_collision: bool = False) -> FuzzyQLearning:
    env = gymnasium.wrappers.TimeLimit(ShapeCycle(SHAPES, robot, terminate_on_collision), EPISODE_STEPS)
    return controller(seed, "random", env).learn(total_episodes=episodes)


def evaluate(agent: FuzzyQLearning, n: int, robot: RobotParams | None = None) -> dict[str, list[Rollout]]:
    """``n`` greedy runs per shape from seeded random starts."""
    return {shape: [rollout(RobotWallFollowing(shape, robot=robot), GreedyController(agent), seed=1000 + k,
                            max_steps=TEST_STEPS) for k in range(n)] for shape in SHAPES}


def _summary(runs: dict[str, list[Rollout]]) -> dict[str, Any]:
    return {shape: {"collided_runs": int(sum(r.collisions > 0 for r in rs)), "runs": len(rs),
                    "contacts": float(np.mean([r.collisions for r in rs])),
                    "steps": float(np.mean([r.steps for r in rs])),
                    "following": float(np.mean([np.mean(r.distances[:, 2] < FOLLOWING) for r in rs]))}
            for shape, rs in runs.items()}


def _collided(summary: dict[str, Any], shapes: tuple[str, ...] = SHAPES) -> int:
    return sum(summary[s]["collided_runs"] for s in shapes)


def _contacts_per_run(summary: dict[str, Any]) -> float:
    return float(np.mean([summary[s]["contacts"] for s in SHAPES]))


def wall_seed_unit(seed: int, episodes: int, n_eval: int, beam_deg: float | None = None,
                   terminate_on_collision: bool = False) -> dict[str, Any]:
    """One FQL controller (a reproduction unit): trained with a beam of ``beam_deg`` degrees
    (None: the default sensors), its evaluation summary, per-episode returns and lengths, its q."""
    robot = None if beam_deg is None else beam_params(beam_deg)
    agent = train(seed, episodes, robot, terminate_on_collision)
    return {"summary": _summary(evaluate(agent, n_eval, robot)), "returns": list(agent.episode_returns),
            "lengths": list(agent.episode_lengths), "q": agent.q}  # fmt: skip


def restored(seed: int, q: Any) -> FuzzyQLearning:
    """The controller of a :func:`wall_seed_unit`: a fresh one holding its learned q."""
    agent = controller(seed, "random")
    for dst, src in zip(agent.q, q, strict=True):
        dst[...] = np.asarray(src, dtype=np.float64)
    return agent


def study(ctx: ReproContext, seeds: list[int], episodes: int, n_eval: int, beam_deg: float | None = None,
          terminate_on_collision: bool = False) -> dict[str, Any]:
    """The hand rules and one FQL controller per seed (one unit each), evaluated on every shape
    with sensors of a beam of ``beam_deg`` degrees (None: the default)."""
    robot = None if beam_deg is None else beam_params(beam_deg)
    hand = _summary(evaluate(controller(0), n_eval, robot))
    kw = {"episodes": episodes, "n_eval": n_eval, "beam_deg": beam_deg,
          "terminate_on_collision": terminate_on_collision}
    trained = ctx.run_units([Unit(wall_seed_unit, {"seed": s, **kw}, ("summary",)) for s in seeds],
                            f"seeds, beam {beam_deg}")
    after = [t["summary"] for t in trained]
    n_runs = len(seeds) * len(SHAPES) * n_eval
    return {
        "trained": trained, "hand_rules": hand, "fql": after,
        "wall_hand_rules_straight_collisions": hand["wall_straight"]["collided_runs"],
        "wall_hand_rules_corner_collisions": _collided(hand, CORNERS),
        "wall_hand_rules_collisions": _collided(hand),
        "wall_hand_rules_collision_rate": _contacts_per_run(hand),
        "wall_fql_collision_rate_after": list(mean_ci([_contacts_per_run(a) for a in after])),
        "wall_fql_collision_rate_after_per_seed": [_contacts_per_run(a) for a in after],
        "wall_fql_collided_runs_after": sum(_collided(a) for a in after), "wall_fql_runs_after": n_runs,
        "wall_fql_collided_runs_after_per_seed": [_collided(a) for a in after],
        "hand_rules_following": float(np.mean([hand[s]["following"] for s in SHAPES])),
        "fql_following": list(mean_ci([np.mean([a[s]["following"] for s in SHAPES]) for a in after])),
        "runs_per_shape": n_eval,
    }


HIDDEN = ("trained", "fql")


def _public(m: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in m.items() if k not in HIDDEN}


def choose_beam(premises: dict[float, tuple[bool, bool]]) -> float | None:
    """The beam rule of the module docstring over ``{beam: (Fig. 7a holds, Fig. 7b holds)}``."""
    both = [b for b, (a, c) in sorted(premises.items()) if a and c]
    straight = [b for b, (a, _) in sorted(premises.items()) if a]
    return both[0] if both else (straight[0] if straight else None)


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
    by_beam: dict[float, dict[str, Any]] = {deg: study(ctx, seeds, episodes, n_eval, deg) for deg in BEAMS_DEG}
    default = default_beam_deg()
    main = by_beam[default] if default in by_beam else study(ctx, seeds, episodes, n_eval)
    ablation = study(ctx, seeds, episodes, n_eval, 0, terminate_on_collision=True)  # where it mattered
    premises = {deg: (b["wall_hand_rules_straight_collisions"] == 0, b["wall_hand_rules_corner_collisions"] > 0)
                for deg, b in by_beam.items()}
    metrics: dict[str, Any] = {
        "runs": len(seeds), "training_episodes": episodes, "test_runs_per_shape": n_eval,
        "sensor_beam_deg": default, "beam_chosen_by_premises": choose_beam(premises),
        "premises_by_beam": {str(d): {"fig7a_straight_followed": a, "fig7b_corners_collide": c}
                             for d, (a, c) in premises.items()},
        **_public(main), "ablation_terminating_one_ray": _public(ablation),
        "one_ray_not_terminating": _public(by_beam[0]),
        "beam_sensitivity": {str(d): outcomes(_comparisons(b)) for d, b in by_beam.items()},
        "beam_sensitivity_metrics": {str(d): {k: b[k] for k in ("wall_hand_rules_straight_collisions",
                                                                 "wall_hand_rules_corner_collisions",
                                                                 "wall_fql_collision_rate_after")}
                                     for d, b in by_beam.items()},
    }
    trained = main["trained"]
    curves = stack_curves([np.asarray(a["returns"]) / np.maximum(np.asarray(a["lengths"]), 1)
                           for a in trained], episodes)
    ended = stack_curves([np.asarray(a["returns"]) / np.maximum(np.asarray(a["lengths"]), 1)
                          for a in ablation["trained"]], episodes)
    ctx.write_curve("training_reward_per_step.csv", {"episode": np.arange(1, episodes + 1),
                                                     "fql_mean": curves.mean(axis=0),
                                                     "fql_ending_at_collision_mean": ended.mean(axis=0)})
    plot_curves({"FQL (eq. 12)": curves, "FQL, one ray, episodes ending at a collision": ended},
                ctx.figure_path("training_reward_per_step.png"), smooth=5, ylabel="mean reward per step",
                title="Wall following: learning with eq. 12 (shapes in turn)")
    hand, after = main["hand_rules"], main["fql"]
    ctx.write_curve("evaluation.csv", {
        "shape": list(SHAPES),
        **{f"hand_beam_{d}_collided": [b["hand_rules"][s]["collided_runs"] for s in SHAPES]
           for d, b in by_beam.items()},
        "fql_collided": [sum(a[s]["collided_runs"] for a in after) for s in SHAPES],
        "hand_following": [hand[s]["following"] for s in SHAPES],
        "fql_following": [float(np.mean([a[s]["following"] for a in after])) for s in SHAPES],
    })
    shown_hand, shown_fql = evaluate(controller(0), 1), evaluate(restored(seeds[0], trained[0]["q"]), 1)
    panels = [(RobotWallFollowing(s), shown_hand[s], f"Table III rules: {s}") for s in SHAPES] + \
             [(RobotWallFollowing(s), shown_fql[s], f"after FQL: {s}") for s in SHAPES]
    path_figure(panels, ctx.figure_path("paths.png"), ncols=5)
    rows = _comparisons(main) + _extra_rows(metrics)
    return Findings(metrics, rows, _notes(metrics))


def _t(x: Any) -> tuple[float, float, float]:
    return float(x[0]), float(x[1]), float(x[2])


def _comparisons(m: dict[str, Any]) -> list[Comparison]:
    """The rows judged for one sensor (also for every beam)."""
    n = m["runs_per_shape"]
    k, runs = m["wall_fql_collided_runs_after"], m["wall_fql_runs_after"]
    straight, corner = m["wall_hand_rules_straight_collisions"], m["wall_hand_rules_corner_collisions"]
    return [
        Comparison("premise: hand-written rules follow a straight wall without collision (Fig. 7a)", "yes",
                   f"{straight} of {n} runs have a contact event",
                   verdict=verdicts.check(straight == 0, "no run may collide", f"{n} runs", f"{straight} of {n}"),
                   note="Table III as transcribed; with the beam it picks the default sensor", kind="sanity"),
        Comparison("premise: hand-written rules collide at corners (Fig. 7b)", "yes",
                   f"{corner} of {len(CORNERS) * n} runs on the block, room and L-shaped walls have a contact event",
                   verdict=verdicts.check(corner > 0, "some run collides", f"{len(CORNERS) * n} runs",
                                          f"{corner} of {len(CORNERS) * n}"),
                   note="a run counts wherever on those walls it collides", kind="sanity"),
        Comparison("after FQL no collision on walls of any shape (Fig. 8)", "yes",
                   f"{k} of {runs} test runs have a contact event; {fmt_ci(_t(m['wall_fql_collision_rate_after']))} "
                   f"contact events per run (hand rules {m['wall_hand_rules_collision_rate']:.2f}); per seed "
                   f"{m['wall_fql_collided_runs_after_per_seed']} colliding runs",
                   verdict=verdicts.proportion(k, runs, REMOVED, at_most=True),
                   note=f"agrees when at most {REMOVED:.0%} of the test runs (seeds × shapes × runs) collide; runs "
                        "of one seed share a controller, so the interval is optimistic"),
    ]


def _extra_rows(m: dict[str, Any]) -> list[Comparison]:
    ab, one = m["ablation_terminating_one_ray"], m["one_ray_not_terminating"]
    sens = m["beam_sensitivity"]
    table = "; ".join(f"{d}°: " + ", ".join(str(o) for o in row.values()) for d, row in sens.items())
    chosen, default = m["beam_chosen_by_premises"], m["sensor_beam_deg"]
    return [
        Comparison("the default sensor beam is the one the Fig. 7 premises choose", "— (the paper gives no beam)",
                   f"default {default:g}°, chosen {chosen}° (premises by beam: "
                   + ", ".join(f"{d}°: 7a {'yes' if p['fig7a_straight_followed'] else 'no'}, 7b "
                               f"{'yes' if p['fig7b_corners_collide'] else 'no'}"
                               for d, p in m["premises_by_beam"].items()) + ")",
                   verdict=verdicts.check(chosen is not None and float(chosen) == default,
                                          "the narrowest beam where both premises hold, else where Fig. 7a holds",
                                          f"{len(m['premises_by_beam'])} beams", f"{chosen}°"),
                   note="measured on the hand rules at this budget", kind="sanity"),
        Comparison("FQL keeps following the wall", "— (Fig. 8 shows it)",
                   f"share of steps with a wall within {FOLLOWING:g} m on the left: rules "
                   f"{m['hand_rules_following']:.2f}, after FQL {fmt_ci(_t(m['fql_following']))}", None,
                   "eq. 12 pays nothing for staying near the wall", kind="demo"),
        Comparison("ablation, one ray: training episodes end at a collision (our earlier set-up)", "—",
                   f"after FQL {ab['wall_fql_collided_runs_after']} of {ab['wall_fql_runs_after']} test runs collide, "
                   f"{fmt_ci(_t(ab['wall_fql_collision_rate_after']))} contact events per run (colliding runs per "
                   f"seed {ab['wall_fql_collided_runs_after_per_seed']}); going on after a collision: "
                   f"{one['wall_fql_collided_runs_after']} of {one['wall_fql_runs_after']}, "
                   f"{fmt_ci(_t(one['wall_fql_collision_rate_after']))}", None,
                   "a terminal step is worth 0 and eq. 12 pays ≤ 0, so crashing beats going on", kind="demo"),
        Comparison("sensitivity: the Fig. 7a and 7b premises and the Fig. 8 claim for beams of 0° (one ray), 10°, "
                   "20°, 30°, 45°", "—", table, None,
                   f"outcomes in that order; default {m['sensor_beam_deg']:g}°, the premises' "
                   f"choice {m['beam_chosen_by_premises']}°; results.json beam_sensitivity", kind="demo"),
    ]


def _notes(m: dict[str, Any]) -> str:
    both = [d for d, p in m["premises_by_beam"].items() if p["fig7a_straight_followed"] and p["fig7b_corners_collide"]]
    return ("Table III of the paper is garbled; robot_wall_following.fcl is its transcription (a left-wall follower; "
            "two cells are our readings, see its header). Each sensor reads the nearest obstacle in a cone; the paper "
            "gives no beam. With one ray or a narrow beam the rules have nothing that turns the robot back from a "
            "wall it approaches at a shallow angle and they hit even the straight wall; from the beam at which they "
            "follow the straight wall they also pass every corner we built. "
            + ("No beam we tried makes both of the paper's premises hold, so the default is the narrowest that "
               "follows the straight wall, and the corner premise is not reproduced. " if not both else
               f"Both premises hold at {', '.join(both)}°. ")
            + "Episodes do not end at a collision (the paper ends only goal seeking there); ending them there, our "
            "earlier set-up, is the ablation row. FQL chooses among three interpretations of each label with eq. 12 "
            "and keeps Table III's velocities. Collisions are contact events (entering contact).")
