"""Verification mode (Costello 2007 §3.3.2, Figs. 5–6): two Q-learners, one fixed random script.

Costello checked his C++ Q-learner against Poole's Java one on GridWorld with the control
noise and the random restarts removed, and every remaining random draw — explore or
exploit, which exploratory action, and "which element to start from when performing the
sort that maximizes over Q-values" — taken from "a randomly generated sequence of 800
actions (0..3) ... combining successive values to simulate sequences other than those of
probability 0.25".  After fixing a discount that Poole's GUI did not pass on, "both
learners performed identically" (Figs. 5–6: 10³ steps, γ = 0.9, α = 1/n(s,a)).

We do the same: fuzzyrl's :class:`~fuzzyrl.agents.QLearning` (ε = 0.1, the thesis's max
search from a random element, ``tie_break="random_start"``) against :class:`Reference`, a
Q-learner and world written below from the thesis's description alone, sharing no code
with the package.  The script (:data:`SCRIPT`, 800 digits 0..3, drawn once with NumPy's
generator seeded 2007 and frozen here) is read four digits per random number,
``u = Σ_i d_i 4^-i`` (256 levels, so "u < 0.1" explores with probability 26/256); it starts
over when used up.  The reference reads the digits itself; fuzzyrl's learner gets the same
numbers through a :class:`~fuzzyrl.agents.ScriptedStream`.  How the thesis combined digits
is not stated; four per draw is our choice.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from fuzzyrl.agents import EpsilonGreedy, QLearning, ScriptedStream
from fuzzyrl.envs.grid.poole import PooleGridWorld
from fuzzyrl.reproductions import verdicts
from fuzzyrl.reproductions.base import Comparison, Findings, ReproContext, reproduction, seeds_for
from fuzzyrl.reproductions.pictures import policy_figure
from fuzzyrl.reproductions.units import Unit

GAMMA, EPSILON = 0.9, 0.1
DIGITS_PER_DRAW = 4
#: the fixed sequence of 800 actions (0..3)
SCRIPT = (
    "1301103211122210221002101333022133013200010313022330110031121120221120023310002302210011100131300130"
    "1011030103302021102302130222231310332000212313301301301320132302000102011113321212123123100011302132"
    "1223222203002233112230012130312122323211102000210302233230032003123200112201202020302330212030010030"
    "2233013021233323121211100321330133332031032330203011231023110103321331111030222203222200303231010122"
    "1101111333222331233121020220311333321202230030030303221030011123210202311123000131132201331221322221"
    "2211020310321302302032302000300302320112132003220113031223120113122212201010230230122102312320122002"
    "3200021201331322102202121221133320311321133101203333203311121101001003021210311221130210032111030321"
    "1233101213320023122022033213202211203321121103022213301330000023101222220000020123323101030233230313"
)


def script_numbers(script: str = SCRIPT, per_draw: int = DIGITS_PER_DRAW) -> list[float]:
    """The random numbers the script gives, ``per_draw`` base-4 digits each (one period)."""
    if len(script) % per_draw:
        raise ValueError(f"the script's {len(script)} digits do not split into draws of {per_draw}")
    return [
        sum(int(d) * 4.0 ** -(i + 1) for i, d in enumerate(script[k : k + per_draw]))
        for k in range(0, len(script), per_draw)
    ]


class Reference:
    """Poole's GridWorld without noise or restarts, and a tabular Q-learner, from §3.3 alone.

    Cells ``(x, y)``, x across, y down; actions 0 left, 1 up, 2 right, 3 down (Poole's
    coding).  Acting in (9,8) gives +10 and in (8,3) +3 and sends the agent to (0,0); in
    (4,5) −5 and in (4,8) −10 with the move made; a move off the grid gives −1 and no move.
    """

    cell_reward = {(9, 8): 10.0, (8, 3): 3.0, (4, 5): -5.0, (4, 8): -10.0}
    step_of = {0: (-1, 0), 1: (0, -1), 2: (1, 0), 3: (0, 1)}

    def __init__(self, gamma: float, epsilon: float, script: str = SCRIPT, per_draw: int = DIGITS_PER_DRAW) -> None:
        self.gamma, self.epsilon = gamma, epsilon
        self.script, self.per_draw, self.cursor = script, per_draw, 0
        self.q: dict[tuple[int, int, int], float] = {}
        self.n: dict[tuple[int, int, int], int] = {}
        self.x = self.y = 0

    def number(self) -> float:
        u, scale = 0.0, 1.0
        for _ in range(self.per_draw):
            scale /= 4.0
            u += int(self.script[self.cursor]) * scale
            self.cursor = (self.cursor + 1) % len(self.script)
        return u

    def value(self, x: int, y: int, a: int) -> float:
        return self.q.get((x, y, a), 0.0)

    def best(self, x: int, y: int) -> int:
        first = int(self.number() * 4)  # which element the maximization starts from
        pick = first
        for k in (1, 2, 3):
            a = (first + k) % 4
            if self.value(x, y, a) > self.value(x, y, pick):
                pick = a
        return pick

    def act(self, a: int) -> float:
        r = self.cell_reward.get((self.x, self.y), 0.0)
        if r > 0:
            self.x = self.y = 0
            return r
        dx, dy = self.step_of[a]
        if 0 <= self.x + dx < 10 and 0 <= self.y + dy < 10:
            self.x, self.y = self.x + dx, self.y + dy
            return r
        return r - 1.0

    def learn(self, steps: int) -> None:
        for _ in range(steps):
            x, y = self.x, self.y
            a = int(self.number() * 4) if self.number() < self.epsilon else self.best(x, y)
            r = self.act(a)
            key = (x, y, a)
            self.n[key] = self.n.get(key, 0) + 1
            target = r + self.gamma * max(self.value(self.x, self.y, b) for b in range(4))
            alpha = 1.0 / self.n[key]  # Q ← Q + α [r + γ max Q' − Q], α = 1/n(s,a) (Fig. 1)
            self.q[key] = self.value(x, y, a) + alpha * (target - self.value(x, y, a))

    def table(self) -> np.ndarray:
        """Q as ``[state, action]`` with state ``y·10 + x``."""
        out = np.zeros((100, 4))
        for (x, y, a), v in self.q.items():
            out[y * 10 + x, a] = v
        return out


def fuzzyrl_learner(tie_break: str, stream: Any, gamma: float = GAMMA) -> QLearning:
    env = PooleGridWorld(noise=0.0, random_restarts=False)
    agent = QLearning(env, alpha="1/n", gamma=gamma, exploration=EpsilonGreedy(EPSILON, tie_break=tie_break), seed=0)
    agent.rng = stream
    return agent


def _diff(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)))


def unscripted_unit(seed: int, steps: int) -> np.ndarray:
    """An unscripted Q-learner on the noiseless world without restarts (a reproduction unit):
    its Q-table after ``steps`` steps."""
    return QLearning(PooleGridWorld(noise=0.0, random_restarts=False), alpha="1/n", gamma=GAMMA,
                     exploration=EpsilonGreedy(EPSILON), seed=seed).learn(steps).q_table  # fmt: skip


@reproduction(
    "verification",
    "Verification: fuzzyrl's Q-learner and an independent one, fed one fixed random script, agree exactly",
    "costello2007",
    "Costello 2007 §3.3.2, Figs. 5–6",
)
def run(ctx: ReproContext) -> Findings:
    checkpoints = ctx.budget([1_000, 10_000], [1_000, 10_000, 100_000])
    numbers = script_numbers()
    ours = fuzzyrl_learner("random_start", ScriptedStream(numbers, cycle=True))
    uniform = fuzzyrl_learner("uniform", ScriptedStream(numbers, cycle=True))
    ref, ref_gamma = Reference(GAMMA, EPSILON), Reference(0.8, EPSILON)
    diffs: dict[str, float] = {}
    uniform_diffs: dict[str, float] = {}
    gamma_diffs: dict[str, float] = {}
    done = 0
    for cp in ctx.track(checkpoints, "steps"):
        for learner in (ours, uniform):
            learner.learn(cp - done, fast_path=False)
        ref.learn(cp - done)
        ref_gamma.learn(cp - done)
        done = cp
        diffs[str(cp)] = _diff(ours.q_table, ref.table())
        uniform_diffs[str(cp)] = _diff(uniform.q_table, ref.table())
        gamma_diffs[str(cp)] = _diff(ours.q_table, ref_gamma.table())
    first = str(checkpoints[0])
    identical = all(d == 0.0 for d in diffs.values())
    # Without a shared script: independently seeded runs, the generator's draws (thesis: "even at
    # 10^5 iterations differences remained").
    seeds = seeds_for(ctx.budget(4, 10))
    n_pair = 100_000
    runs = [np.asarray(q, dtype=np.float64) for q in
            ctx.run_units([Unit(unscripted_unit, {"seed": s, "steps": n_pair}) for s in seeds], "unscripted runs")]
    pairs = list(zip(runs[0::2], runs[1::2], strict=True))
    greedy_differ = [int((a.argmax(1) != b.argmax(1)).sum()) for a, b in pairs]
    q_differ = [_diff(a, b) for a, b in pairs]
    metrics: dict[str, Any] = {
        "identical_q_tables": identical,
        "max_abs_q_difference": max(diffs.values()),
        "max_abs_q_difference_by_steps": diffs,
        "identical_visit_counts": bool(np.array_equal(ours.visits, _visits(ref))),
        "uniform_tie_break_max_abs_q_difference_by_steps": uniform_diffs,
        "reference_gamma_0_8_max_abs_q_difference_by_steps": gamma_diffs,
        "script_digits": len(SCRIPT),
        "digits_per_draw": DIGITS_PER_DRAW,
        "unscripted_pairs_steps": n_pair,
        "unscripted_pairs_states_with_different_greedy_action": greedy_differ,
        "unscripted_pairs_max_abs_q_difference": q_differ,
    }
    ref_first = Reference(GAMMA, EPSILON)
    ref_first.learn(checkpoints[0])
    ours_first = fuzzyrl_learner("random_start", ScriptedStream(numbers, cycle=True)).learn(checkpoints[0])
    world = PooleGridWorld(noise=0.0, random_restarts=False)
    policy_figure(
        world,
        [(ref_first.table(), f"reference after {first} steps (Fig. 5's place)", None),
         (ours_first.q_table, f"fuzzyrl after {first} steps (Fig. 6's place)", None)],
        ctx.figure_path("q_tables.png"),
    )  # fmt: skip
    steps_txt = ", ".join(checkpoints_txt(checkpoints))
    comparisons = [
        Comparison(
            "same script, thesis tie-break: Q-tables identical (Figs. 5–6)", "identical",
            f"largest |ΔQ| {metrics['max_abs_q_difference']:.3g} at {steps_txt} steps",
            verdict=verdicts.check(identical, "Q-tables equal entry by entry", f"{steps_txt} steps"), kind="sanity",
            note="two of our own implementations compared (the thesis's C++ and Java learners are not available)",
        ),
        Comparison(
            "same script, our default tie-break (uniform among ties) instead of the random start",
            "not run", f"largest |ΔQ| {max(uniform_diffs.values()):.3g}", None,
            "the tie-break is one of the three draws that must match", kind="demo",
        ),
        Comparison(
            "same script, the reference with another discount (0.8): the check catches it",
            "Poole's GUI did not pass the discount on; tables differed until fixed",
            f"largest |ΔQ| {max(gamma_diffs.values()):.3g}", None, kind="demo",
        ),
        Comparison(
            f"independent random streams: runs still differ after {n_pair:.0e} steps",
            "differences remained even at 10⁵ iterations",
            f"greedy action differs in {greedy_differ} of 100 states ({len(pairs)} pairs of seeds)",
            verdict=verdicts.check(
                sum(d > 0 for d in greedy_differ) > len(pairs) / 2,
                "greedy actions differ in some state for most pairs", f"{len(pairs)} pairs of seeds",
            ),
            kind="sanity", note="independent streams differ by construction",
        ),
    ]  # fmt: skip
    notes = (
        "Both learners run on the deterministic world (noise 0, restarts to (0,0)), γ = 0.9, α = 1/n(s,a), ε = 0.1. "
        "Every step draws two numbers: explore-or-exploit, then either the exploratory action or the start of "
        "the max search; four base-4 digits make one number, so the 800-digit script gives 200 numbers and "
        "repeats every 100 steps. The reference shares no code "
        "with fuzzyrl (its world, its table and its draws are its own). The thesis's figures show the Q-values "
        "after 10³ steps; we compare the whole tables at each checkpoint. The unscripted pairs use the compiled "
        "path with NumPy generators seeded independently."
    )
    return Findings(metrics, comparisons, notes)


def _visits(ref: Reference) -> np.ndarray:
    out = np.zeros((100, 4), dtype=np.int64)
    for (x, y, a), n in ref.n.items():
        out[y * 10 + x, a] = n
    return out


def checkpoints_txt(checkpoints: list[int]) -> list[str]:
    return [f"{c:,}" for c in checkpoints]
