"""The ``fuzzyrl`` command line: :mod:`.main` (the parser and the entry point), with one module
per command group (:mod:`.experiments` for ``run``/``results``/``sweep``, :mod:`.fuzzy`
for ``fuzzy show|check``, :mod:`.soccer` for ``soccer play|replay|watch``)."""

from __future__ import annotations

from fuzzyrl.cli.main import build_parser, main

__all__ = ["build_parser", "main"]
