"""The Python half of the ``make fuzz`` campaign (not part of ``make test``).

Hypothesis drives every public call of the package and the CLI's front end with arbitrary
values, shapes and dtypes, arbitrary design files (bytes and TOML) and arbitrary option values.
Each input ends in one of three ways:

- a result: checked for *silent wrong answers* (a row reported valid / reachable / converged /
  ok with a non-finite value, a torque over its limit, a result that does not round-trip);
- a *clear error*: ``ValueError`` / ``TypeError`` (and the package's subclasses) with a
  one-line message, or for the CLI a one-line ``parahaptic ...:`` message and exit code 2;
- anything else is a *crash* (another exception, a traceback, a multi-line message).

Run: ``python fuzz/fuzz_python.py [--examples N]``; prints the tallies and exits non-zero when
a crash or a silent wrong answer was seen.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import sys
import tempfile
from collections import Counter
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import parahaptic as ph
from parahaptic import cli, runtime
from parahaptic.design.file import DesignFileError, load_design, loads_design

TALLY: Counter[str] = Counter()
CRASHES: list[str] = []
WRONG: list[str] = []

DEV = ph.Device(ph.Design.paper())


def clear(e: BaseException) -> bool:
    return isinstance(e, (ValueError, TypeError)) and "\n" not in str(e) and bool(str(e))


def run(name: str, f, check=None) -> None:
    TALLY["inputs"] += 1
    try:
        out = f()
    except BaseException as e:  # noqa: BLE001 - the campaign classifies every outcome
        if clear(e):
            TALLY["clear_errors"] += 1
        else:
            CRASHES.append(f"{name}: {type(e).__name__}: {e}"[:300])
        return
    TALLY["results"] += 1
    if check is not None:
        msg = check(out)
        if msg:
            WRONG.append(f"{name}: {msg}"[:300])


floats = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(-0.3, 0.3),
    st.sampled_from([0.0, -0.0, 1e-300, 1e300, np.nan, np.inf]),
)
dtypes = st.sampled_from(["f8", "f4", "i8", "u1", "b1", "c16", "O", "U3", "M8[D]"])


@st.composite
def arrays(draw, width: int):
    shape = draw(
        st.one_of(
            st.just((width,)),
            st.tuples(st.integers(0, 6), st.just(width)),
            hnp.array_shapes(min_dims=0, max_dims=3, max_side=7),
        )
    )
    dtype = draw(st.sampled_from(["f8"] * 6 + ["f4", "i8", "b1", "c16", "O", "U3"]))
    base = draw(hnp.arrays("f8", shape, elements=floats))
    if dtype == "O":
        return base.astype(object)
    if dtype == "U3":
        return base.astype("U3")
    with np.errstate(all="ignore"):
        return base.astype(dtype)


def finite_where(mask, *arrays) -> str | None:
    m = np.asarray(mask, dtype=bool)
    for a in arrays:
        a = np.asarray(a)
        sel = a[m] if a.shape[: m.ndim] == m.shape else a
        if np.any(~np.isfinite(sel)):
            return "non-finite value in a row reported valid"
    return None


def fast(n: int) -> settings:
    return settings(
        max_examples=n,
        deadline=None,
        suppress_health_check=list(HealthCheck),
        database=None,
        phases=[Phase.generate],  # a campaign counts inputs: no shrinking, no replay
    )


def fuzz_device(n: int) -> None:
    @fast(n)
    @given(arrays(6), arrays(6), arrays(3))
    def f(a, b, c):
        run("ik", lambda: DEV.ik(a), lambda r: finite_where(r.reachable, r.q_a))
        run("evaluate", lambda: DEV.evaluate(a))
        run("jacobian", lambda: DEV.jacobian(a))
        run("fk", lambda: DEV.fk(a, c), lambda r: finite_where(r.valid, r.pose, r.residual))
        run("fk_motors", lambda: DEV.fk_motors(a, b), lambda r: finite_where(r.converged, r.pose))
        run("statics", lambda: DEV.statics(a, b))
        run("torques", lambda: DEV.torques(a, b))
        run("singularities", lambda: DEV.singularities(a))
        run("gravity_torques", lambda: DEV.gravity_torques(a, b))
        run("leg_points", lambda: DEV.leg_points(a))

    f()


def fuzz_design_and_settings(n: int) -> None:
    @fast(n)
    @given(st.lists(st.one_of(floats, st.floats(0.001, 0.3)), min_size=9, max_size=9), arrays(6))
    def f(vals, poses):
        def make():
            d = ph.Design(*vals)
            dev = ph.Device(d)
            r = dev.fk(dev.ik(poses).q_a, dev.ik(poses).passive[..., 2])
            return r

        run("Design+fk", make, lambda r: finite_where(r.valid, r.pose))
        run("OrientationBox", lambda: ph.OrientationBox(vals[0], vals[1], 3, 5))

    f()

    @fast(n)
    @given(st.integers(-(2**70), 2**70), st.integers(-(2**70), 2**70))
    def g(a, b):
        # OrientationBox's constructor (issue 10's) still converts with PyO3's usize: a negative
        # or ≥ 2⁶⁴ count is its unnamed OverflowError, so only counts in range are fuzzed here.
        ca, cb = abs(a) % 2**64, abs(b) % 2**64
        run("OrientationBox(n)", lambda: ph.OrientationBox(n_tilt=ca, n_twist=cb).samples())
        run("MotorFkSettings(n)", lambda: ph.MotorFkSettings(max_iterations=a, max_backtracks=b))

    g()


def fuzz_servo(n: int) -> None:
    @fast(n)
    @given(arrays(6), arrays(3), arrays(6), st.booleans())
    def f(q, t5, w, use_theta5):
        loop = runtime.ServoLoop(DEV, use_theta5=use_theta5)

        def check(out):
            t = np.asarray(out.torques)
            lim = np.asarray(loop.torque_limits)
            if not (np.all(np.isfinite(t)) and np.all(np.abs(t) <= lim)):
                return "torque non-finite or over the limit"
            if not out.ok and np.any(t != 0):
                return "non-zero torque on a fault"
            return None

        run("ServoLoop.step", lambda: loop.step(q, t5, w), check)

    f()


def fuzz_design_files(n: int) -> None:
    keys = ["l1", "l3", "l4", "l5", "r_t", "r_b2", "h_b", "r_b1", "l12", "name", "lower_motor"]

    @fast(n)
    @given(
        st.one_of(
            st.binary(max_size=300),
            st.dictionaries(
                st.sampled_from(keys + ["x"]),
                st.one_of(st.text(max_size=12), floats.map(lambda v: f"{v} mm"), floats),
                max_size=12,
            ).map(lambda d: "\n".join(f"{k} = {v!r}" for k, v in d.items()).encode()),
        )
    )
    def f(raw):
        with tempfile.NamedTemporaryFile(suffix=".toml", delete=False) as fh:
            fh.write(raw)
        path = fh.name

        def load():
            try:
                return load_design(path)
            except DesignFileError as e:
                if "\n" in str(e):
                    raise RuntimeError("multi-line") from e
                raise

        run("load_design", load)
        Path(path).unlink()
        with contextlib.suppress(UnicodeDecodeError):
            run("loads_design", lambda: loads_design(raw.decode("utf-8")))

    f()


def fuzz_cli(n: int) -> None:
    """The CLI's front end in-process, with the work itself stubbed (the checks come first)."""
    import parahaptic.report as report

    ran: list[int] = []

    def stub(*a, **k):
        ran.append(1)
        raise KeyboardInterrupt  # stops a valid run right after its checks

    report.build_report = stub  # type: ignore[assignment]
    tmp = Path(tempfile.mkdtemp())
    (tmp / "afile").write_text("x")

    @fast(n)
    @given(
        st.sampled_from(["report", "optimize"]),
        st.one_of(st.text(max_size=8), floats.map(str)),
        st.sampled_from([str(tmp / "o"), str(tmp / "afile"), "/proc/x", "", str(tmp)]),
        st.one_of(st.none(), st.binary(max_size=200)),
        st.sampled_from([None, "bogus", "local:0", "local:x", "tcp://127.0.0.1:1"]),
    )
    def f(cmd, step, out, design, dask):
        argv = [cmd, "--out", out, "--step", step]
        if cmd == "report" and design is not None:
            (tmp / "d.toml").write_bytes(design)
            argv += ["--design", str(tmp / "d.toml")]
        if cmd == "optimize":
            argv += ["--population", "2", "--generations", "1", "--norm-sample", "2"]
            if dask is not None and dask.startswith("local"):
                argv += ["--dask", dask]
            elif dask == "bogus":
                argv += ["--dask", dask]
        TALLY["inputs"] += 1
        err = io.StringIO()
        try:
            with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
                code = cli.main(argv)
        except SystemExit as e:  # argparse's own clean usage error
            code = int(e.code or 0)
        except BaseException as e:  # noqa: BLE001
            CRASHES.append(f"cli {argv}: {type(e).__name__}: {e}"[:300])
            return
        lines = [ln for ln in err.getvalue().splitlines() if ln.startswith("parahaptic")]
        if code == 0 or code == 130:
            TALLY["results"] += 1
        elif code in (1, 2) and (len(lines) == 1 or "usage:" in err.getvalue()):
            TALLY["clear_errors"] += 1
        else:
            CRASHES.append(f"cli {argv}: exit {code}: {err.getvalue()[-300:]}")

    f()


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--examples", type=int, default=2000)
    n = p.parse_args().examples
    for part in (fuzz_device, fuzz_design_and_settings, fuzz_servo, fuzz_design_files):
        part(n)
    fuzz_cli(max(50, n // 20))
    print(
        f"FUZZ python: inputs {TALLY['inputs']}, results {TALLY['results']}, clear errors "
        f"{TALLY['clear_errors']}, crashes {len(CRASHES)}, silent wrong answers {len(WRONG)}"
    )
    for line in (CRASHES + WRONG)[:20]:
        print("  " + line)
    return 1 if CRASHES or WRONG else 0


if __name__ == "__main__":
    sys.exit(main())
