"""Configs, run folders and checkpoints as untrusted input and shared resources (issue 9):
work limits checked before anything is expanded or written, a lock per run folder, one line
and exit 2 for every failure with nothing half-written, the user's umask, O(agent)
checkpoints that fall back past a damaged newest one, tampered checkpoints refused."""

from __future__ import annotations

import dataclasses
import json
import os
import resource
import signal
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest

from fuzzyrl.cli.experiments import main
from fuzzyrl.errors import ConfigError, SaveFileError
from fuzzyrl.experiments.config import expand_sweep, load_config
from fuzzyrl.experiments.runner import RunTask, run_task
from fuzzyrl.persistence import checkpoint

from .conftest import cli_env, config_text, files_under, run_cli
from .test_runner import crash_after, run_outputs


def _cli_capped(*args: str, address_space: int) -> subprocess.CompletedProcess[str]:
    def cap() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (address_space, address_space))

    env = {**cli_env(), "OPENBLAS_NUM_THREADS": "1"}
    return subprocess.run([sys.executable, "-m", "fuzzyrl.cli.experiments", *args], capture_output=True,
                          text=True, env=env, timeout=120, preexec_fn=cap)  # fmt: skip


def _inproc(capsys: pytest.CaptureFixture[str], *args: str, top: bool = False) -> subprocess.CompletedProcess[str]:
    """A command run in this process (``fuzzyrl.cli`` with ``top``), as a finished process."""
    from fuzzyrl.cli import main as top_main

    capsys.readouterr()
    code = (top_main if top else main)(list(args))
    out = capsys.readouterr()
    return subprocess.CompletedProcess(list(args), code, out.out, out.err)


def _one_line(proc: subprocess.CompletedProcess[str], *needles: str) -> str:
    err = proc.stderr.strip()
    assert proc.returncode == 2, f"exit {proc.returncode}: {err[-800:]}"
    assert len(err.splitlines()) == 1, err
    for needle in needles:
        assert needle in err, err
    return err


# ---------------------------------------------------------------------- item 4: work limits
def test_huge_seed_count_is_refused_before_the_list_is_built(write_config, tmp_path):
    """Before: ``seeds.count = 10**8`` grew to 6.2 GB before anything was written; here the
    CLI runs with its address space capped at 1.5 GiB."""
    text = config_text(seeds="{start = 0, count = 100000000}")
    proc = _cli_capped("run", str(write_config(text)), "--out", str(tmp_path / "o"), address_space=1536 << 20)
    _one_line(proc, "'seeds.count'", "100,000,000 runs", "limit of 1,000 runs", "--yes")
    assert not (tmp_path / "o").exists()


def test_large_sweep_is_refused_before_it_is_expanded(write_config):
    alphas = ", ".join(str(round(0.01 * i, 2)) for i in range(1, 101))
    text = config_text(seeds="[0]") + f'\n[sweep]\n"agent.alpha" = [{alphas}]\n"agent.gamma" = [{alphas}]\n'
    start = time.perf_counter()
    with pytest.raises(ConfigError, match=r"\[sweep\] × 'seeds' makes 10,000 runs \(10,000 grid points × 1 seeds\)"):
        load_config(write_config(text))
    assert time.perf_counter() - start < 10  # nothing was built 10,000 times


def test_huge_step_budget_is_refused_unless_the_caller_lifts_the_limit(write_config, tmp_path, capsys):
    path = write_config(config_text(steps=10**12, every=10**9, eval_every=0))
    with pytest.raises(ConfigError, match=r"2,000,000,000,000 environment steps .* limit of 1,000,000,000"):
        load_config(path)
    cfg = load_config(path, limits=None)
    assert cfg.estimate is not None and cfg.estimate.steps == 2 * 10**12
    assert main(["run", str(path), "--out", str(tmp_path / "o")]) == 2
    assert "--yes" in capsys.readouterr().err


def test_the_estimate_is_printed_before_the_runs_start(write_config, tmp_path, capsys):
    path = write_config(config_text(steps=2000, every=1000, seeds="[0, 1]"))
    assert main(["run", str(path), "--out", str(tmp_path / "o"), "--workers", "1"]) == 0
    err = capsys.readouterr().err
    assert "plan: 2 run(s), 4,000 environment steps (+ at most 800 evaluation steps), at most" in err
    assert err.index("plan:") < err.index("started")


