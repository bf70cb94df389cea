"""The reproduction report: the paper's §III-V analysis of a design, side by side with the paper.

:func:`build_report` writes into ``out``:

- ``report.html``: self-contained (PNG figures embedded as base64, plotly.js inline), opens
  offline;
- ``results.json``: every number shown in the report (SI, with mm/deg copies where shown so);
- the figures as PNG: ``design.png``, ``fig10a_workspace.png``, ``fig10_maps.png``,
  ``fig9_gosselin_maps.png``, ``fig9_gosselin_workspace.png``, ``table4_sizing.png``.

References: the paper's Tables 2-4, Figs 9-10, eq (35)-(51); model.md §7, §9.
"""

from __future__ import annotations

import base64
import html
import io
import json
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from . import HOME, Design, Device
from .sizing import PAPER_TABLE_4, ActuatorSizing, size_actuators
from .workspace import (
    DexterousWorkspace,
    OrientationBox,
    dexterous_workspace,
    index_map,
    largest_orientation_box,
)

#: Table 3 of the paper: max width, max height (m), rotation box (deg), payload.
PAPER_TABLE_3 = {
    "max_width_m": 0.200,
    "max_height_m": 0.100,
    "tilt_deg": 45.0,
    "twist_deg": 90.0,
    "force_N": 20.0,
    "moment_Nm": 1.0,
}
#: Azimuths (rad) of the Gosselin-type variant's singular planes (contain z and r_m, model.md §3).
SINGULAR_AZIMUTHS = (0.0, 2 * math.pi / 3, 4 * math.pi / 3)


@dataclass
class ReportSettings:
    """Settings of :func:`build_report`. ``quick`` coarsens the index maps (10 mm instead of
    5 mm) and skips the sensitivity runs (finer orientation sampling)."""

    step: float = 0.01
    map_step: float = 0.005
    map_z: float = 0.15
    quick: bool = False
    progress: bool = True

    def __post_init__(self) -> None:
        if not (math.isfinite(self.step) and self.step > 0):
            raise ValueError(f"step must be a finite length > 0 m, got {self.step}")
        if self.quick:
            self.map_step = max(self.map_step, 0.01)


@dataclass
class Report:
    """What :func:`build_report` produced: the output paths, the results dict and timings."""

    out: Path
    html: Path
    json: Path
    figures: dict[str, Path]
    results: dict[str, Any]
    seconds: float
    timings: dict[str, float] = field(default_factory=dict)


def _png(fig) -> bytes:
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    plt.close(fig)
    return buf.getvalue()


def _ws_summary(ws: DexterousWorkspace) -> dict[str, Any]:
    e = ws.extent
    g = ws.global_indices
    return {
        "criterion": ws.criterion,
        "step_m": ws.step,
        "box_m": ws.box,
        "orientations": {
            "tilt_deg": math.degrees(ws.orientations.tilt),
            "twist_deg": math.degrees(ws.orientations.twist),
            "n_tilt": ws.orientations.n_tilt,
            "n_twist": ws.orientations.n_twist,
        },
        "nodes": int(len(ws.points)),
        "volume_m3": ws.volume,
        "x_mm": [v * 1e3 for v in e.x],
        "y_mm": [v * 1e3 for v in e.y],
        "z_mm": [v * 1e3 for v in e.z],
        "max_width_mm": e.max_width * 1e3,
        "max_height_mm": e.max_height * 1e3,
        "touches_box": ws.touches_box,
        "global_indices": {
            "isotropy": g.isotropy,
            "isotropy_t": g.isotropy_t,
            "isotropy_r": g.isotropy_r,
            "force_ratio_m": g.force_ratio,
            "force_ratio_t_m": g.force_ratio_t,
            "force_ratio_r": g.force_ratio_r,
        },
    }


def _sizing_summary(s: ActuatorSizing) -> dict[str, Any]:
    out: dict[str, Any] = {"over": s.over, "poses": s.poses, "skipped": s.skipped}
    for c in s.cases():
        out[c.payload] = {
            "upper_Nm": c.upper.torque,
            "lower_Nm": c.lower.torque,
            "upper_pose": _pose_dict(c.upper.pose),
            "lower_pose": _pose_dict(c.lower.pose),
            "upper_leg": c.upper.leg,
            "lower_leg": c.lower.leg,
        }
    return out


