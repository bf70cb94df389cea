//! The plate pose u = (x, y, z, θx, θy, θz) (eq 1-2).
//!
//! | symbol       | here        | meaning                                            |
//! |--------------|-------------|----------------------------------------------------|
//! | (x, y, z)    | `p`         | position of {T}'s origin in {B}, m                 |
//! | θx, θy, θz   | `angles`    | R = Rot(x,θx)·Rot(y,θy)·Rot(z,θz) (eq 2), rad      |
//! | [R_b^t]      | `rotation()`| rotation of {T} in {B}                             |

use crate::error::Error;
use crate::error::Result;
use crate::lane::Lane;
use crate::lane::V3;
use nalgebra::{Matrix3, Vector3};

/// A plate pose in SI units. Laid out as the row (x, y, z, θx, θy, θz) ([`Pose::from_rows`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C)]
pub struct Pose {
    pub p: Vector3<f64>,
    pub angles: Vector3<f64>,
}

impl Pose {
    pub fn new(x: f64, y: f64, z: f64, theta_x: f64, theta_y: f64, theta_z: f64) -> Self {
        Pose {
            p: Vector3::new(x, y, z),
            angles: Vector3::new(theta_x, theta_y, theta_z),
        }
    }

    /// The home pose (0, 0, 0.150 m, 0, 0, 0) (model.md §1).
    pub fn home() -> Self {
        Pose::new(0.0, 0.0, 0.150, 0.0, 0.0, 0.0)
    }

    /// From `[x, y, z, θx, θy, θz]`.
    pub fn from_array(u: &[f64; 6]) -> Self {
        Pose::new(u[0], u[1], u[2], u[3], u[4], u[5])
    }

    /// Rows (x, y, z, θx, θy, θz) seen as poses, without a copy (a batch's input: measured, the
    /// copy into a `Vec<Pose>` took 1.5 ms of `evaluate`'s 45 ms on 200 000 poses).
    pub fn from_rows(rows: &[[f64; 6]]) -> &[Pose] {
        const _: () = assert!(
            std::mem::size_of::<Pose>() == std::mem::size_of::<[f64; 6]>()
                && std::mem::align_of::<Pose>() == std::mem::align_of::<[f64; 6]>()
        );
        // SAFETY: `Pose` is `repr(C)` of two `Vector3<f64>`, each a `repr(C)` nalgebra `Matrix`
        // whose only sized field is its `repr(transparent)` `ArrayStorage` of `[[f64; 3]; 1]`:
        // six f64 in the row's order, no padding (size and alignment checked above), and every
        // bit pattern is a valid pose. The new slice borrows `rows` for its lifetime.
        unsafe { std::slice::from_raw_parts(rows.as_ptr().cast::<Pose>(), rows.len()) }
    }

    /// From a slice of length 6.
    pub fn from_slice(u: &[f64]) -> Result<Self> {
        let a: &[f64; 6] = u.try_into().map_err(|_| Error::Shape {
            name: "pose",
            got: u.len(),
            expected: 6,
        })?;
        Ok(Pose::from_array(a))
    }

    pub fn to_array(&self) -> [f64; 6] {
        [
            self.p.x,
            self.p.y,
            self.p.z,
            self.angles.x,
            self.angles.y,
            self.angles.z,
        ]
    }

    /// Error on the first non-finite component.
    pub fn check_finite(&self) -> Result<()> {
        const NAMES: [&str; 6] = ["x", "y", "z", "theta_x", "theta_y", "theta_z"];
        for (name, value) in NAMES.iter().zip(self.to_array()) {
            if !value.is_finite() {
                return Err(Error::NonFinite { name, value });
            }
        }
        Ok(())
    }

    /// eq (2): R = Rot(x, θx) Rot(y, θy) Rot(z, θz) (`rotation` at `f64`).
    pub fn rotation(&self) -> Matrix3<f64> {
        let r = rotation([self.angles.x, self.angles.y, self.angles.z]);
        Matrix3::from_fn(|i, j| r[i][j])
    }

    /// Inverse of eq (2): the angles (θx, θy, θz) of a rotation matrix, θy in [-π/2, π/2]
    /// (`angles_of_entries`, the lanes' form too).
    pub fn angles_of(r: &Matrix3<f64>) -> Vector3<f64> {
        let (a, _) = angles_of_entries(r[(0, 0)], r[(0, 1)], r[(0, 2)], r[(1, 2)], r[(2, 2)]);
        Vector3::new(a[0], a[1], a[2])
    }

    /// This pose carried by a rotation of the whole scene by `angle` about the base z axis:
    /// p' = Rz p and R' = Rz R Rzᵀ, so that each plate point R c turns with the base. With
    /// `angle` = 120° this maps what leg m sees onto leg m + 1 (the device's 3-fold symmetry).
    pub fn rotated_about_z(&self, angle: f64) -> Pose {
        let rz = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), angle);
        let r = rz.matrix() * self.rotation() * rz.matrix().transpose();
        Pose {
            p: rz * self.p,
            angles: Pose::angles_of(&r),
        }
    }
}

/// Inverse of eq (2) over the lane type, from the entries R₀₀, R₀₁, R₀₂, R₁₂, R₂₂ of
/// R = Rot(x, θx) Rot(y, θy) Rot(z, θz): θx = atan2(-R₁₂, R₂₂), θy = atan2(R₀₂, cos θy) with
/// cos θy = √(R₀₀² + R₀₁²) (asin's value for a rotation, without an asin, and defined for a
/// slightly non-orthonormal R), θz = atan2(-R₀₁, R₀₀). Also returns cos θy (0 at gimbal lock,
/// where θx and θz are not separable).
#[inline(always)]
pub(crate) fn angles_of_entries<T: Lane>(r00: T, r01: T, r02: T, r12: T, r22: T) -> ([T; 3], T) {
    let cos_y = r00.hypot(r01);
    (
        [(-r12).atan2(r22), r02.atan2(cos_y), (-r01).atan2(r00)],
        cos_y,
    )
}

/// eq (2): R = Rot(x, θx) Rot(y, θy) Rot(z, θz) of the angles (θx, θy, θz), row-major.
#[inline(always)]
pub(crate) fn rotation<T: Lane>(angles: [T; 3]) -> [[T; 3]; 3] {
    let (sx, cx) = angles[0].sin_cos();
    let (sy, cy) = angles[1].sin_cos();
    let (sz, cz) = angles[2].sin_cos();
    [
        [cy * cz, -cy * sz, sy],
        [sx * sy * cz + cx * sz, -sx * sy * sz + cx * cz, -sx * cy],
        [-cx * sy * cz + sx * sz, cx * sy * sz + sx * cz, cx * cy],
    ]
}

/// eq (10-11): ᵐC = u_t + [R] ᵐc, the plate point `c_local` of {T} in {B}.
#[inline(always)]
pub(crate) fn plate_point<T: Lane>(p: V3<T>, rot: &[[T; 3]; 3], c_local: V3<T>) -> V3<T> {
    let cl = c_local;
    V3 {
        x: rot[0][0] * cl.x + rot[0][1] * cl.y + rot[0][2] * cl.z,
        y: rot[1][0] * cl.x + rot[1][1] * cl.y + rot[1][2] * cl.z,
        z: rot[2][0] * cl.x + rot[2][1] * cl.y + rot[2][2] * cl.z,
    }
    .add(p)
}

impl From<[f64; 6]> for Pose {
    fn from(u: [f64; 6]) -> Self {
        Pose::from_array(&u)
    }
}
