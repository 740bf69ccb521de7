"""The work estimate covers all the work: evaluation episodes, Dyna's planning updates and
episodes-only budgets enter it and the ``--yes`` gate; a table is sized from the spaces
before a learner allocates it, against the same limit its checkpoints are read back with."""

from __future__ import annotations

import os
import resource
import subprocess
import sys

import pytest

from fuzzyrl.errors import ConfigError, SaveFileError
from fuzzyrl.experiments.build import check_table_size
from fuzzyrl.experiments.config import load_config
from fuzzyrl.persistence.loadcheck import Loaded
from fuzzyrl.persistence.savefile import DEFAULT_LIMITS

from .conftest import cli_env, config_text

DYNA = """
name = "dyna"
seeds = [0]
[env]
id = "fuzzyrl/BlockingMaze-v0"
[agent]
name = "dyna_q"
n_planning = {n}
[budget]
{budget}
"""


def test_evaluation_episodes_count(write_config):
    text = config_text(seeds="[0]", steps=1000).replace("episodes = 2", "episodes = 1000000000")
    with pytest.raises(ConfigError, match=r"evaluation steps .*over the limit of 1,000,000,000"):
        load_config(write_config(text))
    assert load_config(write_config(text), limits=None).estimate.eval_steps > 10**9


def test_evaluation_steps_are_bounded_by_the_env_episode_limit(write_config):
    # 4000 steps, eval every 2000: 2 evaluations + the final one, 2 episodes, min(100, 1000) steps
    est = load_config(write_config(config_text(seeds="[0]"))).estimate
    assert est.eval_steps == 3 * 2 * 100 and est.work == 4000 + 600


def test_planning_updates_count(write_config):
    text = DYNA.format(n=10**9, budget="steps = 100")
    with pytest.raises(ConfigError, match=r"100,000,000,000 planning updates \(agent.n_planning × steps\)"):
        load_config(write_config(text))
    default = load_config(write_config(DYNA.format(n=10, budget="steps = 100").replace("n_planning = 10\n", "")))
    assert default.estimate.planning == 10 * 100  # the learner's default n_planning


def test_an_episodes_only_budget_without_an_episode_limit_is_unbounded(write_config):
    text = DYNA.format(n=5, budget="episodes = 10")
    with pytest.raises(ConfigError, match="budget.episodes = 10 without budget.steps.*has no bound"):
        load_config(write_config(text))
    bounded = load_config(write_config(text.replace('"fuzzyrl/BlockingMaze-v0"', '"fuzzyrl/BlockingMaze-v0"\n'
                                                    "kwargs = {max_episode_steps = 200}")))  # fmt: skip
    assert bounded.estimate.steps == 10 * 200 and bounded.estimate.planning == 5 * 2000


def test_the_cli_refuses_planning_work_in_one_line(write_config, tmp_path):
    from .conftest import run_cli

    proc = run_cli("run", str(write_config(DYNA.format(n=10**9, budget="steps = 100"))), "--out", str(tmp_path / "r"))
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert "planning updates" in proc.stderr and not (tmp_path / "r").exists()


BIG = """
name = "big"
seeds = [0]
[env]
id = "fuzzyrl/SwitchingPlant-v0"
kwargs = {{n_levels = {s}, n_actions = {a}}}
[agent]
name = "q_learning"
[budget]
steps = 100
"""


def test_a_huge_table_is_refused_before_it_is_allocated(write_config, tmp_path):
    """20000 × 20000 float64 is 3.2 GB: refused within 1.5 GB of address space beyond start-up."""
    path = write_config(BIG.format(s=20000, a=20000))

    def cap() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (3 * 2**30, 3 * 2**30))

    proc = subprocess.run([sys.executable, "-m", "fuzzyrl.cli.experiments", "run", str(path), "--out",
                           str(tmp_path / "r")], capture_output=True, text=True, env={**cli_env(),
                           "OPENBLAS_NUM_THREADS": "1"}, timeout=300, preexec_fn=cap)  # fmt: skip
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert "400,000,000 entries, over the limit of 16,777,216" in proc.stderr and "LoadLimits.cells" in proc.stderr


def test_a_table_over_the_load_limit_is_refused_when_the_config_is_read(write_config):
    """4097 × 4096 entries: accepted before (the checkpoints it wrote were then refused on --resume)."""
    with pytest.raises(ConfigError, match="over the limit of 16,777,216 entries a checkpoint may hold"):
        load_config(write_config(BIG.format(s=4097, a=4096)))


