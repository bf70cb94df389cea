"""The report's sections, one function each, each returning a typed section (a dataclass).

Each ``*_section`` function computes one part of the report from the devices (and the parts it
needs) and returns a frozen dataclass: its fields are the numbers (SI, with the mm/deg copies
the page shows, labelled in the field name) and the objects the figures are drawn from;
``to_json()`` gives the section's part of ``results.json``. :func:`.compute.compute_report`
calls them in order and replaces a section that fails with an expected failure by an
:class:`~.failures.Unavailable` (:mod:`.failures`).

References: the paper's Tables 2-4, Figs 9-10, eq (35)-(51); model.md §7, §9.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .. import HOME
from .._core import Design
from ..device import Device, LowerMotor
from ..sizing import ActuatorSizing, SizingSettings, size_actuators, size_actuators_at
from ..workspace import (
    DexterousWorkspace,
    OrientationBox,
    WorkspaceSettings,
    dexterous_workspace,
    index_map,
    largest_orientation_box,
)
from .failures import Unavailable, attempt

#: Azimuths (rad) of the Gosselin-type variant's singular planes (contain z and r_m, model.md §3).
SINGULAR_AZIMUTHS = (0.0, 2 * math.pi / 3, 4 * math.pi / 3)
#: A centre claim passes when the centre value is within this fraction of the map's extreme.
CENTRE_TOLERANCE = 0.05
#: The index maps' extent: x, y in ±MAP_HALF_WIDTH (m).
MAP_HALF_WIDTH = 0.15


# --- shared summaries ----------------------------------------------------------------------


@dataclass(frozen=True)
class OrientationSummary:
    """The orientation box of a workspace: scheme, sample count, half-ranges (deg), grid."""

    scheme: str
    samples: int
    tilt_deg: float
    twist_deg: float
    n_tilt: int
    n_twist: int


@dataclass(frozen=True)
class GlobalIndicesSummary:
    """Σ_i (and its parts) and Σ_F (m; the rotational part dimensionless), eq (40, 42)."""

    isotropy: float
    isotropy_t: float
    isotropy_r: float
    force_ratio_m: float
    force_ratio_t_m: float
    force_ratio_r: float


@dataclass(frozen=True)
class WorkspaceSummary:
    """A dexterous workspace as the report shows it: extent in mm, volume in m³."""

    criterion: str
    step_m: float
    box_m: Any
    orientations: OrientationSummary
    nodes: int
    volume_m3: float
    x_mm: list[float]
    y_mm: list[float]
    z_mm: list[float]
    max_width_mm: float
    max_height_mm: float
    touches_box: bool
    global_indices: GlobalIndicesSummary

    @classmethod
    def of(cls, ws: DexterousWorkspace) -> WorkspaceSummary:
        e, g, o = ws.extent, ws.global_indices, ws.orientations
        return cls(
            criterion=ws.criterion,
            step_m=ws.step,
            box_m=ws.box,
            orientations=OrientationSummary(
                scheme=o.scheme,
                samples=int(len(o.samples())),
                tilt_deg=math.degrees(o.tilt),
                twist_deg=math.degrees(o.twist),
                n_tilt=o.n_tilt,
                n_twist=o.n_twist,
            ),
            nodes=int(len(ws.points)),
            volume_m3=ws.volume,
            x_mm=[v * 1e3 for v in e.x],
            y_mm=[v * 1e3 for v in e.y],
            z_mm=[v * 1e3 for v in e.z],
            max_width_mm=e.max_width * 1e3,
            max_height_mm=e.max_height * 1e3,
            touches_box=ws.touches_box,
            global_indices=GlobalIndicesSummary(
                isotropy=float(g.isotropy),
                isotropy_t=float(g.isotropy_t),
                isotropy_r=float(g.isotropy_r),
                force_ratio_m=float(g.force_ratio),
                force_ratio_t_m=float(g.force_ratio_t),
                force_ratio_r=float(g.force_ratio_r),
            ),
        )

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


def _pose_dict(pose: ArrayLike) -> dict[str, list[float]]:
    p = np.asarray(pose, dtype=float)
    return {"position_mm": list(p[:3] * 1e3), "angles_deg": list(np.degrees(p[3:]))}


# --- 1. home ------------------------------------------------------------------------------


@dataclass(frozen=True)
class HomeSamples:
    """Why the home position is (not) dexterous: σ_i and det G_u^A over the paper's box's
    samples at home. ``reachable_samples`` is 0 when none is reachable (the rest None)."""

    reachable_samples: int
    min_isotropy: float | None
    min_isotropy_at_deg: list[float] | None
    det_min: float | None
    det_max: float | None
    det_sign_changes: bool

    def to_json(self) -> dict[str, Any]:
        d = asdict(self)
        if self.reachable_samples:  # the document names the count only when it is 0
            del d["reachable_samples"]
        return d


@dataclass(frozen=True)
class HomeSection:
    """The home pose (0, 0, 150 mm, 0, 0, 0): motor angles (deg), det G_u^A, local indices."""

    reachable: bool
    q_a_deg: list[float]
    leg1_passive_deg: list[float]
    det_g_u_a: float
    isotropy: float
    isotropy_t: float
    isotropy_r: float
    force_ratio_m: float
    force_ratio_t_m: float
    force_ratio_r: float
    samples_paper_box: HomeSamples

    def to_json(self) -> dict[str, Any]:
        d = asdict(self)
        d["samples_paper_box"] = self.samples_paper_box.to_json()
        return d


def _home_samples(device: Device, box: OrientationBox) -> HomeSamples:
    s = box.samples()
    poses = np.column_stack([np.zeros((len(s), 2)), np.full(len(s), HOME[2]), s])
    ev = device.evaluate(poses)
    iso = ev.indices.isotropy
    finite = np.isfinite(iso)
    if not np.any(finite):  # the home position is reachable in no sampled orientation
        return HomeSamples(0, None, None, None, None, False)
    k = int(np.nanargmin(iso))
    det_min, det_max = float(np.nanmin(ev.det)), float(np.nanmax(ev.det))
    return HomeSamples(
        reachable_samples=int(finite.sum()),
        min_isotropy=float(np.nanmin(iso)),
        min_isotropy_at_deg=list(np.degrees(s[k])),
        det_min=det_min,
        det_max=det_max,
        det_sign_changes=bool(det_min < 0 < det_max),
    )


def home_section(device: Device) -> HomeSection:
    """Section 1's home pose, and its samples over the paper's orientation box."""
    ik = device.ik(HOME)
    ev = device.evaluate(HOME)
    ix = ev.indices
    return HomeSection(
        reachable=bool(ik.reachable),
        q_a_deg=list(np.degrees(ik.q_a)),
        leg1_passive_deg=list(np.degrees(ik.passive[0])),
        det_g_u_a=float(ev.det),
        isotropy=float(ix.isotropy),
        isotropy_t=float(ix.isotropy_t),
        isotropy_r=float(ix.isotropy_r),
        force_ratio_m=float(ix.force_ratio),
        force_ratio_t_m=float(ix.force_ratio_t),
        force_ratio_r=float(ix.force_ratio_r),
        samples_paper_box=_home_samples(device, OrientationBox()),
    )


# --- 2. the dexterous workspace, and the variant's -------------------------------------------


@dataclass(frozen=True)
class WorkspaceSection:
    """Section 2 (and 5): the dexterous workspace under the report's reading of eq (36).
    ``lower_motor`` is set for the variant (the other lower-motor orientation), ``seconds``
    and ``home_dexterous`` for the design's own workspace."""

    workspace: DexterousWorkspace
    summary: WorkspaceSummary
    seconds: float | None = None
    home_dexterous: bool | None = None
    lower_motor: LowerMotor | None = None

    @property
    def empty(self) -> bool:
        return self.summary.nodes == 0

    def to_json(self) -> dict[str, Any]:
        d = self.summary.to_json()
        if self.lower_motor is not None:
            d["lower_motor"] = self.lower_motor
        else:
            d["seconds"] = self.seconds
            d["home_dexterous"] = self.home_dexterous
        return d


