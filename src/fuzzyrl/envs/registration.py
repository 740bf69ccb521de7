"""Registration of fuzzyrl's worlds with Gymnasium, and a ``make`` that explains bad ids.

Every built-in world is registered under the ``fuzzyrl/`` namespace when :mod:`fuzzyrl` is
imported.  :func:`make` is :func:`gymnasium.make` with one difference: an unknown id raises
:class:`~fuzzyrl.errors.ConfigError` listing the registered fuzzyrl ids.
"""

from __future__ import annotations

from typing import Any

import gymnasium

from fuzzyrl.errors import ConfigError

NAMESPACE = "fuzzyrl"

_BUILTIN: dict[str, dict[str, Any]] = {}


def register(env_id: str, entry_point: str, **kwargs: Any) -> None:
    """Register ``env_id`` with Gymnasium (``fuzzyrl/`` prefix added when missing)."""
    full = env_id if "/" in env_id else f"{NAMESPACE}/{env_id}"
    if full in gymnasium.registry:
        return
    gymnasium.register(id=full, entry_point=entry_point, **kwargs)
    _BUILTIN[full] = {"entry_point": entry_point, **kwargs}


def register_tabular(env_id: str, entry_point: str, **kwargs: Any) -> None:
    """Register a :class:`~fuzzyrl.envs.tabular.TabularEnv` world together with its native
    vector env (:class:`~fuzzyrl.envs.tabular_vector.TabularVectorEnv`), so that
    ``gymnasium.make_vec(env_id, num_envs=B)`` steps B copies as arrays."""
    from fuzzyrl.envs.tabular_vector import vector_entry_point

    register(env_id, entry_point, vector_entry_point=vector_entry_point(entry_point), **kwargs)


def registered_ids() -> list[str]:
    """The ids of every world registered under the fuzzyrl namespace, sorted."""
    return sorted(k for k in gymnasium.registry if k.startswith(f"{NAMESPACE}/"))


def make(env_id: str, **kwargs: Any) -> gymnasium.Env[Any, Any]:
    """Build a registered world; an unknown id raises a ConfigError naming the known ones."""
    if not isinstance(env_id, str):
        raise ConfigError(f"env id {env_id!r} is not a string; known ids: {', '.join(registered_ids())}")
    if ":" in env_id:  # "module:Id-v0": Gymnasium imports the module, which registers the id
        return gymnasium.make(env_id, **kwargs)
    if env_id not in gymnasium.registry:
        candidates = [env_id if "/" in env_id else f"{NAMESPACE}/{env_id}"]
        found = [c for c in candidates if c in gymnasium.registry]
        if not found:
            raise ConfigError(
                f"unknown env id {env_id!r}; fuzzyrl registers: {', '.join(registered_ids())} "
                "(any other id registered with Gymnasium works too)"
            )
        env_id = found[0]
    return gymnasium.make(env_id, **kwargs)
