"""The exceptions fuzzyrl raises.

Every error a user can cause (a bad parameter, a malformed file, an unknown name) is a
:class:`FuzzyRLError`, so ``except fuzzyrl.FuzzyRLError`` catches them all.  Messages name
the offending value, where it came from and what is allowed.
"""

from __future__ import annotations


class FuzzyRLError(Exception):
    """Base class of every error fuzzyrl raises on bad input."""


class ConfigError(FuzzyRLError, ValueError):
    """A parameter, space, name or configuration value is not allowed."""


class SaveFileError(FuzzyRLError):
    """A save file is truncated, malformed, of an unknown version or not written by fuzzyrl."""


class ActionError(ConfigError):
    """An action the env's action space does not contain (a float for a ``Discrete`` space,
    NaN for a ``Box``, an index out of range)."""


class NonFiniteError(FuzzyRLError, ValueError):
    """A computed number (a reward, a value, a fuzzy output) is NaN or infinite: the
    message names the step and where the number came from.  Raised where it first appears,
    so nothing unloadable is written."""