def workspace_section(device: Device, reading: WorkspaceSettings) -> WorkspaceSection:
    """The design's dexterous workspace, timed, and whether the home position is a node."""
    import time

    t0 = time.perf_counter()
    ws = dexterous_workspace(device, settings=reading)
    seconds = time.perf_counter() - t0
    home = bool(
        len(ws.points) and np.any(np.all(np.abs(ws.points - np.array(HOME[:3])) < 1e-9, axis=1))
    )
    return WorkspaceSection(ws, WorkspaceSummary.of(ws), seconds=seconds, home_dexterous=home)


def variant_section(
    variant: Device, lower_motor: LowerMotor, reading: WorkspaceSettings
) -> WorkspaceSection:
    """The variant's dexterous workspace (``lower_motor``: its lower-motor orientation, the
    design's other one)."""
    ws = dexterous_workspace(variant, settings=reading)
    return WorkspaceSection(ws, WorkspaceSummary.of(ws), lower_motor=lower_motor)


# --- the strict criterion ---------------------------------------------------------------------


@dataclass(frozen=True)
class LargestBox:
    """The largest singularity-free orientation box at home (criterion strict): its scale of
    the paper's box, half-ranges (deg), and the same on a finer sampling."""

    criterion: str
    scale: float
    tilt_deg: float
    twist_deg: float
    tilt_only_deg: float
    twist_only_deg: float
    sampling: list[int]
    fine_sampling: list[int]
    fine_scale: float
    fine_tilt_only_deg: float
    fine_twist_only_deg: float