def _pose_dict(pose) -> dict[str, list[float]]:
    p = np.asarray(pose, dtype=float)
    return {"position_mm": list(p[:3] * 1e3), "angles_deg": list(np.degrees(p[3:]))}


def _home(device: Device) -> dict[str, Any]:
    ik = device.ik(HOME)
    ev = device.evaluate(HOME)
    ix = ev.indices
    return {
        "reachable": bool(ik.reachable),
        "q_a_deg": list(np.degrees(ik.q_a)),
        "leg1_passive_deg": list(np.degrees(ik.passive[0])),
        "det_g_u_a": float(ev.det),
        "isotropy": float(ix.isotropy),
        "isotropy_t": float(ix.isotropy_t),
        "isotropy_r": float(ix.isotropy_r),
        "force_ratio_m": float(ix.force_ratio),
        "force_ratio_t_m": float(ix.force_ratio_t),
        "force_ratio_r": float(ix.force_ratio_r),
    }


def _home_samples(device: Device, box: OrientationBox) -> dict[str, Any]:
    """Why the home position is (not) dexterous: σ_i and det over the box's samples."""
    s = box.samples()
    poses = np.column_stack([np.zeros((len(s), 2)), np.full(len(s), HOME[2]), s])
    ev = device.evaluate(poses)
    iso = ev.indices.isotropy
    k = int(np.nanargmin(iso))
    return {
        "min_isotropy": float(np.nanmin(iso)),
        "min_isotropy_at_deg": list(np.degrees(s[k])),
        "det_min": float(np.nanmin(ev.det)),
        "det_max": float(np.nanmax(ev.det)),
        "det_sign_changes": bool(np.nanmin(ev.det) < 0 < np.nanmax(ev.det)),
    }


def _slice(points: np.ndarray, z: float, step: float) -> np.ndarray:
    if len(points) == 0:
        return points
    return points[np.abs(points[:, 2] - z) < 0.25 * step]


