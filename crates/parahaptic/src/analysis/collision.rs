//! Collision solids of the device and the clearance between them (model.md §11, issue 12;
//! docs/collision.md).
//!
//! | symbol | here | meaning |
//! |--------|------|---------|
//! | A, B, C, D, E, F | [`LegPoints`] | joint points of a leg (model.md §3), m |
//! | r_k | [`LinkGeometry`] | capsule radius of link k, m |
//! | z_T | `rot` column 2 | the plate's normal in {B} |
//! | sd(x) | `signed_distance` | signed distance of a point to a solid cylinder (negative inside), m |
//! | clearance | [`clearance`] | smallest distance between two bodies not joined, m (negative: they intersect) |
//!
//! The bodies ([`BODY_NAMES`], in this order): the plate (a disc of radius `plate_radius` and
//! thickness `plate_thickness`, centred on the plate's x-y plane), the base (a disc about the z
//! axis, z ∈ [−`base_thickness`, 0]), per leg m the capsules `l1_m` (A–E), `lever_m` (C–D, the
//! rigid lever l2 + l5 through E), `l3_m` (B–F) and `l4_m` (F–D), and the lower-motor housings
//! `motor_m` (vertical cylinders of radius `motor_radius` hanging `motor_length` below B; only
//! with vertical lower motors — the horizontal variant of Fig 3, a comparison model, has none).
//! The upper motors are not separate solids: they are taken to lie inside the base solid (the
//! bevel gear of Fig 5 keeps M1 under the base plane). A disc or housing of radius 0 is absent;
//! a capsule of radius 0 is its segment.
//!
//! Pairs ([`PAIRS`], [`PAIR_NAMES`]): every two bodies except those joined to each other — the
//! plate and each lever (spherical joint C), the base and each l1 (θ1 hinge at A), l1_m and
//! lever_m (universal joint E), lever_m and l4_m (spherical joint D), l3_m and l4_m (elbow F),
//! motor_m and l3_m (θ4 shaft at B) — and the fixed bodies among themselves (base, housings).
//! The excluded contacts at a joint are what the joint limits of [`crate::analysis`] cover.
//!
//! Methods: capsule–capsule is the segment–segment distance minus both radii
//! ([`segment_distance`]: the minimum over the four end-point-to-segment distances and the
//! interior stationary point, exact and robust for parallel segments). Capsule–disc and
//! capsule–housing: the signed distance to a solid cylinder is convex, so along the capsule's
//! axis it is a convex function of the axis parameter; its minimum is found by golden-section
//! search to 1e-10 m (a 1-Lipschitz bound stops the search early when the pair cannot be the
//! nearest), minus the capsule radius: exact for separated bodies; for intersecting ones the
//! negative value is how deep the axis dips inside, minus the radius (a penetration measure, not
//! the exact depth). Plate–base and plate–housing (discs with vertical or tilted axes) are
//! conservative: the height of the plate's lowest point above the other solid's top face (a lower
//! bound of the distance when positive; negative whenever the plate dips below that face, even
//! beside the solid). Every pair is first bounded below by the gap between axis-aligned boxes,
//! and computed only when it can come below the smallest distance found so far.

use crate::error::Result;
use crate::kernel::LegPoints;
use crate::model::Device;
use crate::model::LinkGeometry;
use crate::model::LowerMotor;
use crate::model::Pose;
use nalgebra::{Matrix3, Vector3};

type V = Vector3<f64>;

/// Number of bodies.
pub const BODIES: usize = 17;

/// Names of the bodies, in body order (module doc).
pub const BODY_NAMES: [&str; BODIES] = [
    "plate", "base", "l1_1", "lever_1", "l3_1", "l4_1", "l1_2", "lever_2", "l3_2", "l4_2", "l1_3",
    "lever_3", "l3_3", "l4_3", "motor_1", "motor_2", "motor_3",
];

const PLATE: usize = 0;
const BASE: usize = 1;
/// Index of leg i's body `k` (0: l1, 1: lever, 2: l3, 3: l4).
const fn leg_body(i: usize, k: usize) -> usize {
    2 + 4 * i + k
}
const fn motor_body(i: usize) -> usize {
    14 + i
}

/// A fixed body: the base or a housing.
const fn fixed(x: usize) -> bool {
    x == BASE || x >= 14
}