@dataclass(frozen=True)
class StrictSection:
    """`strict` against `paper` (model.md §7): the full box, the largest box at home and the
    strict workspace on that box."""

    full_box: WorkspaceSummary
    largest_box_at_home: LargestBox
    largest_box_workspace: WorkspaceSummary

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


def strict_section(device: Device, step: float) -> StrictSection:
    full = dexterous_workspace(device, step=step, criterion="strict")
    limit = largest_orientation_box(device, position=HOME[:3])
    fine = largest_orientation_box(
        device, position=HOME[:3], base=OrientationBox(n_tilt=5, n_twist=9)
    )
    box = limit.box if limit.scale > 0 else OrientationBox(0.0, 0.0, 1, 1)
    on_box = dexterous_workspace(device, step=step, criterion="strict", orientations=box)
    return StrictSection(
        full_box=WorkspaceSummary.of(full),
        largest_box_at_home=LargestBox(
            criterion=limit.criterion,
            scale=limit.scale,
            tilt_deg=math.degrees(limit.box.tilt),
            twist_deg=math.degrees(limit.box.twist),
            tilt_only_deg=math.degrees(limit.tilt),
            twist_only_deg=math.degrees(limit.twist),
            sampling=[limit.base.n_tilt, limit.base.n_tilt, limit.base.n_twist],
            fine_sampling=[5, 5, 9],
            fine_scale=fine.scale,
            fine_tilt_only_deg=math.degrees(fine.tilt),
            fine_twist_only_deg=math.degrees(fine.twist),
        ),
        largest_box_workspace=WorkspaceSummary.of(on_box),
    )


# --- 3-4. index maps, the Gosselin variant's planes, the paper's claims -----------------------


@dataclass(frozen=True)
class IndexStats:
    min: float | None
    max: float | None
    median: float | None


