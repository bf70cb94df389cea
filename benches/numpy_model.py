"""Vectorised NumPy implementation of the device model (model.md §1-7).

It is written independently of the Rust core, from the model specification only, and serves two
purposes:

* the baseline of ``benches/bench_python.py`` (the same batch IK + Jacobian + indices on the same
  poses, so the speed ratio is a like-for-like comparison);
* an independent oracle in the tests (``tests/test_oracle.py``).

Its Jacobian follows the *direct* derivation (differentiating the loop-closure constraints of each
chain) rather than the paper's influence-coefficient route, so agreement with the Rust core also
cross-checks the two derivations.

Symbols (SI): ``p`` plate position, ``R`` plate rotation (eq 2), ``C``/``D``/``E`` the contact and
elbow points of Fig 7, ``r``/``t`` the radial and tangential unit vectors of each leg.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

PHI = np.deg2rad([0.0, 120.0, 240.0])
R_HAT = np.stack([np.cos(PHI), np.sin(PHI), np.zeros(3)], axis=1)  # (3 legs, 3)
T_HAT = np.stack([-np.sin(PHI), np.cos(PHI), np.zeros(3)], axis=1)
Z_HAT = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True)
class NpDesign:
    """Design parameters in metres (Table 1 symbols)."""

    l1: float = 0.0893
    l3: float = 0.1335
    l4: float = 0.0551
    l5: float = 0.0980
    r_t: float = 0.0377
    r_b2: float = 0.0500
    h_b: float = 0.0500
    r_b1: float = 0.050
    l12: float = 0.250

    @property
    def l2(self) -> float:
        return self.l12 - self.l1


def rotation(angles: np.ndarray) -> np.ndarray:
    """R = Rot(x, θx) Rot(y, θy) Rot(z, θz) (eq 2), angles of shape (N, 3) -> (N, 3, 3)."""
    cx, cy, cz = np.cos(angles).T
    sx, sy, sz = np.sin(angles).T
    out = np.empty((angles.shape[0], 3, 3))
    out[:, 0, 0] = cy * cz
    out[:, 0, 1] = -cy * sz
    out[:, 0, 2] = sy
    out[:, 1, 0] = sx * sy * cz + cx * sz
    out[:, 1, 1] = -sx * sy * sz + cx * cz
    out[:, 1, 2] = -sx * cy
    out[:, 2, 0] = -cx * sy * cz + sx * sz
    out[:, 2, 1] = cx * sy * sz + sx * cz
    out[:, 2, 2] = cx * cy
    return out


@dataclass
class NpIk:
    q_a: np.ndarray  # (N, 6)
    passive: np.ndarray  # (N, 3, 4) theta2, theta3, theta5, theta6
    reachable: np.ndarray  # (N,)
    C: np.ndarray  # (N, 3, 3)
    D: np.ndarray
    E: np.ndarray


def ik(d: NpDesign, poses: np.ndarray, lower_motor: str = "vertical") -> NpIk:
    """Closed-form inverse kinematics (model.md §4), vectorised over N poses."""
    poses = np.atleast_2d(np.asarray(poses, dtype=float))
    n = poses.shape[0]
    R = rotation(poses[:, 3:])
    c_local = d.r_t * R_HAT  # (3, 3)
    C = poses[:, None, :3] + np.einsum("nij,mj->nmi", R, c_local)  # (N, 3, 3)
    A = d.r_b1 * R_HAT
    dvec = C - A
    d_r = np.einsum("nmi,mi->nm", dvec, R_HAT)
    d_z = dvec[..., 2]
    l1, l2 = d.l1, d.l2
    K = (np.einsum("nmi,nmi->nm", dvec, dvec) + l1**2 - l2**2) / (2 * l1)
    rho = np.hypot(d_r, d_z)
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = K / rho
        up_ok = np.abs(ratio) <= 1.0
        th1 = np.arctan2(d_z, d_r) - np.arccos(np.clip(ratio, -1, 1))
    E = A + l1 * (np.cos(th1)[..., None] * R_HAT + np.sin(th1)[..., None] * Z_HAT)
    w = (C - E) / l2
    w_r = np.einsum("nmi,mi->nm", w, R_HAT)
    w_t = np.einsum("nmi,mi->nm", w, T_HAT)
    w_z = w[..., 2]
    th3 = np.arcsin(np.clip(w_t, -1, 1))
    th2 = np.angle(np.exp(1j * (np.arctan2(w_z, w_r) - th1)))  # wrapped to (-π, π]
    D = E - d.l5 * w
    B = d.r_b2 * R_HAT - d.h_b * Z_HAT
    e = D - B
    e_r = np.einsum("nmi,mi->nm", e, R_HAT)
    e_t = np.einsum("nmi,mi->nm", e, T_HAT)
    e_z = e[..., 2]
    if lower_motor == "vertical":
        th4 = np.arctan2(e_t, e_r)
        a = np.cos(th4) * e_r + np.sin(th4) * e_t  # along h
        b = e_z
    else:
        th4 = np.arctan2(e_z, e_r)
        a = np.cos(th4) * e_r + np.sin(th4) * e_z
        b = e_t
    l3, l4 = d.l3, d.l4
    c6 = (a**2 + b**2 - l3**2 - l4**2) / (2 * l3 * l4)
    with np.errstate(invalid="ignore"):
        low_ok = (np.abs(c6) <= 1.0) & up_ok
        th6 = np.arccos(np.clip(c6, -1, 1))
    th5 = np.arctan2(b, a) - np.arctan2(l4 * np.sin(th6), l3 + l4 * np.cos(th6))
    reachable = np.all(up_ok & low_ok, axis=1) & np.all(np.isfinite(poses), axis=1)
    q_a = np.stack([th1, th4], axis=2).reshape(n, 6)
    passive = np.stack([th2, th3, th5, th6], axis=2)
    q_a = np.where(reachable[:, None], q_a, np.nan)
    return NpIk(q_a, passive, reachable, C, D, E)


def jacobian(d: NpDesign, poses: np.ndarray, lower_motor: str = "vertical") -> np.ndarray:
    """G_u^A (N, 6, 6) by differentiating each chain's closure constraint directly.

    Upper chain: |C - E(θ1)|² = l2² gives θ̇1 = (C-E)·Ċ / ((C-E)·∂E/∂θ1).
    Lower chain: D = (1 + l5/l2) E - (l5/l2) C, and θ4 is the azimuth of e = D - B in the plane
    normal to the M2 axis.
    """
    poses = np.atleast_2d(np.asarray(poses, dtype=float))
    n = poses.shape[0]
    sol = ik(d, poses, lower_motor)
    R = rotation(poses[:, 3:])
    rc = np.einsum("nij,mj->nmi", R, d.r_t * R_HAT)  # C - p, (N, 3, 3)
    th1 = sol.q_a[:, 0::2]
    dE = d.l1 * (-np.sin(th1)[..., None] * R_HAT + np.cos(th1)[..., None] * Z_HAT)
    ce = sol.C - sol.E
    # dC/du = [I, -[rc]x]  (eq 17)
    dC = np.zeros((n, 3, 3, 6))
    dC[..., :3] = np.eye(3)
    skew = np.zeros((n, 3, 3, 3))
    skew[..., 0, 1] = -rc[..., 2]
    skew[..., 0, 2] = rc[..., 1]
    skew[..., 1, 0] = rc[..., 2]
    skew[..., 1, 2] = -rc[..., 0]
    skew[..., 2, 0] = -rc[..., 1]
    skew[..., 2, 1] = rc[..., 0]
    dC[..., 3:] = -skew
    row1 = np.einsum("nmi,nmij->nmj", ce, dC) / np.einsum("nmi,nmi->nm", ce, dE)[..., None]
    k = d.l5 / d.l2
    dD = (1 + k) * dE[..., None] * row1[:, :, None, :] - k * dC  # (N, 3, 3, 6)
    B = d.r_b2 * R_HAT - d.h_b * Z_HAT
    e = sol.D - B
    e_r = np.einsum("nmi,mi->nm", e, R_HAT)
    de_r = np.einsum("nmij,mi->nmj", dD, R_HAT)
    if lower_motor == "vertical":
        e_o = np.einsum("nmi,mi->nm", e, T_HAT)
        de_o = np.einsum("nmij,mi->nmj", dD, T_HAT)
    else:
        e_o = e[..., 2]
        de_o = dD[:, :, 2, :]
    row4 = (e_r[..., None] * de_o - e_o[..., None] * de_r) / (e_r**2 + e_o**2)[..., None]
    G = np.stack([row1, row4], axis=2).reshape(n, 6, 6)
    G[~sol.reachable] = np.nan
    return G


@dataclass
class NpIndices:
    isotropy: np.ndarray
    isotropy_t: np.ndarray
    isotropy_r: np.ndarray
    force_ratio: np.ndarray
    force_ratio_t: np.ndarray
    force_ratio_r: np.ndarray


def indices(G: np.ndarray, nominal_length: float = 0.15) -> NpIndices:
    """Local indices (eq 37-41) from G_u^A of shape (N, 6, 6)."""
    n = G.shape[0]
    ok = np.all(np.isfinite(G.reshape(n, -1)), axis=1)
    out = {k: np.full(n, np.nan) for k in NpIndices.__dataclass_fields__}
    if ok.any():
        Gf = np.linalg.inv(G[ok])  # G_A^u (eq 33)
        S = np.diag([1, 1, 1, nominal_length, nominal_length, nominal_length])
        s = np.linalg.svd(S @ Gf, compute_uv=False)
        st = np.linalg.svd(Gf[:, :3, :], compute_uv=False)
        sr = np.linalg.svd(Gf[:, 3:, :], compute_uv=False)
        out["isotropy"][ok] = s[:, -1] / s[:, 0]
        out["isotropy_t"][ok] = st[:, -1] / st[:, 0]
        out["isotropy_r"][ok] = sr[:, -1] / sr[:, 0]
        out["force_ratio"][ok] = s[:, 0]
        out["force_ratio_t"][ok] = st[:, 0]
        out["force_ratio_r"][ok] = sr[:, 0]
    return NpIndices(**out)
