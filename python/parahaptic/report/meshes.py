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

from .._core import body_solids as _body_solids

__all__ = ["Mesh", "body_solids", "capsule_mesh", "cylinder_mesh"]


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


def body_solids(device: Any, pose: ArrayLike) -> dict[str, tuple[str, Any]]:
    """The bodies of ``device`` (a :class:`parahaptic.Device`) at one ``pose`` (6,) as solids:
    name -> ("mesh", (verts, tris)) or ("line", (2, 3) points) for a link of zero radius. The
    solids are the core's (``collision.rs::solids``, ``_core.body_solids``), named as the
    collision pairs name them: ``plate``, ``base``, ``l1_m``, ``lever_m``, ``l3_m``, ``l4_m``
    (m = 1, 2, 3), ``motor_m``; a disc thinner than 0.1 mm is drawn 0.1 mm thick, a housing of
    length 0 is not drawn. Raises ``ValueError`` when the pose is out of reach."""
    out: dict[str, tuple[str, Any]] = {}
    pose6 = [float(v) for v in np.asarray(pose, dtype=float).reshape(6)]
    for name, kind, a, b, radius, half in _body_solids(device._inner, pose6):
        p, q = np.asarray(a), np.asarray(b)
        if kind == "capsule":
            out[name] = (
                ("mesh", capsule_mesh(p, q, radius)) if radius > 0 else ("line", np.array([p, q]))
            )
        elif half > 0 or not name.startswith("motor"):
            h = max(half, 5e-5)
            out[name] = ("mesh", cylinder_mesh(p - h * q, p + h * q, radius))
    return out
