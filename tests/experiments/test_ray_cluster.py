"""A real two-node Ray cluster on this machine, as a user meets one: ``ray start --head`` on a
free local port, a second node joining with ``ray start --address``, a sweep sent to it with
``fuzzyrl sweep --executor ray --address HOST:PORT``, the results byte for byte those of the
local executor, both nodes stopped.  Opt in: ``pytest -m cluster`` (it takes about a minute).
docs/EXPERIMENTS.md gives the same steps for a cluster of several machines."""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from .conftest import cli_env, config_text, run_cli
from .test_runner import run_outputs

pytestmark = pytest.mark.cluster

def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _ray_command() -> str:
    ray = shutil.which("ray")
    if ray is None:
        pytest.skip("the ray command is not on PATH")
    return ray


def _node(args: list[str], env: dict[str, str], log: Path) -> subprocess.Popen[bytes]:
    """``ray start ARGS --block`` in a process group of its own (stopped by :func:`_stop`)."""
    with log.open("wb") as fh:
        return subprocess.Popen([_ray_command(), "start", *args, "--block"], env=env, stdout=fh,
                                stderr=subprocess.STDOUT, start_new_session=True)  # fmt: skip


def _nodes_up(address: str, env: dict[str, str]) -> int:
    """How many nodes ``ray status`` sees at ``address`` (0 while the head is not up)."""
    status = subprocess.run([_ray_command(), "status", "--address", address], capture_output=True, text=True,
                            env=env, timeout=60)  # fmt: skip
    return status.stdout.count(" node_") if status.returncode == 0 else 0


def _wait(what: str, ok: Any, nodes: list[subprocess.Popen[bytes]], logs: list[Path], limit: float = 120) -> None:
    end = time.monotonic() + limit
    while not ok():
        dead = [log for n, log in zip(nodes, logs, strict=True) if n.poll() is not None]
        if dead or time.monotonic() > end:
            text = "\n".join(log.read_text(errors="replace")[-1500:] for log in logs)
            pytest.fail(f"{what}: {'a node exited' if dead else 'timed out'}\n{text}")
        time.sleep(1.0)


def _stop(nodes: list[subprocess.Popen[bytes]], marker: str) -> None:
    """Stop our nodes: SIGTERM to each node's process group (``ray start --block`` then stops
    the node's processes), SIGKILL after 30 s; then any process still naming our session
    folder (never another user's Ray: no ``ray stop``)."""
    for n in reversed(nodes):
        with contextlib.suppress(ProcessLookupError):
            os.killpg(n.pid, signal.SIGTERM)
    for n in reversed(nodes):
        try:
            n.wait(timeout=30)
        except subprocess.TimeoutExpired:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(n.pid, signal.SIGKILL)
            n.wait(timeout=30)
    for proc in Path("/proc").iterdir():
        if proc.name.isdigit():
            with contextlib.suppress(OSError):
                if marker.encode() in (proc / "cmdline").read_bytes():
                    os.kill(int(proc.name), signal.SIGKILL)


@pytest.fixture
def cluster(tmp_path: Path) -> Iterator[str]:
    """``HOST:PORT`` of a head node and a worker node started for this test (stopped after)."""
    pytest.importorskip("ray", reason="ray is not installed (optional extra fuzzyrl[ray])")
    env = cli_env()
    session = tempfile.mkdtemp(prefix="fuzzyrl-ray-")  # short: Ray's socket paths must fit
    address = f"127.0.0.1:{_free_port()}"
    common = ["--num-cpus", "1", "--disable-usage-stats", f"--temp-dir={session}", "--node-ip-address", "127.0.0.1"]
    nodes: list[subprocess.Popen[bytes]] = []
    logs = [tmp_path / "head.log", tmp_path / "worker.log"]
    try:
        nodes.append(_node(["--head", "--port", address.split(":")[1], "--include-dashboard", "false", *common],
                           env, logs[0]))  # fmt: skip
        _wait("the head node", lambda: _nodes_up(address, env) >= 1, nodes, logs[:1])
        nodes.append(_node(["--address", address, *common], env, logs[1]))
        _wait("the second node", lambda: _nodes_up(address, env) >= 2, nodes, logs)
        yield address
    finally:
        _stop(nodes, session)
        shutil.rmtree(session, ignore_errors=True)


def test_sweep_on_a_two_node_cluster_equals_local(cluster: str, write_config, tmp_path: Path) -> None:
    text = config_text(seeds="[0, 1]", steps=3000, every=1000, eval_every=1000)
    text += '\n[sweep]\n"agent.alpha" = [0.1, 0.5]\n"agent.name" = ["q_learning", "sarsa", "expected_sarsa"]\n'
    cfg = write_config(text)
    local = run_cli("sweep", str(cfg), "--out", str(tmp_path / "local"), "--workers", "2", "--quiet")
    assert local.returncode == 0, local.stderr
    env = cli_env()
    proc = subprocess.run(
        [sys.executable, "-m", "fuzzyrl.cli.experiments", "sweep", str(cfg), "--out",
         str(tmp_path / "ray"), "--executor", "ray", "--address", cluster, "--quiet"],
        capture_output=True, text=True, env=env, timeout=600,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-3000:]
    index = json.loads((tmp_path / "local" / "t" / "sweep.json").read_text())
    assert len(index["points"]) == 6
    for point in index["points"]:
        for seed in (0, 1):
            folder = Path("t") / point["folder"] / f"seed-{seed}"
            assert run_outputs(tmp_path / "ray" / folder) == run_outputs(tmp_path / "local" / folder)
    assert json.loads((tmp_path / "ray" / "t" / index["points"][0]["folder"] / "experiment.json").read_text())[
        "executor"] == "ray"  # fmt: skip


def test_a_reproduction_on_a_two_node_cluster_equals_local(cluster: str, tmp_path: Path) -> None:
    """``fuzzyrl reproduce robot_wall_following`` (fuzzy Q-learning) with its units spread over
    the two nodes: the results of the run in one process, timings aside."""
    import re

    def without_timings(doc: Any) -> Any:
        if isinstance(doc, dict):
            return {k: without_timings(v) for k, v in doc.items() if not re.search("seconds", k)}
        return [without_timings(v) for v in doc] if isinstance(doc, list) else doc

    env = cli_env()
    runs = {}
    for where, extra in (("local", []), ("ray", ["--executor", "ray", "--address", cluster])):
        proc = subprocess.run([sys.executable, "-m", "fuzzyrl", "reproduce", "robot_wall_following", "--out",
                               str(tmp_path / where), "--quiet", *extra],
                              capture_output=True, text=True, env=env, timeout=900)  # fmt: skip
        assert proc.returncode == 0, proc.stderr[-3000:]
        runs[where] = json.loads((tmp_path / where / "robot_wall_following" / "results.json").read_text())
    assert without_timings(runs["ray"]) == without_timings(runs["local"])
    units = list((tmp_path / "ray" / "robot_wall_following" / "units").glob("*.json"))
    assert len(units) == 30  # 5 seeds × (5 beams + the ablation), each stored
