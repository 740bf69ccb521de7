"""The published studies fuzzyrl reproduces: one registry, used by the reproductions, the
report and the docstrings that cite them.

Each :class:`Study` has a short ``key`` (what code names), the ``citation`` a reader
recognises, a short in-text form (``cite``, e.g. "Zhai et al. 2009") and the ``file`` of its
plain-text extraction among the project's source documents.  A reproduction names its study
by key (:func:`fuzzyrl.reproductions.base.reproduction`); ``results.json`` records the key, the
citation and the file; the report groups reproductions by study.
"""

from __future__ import annotations

from dataclasses import dataclass

from fuzzyrl.errors import ConfigError

__all__ = ["STUDIES", "Study", "get_study", "study_of_file"]


@dataclass(frozen=True)
class Study:
    """One published study (see the module docstring)."""

    key: str
    citation: str
    cite: str
    file: str


STUDIES: dict[str, Study] = {
    s.key: s
    for s in (
        Study(
            "zhai2009",
            "Zhai, Chen, Li, Guo, A Modified Average Reward Reinforcement Learning Based on Fuzzy Reward "
            "Function (IMECS 2009)",
            "Zhai et al. 2009",
            "000_831dcd6b192d5843.txt",
        ),
        Study(
            "cherroun2012",
            "Cherroun & Boumehraz, Q-learning and fuzzy Q-learning for mobile robot navigation (IJSEI 2012)",
            "Cherroun & Boumehraz 2012",
            "001_cb19c0bb2a8fe72a.txt",
        ),
        Study(
            "rl_survey",
            "Reinforcement Learning: Architectures and Algorithms (survey)",
            "RL survey",
            "002_257867201668073c.txt",
        ),
        Study(
            "costello2007",
            "Costello, The Application of Reinforcement Learning to the Simple Soccer Game (MSc thesis, "
            "NUI Galway 2007)",
            "Costello 2007",
            "003_671f52cc3fd43305.txt",
        ),
    )
}


def get_study(key: str) -> Study:
    """The study registered under ``key``; an unknown key lists the known ones."""
    if key not in STUDIES:
        raise ConfigError(f"unknown study {key!r}; known studies: {', '.join(STUDIES)}")
    return STUDIES[key]


def study_of_file(file: str) -> Study | None:
    """The study whose source document is ``file`` (results written before studies had keys)."""
    return next((s for s in STUDIES.values() if s.file == file), None)
