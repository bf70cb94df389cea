"""Issue 11, "a first hour without tracebacks": each mistake a newcomer makes on the command
line gives one line naming the value and what was expected, a non-zero exit, no traceback and
no partial output."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

OPT_SMALL = ["--population", "6", "--generations", "3", "--bits", "4", "--step", "40"]
OPT_SMALL += ["--norm-sample", "4", "--no-progress"]


def cli(*args: str, env: dict[str, str] | None = None, timeout: float = 300):
    return subprocess.run(
        [sys.executable, "-m", "parahaptic.cli", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
    )


def one_line_error(res, code: int, *needles: str) -> None:
    assert res.returncode == code, (res.returncode, res.stderr[-3000:])
    assert "Traceback" not in res.stderr, res.stderr[-3000:]
    lines = [ln for ln in res.stderr.splitlines() if ln.startswith("parahaptic")]
    assert len(lines) == 1, res.stderr
    for n in needles:
        assert n in lines[0], (n, lines[0])


@pytest.fixture
def afile(tmp_path: Path) -> Path:
    p = tmp_path / "afile"
    p.write_text("not a directory\n")
    return p


def test_report_out_in_proc_is_refused(tmp_path):
    one_line_error(cli("report", "--out", "/proc/x"), 2, "--out /proc/x", "writable directory")


@pytest.mark.parametrize("command", ["report", "optimize"])
def test_out_naming_an_existing_file_is_refused(afile, command):
    extra = OPT_SMALL if command == "optimize" else []
    res = cli(command, "--out", str(afile), *extra)
    one_line_error(res, 2, str(afile), "not a directory")
    assert afile.read_text() == "not a directory\n"


@pytest.mark.parametrize(
    "content, needle",
    [
        (b"\xff\xfe\x00binary", "not a text file"),
        (b"a = " + b"[" * 100000, "larger than"),
        (b"a = " + b"[" * 30000, "nested too deeply"),
        (b"l1 = 1\n" * 20000, "larger than"),
    ],
    ids=["binary", "huge-nested", "nested", "huge"],
)
def test_unreadable_design_files_are_one_line(tmp_path, content, needle):
    f = tmp_path / "design.toml"
    f.write_bytes(content)
    out = tmp_path / "out"
    res = cli("report", "--design", str(f), "--out", str(out))
    one_line_error(res, 2, str(f), needle)
    assert res.stdout == "" and not out.exists()


def test_report_step_zero_is_checked_before_any_work(tmp_path):
    out = tmp_path / "out"
    res = cli("report", "--step", "0", "--out", str(out))
    one_line_error(res, 2, "--step", "got 0", "mm")
    assert res.stdout == "" and not out.exists()


def test_dask_bogus_address(tmp_path):
    res = cli("optimize", "--dask", "bogus", "--out", str(tmp_path / "o"), *OPT_SMALL)
    one_line_error(res, 2, "--dask 'bogus'", "HOST:PORT")
    assert not (tmp_path / "o").exists()


def test_dask_unreachable_address_says_so_within_the_timeout(tmp_path):
    t0 = time.perf_counter()
    res = cli("optimize", "--dask", "tcp://127.0.0.1:1", "--out", str(tmp_path / "o"), *OPT_SMALL)
    assert time.perf_counter() - t0 < 60
    assert "connecting to the Dask scheduler at tcp://127.0.0.1:1" in res.stderr
    one_line_error(res, 2, "cannot connect to a Dask scheduler")
    assert not (tmp_path / "o").exists()


def test_optimize_without_the_optional_dependencies_says_what_to_install(tmp_path):
    # A sitecustomize that hides pymoo, as if the extra were not installed.
    hide = tmp_path / "hide"
    hide.mkdir()
    (hide / "sitecustomize.py").write_text(
        "import sys\n"
        "class Hide:\n"
        "    def find_spec(self, name, path=None, target=None):\n"
        "        if name.split('.')[0] in ('pymoo',):\n"
        "            raise ModuleNotFoundError(f\"No module named '{name}'\", name=name)\n"
        "sys.meta_path.insert(0, Hide())\n"
    )
    env = dict(os.environ, PYTHONPATH=str(hide))
    res = cli("optimize", "--out", str(tmp_path / "o"), *OPT_SMALL, env=env)
    one_line_error(res, 2, "pymoo", "pip install 'parahaptic[optimize]'")


def test_resume_of_a_spoiled_checkpoint_is_one_line(tmp_path):
    out = tmp_path / "o"
    assert cli("optimize", "--out", str(out), *OPT_SMALL).returncode in (0, 1)
    ck = out / "checkpoint.json"
    ck.write_text(ck.read_text()[:100])
    one_line_error(cli("optimize", "--out", str(out), "--resume", *OPT_SMALL), 2, str(ck))


def test_ctrl_c_during_optimize_is_clean_and_resumable(tmp_path):
    out = tmp_path / "o"
    args = [*OPT_SMALL]
    args[args.index("--generations") + 1] = "400"
    proc = subprocess.Popen(
        [sys.executable, "-m", "parahaptic.cli", "optimize", "--out", str(out), *args],
        stderr=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
        # A suite started in the background by a shell without job control inherits SIGINT
        # ignored, and Python then installs no KeyboardInterrupt handler: give the child the
        # default disposition, as a terminal's Ctrl-C would find it.
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    ck = out / "checkpoint.json"
    deadline = time.time() + 120
    while not ck.exists() and time.time() < deadline:
        time.sleep(0.1)
    assert ck.exists()
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and "Traceback" not in err, err
    assert "interrupted" in err and "--resume" in err
    state = json.loads(ck.read_text())["state"]  # intact
    assert state["history"]


def test_an_infeasible_best_is_said_loudly_and_writes_no_best_toml(tmp_path):
    # One bit per variable: every design is a corner of Table 1's box, none of them feasible
    # on this grid (the normalisation sample is drawn uniformly, so it still finds some).
    out = tmp_path / "o"
    args = [*OPT_SMALL]
    for k, v in (("--bits", "1"), ("--population", "2"), ("--generations", "1")):
        args[args.index(k) + 1] = v
    (out).mkdir()
    (out / "best.toml").write_text("# stale, from an earlier run\n")
    res = cli("optimize", "--out", str(out), *args)
    one_line_error(res, 1, "NO FEASIBLE DESIGN", "--step")
    assert not (out / "best.toml").exists()
    json.loads((out / "result.json").read_text())  # strict JSON (no NaN)


EMPTY_DESIGN = """\
l1 = "30 mm"
l3 = "30 mm"
l4 = "30 mm"
l5 = "30 mm"
r_t = "130 mm"
r_b2 = "30 mm"
h_b = "100 mm"
"""


def test_report_of_a_design_with_an_empty_workspace_explains_it(tmp_path):
    f = tmp_path / "empty.toml"
    f.write_text(EMPTY_DESIGN)
    out = tmp_path / "rep"
    res = cli("report", "--design", str(f), "--out", str(out), "--quick")
    assert res.returncode == 0 and "Traceback" not in res.stderr, res.stderr[-3000:]
    assert "dexterous workspace: EMPTY" in res.stdout
    html = (out / "report.html").read_text()
    assert "Empty workspace." in html
    # MuJoCo cannot assemble a device that does not reach home: the section says so, no crash.
    assert "Not simulated:" in html and "does not reach the home pose" in html
    r = json.loads((out / "results.json").read_text())  # strict JSON
    assert r["workspace"]["nodes"] == 0 and "empty_workspace" in r


def test_random_in_bounds_designs_never_crash_the_report_computation():
    """Issue 11: 351 of 400 random in-bounds designs have an empty workspace; the computation
    (everything but the figures) must handle every one of them."""
    import numpy as np

    import parahaptic as ph
    from parahaptic.report.compute import ReportSettings, compute_report

    rng = np.random.default_rng(11)
    b = ph.Design.bounds()
    names = ("l1", "l3", "l4", "l5", "r_t", "r_b2", "h_b")
    empty = 0
    for _ in range(12):
        v = {k: float(rng.uniform(*b[k])) for k in names}
        d = ph.Design(**v, r_b1=0.05, l12=0.25)
        data = compute_report(d, "vertical", None, ReportSettings(quick=True, step=0.02))
        json.dumps(data.results, default=str)
        empty += "empty_workspace" in data.results
    assert empty > 0