@dataclass(frozen=True)
class MapStats:
    """One index map's reachable points, per index min / max / median, centre values."""

    reachable_points: int
    isotropy: IndexStats
    isotropy_t: IndexStats
    isotropy_r: IndexStats
    force_ratio_t: IndexStats
    force_ratio_r: IndexStats
    centre: dict[str, float]

    @classmethod
    def of(cls, m: dict[str, Any]) -> MapStats:
        stats = {}
        for k in ("isotropy", "isotropy_t", "isotropy_r", "force_ratio_t", "force_ratio_r"):
            v = np.ma.masked_invalid(m[k]).compressed()
            stats[k] = (
                IndexStats(float(v.min()), float(v.max()), float(np.median(v)))
                if len(v)
                else IndexStats(None, None, None)  # nothing reachable in the plane
            )
        ci, cj = np.argmin(np.abs(m["y"])), np.argmin(np.abs(m["x"]))
        centre = {
            k: float(np.ma.filled(m[k][ci, cj], np.nan))
            for k in ("isotropy_t", "isotropy_r", "force_ratio_t", "force_ratio_r")
        }
        return cls(int(np.ma.count(m["isotropy"])), centre=centre, **stats)


@dataclass(frozen=True)
class CentreClaim:
    """The paper's claim (Fig 10) that ``index`` is largest (or smallest) at the centre."""

    index: str
    claim: str
    centre: float
    extreme: float
    extreme_at_mm: list[float]
    passed: bool

    def to_json(self) -> dict[str, Any]:
        d = asdict(self)
        d["pass"] = d.pop("passed")
        return d


@dataclass(frozen=True)
class PlaneClaim:
    """The paper's claim (Fig 9): the Gosselin type's isotropy very low on its planes."""

    claim: str
    on_planes_max: float | None
    off_planes_median: float | None
    passed: bool

    def to_json(self) -> dict[str, Any]:
        d = asdict(self)
        d["pass"] = d.pop("passed")
        return d


@dataclass(frozen=True)
class SingularPlanes:
    azimuths_deg: list[float]
    isotropy_on_planes_max: float | None
    isotropy_off_planes_median: float | None


@dataclass(frozen=True)
class IndexMapsSection:
    """Sections 3-4: the index maps at ``z_m`` of the design and the variant (keyed by lower
    motor), the Gosselin type's isotropy on and off its singular planes, the paper's claims."""

    z_m: float
    step_m: float
    maps: dict[str, Any]
    variant_maps: dict[str, Any]
    stats: dict[str, MapStats]
    singular_planes: SingularPlanes
    fig10: list[CentreClaim]
    fig9: PlaneClaim

    def to_json(self) -> dict[str, Any]:
        """Three keys of results.json: ``index_maps``, ``gosselin_singular_planes``,
        ``claims``."""
        return {
            "index_maps": {
                "z_m": self.z_m,
                "step_m": self.step_m,
                **{k: asdict(v) for k, v in self.stats.items()},
            },
            "gosselin_singular_planes": asdict(self.singular_planes),
            "claims": {
                "fig10": [c.to_json() for c in self.fig10],
                "fig9": self.fig9.to_json(),
            },
        }


def _centre_claim(m: dict[str, Any], key: str, largest: bool) -> CentreClaim:
    """The claim that ``key`` is largest (smallest) at the centre of the plane, checked on the
    map: the centre value against the map's extreme and where it is."""
    v = np.ma.masked_invalid(m[key])
    ci, cj = int(np.argmin(np.abs(m["y"]))), int(np.argmin(np.abs(m["x"])))
    centre = float(np.ma.filled(v[ci, cj], np.nan))
    flat = v.filled(-np.inf if largest else np.inf)
    k = np.unravel_index(int(np.argmax(flat) if largest else np.argmin(flat)), flat.shape)
    extreme = float(flat[k])
    ok = (
        centre >= (1 - CENTRE_TOLERANCE) * extreme
        if largest
        else centre <= (1 + CENTRE_TOLERANCE) * extreme
    )
    return CentreClaim(
        index=key,
        claim=f"{key} {'largest' if largest else 'smallest'} at the centre",
        centre=centre,
        extreme=extreme,
        extreme_at_mm=[float(m["x"][k[1]] * 1e3), float(m["y"][k[0]] * 1e3)],
        passed=bool(math.isfinite(centre) and ok),
    )


