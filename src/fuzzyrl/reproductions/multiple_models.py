"""Multiple non-parametric models on a switching plant (RL survey §4.4, Fig. 5).

The survey's claims (qualitative; it gives no figure or number): the learner keeps one
model per plant behaviour in a database; a new model is created when none fits; when the
plant returns to a behaviour the stored model is retrieved, so "the effort of re-learning
the models ... is avoided".  We run :class:`~fuzzyrl.envs.plant.SwitchingPlant` on its
schedule (three behaviours, each returning) and record the set-point error ``|y − 5|``
at every step for four learners: the multiple-model learner; the same learner with
``reuse=False`` (it forgets the old model and relearns); a single model
(``max_blocks=1``); and plain Q-learning (reactive, no model).

The survey also says "only some of the transitions are stored; transitions which can be
recovered through interpolation are discarded".  The multiple-model learner is run with that
pruning too (``interpolation_tolerance``: a transition is discarded when the line between the
block's neighbouring pairs predicts its next level within the tolerance; 0.5 level, and with
``--full`` 0.25 and 1.0 as a sweep), and we report the model size (instances and pairs stored, blocks) and
the error with and without it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from fuzzyrl.agents import EpsilonGreedy, QLearning
from fuzzyrl.agents.multiple_models import MultipleModels
from fuzzyrl.envs.plant import BEHAVIOURS, SwitchingPlant
from fuzzyrl.experiments.plots import plot_curves
from fuzzyrl.reproductions import verdicts
from fuzzyrl.reproductions.base import Comparison, Findings, ReproContext, reproduction, seeds_for
from fuzzyrl.reproductions.intervals import fmt_ci, mean_ci, mean_interval
from fuzzyrl.reproductions.units import Unit

SWITCH_EVERY = 300
TRANSIENT = 100  # steps after a switch over which the transient error is averaged
GAMMA, EPSILON, Q_ALPHA = 0.9, 0.05, 0.2
PRUNE_TOLERANCE = 0.5
PRUNE_SWEEP = (0.25, 1.0)
LEARNERS: dict[str, dict[str, Any]] = {
    "multiple_models": {},
    "relearn": {"reuse": False},
    "single_model": {"max_blocks": 1},
    "pruned": {"interpolation_tolerance": PRUNE_TOLERANCE},
    **{f"pruned_{t:g}".replace(".", "_"): {"interpolation_tolerance": t} for t in PRUNE_SWEEP},
}
MODEL_LEARNERS = ("multiple_models", "pruned", *(f"pruned_{t:g}".replace(".", "_") for t in PRUNE_SWEEP))


def run_one(label: str, seed: int, steps: int, trace: list[tuple[int, int]] | None = None) -> tuple[np.ndarray, Any]:
    """Train one learner from ``seed`` for ``steps`` steps; the per-step |error| and the agent.
    With ``trace`` (multiple-model learners), each step's (plant behaviour, working block) is
    appended to it."""
    env = SwitchingPlant(switch_every=SWITCH_EVERY)
    errors: list[float] = []

    def record(d: dict[str, Any]) -> None:
        errors.append(abs(float(d["info"]["error"])))
        if trace is not None:
            trace.append((int(d["info"]["behaviour"]), int(agent.working)))

    if label == "q_learning":
        agent: Any = QLearning(env, alpha=Q_ALPHA, gamma=GAMMA, exploration=EpsilonGreedy(EPSILON), seed=seed)
    else:
        agent = MultipleModels(env, gamma=GAMMA, exploration=EPSILON, seed=seed, **LEARNERS[label])
    agent.learn(steps, callback=record)
    return np.asarray(errors), agent


def models_unit(label: str, seed: int, steps: int, n_behaviours: int) -> dict[str, Any]:
    """:func:`run_one` as a reproduction unit: the per-step |error| and, for the model learners,
    the blocks created and reused, the correct retrievals and the stored sizes."""
    trace: list[tuple[int, int]] | None = [] if label == "multiple_models" else None
    errs, agent = run_one(label, seed, steps, trace)
    out: dict[str, Any] = {"errors": errs}
    if trace is not None:
        out["created"] = agent.blocks_created
        out["reused"] = sum(1 for _, kind, _ in agent.events if kind == "reused")
        out["retrieved"] = list(correct_retrievals(trace, n_behaviours))
    if label in MODEL_LEARNERS:
        out["size"] = [agent.stored_instances(), agent.stored_pairs(), agent.pruned, agent.blocks_created]
    return out


def correct_retrievals(trace: list[tuple[int, int]], n_behaviours: int) -> tuple[int, int]:
    """``(correct, returns)``: of the segments in which a behaviour returns, how many end with
    the learner working on that behaviour's own model — the block it worked on at the end of
    the behaviour's first visit."""
    segments = [trace[i : i + SWITCH_EVERY] for i in range(0, len(trace), SWITCH_EVERY)]
    own: dict[int, int] = {}
    correct = returns = 0
    for seg in segments:
        behaviour, block_at_end = seg[-1]
        if behaviour not in own:
            own[behaviour] = block_at_end
            continue
        returns += 1
        correct += block_at_end == own[behaviour]
    return correct, returns