def test_run_folders_are_created_as_their_runs_start(write_config, tmp_path):
    from fuzzyrl.experiments import experiment as ex
    from fuzzyrl.experiments.executors import LocalExecutor

    text = config_text(steps=500, every=500, seeds="[0]") + '\n[sweep]\n"agent.alpha" = [0.1, 0.2, 0.3, 0.4]\n'
    cfg = load_config(write_config(text))
    out = tmp_path / "o"
    plans = ex.plan(expand_sweep(cfg), out, resume=False, force=False, quiet=True, sweep_root=True)
    seen: list[int] = []

    class Watching(LocalExecutor):
        def run(self, tasks, progress=None, before=None):  # type: ignore[no-untyped-def]
            def watch(task):  # type: ignore[no-untyped-def]
                root = out / cfg.name
                seen.append(len([p for p in root.iterdir() if p.is_dir()]) if root.is_dir() else 0)
                before(task)

            return super().run(tasks, progress, watch)

    ex.execute(plans, Watching(1), quiet=True, label=cfg.name)
    assert seen == [0, 1, 2, 3]  # one more point folder each time a run starts, not 4 up front


@pytest.mark.parametrize(
    "expr,match",
    [
        ("9**9**9", "exponent of \\*\\* must be a number"),
        ("'x' * 10**10", "'x' is not a number"),
        ("obs[0] ** 100", "exponent 100 is outside"),
        ("__import__('os').system('true')", "only abs, min, max and float"),
        ("obs.__class__", "Attribute is not allowed"),
    ],
)
def test_reward_expressions_are_checked_when_the_file_is_read(write_config, tmp_path, expr, match):
    _fcl(tmp_path)
    text = config_text(seeds="[0]", steps=500, every=500) + _REWARD.format(expr=json.dumps(expr))
    with pytest.raises(ConfigError, match=match):
        load_config(write_config(text))