/// (leg index, part) of a leg body or housing: part 0 l1, 1 lever, 2 l3, 3 l4, 4 housing.
const fn part(x: usize) -> (usize, usize) {
    if x >= 14 {
        (x - 14, 4)
    } else {
        ((x - 2) / 4, (x - 2) % 4)
    }
}

/// Whether bodies `a` < `b` are joined to each other or both fixed (module doc).
const fn excluded(a: usize, b: usize) -> bool {
    if fixed(a) && fixed(b) {
        return true;
    }
    if a == PLATE && b >= 2 && b < 14 {
        return part(b).1 == 1;
    }
    if a == BASE && b >= 2 && b < 14 {
        return part(b).1 == 0;
    }
    if a < 2 {
        return false;
    }
    let ((la, pa), (lb, pb)) = (part(a), part(b));
    if la != lb {
        return false;
    }
    // l1-lever (E), lever-l4 (D), l3-l4 (F), l3-motor (B).
    matches!((pa, pb), (0, 1) | (1, 3) | (2, 3) | (2, 4))
}

/// Number of pairs checked.
pub const N_PAIRS: usize = 112;

/// The pairs checked, (a, b) with a < b in body order ([`BODY_NAMES`]).
pub const PAIRS: [(u8, u8); N_PAIRS] = {
    let mut out = [(0u8, 0u8); N_PAIRS];
    let mut n = 0;
    let mut a = 0;
    while a < BODIES {
        let mut b = a + 1;
        while b < BODIES {
            if !excluded(a, b) {
                out[n] = (a as u8, b as u8);
                n += 1;
            }
            b += 1;
        }
        a += 1;
    }
    assert!(n == N_PAIRS);
    out
};

/// The code of "no pair" (no body pair was below the cutoff).
pub const NO_PAIR: u8 = u8::MAX;

/// Names "a/b" of [`PAIRS`] (e.g. "lever_1/l3_2", "plate/lever_3" is excluded: joined at C).
pub const PAIR_NAMES: [&str; N_PAIRS] = [
    "plate/base",
    "plate/l1_1",
    "plate/l3_1",
    "plate/l4_1",
    "plate/l1_2",
    "plate/l3_2",
    "plate/l4_2",
    "plate/l1_3",
    "plate/l3_3",
    "plate/l4_3",
    "plate/motor_1",
    "plate/motor_2",
    "plate/motor_3",
    "base/lever_1",
    "base/l3_1",
    "base/l4_1",
    "base/lever_2",
    "base/l3_2",
    "base/l4_2",
    "base/lever_3",
    "base/l3_3",
    "base/l4_3",
    "l1_1/l3_1",
    "l1_1/l4_1",
    "l1_1/l1_2",
    "l1_1/lever_2",
    "l1_1/l3_2",
    "l1_1/l4_2",
    "l1_1/l1_3",
    "l1_1/lever_3",
    "l1_1/l3_3",
    "l1_1/l4_3",
    "l1_1/motor_1",
    "l1_1/motor_2",
    "l1_1/motor_3",
    "lever_1/l3_1",
    "lever_1/l1_2",
    "lever_1/lever_2",
    "lever_1/l3_2",
    "lever_1/l4_2",
    "lever_1/l1_3",
    "lever_1/lever_3",
    "lever_1/l3_3",
    "lever_1/l4_3",
    "lever_1/motor_1",
    "lever_1/motor_2",
    "lever_1/motor_3",
    "l3_1/l1_2",
    "l3_1/lever_2",
    "l3_1/l3_2",
    "l3_1/l4_2",
    "l3_1/l1_3",
    "l3_1/lever_3",
    "l3_1/l3_3",
    "l3_1/l4_3",
    "l3_1/motor_2",
    "l3_1/motor_3",
    "l4_1/l1_2",
    "l4_1/lever_2",
    "l4_1/l3_2",
    "l4_1/l4_2",
    "l4_1/l1_3",
    "l4_1/lever_3",
    "l4_1/l3_3",
    "l4_1/l4_3",
    "l4_1/motor_1",
    "l4_1/motor_2",
    "l4_1/motor_3",
    "l1_2/l3_2",
    "l1_2/l4_2",
    "l1_2/l1_3",
    "l1_2/lever_3",
    "l1_2/l3_3",
    "l1_2/l4_3",
    "l1_2/motor_1",
    "l1_2/motor_2",
    "l1_2/motor_3",
    "lever_2/l3_2",
    "lever_2/l1_3",
    "lever_2/lever_3",
    "lever_2/l3_3",
    "lever_2/l4_3",
    "lever_2/motor_1",
    "lever_2/motor_2",
    "lever_2/motor_3",
    "l3_2/l1_3",
    "l3_2/lever_3",
    "l3_2/l3_3",
    "l3_2/l4_3",
    "l3_2/motor_1",
    "l3_2/motor_3",
    "l4_2/l1_3",
    "l4_2/lever_3",
    "l4_2/l3_3",
    "l4_2/l4_3",
    "l4_2/motor_1",
    "l4_2/motor_2",
    "l4_2/motor_3",
    "l1_3/l3_3",
    "l1_3/l4_3",
    "l1_3/motor_1",
    "l1_3/motor_2",
    "l1_3/motor_3",
    "lever_3/l3_3",
    "lever_3/motor_1",
    "lever_3/motor_2",
    "lever_3/motor_3",
    "l3_3/motor_1",
    "l3_3/motor_2",
    "l4_3/motor_1",
    "l4_3/motor_2",
    "l4_3/motor_3",
];