def test_the_config_limit_and_the_load_limit_are_one_number():
    class Space:
        def __init__(self, n: int) -> None:
            from gymnasium.spaces import Discrete

            self.space = Discrete(n)

    class World:
        def __init__(self, s: int, a: int) -> None:
            self.observation_space, self.action_space = Space(s).space, Space(a).space

    n = DEFAULT_LIMITS.cells
    check_table_size(World(n // 4, 4), "w")  # at the limit: the config accepts it ...
    Loaded("ckpt").cells("the Q-table", n // 4, 4)  # ... and so does reading its checkpoint back
    with pytest.raises(ConfigError):
        check_table_size(World(n // 4 + 1, 4), "w")
    with pytest.raises(SaveFileError):
        Loaded("ckpt").cells("the Q-table", n // 4 + 1, 4)


def test_sigint_stops_huge_planning_within_a_second_and_resume_continues(write_config, tmp_path):
    """4 real steps of 10⁸ planning updates each (about a second apiece here), a checkpoint
    after each: SIGINT right after the first checkpoint stops the run at once (before, the
    compiled planning loop held the signal until the step's planning was done), and --resume
    finishes from the last checkpoint written.  Twice in a whole-suite run the run ended
    without seeing the signal (exit 0); the child now starts with SIGINT at its default and
    unblocked (a disposition or mask inherited from the test process would explain it), and
    with four steps a late signal still lands inside the run."""
    import json
    import re
    import signal
    import time

    text = DYNA.format(n=10**8, budget="steps = 4\ncheckpoint_every = 1")
    path, out = write_config(text), tmp_path / "runs"
    args = [sys.executable, "-m", "fuzzyrl.cli.experiments", "run", str(path), "--out", str(out), "--workers", "1"]

    def interruptible() -> None:  # as from a shell: SIGINT neither ignored nor blocked, whatever the test process has
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})

    proc = subprocess.Popen([*args, "--quiet"], stderr=subprocess.PIPE, text=True, env=cli_env(),
                            preexec_fn=interruptible)  # fmt: skip
    ckpts = out / "dyna" / "seed-0" / "checkpoints"
    deadline = time.monotonic() + 240
    while not any(ckpts.glob("ckpt-*")) and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)
    assert proc.poll() is None, proc.communicate()
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    assert proc.stderr is not None
    line = proc.stderr.readline()  # --quiet: the only line is the interruption's
    took = time.monotonic() - sent
    proc.communicate(timeout=60)  # the interpreter's own shutdown (Numba loaded) takes a second or so more
    assert proc.returncode == 130 and "interrupted; continue with --resume" in line, line
    assert took < 1.0, f"the run stopped {took:.2f} s after SIGINT"
    resumed = subprocess.run([*args, "--resume"], capture_output=True, text=True, env=cli_env(), timeout=300)
    assert resumed.returncode == 0, resumed.stderr
    assert re.search(r"resumed from the checkpoint at step [123]\b", resumed.stderr), resumed.stderr
    summary = json.loads((out / "dyna" / "seed-0" / "summary.json").read_text())
    assert summary["timesteps"] == 4


def test_value_iteration_sweeps_of_a_model_count_as_planning(write_config):
    text = BIG.format(s=300, a=5).replace('"q_learning"', '"multiple_models"').replace("steps = 100", "steps = 1000")
    with pytest.raises(ConfigError, match=r"4,500,000,000 planning updates"):
        load_config(write_config(text))  # 10 sweeps × 300 × 5 × 300 per step × 1000 steps
    small = load_config(write_config(BIG.format(s=11, a=5).replace('"q_learning"', '"multiple_models"')))
    assert small.estimate.planning == 10 * 11 * 5 * 11 * 100


def _state(pid: int) -> str | None:
    """A process's state letter (``None``: gone)."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0]
    except OSError:
        return None


def test_pool_workers_stop_soon_after_their_driver_dies(write_config, tmp_path):
    """SIGTERM to a 2-worker sweep's driver while both workers are deep in compiled planning
    (2·10⁸ updates a step): the workers are gone within seconds, not after their step."""
    import signal
    import time

    text = DYNA.format(n=2 * 10**8, budget="steps = 2\ncheckpoint_every = 1")
    text += '[sweep]\n"agent.kappa" = [0.0, 0.001]\n'
    args = [sys.executable, "-m", "fuzzyrl.cli.experiments", "sweep", str(write_config(text)), "--out",
            str(tmp_path / "runs"), "--workers", "2"]  # fmt: skip
    proc = subprocess.Popen(args, stderr=subprocess.PIPE, text=True, env=cli_env())
    children = f"/proc/{proc.pid}/task/{proc.pid}/children"
    assert proc.stderr is not None
    started = 0
    while started < 2:  # both runs started: each worker's "started" line
        line = proc.stderr.readline()
        assert line, "the sweep ended before both runs started"
        started += line.rstrip().endswith("] started")
    time.sleep(1.5)  # inside the compiled planning loop now
    with open(children) as fh:
        workers = [int(p) for p in fh.read().split()]
    assert workers and proc.poll() is None
    proc.send_signal(signal.SIGTERM)
    proc.wait(timeout=30)
    stop = time.monotonic() + 5
    while time.monotonic() < stop and any(_state(w) not in (None, "Z") for w in workers):
        time.sleep(0.05)
    alive = [w for w in workers if _state(w) not in (None, "Z")]
    for w in alive:  # leave nothing behind, whatever the outcome (only the processes this test started)
        os.kill(w, signal.SIGKILL)
    assert not alive, f"workers {alive} outlived their driver by 5 s"
