"""The registry of agents by name, so configs, save files and the CLI can name them."""

from __future__ import annotations

import re
from typing import Any, TypeVar

from fuzzyrl.errors import ConfigError

T = TypeVar("T", bound=type)

AGENTS: dict[str, type] = {}


def register_agent(cls: T) -> T:
    """Class decorator: register ``cls`` under ``cls.name``."""
    name = getattr(cls, "name", None)
    if not isinstance(name, str) or not name:
        raise ConfigError(f"{cls.__name__} has no 'name' to register under")
    AGENTS[name] = cls
    return cls


def agent_class(name: str) -> type:
    """The class registered under ``name`` (or its class name); unknown names list the known."""
    if name in AGENTS:
        return AGENTS[name]
    for cls in AGENTS.values():
        if cls.__name__ == name:
            return cls
    raise ConfigError(f"unknown agent {name!r}; registered agents: {', '.join(sorted(AGENTS))}")


def make_agent(name: str, env: Any = None, **kwargs: Any) -> Any:
    """Build the agent registered under ``name``."""
    return agent_class(name)(env, **kwargs)


_ROLE = re.compile(r":[a-z]+:`~?(?:[\w.]*\.)?([^`]+)`")


def plain(text: str) -> str:
    """reST markup a terminal shows raw, made plain: ``:class:`~a.B``` → ``B``, double backquotes dropped."""
    return _ROLE.sub(r"\1", text).replace("``", "")


def describe_agents() -> list[tuple[str, str, str]]:
    """``(name, class name, first docstring paragraph)`` of every registered agent."""
    rows = []
    for name in sorted(AGENTS):
        cls = AGENTS[name]
        paragraph = (cls.__doc__ or "").strip().split("\n\n")[0]
        rows.append((name, cls.__name__, plain(" ".join(paragraph.split()))))
    return rows
