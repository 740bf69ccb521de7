"""AliasingWorld and MarkerPerception by hand: views, aliasing, rewards, the fixed sensor."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzyrl.envs.perception import GRAB, NORTH, WEST, AliasingWorld, FixedPerception
from fuzzyrl.errors import ConfigError, SaveFileError


def _world(agent, objects, target):  # type: ignore[no-untyped-def]
    env = AliasingWorld()
    obs, _ = env.reset(seed=0, options={"agent": agent, "objects": objects, "target": target})
    return env, obs


def test_perception_registers_light_and_torus_offset() -> None:
    env, obs = _world((0, 0), [(4, 1), (2, 2)], 1)
    p = env.perception
    assert p.describe(p.perceive(obs, 0)) == (1, 4, 1)  # (4-0) mod 5, (1-0) mod 5
    assert p.describe(p.perceive(obs, 1)) == (1, 2, 2)
    assert p.perceive_all(obs) == [p.perceive(obs, 0), p.perceive(obs, 1)]
    with pytest.raises(ConfigError):
        p.perceive(obs, 2)


def test_a_fixed_configuration_aliases_world_states() -> None:
    # Same agent, R and light; B (the target) elsewhere: marker on R sees the same thing,
    # although the right move differs; the marker on B tells them apart.
    _, o1 = _world((0, 0), [(1, 1), (0, 3)], 1)
    env, o2 = _world((0, 0), [(1, 1), (3, 0)], 1)
    p = env.perception
    assert p.perceive(o1, 0) == p.perceive(o2, 0)
    assert p.perceive(o1, 1) != p.perceive(o2, 1)


def test_moves_wrap_and_grab_rewards_only_the_target() -> None:
    env, _ = _world((0, 0), [(4, 0), (0, 4)], 0)
    obs, r, term, *_ = env.step(NORTH)
    assert tuple(obs[:2]) == (4, 0) and r == 0.0 and not term
    obs, r, term, _, info = env.step(GRAB)
    assert r == 1.0 and term and info == {"target": 0, "grabbed": 0}
    env, _ = _world((0, 0), [(4, 0), (0, 4)], 0)
    env.step(WEST)
    *_, r, term, _, info = env.step(GRAB)
    assert (r, term, info["grabbed"]) == (0.0, True, 1)


def test_fixed_perception_wrapper_is_discrete_view() -> None:
    env = FixedPerception(AliasingWorld(), config=1)
    obs, _ = env.reset(seed=3)
    inner = np.asarray(env.unwrapped._obs())  # type: ignore[attr-defined]
    assert env.observation_space.n == 50 and obs == env.perception.perceive(inner, 1)
    with pytest.raises(ConfigError):
        FixedPerception(AliasingWorld(), config=2)


def test_state_round_trip() -> None:
    a, _ = _world((1, 1), [(2, 2), (3, 3)], 1)
    b = AliasingWorld()
    b.reset(seed=9)
    b.set_state(a.get_state())
    assert (b._obs() == a._obs()).all()


def test_a_state_with_the_agent_on_an_object_round_trips() -> None:
    a, _ = _world((1, 1), [(2, 2), (3, 3)], 1)
    a.set_state({"agent": [2, 2], "objects": [[2, 2], [3, 3]], "target": 0})  # where play leaves it before a grab
    b = AliasingWorld()
    b.reset(seed=9)
    b.set_state(a.get_state())
    assert b.agent == (2, 2) and (b._obs() == a._obs()).all()
    assert b.step(GRAB)[1:3] == (1.0, True)  # the grab pays as it would have in play


def test_a_refused_state_leaves_the_world_as_it_was() -> None:
    a, _ = _world((1, 1), [(2, 2), (3, 3)], 1)
    before = a.get_state()
    with pytest.raises(SaveFileError, match="share a cell"):
        a.set_state({"agent": [0, 0], "objects": [[2, 2], [2, 2]], "target": 0})
    assert a.get_state() == before
    with pytest.raises(ConfigError, match="agent .* share a cell"):  # a reset never starts on an object
        a.reset(options={"agent": [2, 2], "objects": [[2, 2], [3, 3]]})


@pytest.mark.parametrize("kwargs", [{"height": 1}, {"n_objects": 1}, {"n_objects": 7}, {"render_mode": "video"}])
def test_bad_parameters_raise(kwargs: dict) -> None:
    with pytest.raises(ConfigError):
        AliasingWorld(**kwargs)


def test_bad_reset_options_raise() -> None:
    with pytest.raises(ConfigError):
        AliasingWorld().reset(options={"agent": (0, 0), "objects": [(0, 0), (1, 1)]})