def build_report(
    out: str | Path,
    design: Design | None = None,
    lower_motor: str = "vertical",
    name: str | None = None,
    settings: ReportSettings | None = None,
) -> Report:
    """Analyse ``design`` (default Table 2) and write the report into ``out`` (see module doc)."""
    from . import plots

    settings = settings or ReportSettings()
    design = design or Design.paper()
    name = name or ("Table 2 (paper optimum)" if design == Design.paper() else "custom design")
    other = "horizontal" if lower_motor == "vertical" else "vertical"
    device = Device(design, lower_motor)
    variant = Device(design, other)
    gosselin = variant if other == "horizontal" else device
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()
    timings: dict[str, float] = {}
    figures: dict[str, Path] = {}
    pngs: dict[str, bytes] = {}
    results: dict[str, Any] = {
        "design": {"name": name, "lower_motor": lower_motor},
        "settings": {
            "step_m": settings.step,
            "map_step_m": settings.map_step,
            "map_z_m": settings.map_z,
            "quick": settings.quick,
        },
        "paper": {"table3": PAPER_TABLE_3, "table4_Nm": PAPER_TABLE_4},
    }
    d = design.to_dict()
    results["design"]["parameters_m"] = {**d, "l2": design.l2}
    results["design"]["parameters_mm"] = {k: v * 1e3 for k, v in {**d, "l2": design.l2}.items()}

    steps = [
        "home",
        "workspace",
        "variant workspace",
        "strict",
        "index maps",
        "sizing",
        "sensitivity",
        "figures",
        "html",
    ]
    bar = tqdm(total=len(steps), desc="report", disable=not settings.progress, unit="step")

    def done(step: str, t0: float) -> None:
        timings[step] = time.perf_counter() - t0
        bar.set_postfix_str(f"{step} {timings[step]:.1f} s")
        bar.update(1)

    t0 = time.perf_counter()
    results["home"] = _home(device)
    results["home"]["samples_paper_box"] = _home_samples(device, OrientationBox())
    done("home", t0)

    t0 = time.perf_counter()
    ws = dexterous_workspace(device, step=settings.step)
    timings["dexterous_workspace_s"] = time.perf_counter() - t0
    results["workspace"] = _ws_summary(ws)
    results["workspace"]["seconds"] = timings["dexterous_workspace_s"]
    results["workspace"]["home_dexterous"] = bool(
        len(ws.points) and np.any(np.all(np.abs(ws.points - np.array(HOME[:3])) < 1e-9, axis=1))
    )
    done("workspace", t0)

    t0 = time.perf_counter()
    ws_v = dexterous_workspace(variant, step=settings.step)
    results["variant_workspace"] = _ws_summary(ws_v)
    results["variant_workspace"]["lower_motor"] = other
    done("variant workspace", t0)

    t0 = time.perf_counter()
    strict_full = dexterous_workspace(device, step=settings.step, criterion="strict")
    limit = largest_orientation_box(device, position=HOME[:3])
    limit_fine = largest_orientation_box(
        device, position=HOME[:3], base=OrientationBox(n_tilt=5, n_twist=9)
    )
    results["strict"] = {
        "full_box": _ws_summary(strict_full),
        "largest_box_at_home": {
            "criterion": limit.criterion,
            "scale": limit.scale,
            "tilt_deg": math.degrees(limit.box.tilt),
            "twist_deg": math.degrees(limit.box.twist),
            "tilt_only_deg": math.degrees(limit.tilt),
            "twist_only_deg": math.degrees(limit.twist),
            "sampling": [limit.base.n_tilt, limit.base.n_tilt, limit.base.n_twist],
            "fine_sampling": [5, 5, 9],
            "fine_scale": limit_fine.scale,
            "fine_tilt_only_deg": math.degrees(limit_fine.tilt),
            "fine_twist_only_deg": math.degrees(limit_fine.twist),
        },
    }
    strict_box = limit.box if limit.scale > 0 else OrientationBox(0.0, 0.0, 1, 1)
    ws_strict = dexterous_workspace(
        device, step=settings.step, criterion="strict", orientations=strict_box
    )
    results["strict"]["largest_box_workspace"] = _ws_summary(ws_strict)
    done("strict", t0)

    t0 = time.perf_counter()
    half = 0.15
    ext = ((-half, half), (-half, half))
    maps = index_map(device, z=settings.map_z, step=settings.map_step, extent=ext)
    maps_v = index_map(variant, z=settings.map_z, step=settings.map_step, extent=ext)
    gos_maps = maps_v if variant is gosselin else maps

    def map_stats(m: dict[str, np.ndarray]) -> dict[str, Any]:
        o: dict[str, Any] = {"reachable_points": int(np.ma.count(m["isotropy"]))}
        for k in ("isotropy", "isotropy_t", "isotropy_r", "force_ratio_t", "force_ratio_r"):
            v = np.ma.masked_invalid(m[k]).compressed()
            o[k] = {"min": float(v.min()), "max": float(v.max()), "median": float(np.median(v))}
        # value at the centre of the plane
        ci, cj = np.argmin(np.abs(m["y"])), np.argmin(np.abs(m["x"]))
        o["centre"] = {k: float(np.ma.filled(m[k][ci, cj], np.nan)) for k in
                       ("isotropy_t", "isotropy_r", "force_ratio_t", "force_ratio_r")}
        return o

    results["index_maps"] = {"z_m": settings.map_z, "step_m": settings.map_step,
                             lower_motor: map_stats(maps), other: map_stats(maps_v)}
    # The Gosselin variant's singular planes: isotropy on the traces vs off them.
    g_iso = np.ma.masked_invalid(gos_maps["isotropy"])
    X, Y = np.meshgrid(gos_maps["x"], gos_maps["y"])
    az = np.arctan2(Y, X)
    dist = np.min(
        [np.abs(np.sin(az - a)) * np.hypot(X, Y) for a in SINGULAR_AZIMUTHS], axis=0
    )
    # on the planes: evaluated on the rays ±r_m themselves (not on the map's grid)
    radii = np.linspace(-0.14, 0.14, 57)
    rays = np.array([(r * math.cos(a), r * math.sin(a), settings.map_z, 0.0, 0.0, 0.0)
                     for a in SINGULAR_AZIMUTHS for r in radii])
    on = np.ma.masked_invalid(gosselin.indices(rays).isotropy).compressed()
    off = g_iso[dist > 0.03].compressed()
    results["gosselin_singular_planes"] = {
        "azimuths_deg": [0.0, 120.0, 240.0],
        "isotropy_on_planes_max": float(on.max()) if on.size else None,
        "isotropy_off_planes_median": float(np.median(off)) if off.size else None,
    }
    done("index maps", t0)

    t0 = time.perf_counter()
    sizing = {
        "nominal": size_actuators(device, ws, over="nominal"),
        "all": size_actuators(device, ws, over="all"),
    }
    results["sizing"] = {k: _sizing_summary(v) for k, v in sizing.items()}
    home_ws = DexterousWorkspace(
        points=np.array([HOME[:3]]), nodes=np.zeros((1, 3), int), local=ws.local,
        volume=0.0, global_indices=ws.global_indices, grid_shape=(1, 1, 1), touches_box=False,
        step=settings.step, box=ws.box, orientations=ws.orientations, criterion=ws.criterion,
    )
    sizing["home"] = size_actuators(device, home_ws, over="nominal")
    results["sizing"]["home"] = _sizing_summary(sizing["home"])
    # Over the part of the workspace inside Table 3's box (200 mm wide, 100 mm high at 150 mm).
    inside = (np.abs(ws.points[:, 0]) <= 0.1 + 1e-9) & (np.abs(ws.points[:, 1]) <= 0.1 + 1e-9)
    inside &= np.abs(ws.points[:, 2] - 0.15) <= 0.05 + 1e-9
    if inside.any():
        t3_ws = DexterousWorkspace(
            points=ws.points[inside], nodes=ws.nodes[inside], local=ws.local, volume=0.0,
            global_indices=ws.global_indices, grid_shape=ws.grid_shape, touches_box=False,
            step=ws.step, box=ws.box, orientations=ws.orientations, criterion=ws.criterion,
        )
        sizing["table3_box"] = size_actuators(device, t3_ws, over="nominal")
        results["sizing"]["table3_box"] = _sizing_summary(sizing["table3_box"])
    done("sizing", t0)

    t0 = time.perf_counter()
    sens: dict[str, Any] = {}
    if not settings.quick:
        fine = dexterous_workspace(
            device, step=settings.step, orientations=OrientationBox(n_tilt=5, n_twist=9)
        )
        sens["orientation_sampling_5x5x9"] = _ws_summary(fine)
        loose = dexterous_workspace(device, step=settings.step, min_isotropy=0.0)
        sens["min_isotropy_0"] = _ws_summary(loose)
        # FK∘IK round trip over the workspace at the nominal orientation (the FK rule's check).
        poses = np.column_stack([ws.points, np.zeros((len(ws.points), 3))])
        ik = device.ik(poses)
        fk = device.fk(ik.q_a, ik.theta5)
        err = np.linalg.norm(fk.pose[:, :3] - poses[:, :3], axis=1)
        sens["fk_ik_round_trip_max_m"] = float(np.nanmax(err)) if len(err) else None
        sens["fk_residual_max_m"] = float(np.nanmax(fk.residual)) if len(err) else None
    results["sensitivity"] = sens
    done("sensitivity", t0)

    t0 = time.perf_counter()
    home_pts = device.leg_points(HOME)
    tilted = (0.03, -0.02, 0.16, math.radians(15), math.radians(-10), math.radians(30))
    tilted_pts = device.leg_points(tilted)
    pngs["design"] = _png(plots.design_figure(home_pts, {**d, "l2": design.l2},
                                              f"{name}: mechanism at home (0, 0, 150 mm)"))
    pngs["fig10a_workspace"] = _png(plots.workspace_figure(
        ws.points, ws.local.isotropy,
        f"Fig 10(a): dexterous workspace, {lower_motor} lower motors "
        f"({len(ws.points)} nodes, V = {ws.volume * 1e6:.0f} cm³)"))
    z_slice = _slice(ws.points, settings.map_z, settings.step)
    pngs["fig10_maps"] = _png(plots.index_maps_figure(
        maps, f"Fig 10(b)-(e): indices at z = {settings.map_z * 1e3:.0f} mm, θ = 0 "
        f"({lower_motor} lower motors)", slice_points=z_slice))
    pngs["fig9_gosselin_maps"] = _png(plots.index_maps_figure(
        gos_maps, f"Fig 9: Gosselin-type variant (horizontal lower motors) at z = "
        f"{settings.map_z * 1e3:.0f} mm, θ = 0; dashed: singular planes",
        slice_points=_slice((ws_v if variant is gosselin else ws).points, settings.map_z,
                            settings.step),
        singular_azimuths=SINGULAR_AZIMUTHS, letters="abcd"))
    gws = ws_v if variant is gosselin else ws
    pngs["fig9_gosselin_workspace"] = _png(plots.workspace_figure(
        gws.points, gws.local.isotropy,
        f"Gosselin-type variant: dexterous workspace ({len(gws.points)} nodes)"))
    computed = {"ours, nominal θ": sizing["nominal"].table()}
    if "table3_box" in sizing:
        computed["ours, inside Table 3 box"] = sizing["table3_box"].table()
    computed["ours, at home"] = sizing["home"].table()
    pngs["table4_sizing"] = _png(plots.sizing_figure(computed, PAPER_TABLE_4))
    for k, data in pngs.items():
        path = out / f"{k}.png"
        path.write_bytes(data)
        figures[k] = path
    plotly_html = plots.mechanism_3d_html(
        [("home", home_pts), ("tilted pose", tilted_pts)], ws.points, ws.local.isotropy,
        "mechanism (links A–E–C, E–D, B–F–D per leg; plate) and dexterous workspace",
    )
    done("figures", t0)

    t0 = time.perf_counter()
    results["differences"] = differences(results)
    timings["total_before_html_s"] = time.perf_counter() - t_start
    results["timings_s"] = timings
    html_text = render_html(results, pngs, plotly_html)
    html_path = out / "report.html"
    html_path.write_text(html_text, encoding="utf-8")
    done("html", t0)
    bar.close()
    seconds = time.perf_counter() - t_start
    results["timings_s"]["total_s"] = seconds
    json_path = out / "results.json"
    json_path.write_text(json.dumps(_jsonable(results), indent=2, allow_nan=False))
    return Report(out, html_path, json_path, figures, results, seconds, timings)