def _singular_planes(gosselin: Device, maps: dict[str, Any], z: float) -> SingularPlanes:
    """The Gosselin variant's isotropy on its singular planes (evaluated on the rays ±r_m
    themselves, not on the map's grid) and off them (the map, 30 mm or more away)."""
    g_iso = np.ma.masked_invalid(maps["isotropy"])
    X, Y = np.meshgrid(maps["x"], maps["y"])
    az = np.arctan2(Y, X)
    dist = np.min([np.abs(np.sin(az - a)) * np.hypot(X, Y) for a in SINGULAR_AZIMUTHS], axis=0)
    radii = np.linspace(-0.14, 0.14, 57)
    rays = np.array(
        [
            (r * math.cos(a), r * math.sin(a), z, 0.0, 0.0, 0.0)
            for a in SINGULAR_AZIMUTHS
            for r in radii
        ]
    )
    on = np.ma.masked_invalid(gosselin.indices(rays).isotropy).compressed()
    off = g_iso[dist > 0.03].compressed()
    return SingularPlanes(
        azimuths_deg=[0.0, 120.0, 240.0],
        isotropy_on_planes_max=float(on.max()) if on.size else None,
        isotropy_off_planes_median=float(np.median(off)) if off.size else None,
    )


def _plane_claim(g: SingularPlanes) -> PlaneClaim:
    """Fig 9's claim: the largest σ_i on the planes below 1e-3 of the median 30 mm or more
    away."""
    on, off = g.isotropy_on_planes_max, g.isotropy_off_planes_median
    return PlaneClaim(
        claim="isotropy very low on the planes through the actuator axes",
        on_planes_max=on,
        off_planes_median=off,
        passed=bool(on is not None and off is not None and on < 1e-3 * off),
    )


def index_maps_section(device: Device, variant: Device, z: float, step: float) -> IndexMapsSection:
    ext = ((-MAP_HALF_WIDTH, MAP_HALF_WIDTH), (-MAP_HALF_WIDTH, MAP_HALF_WIDTH))
    maps = index_map(device, z=z, step=step, extent=ext)
    maps_v = index_map(variant, z=z, step=step, extent=ext)
    gosselin, gos_maps = (
        (variant, maps_v) if variant.lower_motor == "horizontal" else (device, maps)
    )
    planes = _singular_planes(gosselin, gos_maps, z)
    return IndexMapsSection(
        z_m=z,
        step_m=step,
        maps=maps,
        variant_maps=maps_v,
        stats={device.lower_motor: MapStats.of(maps), variant.lower_motor: MapStats.of(maps_v)},
        singular_planes=planes,
        fig10=[
            _centre_claim(maps, "isotropy_t", True),
            _centre_claim(maps, "isotropy_r", True),
            _centre_claim(maps, "force_ratio_t", False),
            _centre_claim(maps, "force_ratio_r", False),
        ],
        fig9=_plane_claim(planes),
    )


# --- 6. actuator sizing -----------------------------------------------------------------------


@dataclass(frozen=True)
class SizingCase:
    """The largest torque of each motor for one payload (N·m), where (mm, deg) and which leg."""

    upper_Nm: float
    lower_Nm: float
    upper_pose: dict[str, list[float]]
    lower_pose: dict[str, list[float]]
    upper_leg: int
    lower_leg: int


@dataclass(frozen=True)
class SizingSummary:
    """One region's sizing: over "nominal" or "all" orientations, poses used and skipped, one
    :class:`SizingCase` per payload (force, moment, both); ``at_edge`` for the workspace's."""

    over: str
    poses: int
    skipped: int
    cases: dict[str, SizingCase]
    at_edge: bool | None = None
    has_at_edge: bool = False

    @classmethod
    def of(cls, s: ActuatorSizing) -> SizingSummary:
        cases = {
            c.payload: SizingCase(
                upper_Nm=c.upper.torque,
                lower_Nm=c.lower.torque,
                upper_pose=_pose_dict(c.upper.pose),
                lower_pose=_pose_dict(c.lower.pose),
                upper_leg=c.upper.leg,
                lower_leg=c.lower.leg,
            )
            for c in s.cases()
        }
        return cls(s.over, s.poses, s.skipped, cases)

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"over": self.over, "poses": self.poses, "skipped": self.skipped}
        out.update({k: asdict(c) for k, c in self.cases.items()})
        if self.has_at_edge:
            out["at_edge"] = self.at_edge
        return out


