"""Section 9 of the report: each choice of model.md that changes a number, with its measured
effect, read from the results document (``results.json``'s content).

Each row is one small function of the document; a row whose numbers come from a section that
was not computed (:mod:`.failures`) says so instead of quoting them.

References: model.md §3, §7, §9; the paper's Tables 3-4.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ..sizing import PAPER_TABLE_4
from .failures import is_unavailable

#: What the report says when a design has no dexterous workspace.
EMPTY_WORKSPACE_NOTE = (
    "The dexterous workspace of this design is empty: no grid node keeps every orientation of "
    "the box reachable with isotropy above the threshold, so its volume, global indices and "
    "actuator sizing are not defined (shown as n/a). Most designs inside Table 1's bounds are "
    "like this; try a design nearer Table 2, or a finer --step."
)


@dataclass(frozen=True)
class Difference:
    """One choice of model.md that changes a number, and its measured effect (text)."""

    choice: str
    effect: str


Row = Callable[[dict[str, Any]], Difference]


def _needs(r: dict[str, Any], *keys: str) -> str | None:
    """The effect text when one of the sections ``keys`` of ``r`` was not computed."""
    for k in keys:
        part = r.get(k)
        if isinstance(part, dict) and is_unavailable(part):
            return f"The {k.replace('_', ' ')} section: {part['line']}"
    return None


def _lever(r: dict[str, Any]) -> Difference:
    choice = (
        "Straight lever E–C–D and the leg geometry of model.md §3 (the paper gives no drawing "
        "with the lever's shape)"
    )
    ws = r["workspace"]
    effect = _needs(r, "workspace") or (
        f"Dexterous workspace {ws['max_width_mm']:.0f} mm wide × "
        f"{ws['max_height_mm']:.0f} mm high (x {ws['x_mm'][0]:.0f}..{ws['x_mm'][1]:.0f}, "
        f"y {ws['y_mm'][0]:.0f}..{ws['y_mm'][1]:.0f}, z {ws['z_mm'][0]:.0f}.."
        f"{ws['z_mm'][1]:.0f} mm) against Table 3's 200 × 100 mm."
    )
    return Difference(choice, effect)


def _branches(r: dict[str, Any]) -> Difference:
    q = r["home"].get("q_a_deg")
    effect = _needs(r, "home") or (
        f"Fixes θ1 = {q[0]:.3f}° and θ4 = {q[1]:.3f}° at home and which side of the lower arm "
        "plane F lies; the other branches give another workspace (not computed here)."
    )
    return Difference("Branches: upper elbow outward, lower elbow down (θ6 ∈ (0, π))", effect)


def _criterion(r: dict[str, Any]) -> Difference:
    ws, home = r["workspace"], r["home"]
    if _needs(r, "workspace"):
        return Difference(
            f"Criterion `paper` with σ_min = {r['settings']['min_isotropy']:g}",
            str(_needs(r, "workspace")),
        )
    o = ws["orientations"]
    choice = (
        f"Criterion `paper` with σ_min = {r['settings']['min_isotropy']:g} at every one of the "
        f"{o['samples']} orientation samples ({o['scheme']} scheme)"
    )
    effect = (
        "The workspace is not a solid: nodes where a sample passes close to a parallel "
        "singularity drop out. "
    )
    s = home.get("samples_paper_box", {}) if not is_unavailable(home) else {}
    if s.get("min_isotropy") is not None:
        angles = ", ".join(f"{a:.0f}" for a in s["min_isotropy_at_deg"])
        effect += (
            f"Even the home position fails: min σ_i over its samples is "
            f"{s['min_isotropy']:.2e} at θ = ({angles})°."
        )
    else:
        effect += "The home position is reachable in none of the box's samples."
    return Difference(choice, effect)


def _strict(r: dict[str, Any]) -> Difference:
    choice = "`strict` vs `paper` (model.md §7): det G_u^A keeps its home sign"
    missing = _needs(r, "strict", "home")
    if missing:
        return Difference(choice, missing)
    st, home = r["strict"]["largest_box_at_home"], r["home"]["samples_paper_box"]
    dets = (
        f"{home['det_min']:.2f} .. {home['det_max']:.2f}"
        if home.get("det_min") is not None
        else "none reachable"
    )
    return Difference(
        choice,
        f"With the full ±45°/±45°/±90° box `strict` gives {r['strict']['full_box']['nodes']} "
        f"nodes (det changes sign over the samples at home: {dets}). The largest "
        f"singularity-free box at home is s = {st['scale']:.3f} of it "
        f"(±{st['tilt_deg']:.1f}° tilt, ±{st['twist_deg']:.1f}° twist); tilt alone "
        f"±{st['tilt_only_deg']:.1f}°, twist alone ±{st['twist_only_deg']:.1f}°; on that "
        f"box `strict` gives {r['strict']['largest_box_workspace']['nodes']} nodes.",
    )


def _sampling(r: dict[str, Any]) -> Difference:
    if _needs(r, "workspace"):
        return Difference("Orientation sampling", str(_needs(r, "workspace")))
    ws, sens = r["workspace"], r["sensitivity"]
    o = ws["orientations"]
    choice = (
        f"Orientation sampling {o['n_tilt']} × {o['n_tilt']} × {o['n_twist']} "
        f"({o['scheme']}, {o['samples']} samples)"
    )
    if is_unavailable(sens):
        return Difference(choice, str(_needs(r, "sensitivity")))
    if "orientation_sampling_5x5x9" not in sens:
        return Difference(choice, "Not measured in --quick mode.")
    return Difference(
        choice,
        f"With 5 × 5 × 9 samples: {sens['orientation_sampling_5x5x9']['nodes']} nodes "
        f"instead of {ws['nodes']}.",
    )


def _min_isotropy(r: dict[str, Any]) -> Difference:
    choice = f"σ_min = {r['settings']['min_isotropy']:g}"
    sens = r["sensitivity"]
    if is_unavailable(sens):
        return Difference(choice, str(_needs(r, "sensitivity")))
    if "min_isotropy_0" not in sens:
        return Difference(choice, "Not measured in --quick mode.")
    s0 = sens["min_isotropy_0"]
    return Difference(
        choice,
        f"With σ_min = 0 (reach and no serial singularity only): {s0['nodes']} nodes, "
        f"{s0['max_width_mm']:.0f} × {s0['max_height_mm']:.0f} mm.",
    )


def _grid(r: dict[str, Any]) -> Difference:
    ws = r["workspace"]
    return Difference(
        "Grid step and box (model.md §7: 10 mm, x, y ±200 mm, z 0..320 mm)",
        _needs(r, "workspace")
        or f"Step {r['settings']['step_m'] * 1e3:.0f} mm here; V = nodes × step³ = "
        f"{ws['volume_m3']:.2e} m³.",
    )


def _nominal_length(r: dict[str, Any]) -> Difference:
    g = r["workspace"].get("global_indices", {})
    return Difference(
        "Nominal length l_NL = 150 mm in S (eq 38)",
        _needs(r, "workspace")
        or f"Scales the rotational rows: Σ_i = {g['isotropy']:.4f}, "
        f"Σ_F = {g['force_ratio_m']:.3f} m.",
    )


def _fk(r: dict[str, Any]) -> Difference:
    sens = r["sensitivity"]
    trip = None if is_unavailable(sens) else sens.get("fk_ik_round_trip_max_m")
    return Difference(
        "FK with the θ5 sensors: of the 2³ candidate combinations keep the best plate fit, "
        'not the paper\'s "outer one"',
        f"No workspace or sizing number depends on it; FK∘IK over the workspace returns the "
        f"position to {trip:.1e} m."
        if trip is not None
        else "No workspace or sizing number depends on it.",
    )


def _sizing(r: dict[str, Any]) -> Difference:
    choice = "Sizing: maximised over the dexterous nodes at θ = 0, zero masses (model.md §9)"
    missing = _needs(r, "sizing", "workspace")
    if missing:
        return Difference(choice, missing)
    sz, t4, every = r["sizing"]["nominal"], PAPER_TABLE_4, r["sizing"]["all"]["both"]
    edge = {
        True: "Every maximum sits at the workspace's edge",
        False: "Not every maximum sits at the workspace's edge",
        None: "The workspace is empty",
    }[sz.get("at_edge")]
    ours = ", ".join(
        f"{c} {sz[c]['upper_Nm']:.2f} / {sz[c]['lower_Nm']:.2f}" for c in ("force", "moment")
    )
    paper = ", ".join(f"{t4[c][0]} / {t4[c][1]}" for c in ("force", "moment", "both"))
    return Difference(
        choice,
        f"{ours}, both {sz['both']['upper_Nm']:.2f} / {sz['both']['lower_Nm']:.2f} N·m "
        f"(upper / lower) against Table 4's {paper}. {edge}; over all "
        f"{r['workspace']['orientations']['samples']} orientation samples they are "
        f"{every['upper_Nm']:.0f} / {every['lower_Nm']:.0f} N·m (both).",
    )


def _fixed_rows() -> list[Difference]:
    return [
        Difference(
            "Normalisation sample of the composite index (eq 43-45)",
            "Not used here: the report analyses the given design; it is not re-optimised (see "
            "`parahaptic optimize`).",
        ),
        Difference(
            "Leg 1 on +x, legs at 0°, 120°, 240°",
            "Orientation of the figures only; every number is invariant under the 120° symmetry.",
        ),
    ]


def _reading_rows(r: dict[str, Any]) -> list[Difference]:
    """The reading of eq (36) and the lower-motor force row, as differences."""
    rd = r.get("reading")
    if not rd or is_unavailable(rd):
        return []
    c = rd["rows"][rd["closest"]]
    items = [
        Difference(
            "Reading of eq (36): how the orientation box is sampled and which σ_min (the paper "
            "says neither)",
            f"The row closest to Tables 3-4 is {c['scheme']}, σ_min = {c['min_isotropy']:g}: "
            f"{c['max_width_mm']:.0f} × {c['max_height_mm']:.0f} mm, z {c['z_mm'][0]:.0f}.."
            f"{c['z_mm'][1]:.0f} mm (see the reading study).",
        )
    ]
    lm = rd.get("lower_motor")
    if lm:
        items.append(Difference("Table 4's lower-motor force row (paper 12.03 N·m)", _lower(lm)))
    return items


def _lower(lm: dict[str, Any]) -> str:
    n, t4 = lm["nominal"], PAPER_TABLE_4
    masses = ", ".join(
        f"{lm[k]['force'][0]:.2f} / {lm[k]['force'][1]:.2f}"
        for k in ("mass_0.3kg", "mass_1kg", "mass_2kg")
    )
    return (
        f"Not found. Under the paper-matching reading ours is {n['force'][1]:.2f} N·m (upper "
        f"{n['force'][0]:.2f}). Candidates, force row upper / lower: gravity of eq 51 with a "
        f"plate of 0.3 / 1 / 2 kg (links 1/10 of it) {masses}; force bounded per component "
        f"(L∞ box, not the ball of eq 48) {lm['force_box']['force'][0]:.2f} / "
        f"{lm['force_box']['force'][1]:.2f}; the maximum over all orientation samples "
        f"{lm['all_samples']['force'][0]:.1f} / {lm['all_samples']['force'][1]:.1f}; a 2:1 "
        f"bevel stage (Fig 5) on the lower motors doubles the lower row: force "
        f"{lm['bevel_x2']['force'][1]:.2f} but moment {lm['bevel_x2']['moment'][1]:.2f} "
        f"against Table 4's {t4['moment'][1]}. None brings the lower force near 12 N·m while "
        "keeping the upper force and the lower moment rows near the paper's."
    )


#: The rows before the reading study's, in the order shown.
ROWS: tuple[Row, ...] = (
    _lever,
    _branches,
    _criterion,
    _strict,
    _sampling,
    _min_isotropy,
    _grid,
    _nominal_length,
    _fk,
    _sizing,
)


def differences(r: dict[str, Any]) -> list[Difference]:
    """Each choice of model.md that changes a number, with the measured difference, from the
    results document ``r``; one row for an empty dexterous workspace."""
    if "empty_workspace" in r:
        return [Difference("Dexterous workspace", EMPTY_WORKSPACE_NOTE)]
    return [row(r) for row in ROWS] + _reading_rows(r) + _fixed_rows()
