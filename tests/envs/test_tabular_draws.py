"""The tabular worlds' outcome rule: the first ``k < n`` with ``u < cum[k]``, by bisection for
a NumPy array (a start distribution) and by a scan for a list (one state's outcomes)."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzyrl.envs.tabular import TabularEnv, TransitionTables, draw_index


def _scan(cum, n: int, u: float) -> int:
    k = 0
    while k < n - 1 and u >= cum[k]:
        k += 1
    return k


class _Fixed:
    """A generator whose ``random()`` returns the given value (the rule reads one uniform)."""

    def __init__(self, u: float) -> None:
        self.u = u

    def random(self) -> float:
        return self.u


@settings(max_examples=300, deadline=None)
@given(st.lists(st.floats(0.0, 1.0), min_size=1, max_size=40), st.floats(0.0, 1.0, exclude_max=True),
       st.booleans())  # fmt: skip
def test_bisection_and_scan_pick_the_same_outcome(weights, u, ones) -> None:
    w = np.asarray(weights) + (1e-3 if ones else 0.0)
    if w.sum() <= 0.0:
        w = np.ones_like(w)
    cum = np.cumsum(w / w.sum())
    cum[-1] = 1.0  # as the tables set it (may sit a rounding below its neighbour)
    for n in {len(cum), max(1, len(cum) // 2)}:
        want = _scan(cum.tolist(), n, u)
        assert draw_index(cum, n, _Fixed(u)) == want == draw_index(cum.tolist(), n, _Fixed(u))
    assert draw_index(cum, len(cum), _Fixed(float(cum[0]))) == _scan(cum, len(cum), float(cum[0]))  # a tie: next one


def test_reset_over_many_start_states_follows_the_start_distribution_and_the_stream() -> None:
    n = 5000
    init = np.random.default_rng(0).random(n)
    outcomes = [[[(1.0, (s + 1) % n, 0.0, False)]] for s in range(n)]
    tables = TransitionTables.from_outcomes(outcomes, init / init.sum())
    env = TabularEnv(tables)
    got = [env.reset(seed=7 if i == 0 else None)[0] for i in range(200)]
    rng = np.random.default_rng(7)
    want = [int(tables.init_states[_scan(tables.init_cum, len(tables.init_states), rng.random())]) for _ in range(200)]
    assert got == want
    s, r, term, trunc, info = env.step(0)  # the per-step lists are made at the first step
    assert s == (got[-1] + 1) % n and info == {"prob": 1.0}
