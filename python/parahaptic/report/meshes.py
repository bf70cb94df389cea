"""The bodies of the device as surface meshes for the report's 3-D view (plotly ``Mesh3d``).

Capsules for the links, cylinders for the plate, the base and the motor housings: vertices
(V, 3) in m and triangles (T, 3) as vertex indices. :func:`body_solids` gives every body of the
device at one pose, named as the collision pairs name them. No plotting here (:mod:`.figures`
draws).

References: model.md §11 (the solids of collision.rs).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["CAPSULES", "Mesh", "body_solids", "capsule_mesh", "cylinder_mesh"]


def _frame(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors perpendicular to the unit vector ``u`` and to each other."""
    a = np.array([1.0, 0.0, 0.0]) if abs(u[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(u, a)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(u, e1)


Mesh = tuple[np.ndarray, np.ndarray]


def _rings_mesh(rings: list[tuple[np.ndarray, float]], u: np.ndarray, n: int) -> Mesh:
    """Vertices and triangles of the surface through circles (centre, radius) about the axis
    ``u``, each with ``n`` points; consecutive circles joined by two triangles per segment."""
    e1, e2 = _frame(u)
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    verts = np.array(
        [c + r * (np.cos(a) * e1 + np.sin(a) * e2) for c, r in rings for a in t]
    ).reshape(-1, 3)
    tri = []
    for k in range(len(rings) - 1):
        for q in range(n):
            a0, a1 = k * n + q, k * n + (q + 1) % n
            b0, b1 = a0 + n, a1 + n
            tri += [(a0, a1, b1), (a0, b1, b0)]
    return verts, np.array(tri)


def capsule_mesh(p0: ArrayLike, p1: ArrayLike, r: float, n: int = 14, m: int = 5) -> Mesh:
    """A capsule (segment p0–p1 swept by a ball of radius ``r``) as vertices (V, 3) and
    triangles (T, 3)."""
    a, b = np.asarray(p0, float), np.asarray(p1, float)
    d = b - a
    length = float(np.linalg.norm(d))
    u = d / length if length > 0 else np.array([0.0, 0.0, 1.0])
    phis = np.linspace(-np.pi / 2, 0, m + 1)
    rings = [(a + u * r * np.sin(f), r * np.cos(f)) for f in phis]
    rings += [(b + u * r * np.sin(f), r * np.cos(f)) for f in -phis[::-1]]
    return _rings_mesh(rings, u, n)


def cylinder_mesh(c0: ArrayLike, c1: ArrayLike, r: float, n: int = 28) -> Mesh:
    """A closed cylinder of radius ``r`` between the centres c0 and c1, as vertices and
    triangles."""
    a, b = np.asarray(c0, float), np.asarray(c1, float)
    d = b - a
    u = d / np.linalg.norm(d)
    return _rings_mesh([(a, 0.0), (a, r), (b, r), (b, 0.0)], u, n)


def _rotation(angles: np.ndarray) -> np.ndarray:
    """R = Rot(x, θx) Rot(y, θy) Rot(z, θz) (eq 2)."""
    ax, ay, az = angles
    cx, sx, cy, sy, cz, sz = np.cos(ax), np.sin(ax), np.cos(ay), np.sin(ay), np.cos(az), np.sin(az)
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return rx @ ry @ rz


#: The capsules of one leg: body name stem, (point indices in [A, B, C, D, E, F]), radius field
#: of LinkGeometry.
CAPSULES = (
    ("l1", (0, 4), "l1"),
    ("lever", (2, 3), "lever"),
    ("l3", (1, 5), "l3"),
    ("l4", (5, 3), "l4"),
)


def body_solids(
    points: np.ndarray, pose: np.ndarray, links: Any, lower_motor: str = "vertical"
) -> dict[str, tuple[str, Any]]:
    """The bodies of the device at one pose as solids: name -> ("mesh", (verts, tris)) or
    ("line", (2, 3) points) for a link of zero radius. Names as the collision pairs name them:
    ``l1_m``, ``lever_m``, ``l3_m``, ``l4_m`` (m = 1, 2, 3), ``plate``, ``base``, ``motor_m``.
    ``points`` (3, 6, 3) from :meth:`Device.leg_points`; ``links`` a LinkGeometry (m). The
    solids of collision.rs: the plate disc centred on the plate's x-y plane, the base disc
    z ∈ [−base_thickness, 0], the housings hanging below B (vertical lower motors only)."""
    out: dict[str, tuple[str, Any]] = {}
    for leg in range(3):
        for stem, (a, b), radius in CAPSULES:
            r = float(getattr(links, radius))
            p0, p1 = points[leg, a], points[leg, b]
            name = f"{stem}_{leg + 1}"
            out[name] = ("mesh", capsule_mesh(p0, p1, r)) if r > 0 else ("line", np.array([p0, p1]))
    pr, pt = float(links.plate_radius), float(links.plate_thickness)
    if pr > 0:
        n_t = _rotation(np.asarray(pose[3:], float)) @ np.array([0.0, 0.0, 1.0])
        c = np.asarray(pose[:3], float)
        h = max(pt, 1e-4) / 2
        out["plate"] = ("mesh", cylinder_mesh(c - h * n_t, c + h * n_t, pr))
    br, bt = float(links.base_radius), float(links.base_thickness)
    if br > 0:
        out["base"] = ("mesh", cylinder_mesh([0, 0, -max(bt, 1e-4)], [0, 0, 0], br))
    mr, ml = float(links.motor_radius), float(links.motor_length)
    if mr > 0 and ml > 0 and lower_motor == "vertical":
        for leg in range(3):
            b = points[leg, 1]
            out[f"motor_{leg + 1}"] = ("mesh", cylinder_mesh(b - [0, 0, ml], b, mr))
    return out
