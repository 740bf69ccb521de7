"""SwitchingPlant: the documented dynamics by hand, the schedule, random switching, state."""

from __future__ import annotations

import pytest

from fuzzyrl.envs.plant import BEHAVIOURS, SwitchingPlant
from fuzzyrl.errors import ConfigError


def test_one_step_follows_the_documented_equation() -> None:
    env = SwitchingPlant(noise=0.0)
    env.reset(seed=0, options={"output": 3.0, "behaviour": 0})
    obs, r, term, trunc, info = env.step(4)
    y = 3.0 + (2.5 * 4 - 3.0) / 2.0  # nominal: gain 2.5, T = 2
    assert info["output"] == pytest.approx(y)
    assert obs == round(y) and r == pytest.approx(-abs(y - 5.0)) and not term and not trunc
    env.reset(options={"output": 3.0, "behaviour": 2})
    *_, info = env.step(4)
    assert info["output"] == pytest.approx(3.0 + (-2.5 * 4 + 10.0 - 3.0) / 1.5)  # reversed actuator


def test_each_behaviour_holds_the_set_point_with_its_documented_control() -> None:
    env = SwitchingPlant(noise=0.0, switch_every=10_000)
    for b, u in ((0, 2), (1, 4), (2, 2)):
        env.reset(seed=0, options={"output": 5.0, "behaviour": b})
        *_, info = env.step(u)
        assert info["output"] == pytest.approx(5.0), BEHAVIOURS[b].name


def test_schedule_cycles_and_returns() -> None:
    env = SwitchingPlant(switch_every=3, noise=0.0)
    env.reset(seed=1)
    seen = [env.step(0)[4]["behaviour"] for _ in range(12)]
    assert seen == [0, 0, 1, 1, 1, 2, 2, 2, 0, 0, 0, 1]


def test_random_switching_is_seeded_and_switches() -> None:
    def trace(seed: int) -> list[int]:
        env = SwitchingPlant(switching="random", switch_prob=0.2)
        env.reset(seed=seed)
        return [env.step(1)[4]["behaviour"] for _ in range(200)]

    assert trace(3) == trace(3) and trace(3) != trace(4)
    assert len(set(trace(3))) == 3


def test_state_round_trip_continues_identically() -> None:
    a, b = SwitchingPlant(), SwitchingPlant()
    a.reset(seed=5)
    for _ in range(7):
        a.step(3)
    b.reset(seed=0)
    b.set_state(a.get_state())
    b.np_random.bit_generator.state = a.np_random.bit_generator.state
    assert [a.step(k % 5)[:2] for k in range(20)] == [b.step(k % 5)[:2] for k in range(20)]


@pytest.mark.parametrize(
    "kwargs",
    [{"switching": "sometimes"}, {"switch_every": 0}, {"noise": -1}, {"set_point": 11}, {"n_levels": 1},
     {"behaviours": []}, {"behaviours": [{"name": "x", "gain": 1, "offset": 0, "time_constant": 0.5}]},
     {"render_mode": "video"}],
)  # fmt: skip
def test_bad_parameters_raise(kwargs: dict) -> None:
    with pytest.raises(ConfigError):
        SwitchingPlant(**kwargs)
