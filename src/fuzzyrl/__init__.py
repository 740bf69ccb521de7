"""fuzzyrl: reinforcement learning with fuzzy knowledge.

The public façade: :func:`make` builds a registered world, :func:`register` adds one,
:data:`__version__` is the package version.  Importing fuzzyrl registers its worlds with
Gymnasium under the ``fuzzyrl/`` namespace, so ``gymnasium.make("fuzzyrl/CliffWorld-v0")``
works after ``import fuzzyrl``.
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

from fuzzyrl.compiled_cache import drop_stale_cache

drop_stale_cache()  # before any kernel loads: a cache compiled from other sources is dropped

from fuzzyrl.errors import ConfigError, FuzzyRLError, SaveFileError  # noqa: E402

try:
    __version__ = version("fuzzyrl")
except PackageNotFoundError:  # running from a source tree without installation
    __version__ = "0.0.0+unknown"

from fuzzyrl.envs.registration import make, register, registered_ids  # noqa: E402

__all__ = [
    "ConfigError",
    "FuzzyRLError",
    "SaveFileError",
    "__version__",
    "make",
    "register",
    "registered_ids",
]