/// The name of a pair code ([`PAIR_NAMES`], or "none" for [`NO_PAIR`]).
pub fn pair_name(code: u8) -> &'static str {
    PAIR_NAMES.get(code as usize).copied().unwrap_or("none")
}

/// A collision solid in {B}, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Solid {
    /// The points within `radius` of the segment p–q.
    Capsule { p: V, q: V, radius: f64 },
    /// A solid cylinder: |ζ| ≤ `half_length` along the unit `axis` from `centre`, radial
    /// distance ≤ `radius`.
    Cylinder {
        centre: V,
        axis: V,
        radius: f64,
        half_length: f64,
    },
    /// No solid (a disc or housing of radius 0).
    Absent,
}

impl Solid {
    /// Axis-aligned bounding box (min, max); `None` when absent.
    fn aabb(&self) -> Option<(V, V)> {
        match *self {
            Solid::Capsule { p, q, radius } => {
                let r = V::repeat(radius);
                Some((p.inf(&q) - r, p.sup(&q) + r))
            }
            Solid::Cylinder {
                centre,
                axis,
                radius,
                half_length,
            } => {
                let e = V::from_fn(|k, _| {
                    radius * (1.0 - axis[k] * axis[k]).max(0.0).sqrt() + half_length * axis[k].abs()
                });
                Some((centre - e, centre + e))
            }
            Solid::Absent => None,
        }
    }

    /// The lowest and highest z of a cylinder.
    fn z_range(centre: &V, axis: &V, radius: f64, half_length: f64) -> (f64, f64) {
        let e = radius * (1.0 - axis.z * axis.z).max(0.0).sqrt() + half_length * axis.z.abs();
        (centre.z - e, centre.z + e)
    }
}

/// The solids of every body at a pose (module doc), in body order: from the joint points of
/// each leg (A, B, C, D, E, F) and the plate rotation `rot` (its column 2 is z_T).
pub fn solids(
    links: &LinkGeometry,
    lower_motor: LowerMotor,
    points: &LegPoints,
    rot: &Matrix3<f64>,
) -> [Solid; BODIES] {
    let mut out = [Solid::Absent; BODIES];
    let centre = (points[0][2] + points[1][2] + points[2][2]) / 3.0;
    if links.plate_radius > 0.0 {
        out[PLATE] = Solid::Cylinder {
            centre,
            axis: rot.column(2).into_owned(),
            radius: links.plate_radius,
            half_length: 0.5 * links.plate_thickness,
        };
    }
    if links.base_radius > 0.0 {
        out[BASE] = Solid::Cylinder {
            centre: V::new(0.0, 0.0, -0.5 * links.base_thickness),
            axis: V::z(),
            radius: links.base_radius,
            half_length: 0.5 * links.base_thickness,
        };
    }
    for (i, [a, b, c, d, e, f]) in points.iter().enumerate() {
        let capsule = |p: &V, q: &V, radius| Solid::Capsule {
            p: *p,
            q: *q,
            radius,
        };
        out[leg_body(i, 0)] = capsule(a, e, links.l1);
        out[leg_body(i, 1)] = capsule(c, d, links.lever);
        out[leg_body(i, 2)] = capsule(b, f, links.l3);
        out[leg_body(i, 3)] = capsule(f, d, links.l4);
        if links.motor_radius > 0.0 && lower_motor == LowerMotor::Vertical {
            out[motor_body(i)] = Solid::Cylinder {
                centre: b - V::z() * (0.5 * links.motor_length),
                axis: V::z(),
                radius: links.motor_radius,
                half_length: 0.5 * links.motor_length,
            };
        }
    }
    out
}

