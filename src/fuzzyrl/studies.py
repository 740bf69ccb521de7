"""The published studies fuzzyrl reproduces: one registry, used by the reproductions, the
report and the docstrings that cite them.

Each :class:`Study` has a short ``key`` (what code names), the ``citation`` a reader
recognises and a short in-text form (``cite``, e.g. "Zhai et al. 2009").  A reproduction names
its study by key (:func:`fuzzyrl.reproductions.base.reproduction`); ``results.json`` records the
key and the citation; the report groups reproductions by study.
"""

from __future__ import annotations

from dataclasses import dataclass

from fuzzyrl.errors import ConfigError

__all__ = ["STUDIES", "Study", "get_study"]


@dataclass(frozen=True)
class Study:
    """One published study (see the module docstring)."""

    key: str
    citation: str
    cite: str


STUDIES: dict[str, Study] = {
    s.key: s
    for s in (
        Study(
            "zhai2009",
            "Zhai, Chen, Li, Guo, A Modified Average Reward Reinforcement Learning Based on Fuzzy Reward "
            "Function (IMECS 2009)",
            "Zhai et al. 2009",
        ),
        Study(
            "cherroun2012",
            "Cherroun & Boumehraz, Q-learning and fuzzy Q-learning for mobile robot navigation (IJSEI 2012)",
            "Cherroun & Boumehraz 2012",
        ),
        Study(
            "rl_survey",
            "Reinforcement Learning: Architectures and Algorithms (survey)",
            "RL survey",
        ),
        Study(
            "costello2007",
            "Costello, The Application of Reinforcement Learning to the Simple Soccer Game (MSc thesis, "
            "NUI Galway 2007)",
            "Costello 2007",
        ),
    )
}


def get_study(key: str) -> Study:
    """The study registered under ``key``; an unknown key lists the known ones."""
    if key not in STUDIES:
        raise ConfigError(f"unknown study {key!r}; known studies: {', '.join(STUDIES)}")
    return STUDIES[key]