@dataclass(frozen=True)
class SizingSection:
    """Section 6 (Table 4): the sizing by region — ``nominal`` and ``all`` over the dexterous
    workspace, ``home``, ``table3_box`` (the nodes inside Table 3's box); a region that could
    not be sized is an :class:`Unavailable`, a region with no node is absent. ``empty_note``:
    the workspace is empty (nothing sized)."""

    sizing: dict[str, ActuatorSizing] = field(default_factory=dict)
    summaries: dict[str, SizingSummary | Unavailable] = field(default_factory=dict)
    empty_note: str | None = None

    def to_json(self) -> dict[str, Any]:
        return {k: v.to_json() for k, v in self.summaries.items()}


def _maxima_at_edge(ws: DexterousWorkspace, s: ActuatorSizing) -> bool | None:
    """Whether every maximum of ``s`` sits at a node of ``ws`` with a grid neighbour outside the
    workspace (None for an empty workspace)."""
    if not len(ws.nodes):
        return None
    nodes = {tuple(int(v) for v in n) for n in ws.nodes}
    steps = [np.eye(3, dtype=int)[a] * d for a in range(3) for d in (-1, 1)]

    def edge(p: ArrayLike) -> bool:
        k = np.rint((np.asarray(p, dtype=float)[:3] - np.array(ws.box)[:, 0]) / ws.step)
        n = tuple(int(v) for v in k)
        return any(tuple(int(v) for v in np.add(n, d)) not in nodes for d in steps)

    return all(edge(c.upper.pose) and edge(c.lower.pose) for c in s.cases())


def sizing_section(device: Device, ws: DexterousWorkspace, empty_note: str) -> SizingSection:
    """Table 4's sizing over the workspace (θ = 0 and every orientation sample), at home and
    inside Table 3's box (200 mm wide, 100 mm high at 150 mm). The home and the Table 3 box
    regions fail alone (an :class:`Unavailable` in their place): the rest is still sized."""
    if len(ws.points) == 0:
        # An empty dexterous workspace (most random in-bounds designs): the report says so
        # instead of sizing over nothing.
        return SizingSection(empty_note=empty_note)
    sizing = {
        "nominal": size_actuators(device, ws, over="nominal"),
        "all": size_actuators(device, ws, over="all"),
    }
    summaries: dict[str, SizingSummary | Unavailable] = {
        "nominal": SizingSummary.of(sizing["nominal"]),
        "all": SizingSummary.of(sizing["all"]),
    }
    p = ws.points
    inside = (np.abs(p[:, 0]) <= 0.1 + 1e-9) & (np.abs(p[:, 1]) <= 0.1 + 1e-9)
    inside &= np.abs(p[:, 2] - 0.15) <= 0.05 + 1e-9
    regions = {"home": np.array([HOME[:3]])}
    if inside.any():
        regions["table3_box"] = p[inside]
    nominal_settings = SizingSettings(over="nominal")
    for key, region in regions.items():

        def size(r: np.ndarray = region) -> ActuatorSizing:
            return size_actuators_at(device, r, np.zeros((1, 3)), nominal_settings)

        got = attempt(f"sizing_{key}", size)
        if isinstance(got, Unavailable):
            summaries[key] = got
        else:
            sizing[key] = got
            summaries[key] = SizingSummary.of(got)
    nominal = summaries["nominal"]
    assert isinstance(nominal, SizingSummary)
    summaries["nominal"] = SizingSummary(
        nominal.over,
        nominal.poses,
        nominal.skipped,
        nominal.cases,
        at_edge=_maxima_at_edge(ws, sizing["nominal"]),
        has_at_edge=True,
    )
    return SizingSection(sizing, summaries)


