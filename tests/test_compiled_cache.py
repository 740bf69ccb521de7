"""Numba's on-disk cache is dropped when the sources its kernels were compiled from change
(a kernel module, or a module it imports constants from), and kept otherwise."""

from __future__ import annotations

from pathlib import Path

import pytest

from fuzzyrl.compiled_cache import STAMP, drop_stale_cache, kernel_sources


@pytest.fixture
def package(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.delenv("NUMBA_DISABLE_JIT", raising=False)
    root = tmp_path / "fuzzyrl"
    (root / "sub").mkdir(parents=True)
    (root / "__init__.py").write_text("")
    (root / "sub" / "__init__.py").write_text("")
    (root / "sub" / "codes.py").write_text("GREEDY = 0\n")
    (root / "sub" / "kernels.py").write_text(
        "from numba import njit\nfrom fuzzyrl.sub.codes import (\n    GREEDY,  # a constant\n)\n"
        "@njit(cache=True)\ndef f():\n    return GREEDY\n")
    (root / "sub" / "plain.py").write_text("X = 1\n")
    (root / "sub" / "__pycache__").mkdir()
    return root


def _cache(root: Path) -> list[Path]:
    return sorted((root / "sub" / "__pycache__").glob("*.nb*"))


def _write_cache(root: Path) -> None:
    for suffix in ("nbi", "nbc"):
        (root / "sub" / "__pycache__" / f"kernels.f-5.py311.{suffix}").write_text("compiled")


def test_the_kernel_sources_are_the_numba_modules_and_what_they_import(package: Path) -> None:
    assert [p.relative_to(package).as_posix() for p in kernel_sources(package)] == [
        "sub/codes.py", "sub/kernels.py"]


def test_a_cache_is_dropped_when_a_kernel_or_a_constant_changes(package: Path) -> None:
    _write_cache(package)
    assert drop_stale_cache(package) and not _cache(package)  # no stamp yet: dropped
    assert (package / STAMP).is_file()
    _write_cache(package)
    assert not drop_stale_cache(package) and len(_cache(package)) == 2  # same sources: kept
    (package / "sub" / "plain.py").write_text("X = 2\n")  # no kernel reads it
    assert not drop_stale_cache(package) and len(_cache(package)) == 2
    (package / "sub" / "codes.py").write_text("GREEDY = 3\n")  # a constant the kernel holds
    assert drop_stale_cache(package) and not _cache(package)
    _write_cache(package)
    (package / "sub" / "kernels.py").write_text("from numba import njit\n")
    assert drop_stale_cache(package) and not _cache(package)


def test_a_redirected_cache_or_no_jit_is_left_alone(package: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    _write_cache(package)
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(package.parent / "elsewhere"))
    assert not drop_stale_cache(package) and len(_cache(package)) == 2
    monkeypatch.delenv("NUMBA_CACHE_DIR")
    monkeypatch.setenv("NUMBA_DISABLE_JIT", "1")
    assert not drop_stale_cache(package) and len(_cache(package)) == 2