/// Squared distance from `x` to the segment p + t·d, t ∈ [0, 1] (`dd` = d·d).
#[inline]
fn point_segment_sq(x: &V, p: &V, d: &V, dd: f64) -> f64 {
    let t = if dd > 0.0 {
        ((x - p).dot(d) / dd).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (x - p - d * t).norm_squared()
}

/// Distance between the segments p1–q1 and p2–q2, m: the smallest of the four end-point-to-
/// segment distances (the edges of the parameter square) and, when it lies inside the square,
/// the stationary point of the squared distance. Every candidate is a distance between two
/// actual points, so rounding never puts the result below the true distance by more than an ulp;
/// parallel or degenerate (point) segments take the edge candidates only.
pub fn segment_distance(p1: &V, q1: &V, p2: &V, q2: &V) -> f64 {
    let (d1, d2, r) = (q1 - p1, q2 - p2, p1 - p2);
    let (a, e, b) = (d1.dot(&d1), d2.dot(&d2), d1.dot(&d2));
    let mut best = point_segment_sq(p1, p2, &d2, e)
        .min(point_segment_sq(q1, p2, &d2, e))
        .min(point_segment_sq(p2, p1, &d1, a))
        .min(point_segment_sq(q2, p1, &d1, a));
    let denom = a * e - b * b;
    if denom > 0.0 {
        let (c, f) = (d1.dot(&r), d2.dot(&r));
        let s = (b * f - c * e) / denom;
        let t = (a * f - b * c) / denom;
        if (0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&t) {
            best = best.min((r + d1 * s - d2 * t).norm_squared());
        }
    }
    best.sqrt()
}

/// Signed distance of `x` to the solid cylinder (negative inside), m: exact.
#[inline]
pub fn signed_distance(x: &V, centre: &V, axis: &V, radius: f64, half_length: f64) -> f64 {
    let v = x - centre;
    let dz = v.dot(axis).abs() - half_length;
    let dr = v.cross(axis).norm() - radius;
    if dr > 0.0 || dz > 0.0 {
        let (r, z) = (dr.max(0.0), dz.max(0.0));
        (r * r + z * z).sqrt()
    } else {
        dr.max(dz)
    }
}

/// 1/φ, the golden-section ratio.
const INV_PHI: f64 = 0.618_033_988_749_894_8;

/// Tolerance of the golden-section search, m (of the distance).
pub const SEARCH_TOLERANCE: f64 = 1e-10;

/// Smallest signed distance of the segment p–q to the cylinder, minus `radius` (module doc):
/// golden-section search of the convex function t ↦ sd(p + t(q − p)). Returns a value ≥ `best`
/// as soon as a Lipschitz bound shows the minimum cannot come below `best` (so it is exact only
/// below `best`), and returns at once a value < `best` when `first_below`.
#[allow(clippy::too_many_arguments)]
fn segment_cylinder(
    p: &V,
    q: &V,
    radius: f64,
    centre: &V,
    axis: &V,
    cyl_radius: f64,
    half_length: f64,
    best: f64,
    first_below: bool,
) -> f64 {
    let d = q - p;
    let len = d.norm();
    let f = |t: f64| signed_distance(&(p + d * t), centre, axis, cyl_radius, half_length) - radius;
    let (mut a, mut b) = (0.0, 1.0);
    let (mut fa, mut fb) = (f(a), f(b));
    let mut x1 = b - INV_PHI * (b - a);
    let mut x2 = a + INV_PHI * (b - a);
    let (mut f1, mut f2) = (f(x1), f(x2));
    loop {
        let low = fa.min(fb).min(f1).min(f2);
        if first_below && low < best {
            return low;
        }
        // f is len-Lipschitz in t: between two neighbouring samples u < v it stays above
        // (f(u) + f(v) − len·(v − u))/2.
        let gap = |fu: f64, fv: f64, w: f64| 0.5 * (fu + fv - len * w);
        let bound = gap(fa, f1, x1 - a)
            .min(gap(f1, f2, x2 - x1))
            .min(gap(f2, fb, b - x2));
        if bound >= best {
            return bound;
        }
        if len * (b - a) <= SEARCH_TOLERANCE || !(b - a > 0.0) {
            return low;
        }
        if f1 < f2 {
            (b, fb) = (x2, f2);
            (x2, f2) = (x1, f1);
            x1 = b - INV_PHI * (b - a);
            f1 = f(x1);
        } else {
            (a, fa) = (x1, f1);
            (x1, f1) = (x2, f2);
            x2 = a + INV_PHI * (b - a);
            f2 = f(x2);
        }
    }
}

/// Distance between two solids (module doc; negative when they intersect), exact below
/// `best`: a value ≥ `best` only says the pair is not nearer than `best`.
pub fn solid_distance(a: &Solid, b: &Solid, best: f64, first_below: bool) -> f64 {
    match (a, b) {
        (
            Solid::Capsule {
                p: p1,
                q: q1,
                radius: r1,
            },
            Solid::Capsule {
                p: p2,
                q: q2,
                radius: r2,
            },
        ) => segment_distance(p1, q1, p2, q2) - r1 - r2,
        (
            Solid::Capsule { p, q, radius },
            Solid::Cylinder {
                centre,
                axis,
                radius: rc,
                half_length,
            },
        )
        | (
            Solid::Cylinder {
                centre,
                axis,
                radius: rc,
                half_length,
            },
            Solid::Capsule { p, q, radius },
        ) => segment_cylinder(
            p,
            q,
            *radius,
            centre,
            axis,
            *rc,
            *half_length,
            best,
            first_below,
        ),
        (
            Solid::Cylinder {
                centre: c1,
                axis: a1,
                radius: r1,
                half_length: h1,
            },
            Solid::Cylinder {
                centre: c2,
                axis: a2,
                radius: r2,
                half_length: h2,
            },
        ) => {
            // The plate (first in body order) above the other's top face (conservative).
            let (lo1, _) = Solid::z_range(c1, a1, *r1, *h1);
            let (_, hi2) = Solid::z_range(c2, a2, *r2, *h2);
            lo1 - hi2
        }
        _ => f64::INFINITY,
    }
}

/// The smallest distance below `cutoff` between two bodies of a pair in [`PAIRS`], and its pair
/// code; `(cutoff, NO_PAIR)` when no pair is nearer than `cutoff`. With `first_below`, the first
/// pair found below `cutoff` is returned (not necessarily the nearest): a collision test.
pub fn min_distance(solids: &[Solid; BODIES], cutoff: f64, first_below: bool) -> (f64, u8) {
    // Boxes as plain arrays (32 rows, indexed by a body number masked to 5 bits); an absent
    // body gets the empty box (+∞, −∞), which no gap test passes.
    let mut lo = [[f64::INFINITY; 3]; 32];
    let mut hi = [[f64::NEG_INFINITY; 3]; 32];
    for (k, s) in solids.iter().enumerate() {
        if let Some((l, h)) = s.aabb() {
            lo[k] = l.into();
            hi[k] = h.into();
        }
    }
    let mut best = (cutoff, NO_PAIR);
    // The closed-form capsule pairs first (they set a small `best` that prunes the searched
    // cylinder pairs), then the rest.
    for codes in [&CAPSULE_PAIRS[..], &OTHER_PAIRS[..]] {
        for &(code, a, b) in codes {
            let (a, b) = (a as usize & 31, b as usize & 31);
            // The gap between the boxes along any axis bounds the distance from below (z
            // first: it separates most pairs).
            let (la, ha, lb, hb) = (&lo[a], &hi[a], &lo[b], &hi[b]);
            let t = best.0;
            if lb[2] - ha[2] >= t
                || la[2] - hb[2] >= t
                || lb[0] - ha[0] >= t
                || la[0] - hb[0] >= t
                || lb[1] - ha[1] >= t
                || la[1] - hb[1] >= t
            {
                continue;
            }
            let d = solid_distance(&solids[a % BODIES], &solids[b % BODIES], t, first_below);
            if d < t {
                best = (d, code);
                if first_below {
                    return best;
                }
            }
        }
    }
    best
}

/// Whether body `x` is a capsule (a link) in body order.
const fn is_capsule(x: u8) -> bool {
    x >= 2 && x < 14
}

/// Number of capsule–capsule pairs in [`PAIRS`].
const N_CAPSULE_PAIRS: usize = {
    let mut n = 0;
    let mut k = 0;
    while k < N_PAIRS {
        if is_capsule(PAIRS[k].0) && is_capsule(PAIRS[k].1) {
            n += 1;
        }
        k += 1;
    }
    n
};

/// (code, a, b) of the pairs of two capsules (`capsules`) or not, in code order.
const fn pair_codes<const N: usize>(capsules: bool) -> [(u8, u8, u8); N] {
    let mut out = [(0u8, 0u8, 0u8); N];
    let (mut n, mut k) = (0, 0);
    while k < N_PAIRS {
        if (is_capsule(PAIRS[k].0) && is_capsule(PAIRS[k].1)) == capsules {
            out[n] = (k as u8, PAIRS[k].0, PAIRS[k].1);
            n += 1;
        }
        k += 1;
    }
    assert!(n == N);
    out
}

const CAPSULE_PAIRS: [(u8, u8, u8); N_CAPSULE_PAIRS] = pair_codes(true);
const OTHER_PAIRS: [(u8, u8, u8); N_PAIRS - N_CAPSULE_PAIRS] = pair_codes(false);

/// Clearance at a pose (model.md §11): the smallest distance between two bodies not joined to
/// each other (negative when they intersect), m, and the pair ([`PAIR_NAMES`]). `points` from
/// [`Device::leg_points`], `rot` the plate rotation ([`crate::Pose::rotation`]).
pub fn clearance_of(
    links: &LinkGeometry,
    lower_motor: LowerMotor,
    points: &LegPoints,
    rot: &Matrix3<f64>,
) -> (f64, u8) {
    min_distance(
        &solids(links, lower_motor, points, rot),
        f64::INFINITY,
        false,
    )
}

/// Whether two bodies intersect (clearance < 0) at a pose: [`min_distance`] stopping at the
/// first intersecting pair.
pub fn collides(
    links: &LinkGeometry,
    lower_motor: LowerMotor,
    points: &LegPoints,
    rot: &Matrix3<f64>,
) -> bool {
    min_distance(&solids(links, lower_motor, points, rot), 0.0, true).1 != NO_PAIR
}

/// [`clearance_of`] with the device's solids ([`Device::physical`]).
pub fn clearance(dev: &Device, points: &LegPoints, rot: &Matrix3<f64>) -> (f64, u8) {
    clearance_of(&dev.physical().links, dev.lower_motor(), points, rot)
}

impl Device {
    /// The clearance (m, negative when two bodies intersect) and its pair code ([`PAIR_NAMES`])
    /// at a pose; an error when the pose is unreachable (or not finite).
    pub fn clearance(&self, pose: &Pose) -> Result<(f64, u8)> {
        let ik = self.ik(pose)?;
        Ok(clearance(self, &self.leg_points(&ik), &pose.rotation()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pair_names_follow_the_pairs() {
        for (k, &(a, b)) in PAIRS.iter().enumerate() {
            assert_eq!(
                PAIR_NAMES[k],
                format!("{}/{}", BODY_NAMES[a as usize], BODY_NAMES[b as usize])
            );
        }
        assert_eq!(pair_name(NO_PAIR), "none");
    }

    #[test]
    fn joined_pairs_are_excluded() {
        for (a, b) in [
            ("plate", "lever_3"),
            ("l1_2", "lever_2"),
            ("l3_1", "motor_1"),
        ] {
            assert!(!PAIR_NAMES.contains(&format!("{a}/{b}").as_str()));
        }
        for n in ["lever_1/l3_2", "base/lever_1", "l4_1/motor_1", "plate/l1_1"] {
            assert!(PAIR_NAMES.contains(&n), "{n}");
        }
    }
}
