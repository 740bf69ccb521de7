"""The table "Restoring them one at a time" of docs/SOCCER.md: the book's behaviours switched on
one after another (``SoccerParams`` switches, docs/SOCCER.md), scripted team against scripted team.

Each row plays ``--seeds`` matches of ``--ticks`` ticks (``simulate_batch``, seeds 100, 101, …)
and prints goals per 100k ticks per side, ticks per goal, the score, shots per 100k ticks,
goals per shot judged possible, kicks per 1000 ticks and the attackers' share of the goals.

Run: python benchmarks/soccer_switches.py [--ticks 250000] [--seeds 8]
"""

from __future__ import annotations

import argparse

from fuzzyrl.envs.soccer import simulate_batch
from fuzzyrl.envs.soccer.params import SoccerParams

STEPS = [  # (row label, switches turned on by this row)
    ("none (first version)", {}),
    ("+ a `keeper_window_y`", {"keeper_window_y": True}),
    ("+ b separation, cumulative steering", {"keeper_separation": True, "cumulative_steering": True}),
    ("+ c `hot_region_y`", {"hot_region_y": True}),
    ("+ d `spot_distance_needs_supporter`", {"spot_distance_needs_supporter": True}),
    ("+ e `keeper_counts_as_closest`", {"keeper_counts_as_closest": True}),
    ("+ f Wait back to its spot first", {"wait_chases_off_spot": False}),
    ("+ g `immediate_messages`", {"immediate_messages": True}),
    ("+ `keeper_intercepts_unless_in_control` (= the book)", {"keeper_intercepts_unless_in_control": True}),
]


def row(params: SoccerParams, ticks: int, seeds: list[int]) -> dict[str, float]:
    runs = simulate_batch(ticks, seeds, params=params)
    total = sum(r["ticks"] for r in runs)
    home, away = sum(r["goals_home"] for r in runs), sum(r["goals_away"] for r in runs)
    goals = home + away
    kicks = {k: sum(r["kicks"][k] for r in runs) for k in runs[0]["kicks"]}
    attackers = sum(r["scorers"]["attacker"] for r in runs)
    return {"per_side": goals / 2 / total * 1e5, "ticks_per_goal": total / max(goals, 1), "home": home,
            "away": away, "shots": kicks["shot"] / total * 1e5, "per_shot": goals / max(kicks["shot"], 1),
            "kicks": sum(kicks.values()) / total * 1e3, "attackers": attackers / max(goals, 1),
            "stalls": sum(r["stalls"] for r in runs), "loose": sum(r["loose_balls"] for r in runs)}  # fmt: skip


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--ticks", type=int, default=250_000)
    p.add_argument("--seeds", type=int, default=8)
    a = p.parse_args()
    seeds = list(range(100, 100 + a.seeds))
    on: dict[str, bool] = {}
    print("| switches on | goals per 100k ticks per side | ticks per goal | red : blue | shots per 100k ticks "
          "| goals per shot | kicks per 1000 ticks | attackers' goals | stalls | loose balls |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for label, switches in STEPS:
        on.update(switches)
        r = row(SoccerParams.first_version(**on), a.ticks, seeds)
        print(f"| {label} | {r['per_side']:.1f} | {r['ticks_per_goal']:,.0f} | {r['home']} : {r['away']} | "
              f"{r['shots']:.1f} | {r['per_shot']:.2f} | {r['kicks']:.1f} | {100 * r['attackers']:.1f} % | "
              f"{r['stalls']} | {r['loose']} |")  # fmt: skip
    assert SoccerParams.first_version(**on) == SoccerParams(), "the last row must be the book's defaults"


if __name__ == "__main__":
    main()
