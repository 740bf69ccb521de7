"""Opt-in tests: ``slow`` (long runs), ``cluster`` (a real two-node Ray cluster) and ``sb3``
(Stable-Baselines3's own callbacks) run only when asked for, ``pytest -m slow`` /
``pytest -m cluster`` / ``pytest -m sb3``."""

from __future__ import annotations

import pytest

OPT_IN = {
    "slow": "long run: opt in with -m slow",
    "cluster": "starts a two-node Ray cluster: opt in with -m cluster",
    "sb3": "needs stable-baselines3 (and torch): opt in with -m sb3",
}


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    asked = config.getoption("-m") or ""
    skips = {m: pytest.mark.skip(reason=why) for m, why in OPT_IN.items() if m not in asked}
    for item in items:
        for marker, skip in skips.items():
            if marker in item.keywords:
                item.add_marker(skip)