def transient_errors(errors: np.ndarray, n_behaviours: int) -> tuple[float, float]:
    """Mean |error| over the first ``TRANSIENT`` steps of each segment: segments where a
    behaviour appears for the first time, and segments where it returns."""
    segments = errors.reshape(-1, SWITCH_EVERY)[:, :TRANSIENT]
    first = segments[1:n_behaviours].mean()  # segment 0 starts from nothing for every learner
    back = segments[n_behaviours:].mean()
    return float(first), float(back)


@reproduction(
    "multiple_models",
    "Multiple non-parametric models on a switching plant (RL survey §4.4)",
    "rl_survey",
    "RL survey §4.4, Fig. 5 (restructurable control with a database of models)",
    quick_seconds=31,
)
def run(ctx: ReproContext) -> Findings:
    n_runs = ctx.budget(5, 20)
    cycles = ctx.budget(3, 5)
    n_b = len(BEHAVIOURS)
    steps = cycles * n_b * SWITCH_EVERY
    seeds = seeds_for(n_runs)
    curves: dict[str, np.ndarray] = {}
    metrics: dict[str, Any] = {"runs": n_runs, "steps": steps, "switch_every": SWITCH_EVERY, "behaviours": n_b}
    created: list[int] = []
    reused: list[int] = []
    retrieved = [0, 0]  # correct retrievals, returns
    sweep = [f"pruned_{t:g}".replace(".", "_") for t in PRUNE_SWEEP]
    labels = [k for k in LEARNERS if ctx.full or k not in sweep]
    done = iter(ctx.run_units([Unit(models_unit, {"label": label, "seed": s, "steps": steps, "n_behaviours": n_b},
                                    ("errors",)) for label in [*labels, "q_learning"] for s in seeds], "learners"))
    for label in [*labels, "q_learning"]:
        runs, size = [], []
        for _ in seeds:
            u = next(done)
            runs.append(np.asarray(u["errors"], dtype=np.float64))
            if label == "multiple_models":
                created.append(u["created"])
                reused.append(u["reused"])
                retrieved[0] += u["retrieved"][0]
                retrieved[1] += u["retrieved"][1]
            if label in MODEL_LEARNERS:
                size.append(tuple(u["size"]))
        if size:
            for i, name in enumerate(("stored_instances", "stored_pairs", "pruned_transitions", "blocks_created")):
                metrics[f"{label}_{name}"] = mean_interval([row[i] for row in size])
        data = np.stack(runs)
        curves[label] = data
        first, back = zip(*(transient_errors(r, n_b) for r in data), strict=True)
        metrics[f"{label}_mean_error"] = float(data.mean())
        metrics[f"{label}_mean_error_per_run"] = mean_interval(data.mean(axis=1))
        metrics[f"{label}_error_after_first_visit"] = float(np.mean(first))
        metrics[f"{label}_error_after_return"] = float(np.mean(back))
        metrics[f"{label}_error_after_return_per_run"] = [float(x) for x in back]
        metrics[f"{label}_error_after_first_visit_per_run"] = [float(x) for x in first]
    metrics["blocks_created"] = created
    metrics["reuse_events"] = reused
    metrics["correct_retrievals"] = {"correct": retrieved[0], "returns": retrieved[1]}
    means = {f"{k}_mean": v.mean(0) for k, v in curves.items()}
    ctx.write_curve("errors.csv", {"step": np.arange(1, steps + 1), **means})
    plot_curves(
        {"multiple models": curves["multiple_models"], f"pruned (tolerance {PRUNE_TOLERANCE})": curves["pruned"],
         "relearn (no reuse)": curves["relearn"],
         "single model": curves["single_model"], "Q-learning": curves["q_learning"]},
        ctx.figure_path("errors.png"), xlabel="step", ylabel="|y − set point|", smooth=25,
        title=f"Switching plant, behaviour changes every {SWITCH_EVERY} steps ({n_runs} runs, 25-step average)",
    )  # fmt: skip
    mm = metrics["multiple_models_error_after_return"]
    mm_first = metrics["multiple_models_error_after_first_visit"]
    sm, ql, mm_all = metrics["single_model_mean_error"], metrics["q_learning_mean_error"], metrics[
        "multiple_models_mean_error"]
    exact = sum(c == n_b for c in created)
    n_ok, n_back = retrieved
    after = {k: np.asarray(metrics[f"{k}_error_after_return_per_run"]) for k in ("multiple_models", "relearn")}
    comparisons = [
        Comparison("models created: exactly one per behaviour, in most runs", f"one per behaviour ({n_b})",
                   f"{exact} of {n_runs} runs make exactly {n_b} blocks ({min(created)}–{max(created)} per run)",
                   verdict=verdicts.proportion(exact, n_runs, 0.5),
                   note="tests our change detector as much as the survey's scheme"),
        Comparison("a stored model is retrieved when the plant returns (in most returns)", "yes",
                   f"{n_ok} of {n_back} returns end on the behaviour's own model; "
                   f"{np.mean(reused):.1f} reuse events per run",
                   verdict=verdicts.proportion(n_ok, n_back, 0.5, unit="returns"),
                   note="own model: the block worked on at the end of the behaviour's first visit"),
        Comparison(f"error in the {TRANSIENT} steps after a return: reuse vs relearn",
                   "re-learning avoided (smaller)", f"{fmt_ci(mean_ci(after['multiple_models']), 2)} vs "
                   f"{fmt_ci(mean_ci(after['relearn']), 2)} (mean [95% bootstrap interval] over runs)",
                   verdict=verdicts.direction(after["multiple_models"], after["relearn"], higher_is_better=False,
                                              unit="runs")),
        Comparison("error after a return vs after a first visit (multiple models)",
                   "not stated (re-learning avoided suggests smaller)", f"{mm:.2f} vs {mm_first:.2f}", kind="demo"),
        Comparison("mean error: multiple models vs a single model and Q-learning", "not stated",
                   f"{mm_all:.2f} vs {sm:.2f}, {ql:.2f}", kind="demo"),
        *_pruning_rows(metrics),
    ]  # fmt: skip
    notes = (
        "The survey gives no plant, no error measure and no numbers; the plant (a first-order lag switching "
        "between a nominal, a weak and a reversed actuator), the prediction error 1 − p̂(s'|s,a) over a window "
        "of 8 transitions with threshold 0.5, and value-iteration control on the working block are our "
        "choices (see fuzzyrl.agents.multiple_models). A return to a behaviour whose model predicts the "
        "recent transitions as well as the working one (e.g. nominal and reversed both hold the set point "
        "with u = 2) need not trigger a switch: selection is by prediction, and both predict alike there. "
        "For the same reason a run can create fewer blocks than behaviours: when the fresh window after a "
        "change lies where two behaviours agree, the stored block fits it and absorbs the new behaviour's "
        "instances (seen with seed 3 in the quick run: reversed merged into nominal); we report this rather "
        "than tune the window. Pruning can only discard the first instances of a pair the block can interpolate "
        "(an instance of a stored pair is counted, so its statistics stay unbiased); on 11 output levels x 5 "
        "control levels the controlled plant revisits the same few pairs, so little is interpolable and the "
        "saving is small. The survey's reason for pruning, a continuous state space where every transition is "
        "a new point, is not what this discretised plant has."
    )
    return Findings(metrics, comparisons, notes)


