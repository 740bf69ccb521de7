"""The results store survives damage: a damaged ``experiment.json`` or ``summary.json`` is
skipped with one warning line naming its folder, the other runs are listed, exit 0.

Before: each of these made ``fuzzyrl results`` exit 1 with a traceback (or hang, for a
FIFO), and the one bad folder hid every run.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fuzzyrl.cli.experiments import main
from fuzzyrl.experiments.results import MAX_DOC_BYTES, find_runs

from .conftest import config_text


@pytest.fixture(scope="module")
def store(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp("store")
    out = tmp / "runs"
    for name in ("a", "b"):
        path = tmp / f"{name}.toml"
        path.write_text(config_text(name=name, seeds="[0]", steps=1000, every=1000))
        assert main(["run", str(path), "--out", str(out), "--quiet", "--workers", "1"]) == 0
    return out


def _damage(original: bytes, kind: str) -> bytes:
    doc = json.loads(original)
    if kind == "deep nesting":
        return b"[" * 100_000 + b"]" * 100_000
    if kind == "wrong types":
        if "config" in doc:
            doc["config"]["budget"]["steps"] = "many"
        else:
            doc["final"]["eval_return"] = {"mean": "high", "std": 0}
        return json.dumps(doc).encode()
    if kind == "-inf":
        text = json.dumps(doc)
        key = '"steps": ' if "config" in doc else '"mean": '
        i = text.index(key) + len(key)
        j = i + len(text[i:].split(",")[0].split("}")[0])
        return (text[:i] + "-Infinity" + text[j:]).encode()
    if kind == "-inf string":
        if "config" in doc:
            doc["seeds"] = ["-inf"]
        else:
            doc["final"]["mean_return_last_k"]["mean"] = "-inf"
        return json.dumps(doc).encode()
    if kind == "truncated":
        return original[: len(original) // 2]
    if kind == "not an object":
        return b"[1, 2, 3]"
    if kind == "huge":
        return b" " * (MAX_DOC_BYTES + 1) + b"{}"
    if kind == "binary":
        return bytes(range(256)) * 4
    raise AssertionError(kind)


KINDS = ["deep nesting", "wrong types", "-inf", "-inf string", "truncated", "not an object", "huge", "binary"]


@pytest.mark.parametrize("name", ["experiment.json", "summary.json"])
@pytest.mark.parametrize("kind", KINDS)
def test_a_damaged_file_skips_its_folder_only(store, tmp_path, capsys, name, kind):
    root = tmp_path / "runs"
    shutil.copytree(store, root)
    target = root / "a" / name
    target.write_bytes(_damage(target.read_bytes(), kind))
    capsys.readouterr()
    assert main(["results", "--root", str(root)]) == 0
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("fuzzyrl results: skipping a: "), err
    assert str(target) in lines[0] and "Traceback" not in err
    assert "1 run(s)" in out and "│ b" in out


@pytest.mark.parametrize("special", ["fifo", "device", "folder"])
def test_a_special_file_is_refused_without_reading_it(store, tmp_path, capsys, special):
    root = tmp_path / "runs"
    shutil.copytree(store, root)
    target = root / "a" / "summary.json"
    target.unlink()
    if special == "fifo":
        os.mkfifo(target)  # before: the reader blocked forever
    elif special == "device":
        target.symlink_to("/dev/zero")  # before: MemoryError
    else:
        target.mkdir()
    capsys.readouterr()
    assert main(["results", "--root", str(root)]) == 0
    out, err = capsys.readouterr()
    assert "skipping a:" in err and "not a regular file" in err and "│ b" in out


def test_compare_names_a_damaged_run_in_one_line(store, tmp_path, capsys):
    root = tmp_path / "runs"
    shutil.copytree(store, root)
    (root / "a" / "experiment.json").write_bytes(b"{")
    capsys.readouterr()
    assert main(["results", "--root", str(root), "--compare", "a", "b"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("fuzzyrl results: error: --compare 'a':") and "not valid JSON" in err[-1]


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_any_mutation_of_a_store_file_lists_or_skips(store, tmp_path_factory, data):
    root = tmp_path_factory.mktemp("mut") / "runs"
    shutil.copytree(store, root)
    target = root / "a" / data.draw(st.sampled_from(["experiment.json", "summary.json"]))
    raw = bytearray(target.read_bytes())
    for _ in range(data.draw(st.integers(1, 8))):
        i = data.draw(st.integers(0, len(raw) - 1))
        op = data.draw(st.sampled_from(["flip", "cut", "dup"]))
        if op == "flip":
            raw[i] = data.draw(st.integers(0, 255))
        elif op == "cut":
            del raw[i:i + data.draw(st.integers(1, 40))]
        else:
            raw[i:i] = raw[i:i + data.draw(st.integers(1, 40))]
        if not raw:
            break
    target.write_bytes(bytes(raw))
    skipped: list[str] = []
    runs = find_runs(root, warn=lambda rid, why: skipped.append(rid))
    ids = [r.id for r in runs]
    assert "b" in ids and sorted(ids + skipped) == ["a", "b"]
    import io

    from rich.console import Console

    from fuzzyrl.experiments.results import compare_table, list_table

    Console(file=io.StringIO(), width=140).print(list_table(runs), compare_table(runs))


@pytest.mark.parametrize("damage", [b"timesteps,mean_return_last_k\n1000,abc\n", b"timesteps,episodes\n1000\n",
                                    bytes(range(256)), b"timesteps,mean_return_last_k\n1000,-inf\n"])
@pytest.mark.parametrize("metric", ["mean_return_last_k", "eval_return"])
def test_compare_plot_skips_a_damaged_metrics_file(store, tmp_path, capsys, damage, metric):
    """Before: float('abc'), a short row or bad UTF-8 in one seed's metrics.csv was a traceback.
    The return metric is drawn per episode from episodes.json, the others from metrics.csv:
    damage either and the seed is named and left out."""
    root = tmp_path / "runs"
    shutil.copytree(store, root)
    name = "episodes.json" if metric == "mean_return_last_k" else "metrics.csv"
    (root / "a" / "seed-0" / name).write_bytes(damage)
    png = tmp_path / "cmp.png"
    capsys.readouterr()
    code = main(["results", "--root", str(root), "--compare", "a", "b", "--plot", str(png), "--y", metric])
    err = capsys.readouterr().err
    assert code == 0 and png.stat().st_size > 1000, err
    assert "skipping" in err and "a/seed-0" in err and "Traceback" not in err