def _jsonable(x: Any) -> Any:
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, (np.floating, float)):
        v = float(x)
        return v if math.isfinite(v) else None
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    if hasattr(x, "__dataclass_fields__"):
        return _jsonable(asdict(x))
    if hasattr(x, "to_dict"):  # the core's frozen settings classes
        return _jsonable(x.to_dict())
    return x


def differences(r: dict[str, Any]) -> list[dict[str, str]]:
    """Each choice of model.md that changes a number, with the measured difference."""
    ws, sz = r["workspace"], r["sizing"]["nominal"]
    st = r["strict"]["largest_box_at_home"]
    home = r["home"]["samples_paper_box"]
    sens = r.get("sensitivity", {})
    t4 = PAPER_TABLE_4
    items = [
        {
            "choice": "Straight lever E–C–D and the leg geometry of model.md §3 (the paper gives "
            "no drawing with the lever's shape)",
            "effect": f"Dexterous workspace {ws['max_width_mm']:.0f} mm wide × "
            f"{ws['max_height_mm']:.0f} mm high (x {ws['x_mm'][0]:.0f}..{ws['x_mm'][1]:.0f}, "
            f"y {ws['y_mm'][0]:.0f}..{ws['y_mm'][1]:.0f}, z {ws['z_mm'][0]:.0f}.."
            f"{ws['z_mm'][1]:.0f} mm) against Table 3's 200 × 100 mm.",
        },
        {
            "choice": "Branches: upper elbow outward, lower elbow down (θ6 ∈ (0, π))",
            "effect": "Fixes θ1 = 14.977° and θ4 = 0 at home and which side of the lower arm "
            "plane F lies; the other branches give another workspace (not computed here).",
        },
        {
            "choice": "Criterion `paper` with σ_min = 1e-3 at every one of the 3 × 3 × 5 "
            "orientation samples (corners included)",
            "effect": f"The workspace is not a solid: nodes where a sample passes close to a "
            f"parallel singularity drop out. Even the home position fails: min σ_i over its "
            f"samples is {home['min_isotropy']:.2e} at θ = "
            f"({', '.join(f'{a:.0f}' for a in home['min_isotropy_at_deg'])})°.",
        },
        {
            "choice": "`strict` vs `paper` (model.md §7): det G_u^A keeps its home sign",
            "effect": f"With the full ±45°/±45°/±90° box `strict` gives "
            f"{r['strict']['full_box']['nodes']} nodes (det changes sign over the samples "
            f"at home: {home['det_min']:.2f} .. {home['det_max']:.2f}). The largest "
            f"singularity-free box at home is s = {st['scale']:.3f} of it "
            f"(±{st['tilt_deg']:.1f}° tilt, ±{st['twist_deg']:.1f}° twist); tilt alone "
            f"±{st['tilt_only_deg']:.1f}°, twist alone ±{st['twist_only_deg']:.1f}°; on that "
            f"box `strict` gives {r['strict']['largest_box_workspace']['nodes']} nodes.",
        },
        {
            "choice": "Orientation sampling 3 × 3 × 5 (45 samples)",
            "effect": (
                f"With 5 × 5 × 9 samples: {sens['orientation_sampling_5x5x9']['nodes']} nodes "
                f"instead of {ws['nodes']}."
                if "orientation_sampling_5x5x9" in sens
                else "Not measured in --quick mode."
            ),
        },
        {
            "choice": "σ_min = 1e-3",
            "effect": (
                f"With σ_min = 0 (reach and no serial singularity only): "
                f"{sens['min_isotropy_0']['nodes']} nodes, "
                f"{sens['min_isotropy_0']['max_width_mm']:.0f} × "
                f"{sens['min_isotropy_0']['max_height_mm']:.0f} mm."
                if "min_isotropy_0" in sens
                else "Not measured in --quick mode."
            ),
        },
        {
            "choice": "Grid step and box (model.md §7: 10 mm, x, y ±200 mm, z 0..320 mm)",
            "effect": f"Step {r['settings']['step_m'] * 1e3:.0f} mm here; V = nodes × step³ = "
            f"{ws['volume_m3']:.2e} m³.",
        },
        {
            "choice": "Nominal length l_NL = 150 mm in S (eq 38)",
            "effect": f"Scales the rotational rows: Σ_i = {ws['global_indices']['isotropy']:.4f},"
            f" Σ_F = {ws['global_indices']['force_ratio_m']:.3f} m.",
        },
        {
            "choice": "FK with the θ5 sensors: of the 2³ candidate combinations keep the best "
            "plate fit, not the paper's \"outer one\"",
            "effect": (
                f"No workspace or sizing number depends on it; FK∘IK over the workspace returns "
                f"the position to {sens['fk_ik_round_trip_max_m']:.1e} m."
                if sens.get("fk_ik_round_trip_max_m") is not None
                else "No workspace or sizing number depends on it."
            ),
        },
        {
            "choice": "Sizing: maximised over the dexterous nodes at θ = 0, zero masses "
            "(model.md §9)",
            "effect": "force {:.2f} / {:.2f}, moment {:.2f} / {:.2f}, both {:.2f} / {:.2f} N·m "
            "(upper / lower) against Table 4's {} / {}, {} / {}, {} / {}. The maxima sit at the "
            "workspace's edge; over all 45 samples they are {:.0f} / {:.0f} N·m (both).".format(
                sz["force"]["upper_Nm"], sz["force"]["lower_Nm"], sz["moment"]["upper_Nm"],
                sz["moment"]["lower_Nm"], sz["both"]["upper_Nm"], sz["both"]["lower_Nm"],
                *t4["force"], *t4["moment"], *t4["both"],
                r["sizing"]["all"]["both"]["upper_Nm"], r["sizing"]["all"]["both"]["lower_Nm"],
            ),
        },
        {
            "choice": "Normalisation sample of the composite index (eq 43-45)",
            "effect": "Not used here: the report analyses the given design; it is not "
            "re-optimised (see `parahaptic optimize`).",
        },
        {
            "choice": "Leg 1 on +x, legs at 0°, 120°, 240°",
            "effect": "Orientation of the figures only; every number is invariant under the "
            "120° symmetry.",
        },
    ]
    return items