# --- 7. the reading study ---------------------------------------------------------------------


@dataclass(frozen=True)
class ReadingSection:
    """Section 7: the reading study of :mod:`.reading` for the design reported (``rows``, the
    ``closest`` to Tables 3-4, the two readings, the lower-motor candidates) and where the
    design stands in the stored GA study (``ga``, None without the stored study)."""

    rows: list[dict[str, Any]]
    closest: int
    paper_reading: dict[str, Any]
    default_reading: dict[str, Any]
    lower_motor: Any
    ga: dict[str, Any] | None

    def to_json(self) -> dict[str, Any]:
        d = asdict(self)
        if self.ga is None:
            del d["ga"]
        return d


def _ga_placement(design: Design, step: float) -> dict[str, Any] | None:
    from . import reading as rd

    ga = rd.load_ga_study()
    if ga is None:
        return None
    return {
        "design": rd.place_design(design, ga),
        "table2": rd.place_design(Design.paper(), ga),
        "best_design_mm": {k: v * 1e3 for k, v in ga["best"]["design"].items()},
        # the optimum's workspace under the default (grid) reading
        "best_grid_nodes": len(
            dexterous_workspace(Device(Design(**ga["best"]["design"])), step=step).points
        ),
        "generations": ga["ga"]["generations"],
        "population": ga["ga"]["population"],
        "seed": ga["ga"]["seed"],
        "random_draws": ga["random_draws"],
        "command": ga["command"],
    }


def reading_section(device: Device, design: Design, step: float) -> ReadingSection:
    from . import reading as rd

    rows = rd.study(device, step)
    return ReadingSection(
        rows=[asdict(r) for r in rows],
        closest=int(np.argmin([r.distance for r in rows])),
        paper_reading=rd.PAPER_READING,
        default_reading={"scheme": "grid", "min_isotropy": 1e-3},
        lower_motor=rd.lower_motor_candidates(device, step),
        ga=_ga_placement(design, step),
    )


# --- sensitivity ------------------------------------------------------------------------------


@dataclass(frozen=True)
class SensitivitySection:
    """The workspace under a finer orientation sampling (5 × 5 × 9) and σ_min = 0, and the
    FK∘IK round trip over the workspace (m); nothing measured in quick mode."""

    measured: bool
    orientation_sampling_5x5x9: WorkspaceSummary | None = None
    min_isotropy_0: WorkspaceSummary | None = None
    fk_ik_round_trip_max_m: float | None = None
    fk_residual_max_m: float | None = None

    def to_json(self) -> dict[str, Any]:
        if not self.measured:
            return {}
        d = asdict(self)
        del d["measured"]
        return d


def sensitivity_section(device: Device, ws: DexterousWorkspace, step: float) -> SensitivitySection:
    fine = dexterous_workspace(device, step=step, orientations=OrientationBox(n_tilt=5, n_twist=9))
    loose = dexterous_workspace(device, step=step, min_isotropy=0.0)
    # FK∘IK round trip over the workspace at the nominal orientation (the FK rule's check).
    poses = np.column_stack([ws.points, np.zeros((len(ws.points), 3))])
    ik = device.ik(poses)
    fk = device.fk(ik.q_a, ik.theta5)
    err = np.linalg.norm(fk.pose[:, :3] - poses[:, :3], axis=1)
    return SensitivitySection(
        measured=True,
        orientation_sampling_5x5x9=WorkspaceSummary.of(fine),
        min_isotropy_0=WorkspaceSummary.of(loose),
        fk_ik_round_trip_max_m=float(np.nanmax(err)) if len(err) else None,
        fk_residual_max_m=float(np.nanmax(fk.residual)) if len(err) else None,
    )