@pytest.mark.parametrize(
    "expr,match",
    [
        ("obs[100]", r"reward.inputs.column: 'obs\[100\]': an index is out of range for the observation of shape \(\)"),
        ("info['nope']", r"reward.inputs.column: \"info\['nope'\]\": info has no key 'nope' \(its keys: 'prob'\)"),
    ],
)
def test_missing_obs_index_or_info_key_is_one_clear_error(write_config, tmp_path, capsys, expr, match):
    """The reward wrapper takes one step when the config is read: the error comes before any
    folder exists, and names the input, the expression and what is there."""
    _fcl(tmp_path)
    path = write_config(config_text(seeds="[0]", steps=500, every=500) + _REWARD.format(expr=json.dumps(expr)))
    with pytest.raises(ConfigError, match=match):
        load_config(path)
    assert main(["run", str(path), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()


_REWARD = """
[reward]
kind = "fuzzy"
fcl = "r.fcl"
inputs = {{column = {expr}}}
mode = "add"
weight = 0.5
"""

_FCL = """FUNCTION_BLOCK r
VAR_INPUT
    column : REAL;
END_VAR
VAR_OUTPUT
    bonus : REAL;
END_VAR
FUZZIFY column
    TERM low := (0, 1) (11, 0);
    TERM high := (0, 0) (11, 1);
END_FUZZIFY
DEFUZZIFY bonus
    TERM none := (0, 1) (1, 0);
    TERM some := (0, 0) (1, 1);
    METHOD : COG;
    RANGE := (0 .. 1);
END_DEFUZZIFY
RULEBLOCK rules
    RULE 1 : IF column IS high THEN bonus IS some;
    RULE 2 : IF column IS low THEN bonus IS none;
END_RULEBLOCK
END_FUNCTION_BLOCK
"""


def _fcl(folder: Path, text: str = _FCL) -> Path:
    path = folder / "r.fcl"
    path.write_text(text)
    return path


# ---------------------------------------------------------------------- item 5: the run lock
def _wait_for(predicate, timeout: float = 90.0) -> None:  # type: ignore[no-untyped-def]
    end = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > end:
            raise AssertionError("timed out")
        time.sleep(0.05)


def test_second_process_on_a_live_run_gets_one_line_and_exit_2(write_config, tmp_path):
    """Before: a second --resume or --force on a live run crashed with tracebacks and deleted
    the other process's temporary folders and even experiment.json."""
    path = write_config(config_text(seeds="[0]", steps=10**8, every=10**6, eval_every=0))
    out = tmp_path / "o"
    first = subprocess.Popen([sys.executable, "-m", "fuzzyrl.cli.experiments", "run", str(path), "--out", str(out),
                              "--quiet", "--yes"], env=cli_env(), stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL, start_new_session=True)  # fmt: skip
    try:
        _wait_for(lambda: (out / "t" / "experiment.json").is_file() or first.poll() is not None)
        assert first.poll() is None, "the first run ended too early"
        before = files_under(out)
        for flag in ("--resume", "--force"):
            proc = run_cli("run", str(path), "--out", str(out), "--quiet", "--yes", flag)
            _one_line(proc, f"{out / 't'} is in use by process {first.pid}")
        assert first.poll() is None and set(before) <= set(files_under(out))
        assert (out / "t" / "experiment.json").is_file()
    finally:
        os.killpg(first.pid, signal.SIGKILL)
        first.wait()


def test_a_killed_holders_lock_is_taken_over(write_config, tmp_path, capsys):
    from fuzzyrl.experiments.lock import RunLock

    out = tmp_path / "o"
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time; sys.path.insert(0, sys.argv[1]);"
         "from fuzzyrl.experiments.lock import RunLock; RunLock(sys.argv[2]).acquire(); print(1, flush=True);"
         "time.sleep(60)", str(Path(checkpoint.__file__).parents[2]), str(out / "t")],
        stdout=subprocess.PIPE,
    )  # fmt: skip
    assert holder.stdout is not None and holder.stdout.readline().strip() == b"1"
    with pytest.raises(ConfigError, match=f"in use by process {holder.pid}"):
        RunLock(out / "t").acquire()
    holder.kill()
    holder.wait()
    proc = _inproc(capsys, "run", str(write_config(config_text(seeds="[0]", steps=500, every=500))), "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    assert f"took over the lock left by process {holder.pid}, which is gone" in proc.stderr


# ---------------------------------------------------------------------- item 6: one line, nothing half-written
def test_read_only_output_is_one_line_for_every_command(write_config, tmp_path, read_only_dir, capsys):
    cfg = write_config(config_text(seeds="[0]", steps=500, every=500))
    ro = read_only_dir
    _one_line(_inproc(capsys, "run", str(cfg), "--out", str(ro / "runs")), "fuzzyrl run: error:", str(ro))
    good = tmp_path / "good"
    assert _inproc(capsys, "run", str(cfg), "--out", str(good), "--quiet").returncode == 0
    proc = _inproc(capsys, "results", "--root", str(good), "--compare", "t", "--plot", str(ro / "cmp.png"))
    _one_line(proc, "fuzzyrl results: error:", str(ro))
    fcl = _fcl(tmp_path)
    for args, name in ((["fuzzy", "show", str(fcl), "--out", str(ro / "pics")], "fuzzy"),
                       (["reproduce", "automata", "--out", str(ro / "r"), "--quiet"], "reproduce")):  # fmt: skip
        _one_line(_inproc(capsys, *args, top=True), f"fuzzyrl {name}: error:", str(ro))
    assert not any(ro.iterdir())


def test_full_disk_is_one_line_and_the_corrected_rerun_is_not_blocked(write_config, tmp_path, capsys):
    """Files capped at 1,000 bytes (RLIMIT_FSIZE) fail like a full disk at the first write."""
    cfg = write_config(config_text(seeds="[0]", steps=500, every=500))
    out = tmp_path / "o"
    proc = run_cli("run", str(cfg), "--out", str(out), "--quiet", file_size=1000)
    _one_line(proc, "File too large")
    assert not out.exists() or not files_under(out)
    again = _inproc(capsys, "run", str(cfg), "--out", str(out), "--quiet")
    assert again.returncode == 0, again.stderr


def test_fcl_errors_name_the_file_and_come_before_any_write(write_config, tmp_path, capsys):
    """Before: the FCL file was read only in the worker, after experiment.json was written,
    and its errors did not name it; the corrected rerun was then refused."""
    fcl = _fcl(tmp_path, _FCL.replace("    column : REAL;", "    column REAL;"))
    path = write_config(config_text(seeds="[0]", steps=500, every=500) + _REWARD.format(expr='"obs % 12"'))
    out = tmp_path / "o"
    _one_line(_inproc(capsys, "run", str(path), "--out", str(out)), f"{fcl}:3:12: expected ':'")
    assert not out.exists()
    _fcl(tmp_path)
    proc = _inproc(capsys, "run", str(path), "--out", str(out), "--quiet")
    assert proc.returncode == 0, proc.stderr


@pytest.mark.parametrize("bad", ['output = "nope"', "weight = inf"])
def test_reward_output_and_weight_are_checked_when_read(write_config, tmp_path, bad):
    _fcl(tmp_path)
    text = config_text(seeds="[0]", steps=500, every=500) + _REWARD.format(expr='"obs % 12"') + bad + "\n"
    with pytest.raises(ConfigError):
        load_config(write_config(text))


# ---------------------------------------------------------------------- item 7: umask
@pytest.mark.parametrize("umask,mode", [(0o022, 0o644), (0o027, 0o640), (0o077, 0o600)])
def test_output_files_get_the_users_umask(write_config, tmp_path, umask, mode):
    """Before: every file was created -rw------- (a temporary file renamed into place)."""
    cfg = write_config(config_text(seeds="[0]", steps=500, every=500))
    out = tmp_path / "o"
    proc = subprocess.run(
        [sys.executable, "-m", "fuzzyrl.cli.experiments", "run", str(cfg), "--out", str(out), "--quiet"],
        env=cli_env(), capture_output=True, text=True, timeout=120, preexec_fn=lambda: os.umask(umask),
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    files = [p for p in files_under(out) if p.name != ".lock"]
    assert files and {oct(p.stat().st_mode & 0o777) for p in files} == {oct(mode)}


# ---------------------------------------------------------------------- item 8: checkpoints
def _crashed(cfg_text: str, write_config, folder: Path, k: int) -> RunTask:  # type: ignore[no-untyped-def]
    cfg = load_config(write_config(cfg_text))
    task = RunTask(cfg, cfg.seeds[0], str(folder), "t/seed-0", quiet=True)
    with pytest.raises(Exception, match=str(k)):
        run_task(task, crash_after(k))
    return task


def _checkpoint_bytes(folder: Path) -> int:
    ck = checkpoint.latest(folder)
    assert ck is not None
    return sum(p.stat().st_size for p in ck.path.iterdir())


def test_a_checkpoint_is_o_agent_not_o_history(write_config, tmp_path):
    """Before: every checkpoint held all episodes and metric rows so far, so total checkpoint
    I/O grew quadratically with the run; now its size does not depend on the step."""
    text = config_text(seeds="[0]", steps=100_000, every=500, eval_every=0)
    sizes = {}
    for k in (1000, 40_000):
        _crashed(text, write_config, tmp_path / f"c{k}", k)
        sizes[k] = _checkpoint_bytes(tmp_path / f"c{k}")
        log = tmp_path / f"c{k}" / "checkpoints"
        assert (log / "episodes.bin").stat().st_size % 16 == 0
    assert sizes[40_000] <= sizes[1000] + 512, sizes


def _outputs_after_resume(task: RunTask, capsys) -> tuple[dict[str, bytes], str]:  # type: ignore[no-untyped-def]
    run_task(dataclasses.replace(task, resume=True, quiet=False))
    return run_outputs(Path(task.folder)), capsys.readouterr().err


def test_truncated_newest_checkpoint_falls_back_to_the_previous_one(write_config, tmp_path, capsys):
    text = config_text(seeds="[0]", steps=3000, every=500, eval_every=1000)
    cfg = load_config(write_config(text))
    ref = RunTask(cfg, 0, str(tmp_path / "ref"), "t/seed-0", quiet=True)
    run_task(ref)
    task = _crashed(text, write_config, tmp_path / "c", 2000)
    newest = checkpoint.latest(Path(task.folder))
    assert newest is not None and newest.timesteps == 2000
    data = newest.agent_path.read_bytes()
    newest.agent_path.write_bytes(data[: len(data) // 2])
    outputs, err = _outputs_after_resume(task, capsys)
    assert "checkpoint ckpt-000000002000 cannot be used" in err and "trying the previous one" in err
    assert "resumed from the checkpoint at step 1,500" in err
    assert outputs == run_outputs(tmp_path / "ref")


def _tamper(ck_dir: Path, edit) -> None:  # type: ignore[no-untyped-def]
    path = ck_dir / "agent.zip"
    with zipfile.ZipFile(path) as zf:
        members = {n: zf.read(n) for n in zf.namelist()}
    doc = json.loads(members["fuzzyrl.json"])
    edit(doc)
    members["fuzzyrl.json"] = json.dumps(doc).encode()
    with zipfile.ZipFile(path, "w") as zf:
        for n, d in members.items():
            zf.writestr(n, d)


def test_tampered_checkpoints_and_resume_from_the_cli(write_config, tmp_path, capsys):
    """Before: ``state = 10**9`` in a checkpoint's agent.zip segfaulted ``fuzzyrl run --resume``."""
    text = config_text(seeds="[0]", steps=3000, every=500, eval_every=0, fast='"auto"')
    path = write_config(text)
    out = tmp_path / "o"
    proc = _inproc(capsys, "run", str(path), "--out", str(out), "--quiet")
    assert proc.returncode == 0
    task = _crashed(text, write_config, out / "t" / "seed-0", 2000)
    (Path(task.folder) / "summary.json").unlink(missing_ok=True)
    for ck in sorted((Path(task.folder) / "checkpoints").glob("ckpt-*")):
        _tamper(ck, lambda d: d["state"].__setitem__("state", 10**9))
    proc = run_cli("run", str(path), "--out", str(out), "--resume", "--quiet")
    err = _one_line(proc, "no checkpoint can be used", "state.state", "--force")
    assert "Segmentation" not in err


def test_tampered_env_state_is_refused(write_config, tmp_path, capsys):
    text = config_text(seeds="[0]", steps=3000, every=500, eval_every=0)
    task = _crashed(text, write_config, tmp_path / "c", 1000)
    for ck in (Path(task.folder) / "checkpoints").glob("ckpt-*"):
        state = json.loads((ck / "state.json").read_text())
        state["env"]["s"] = 60
        (ck / "state.json").write_text(json.dumps(state))
    with pytest.raises(SaveFileError, match=r"'env.s' = 60 is outside \[0, 47\]"):
        run_task(dataclasses.replace(task, resume=True))


@pytest.mark.parametrize("damage,match", [("cut", "episodes.bin holds"), ("flip", "episodes.bin does not match")])
def test_the_log_behind_a_checkpoint_must_hold_what_it_committed(tmp_path, damage, match):
    import fuzzyrl
    from fuzzyrl.agents import QLearning

    env = fuzzyrl.make("fuzzyrl/CliffWorld-v0")
    agent = QLearning(env, seed=1).learn(3000)
    log = checkpoint.RunLog(tmp_path)
    checkpoint.save(tmp_path, agent, env, log, [{"timesteps": 3000, "episodes": len(agent.episode_returns)}])
    episodes = tmp_path / "checkpoints" / "episodes.bin"
    raw = bytearray(episodes.read_bytes())
    if damage == "cut":
        del raw[-8:]
    else:
        raw[3] ^= 0x40
    episodes.write_bytes(bytes(raw))
    fresh = fuzzyrl.make("fuzzyrl/CliffWorld-v0")
    with pytest.raises(SaveFileError, match=f"no checkpoint can be used.*{match}"):
        checkpoint.resume(tmp_path, fresh, lambda p: QLearning.load(p, env=fresh), checkpoint.RunLog(tmp_path),
                          say=lambda m: None)  # fmt: skip
    assert np.isfinite(agent.q_table).all()


def test_fast_path_true_for_a_learner_without_a_compiled_loop_is_refused(write_config, tmp_path):
    text = config_text(seeds="[0]", steps=500, every=500, fast="true").replace(
        'name = "q_learning"\nalpha = 0.5\ngamma = 1.0\nexploration = 0.1', 'name = "l_ri"'
    ).replace("fuzzyrl/CliffWorld-v0", "fuzzyrl/BernoulliBandit-v0")
    with pytest.raises(ConfigError, match=r"'budget.fast_path' = true: LinearRewardInaction has no compiled loop"):
        load_config(write_config(text))
