"""``parahaptic simulate wall``: the servo step rendering a virtual wall on the MuJoCo model of
the device, with a simulated hand; Z-width and fault drill (issue 13, docs/mjcf.md)."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from .common import EPILOG, UsageError, add_physical_option, device_with_physical, output_dir


def _stiffness(text: str) -> float:
    """``--stiffness`` in N/mm, returned in N/m."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a stiffness in N/mm, got {text!r}") from None
    if not (v > 0 and v < 1e6):
        raise argparse.ArgumentTypeError(f"--stiffness is in N/mm and must be > 0, got {text}")
    return v * 1e3


def _damping(text: str) -> float:
    """``--damping`` in N·s/m (0 allowed: no virtual damping)."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a damping in N·s/m, got {text!r}") from None
    if not (v >= 0 and v < 1e6):
        raise argparse.ArgumentTypeError(
            f"--damping is in N·s/m and must be >= 0 (and below 1e6), got {text}"
        )
    return v


def _seconds(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a duration in s, got {text!r}") from None
    if not (0.01 <= v <= 600):
        raise argparse.ArgumentTypeError(f"--seconds must be in [0.01, 600] s, got {text}")
    return v


def _wall(args: argparse.Namespace) -> int:
    try:
        from ..engine.outputs import write_simulation
        from ..engine.simulate import StartPoseError, WallSettings, check_start
    except ImportError as e:
        raise UsageError(f"{e}") from None

    device, source = device_with_physical(args.design, args.physical, allow_ideal=False)
    problem = check_start(device)
    if problem:
        raise UsageError(f"cannot simulate this design with {source}: {problem}")
    try:
        settings = WallSettings(
            stiffness=args.stiffness,
            damping=args.damping,
            rate=float(args.rate),
            seconds=args.seconds,
            fault_time=0.7 * args.seconds,
        )
    except ValueError as e:
        raise UsageError(str(e)) from None
    output_dir(args.out)
    print(f"physical data: {source}")
    try:
        out = write_simulation(device, args.out, settings, zwidth=not args.no_zwidth)
    except StartPoseError as e:
        raise UsageError(str(e)) from None
    w = out.numbers["wall"]
    assert isinstance(w, dict)
    print(
        f"wall k = {args.stiffness / 1e3:g} N/mm, b = {args.damping:g} N·s/m at {args.rate} Hz: "
        f"{out.wall.verdict}; {w['faulted_steps']} of {w['steps']} steps faulted; max "
        f"penetration {w['max_penetration_m'] * 1e3:.3f} mm, final force "
        f"{w['final_force_N']:.2f} N"
    )
    print(
        f"loop: {args.seconds:g} s simulated in {w['wall_seconds']:.2f} s wall; servo step "
        f"latency mean {w['latency_mean_s'] * 1e6:.1f} µs, p99 {w['latency_p99_s'] * 1e6:.1f} µs, "
        f"max {w['latency_max_s'] * 1e6:.0f} µs; closed chain within "
        f"{w['max_closure_error_m'] * 1e3:.2e} mm"
    )
    for fd in out.drills:
        print(
            f"fault {fd.kind}: {fd.status_after}, zero torque "
            f"{fd.steps_to_zero} step(s) after the fault"
        )
    zt = out.numbers.get("zwidth")
    if isinstance(zt, dict):
        for i, rate in enumerate(zt["rates_Hz"]):
            cells = ", ".join(
                f"B = {b:g}: {zt['k_stable_N_per_m'][i][j] / 1e3:.3g} "
                f"(passive {zt['k_passive_N_per_m'][i][j] / 1e3:.3g})"
                for j, b in enumerate(zt["dampings_Ns_per_m"])
                if b in (0.0, 2.0, 5.0)
            )
            print(f"Z-width (theory) at {rate:g} Hz, N/mm: {cells}")
    if out.zwidth is not None:
        zw = out.zwidth
        for i, rate in enumerate(zw.rates):
            cells = ", ".join(
                f"b = {b:g}: {zw.k_stable[i, j] / 1e3:.3g} (passive {zw.k_passive[i, j] / 1e3:.3g})"
                for j, b in enumerate(zw.dampings)
            )
            print(f"Z-width at {rate:g} Hz, N/mm: {cells}")
    print("wrote " + ", ".join(str(p) for p in out.files.values()))
    if out.wall.no_verdict is not None:
        print(f"parahaptic simulate: {out.wall.verdict}", file=sys.stderr)
        return 1
    return 0


def add_parser(sub: Any) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "simulate",
        help="run the servo loop on the device simulated in MuJoCo (wall: a virtual wall)",
        description="Run the project's servo step on the MuJoCo model of the device. Scenes: "
        "wall (a virtual wall a simulated hand pushes into). 'parahaptic simulate wall --help' "
        "lists its options.",
        epilog=EPILOG,
    )
    scenes = p.add_subparsers(dest="scene", required=True, metavar="SCENE")
    w = scenes.add_parser(
        "wall",
        help="a horizontal virtual wall 5 mm below home, pushed into by a simulated hand",
        description="The project's servo step renders a virtual wall on the MuJoCo model of "
        "the device while a simulated hand pushes into it; writes the force, penetration and "
        "energy traces, the fault drill and the Z-width (docs/mjcf.md). The start pose (home) "
        "must be reachable, away from singularities, within the joint limits and free of "
        "collisions; a run without contact, or with faulted steps, gives no verdict (exit 1).",
        epilog=EPILOG,
    )
    w.add_argument("--design", help="design file (TOML, explicit units) (default: Table 2)")
    add_physical_option(w, ideal=False)
    w.add_argument("--rate", type=int, choices=(1000, 10000), default=1000, help="servo rate, Hz")
    w.add_argument(
        "--stiffness", type=_stiffness, default=2e3, metavar="N/mm", help="wall stiffness (2)"
    )
    w.add_argument(
        "--damping",
        type=_damping,
        default=0.0,
        metavar="Ns/m",
        help="wall damping, N·s/m, >= 0 (0)",
    )
    w.add_argument("--seconds", type=_seconds, default=1.0, help="simulated time, s (1)")
    w.add_argument(
        "--no-zwidth",
        action="store_true",
        help="skip the Z-width (theory and two simulated checks, ~2 s)",
    )
    w.add_argument("--out", default="out/simulate", help="output directory (default: %(default)s)")
    w.set_defaults(func=_wall)
    return p