def _table(rows: list[list[Any]], header: list[str]) -> str:
    h = "".join(f"<th>{html.escape(str(c))}</th>" for c in header)
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in row) + "</tr>" for row in rows
    )
    return f"<table><thead><tr>{h}</tr></thead><tbody>{body}</tbody></table>"


def _img(pngs: dict[str, bytes], key: str, alt: str) -> str:
    b64 = base64.b64encode(pngs[key]).decode("ascii")
    return f'<figure><img alt="{html.escape(alt)}" src="data:image/png;base64,{b64}"/>' \
           f"<figcaption>{html.escape(alt)}</figcaption></figure>"


def _f(v: Any, fmt: str = ".3g") -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "—"
    return format(v, fmt)


def render_html(r: dict[str, Any], pngs: dict[str, bytes], plotly_html: str) -> str:
    """The self-contained HTML page of the report."""
    ws, wv = r["workspace"], r["variant_workspace"]
    pm = r["design"]["parameters_mm"]
    paper_t2 = {"l1": 89.3, "l2": 160.7, "l3": 133.5, "l4": 55.1, "l5": 98.0, "r_t": 37.7,
                "r_b2": 50.0, "h_b": 50.0, "r_b1": 50.0, "l12": 250.0}
    design_rows = [[k, _f(pm[k], ".1f"), _f(paper_t2.get(k), ".1f")] for k in
                   ("l1", "l2", "l3", "l4", "l5", "r_t", "r_b2", "h_b", "r_b1", "l12")]
    t3 = r["paper"]["table3"]
    st = r["strict"]["largest_box_at_home"]
    t3_rows = [
        ["max width (mm)", _f(ws["max_width_mm"], ".0f"), _f(t3["max_width_m"] * 1e3, ".0f")],
        ["max height (mm)", _f(ws["max_height_mm"], ".0f"), _f(t3["max_height_m"] * 1e3, ".0f")],
        ["x range (mm)", f"{ws['x_mm'][0]:.0f} .. {ws['x_mm'][1]:.0f}", "—"],
        ["y range (mm)", f"{ws['y_mm'][0]:.0f} .. {ws['y_mm'][1]:.0f}", "—"],
        ["z range (mm)", f"{ws['z_mm'][0]:.0f} .. {ws['z_mm'][1]:.0f}", "(centred at 150)"],
        ["dexterous nodes", ws["nodes"], "—"],
        ["volume V (m³)", _f(ws["volume_m3"], ".3e"), "—"],
        ["rotation box (criterion paper)", "±45° / ±45° / ±90° (3×3×5 samples)",
         "±45° / ±45° / ±90°"],
        ["largest singularity-free box at home (strict)",
         f"±{st['tilt_deg']:.1f}° / ±{st['tilt_deg']:.1f}° / ±{st['twist_deg']:.1f}°", "—"],
        ["payload", "20 N / 1 N·m", "20 N / 1 N·m"],
    ]
    gi_rows = []
    for label, w in ((f"{r['design']['lower_motor']} (proposed)", ws),
                     (f"{wv['lower_motor']} (Gosselin type)" if wv["lower_motor"] == "horizontal"
                      else wv["lower_motor"], wv)):
        g = w["global_indices"]
        gi_rows.append([label, w["nodes"], _f(w["volume_m3"], ".2e"), _f(g["isotropy"], ".4f"),
                        _f(g["isotropy_t"], ".4f"), _f(g["isotropy_r"], ".4f"),
                        _f(g["force_ratio_m"], ".3f"), _f(g["force_ratio_t_m"], ".4f"),
                        _f(g["force_ratio_r"], ".3f")])
    sz = r["sizing"]
    t4 = r["paper"]["table4_Nm"]
    t4_rows = []
    for case in ("force", "moment", "both"):
        for m, motor in ((0, "upper θ1 (T_A1)"), (1, "lower θ4 (T_A2)")):
            key = "upper" if m == 0 else "lower"
            row = [case, motor, _f(t4[case][m], ".2f"), _f(sz["nominal"][case][f"{key}_Nm"], ".2f")]
            row.append(_f(sz["table3_box"][case][f"{key}_Nm"], ".2f") if "table3_box" in sz
                       else "—")
            row.append(_f(sz["home"][case][f"{key}_Nm"], ".2f"))
            row.append(_f(sz["all"][case][f"{key}_Nm"], ".1f"))
            p = sz["nominal"][case][f"{key}_pose"]["position_mm"]
            row.append(f"({p[0]:.0f}, {p[1]:.0f}, {p[2]:.0f}) mm, leg "
                       f"{sz['nominal'][case][f'{key}_leg']}")
            t4_rows.append(row)
    gsp = r["gosselin_singular_planes"]
    diff_rows = [[d["choice"], d["effect"]] for d in r["differences"]]
    home = r["home"]
    timings = r["timings_s"]
    css = (
        "body{font-family:sans-serif;max-width:1150px;margin:auto;padding:1em;color:#222}"
        "table{border-collapse:collapse;margin:0.6em 0}td,th{border:1px solid #bbb;"
        "padding:3px 8px;font-size:0.9em}th{background:#eee}img{max-width:100%}"
        "figure{margin:1em 0}figcaption{font-size:0.85em;color:#555}"
        ".note{background:#fff6dd;padding:0.5em;border-left:4px solid #e0b000}"
    )
    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        "<title>parahaptic reproduction report</title>",
        f"<style>{css}</style></head><body>",
        "<h1>parahaptic: reproduction of Lee, Kim, Yi, Suh — 6-DOF parallel haptic device</h1>",
        f"<p>Design: <b>{html.escape(r['design']['name'])}</b>, "
        f"{html.escape(r['design']['lower_motor'])} lower motors. Grid step "
        f"{r['settings']['step_m'] * 1e3:.0f} mm; index maps every "
        f"{r['settings']['map_step_m'] * 1e3:.0f} mm at z = {r['settings']['map_z_m'] * 1e3:.0f}"
        f" mm. All numbers are in <code>results.json</code>.</p>",
        "<h2>1. Design (Table 2)</h2>",
        _table(design_rows, ["parameter", "this design (mm)", "Table 2 (mm)"]),
        _img(pngs, "design", "The mechanism at the home pose (side and top view)."),
        "<p>Home pose (0, 0, 150 mm, 0, 0, 0): q_A = "
        + ", ".join(f"{q:.4f}°" for q in home["q_a_deg"])
        + f"; det G_u^A = {home['det_g_u_a']:.4f}; σ_i = {home['isotropy']:.6f} "
        f"(translational {home['isotropy_t']:.6f}, rotational {home['isotropy_r']:.6f}); "
        f"σ_F = {home['force_ratio_m']:.6f} m.</p>",
        "<h2>2. Dexterous workspace (Table 3, Fig 10a)</h2>",
        _table(t3_rows, ["", "computed", "Table 3"]),
        _img(pngs, "fig10a_workspace", "Fig 10(a): the dexterous workspace; dashed: Table 3's "
             "200 mm × 100 mm."),
        "<p class='note'>The paper's rotation box is not singularity-free in this model: under "
        f"<code>strict</code> the full box gives {r['strict']['full_box']['nodes']} nodes. The "
        f"largest box at home is s = {st['scale']:.3f} of it (±{st['tilt_deg']:.1f}° tilt, "
        f"±{st['twist_deg']:.1f}° twist; tilt alone ±{st['tilt_only_deg']:.1f}°, twist alone "
        f"±{st['twist_only_deg']:.1f}°; 5×5×9 sampling: s = {st['fine_scale']:.3f}). With that "
        f"box the strict workspace has {r['strict']['largest_box_workspace']['nodes']} nodes "
        f"({r['strict']['largest_box_workspace']['max_width_mm']:.0f} × "
        f"{r['strict']['largest_box_workspace']['max_height_mm']:.0f} mm).</p>",
        "<h2>3. Local indices at z = 150 mm (Fig 10 b–e)</h2>",
        _img(pngs, "fig10_maps", "Fig 10(b)-(e): translational / rotational isotropy and force "
             "transmission ratio at θ = 0; dots: dexterous nodes of this slice."),
        "<h2>4. The Gosselin-type variant (Fig 9)</h2>",
        f"<p>Horizontal lower motors. The isotropy collapses on the three vertical planes through "
        f"z containing r_m (azimuths 0°, 120°, 240°; dashed): at most "
        f"{_f(gsp['isotropy_on_planes_max'], '.2e')} on them, median "
        f"{_f(gsp['isotropy_off_planes_median'], '.3f')} 30 mm or more away.</p>",
        _img(pngs, "fig9_gosselin_maps", "Fig 9: the same maps for the Gosselin-type variant."),
        _img(pngs, "fig9_gosselin_workspace", "The Gosselin-type variant's dexterous workspace."),
        "<h2>5. Global indices (eq 40, 42)</h2>",
        _table(gi_rows, ["lower motors", "nodes", "V (m³)", "Σ_i", "Σ_i,t", "Σ_i,r", "Σ_F (m)",
                         "Σ_F,t (m)", "Σ_F,r"]),
        "<h2>6. Actuator sizing (Table 4, eq 48–51)</h2>",
        _table(t4_rows, ["payload", "motor", "Table 4 (N·m)", "ours: workspace, θ = 0",
                         "ours: inside Table 3 box", "ours: at home", "ours: all 45 samples",
                         "where (θ = 0)"]),
        _img(pngs, "table4_sizing", "Table 4 next to the computed sizing."),
        "<h2>7. Interactive view</h2>",
        "<p>Drag to rotate; click the legend to show the tilted pose.</p>",
        plotly_html,
        "<h2>8. Differences from the paper</h2>",
        _table(diff_rows, ["choice (model.md)", "effect on the numbers"]),
        "<h2>9. Timing</h2>",
        _table([[k, f"{v:.2f}"] for k, v in timings.items()], ["step", "seconds"]),
        "</body></html>",
    ]
    return "\n".join(parts)
