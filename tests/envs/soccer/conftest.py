"""``slow`` tests (the long soak) run only when asked for: ``pytest -m slow``."""

from __future__ import annotations

import pytest


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if "slow" in (config.getoption("-m") or ""):
        return
    skip = pytest.mark.skip(reason="long run: opt in with -m slow")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)