def _boot(summary: dict[str, Any], digits: int) -> str:
    """Mean [95% bootstrap interval] of a :func:`mean_interval` summary's runs (counts and
    errors are ≥ 0: no Student-t interval below zero)."""
    return fmt_ci(mean_ci(summary["per_run"]), digits)


def _pruning_rows(m: dict[str, Any]) -> list[Comparison]:
    plain, pruned = m["multiple_models_stored_instances"], m["pruned_stored_instances"]
    tags = {t: f"pruned_{t:g}".replace(".", "_") for t in PRUNE_SWEEP}
    sweep = "; ".join(
        f"tol {t}: {m[f'{tag}_stored_instances']['mean']:.0f} instances, error {m[f'{tag}_mean_error']:.2f}"
        if f"{tag}_mean_error" in m else f"tol {t}: with --full"
        for t, tag in tags.items()
    )
    return [
        Comparison(
            f"model size with pruning (tolerance {PRUNE_TOLERANCE} level) vs without: instances stored",
            "only some transitions are stored", f"{_boot(pruned, 0)} vs {_boot(plain, 0)}"
            f"; pairs {m['pruned_stored_pairs']['mean']:.1f} vs {m['multiple_models_stored_pairs']['mean']:.1f}; "
            f"discarded {m['pruned_pruned_transitions']['mean']:.0f}",
            verdict=verdicts.check(pruned["mean"] < plain["mean"], "fewer instances stored on average"),
            note="fewer by construction once anything is pruned", kind="sanity",
        ),
        Comparison(
            "models (blocks) created and set-point error, with vs without pruning", "not stated",
            f"blocks {m['pruned_blocks_created']['mean']:.1f} vs {m['multiple_models_blocks_created']['mean']:.1f}; "
            f"mean |error| {_boot(m['pruned_mean_error_per_run'], 2)} vs "
            f"{_boot(m['multiple_models_mean_error_per_run'], 2)}; error after a return "
            f"{m['pruned_error_after_return']:.2f} vs {m['multiple_models_error_after_return']:.2f}; {sweep}",
            kind="demo",
        ),
    ]  # fmt: skip
