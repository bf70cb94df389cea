//! Device runtime: pose from encoders, wrench to torques, gravity compensation and safety in one
//! allocation-free, lock-free servo step (model.md §5-7, eq 3-7, 33-34).
//!
//! | symbol | here | meaning |
//! |--------|------|---------|
//! | q_A | `q_a` | measured motor angles (θ1¹, θ4¹, θ1², θ4², θ1³, θ4³), rad |
//! | θ5^m | `theta5` | the three θ5 sensor readings, rad |
//! | u = (p, R) | [`Pose`] | plate pose; increments u̇ = (v, ω) as eq (18) |
//! | r(u) = q_A^ik(u) - q_A | — | closure residual of the motor-only FK, each entry wrapped to (-π, π], rad |
//! | Δu = -\[G_u^A\]⁻¹ r | — | Newton step (eq 32); p += v, R ← exp(\[ω\]×) R |
//! | T_u | `wrench` | wanted plate wrench (force N, moment N·m about the plate centre, {B}) |
//! | T_u^G | [`Device::gravity_wrench`] | plate wrench that balances gravity |
//! | T_A = [G_A^u]ᵀ (s T_u + T_u^G) | `torques` | motor torques (eq 33-34), N·m |
//! | σ_i | `isotropy` | isotropy of the scaled forward Jacobian (eq 37-39) |
//! | s | `wrench_scale` | smooth singularity scaling of the wanted wrench, in [0, 1] |
//! | ε_fit | `fit_residual` | plate-fit residual of the sensor FK (model.md §5), m |
//!
//! The step ([`Servo::step`]) works on fixed-size stack values only: no heap allocation, no lock,
//! no panic on any input (every non-finite value is caught and turned into a fault status with zero
//! torque).

use crate::design::Device;
use crate::error::{Error, Result};
use crate::gravity::MassModel;
use crate::ik::IkSolution;
use crate::indices::NOMINAL_LENGTH;
use crate::leg::wrap;
use crate::pose::Pose;
use nalgebra::{Matrix6, Rotation3, Vector3, Vector6};

// ---------------------------------------------------------------------------------------------
// Forward kinematics from the six motor angles alone
// ---------------------------------------------------------------------------------------------

/// Settings of the Newton-Raphson motor-only forward kinematics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorFkSettings {
    /// Maximum number of Newton updates.
    pub max_iterations: u32,
    /// Converged when max |r| ≤ this, rad.
    pub tolerance: f64,
    /// Largest position change of one update, m (keeps a cold start on its assembly branch).
    pub max_step_position: f64,
    /// Largest rotation of one update, rad.
    pub max_step_angle: f64,
    /// Step halvings tried when an update leaves the reachable set or does not reduce max |r|.
    pub max_backtracks: u32,
}

impl Default for MotorFkSettings {
    fn default() -> Self {
        MotorFkSettings {
            max_iterations: 30,
            tolerance: 1e-12,
            max_step_position: 0.01,
            max_step_angle: 0.1,
            max_backtracks: 6,
        }
    }
}

impl MotorFkSettings {
    /// Error naming the first setting outside its domain.
    pub fn validate(&self) -> Result<()> {
        for (name, v, max) in [
            ("motor_fk.max_iterations", self.max_iterations, 10_000),
            ("motor_fk.max_backtracks", self.max_backtracks, 60),
        ] {
            if v > max {
                return Err(Error::InvalidOption {
                    name,
                    value: v.to_string(),
                    expected: if max == 60 {
                        "an integer from 0 to 60"
                    } else {
                        "an integer from 0 to 10000"
                    },
                });
            }
        }
        let positive = [
            ("motor_fk.tolerance", self.tolerance),
            ("motor_fk.max_step_position", self.max_step_position),
            ("motor_fk.max_step_angle", self.max_step_angle),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(name, v, "a finite value > 0"));
            }
        }
        Ok(())
    }
}

fn invalid(name: &'static str, value: f64, expected: &'static str) -> Error {
    Error::InvalidOption {
        name,
        value: value.to_string(),
        expected,
    }
}

/// Result of the motor-only forward kinematics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorFk {
    /// The last iterate (the solution when `converged`).
    pub pose: Pose,
    /// max |r| ≤ tolerance at `pose`.
    pub converged: bool,
    /// Newton updates applied.
    pub iterations: u32,
    /// max |q_A^ik(pose) - q_A| (wrapped), rad; infinite when the guess is not reachable.
    pub residual: f64,
    /// Inverse kinematics at `pose` (None when not even the guess is reachable).
    pub ik: Option<IkSolution>,
}

/// An angle difference wrapped to (-π, π] whatever multiple of 2π it is off by (an encoder that
/// counts turns): one shift (the kernel's [`wrap`], exact for |a| ≤ 3π), else a full reduction.
#[inline]
pub(crate) fn wrap_any(a: f64) -> f64 {
    let w = wrap(a);
    if w > -std::f64::consts::PI && w <= std::f64::consts::PI {
        return w;
    }
    if !a.is_finite() {
        return f64::NAN;
    }
    let two_pi = 2.0 * std::f64::consts::PI;
    let r = a - two_pi * (a / two_pi).round();
    wrap(r)
}

/// max |wrap(q_ik - q)| over the six motors.
#[inline]
fn closure_residual(ik: &IkSolution, q_a: &[f64; 6]) -> (Vector6<f64>, f64) {
    let q = ik.q_a();
    let mut r = Vector6::zeros();
    let mut m = 0.0f64;
    for k in 0..6 {
        r[k] = wrap_any(q[k] - q_a[k]);
        m = m.max(r[k].abs());
    }
    if m.is_nan() {
        m = f64::INFINITY;
    }
    (r, m)
}

/// u ⊕ α Δu: p += α v, R ← exp([α ω]×) R.
#[inline]
fn apply_increment(pose: &Pose, delta: &Vector6<f64>, alpha: f64) -> Pose {
    let v = Vector3::new(delta[0], delta[1], delta[2]) * alpha;
    let w = Vector3::new(delta[3], delta[4], delta[5]) * alpha;
    let r = Rotation3::new(w).matrix() * pose.rotation();
    Pose {
        p: pose.p + v,
        angles: Pose::angles_of(&r),
    }
}

impl Device {
    /// Forward kinematics from the six motor angles alone (no θ5 sensors): Newton-Raphson on the
    /// closure equations q_A^ik(u) = q_A, warm-started from `guess` (the previous pose in a servo
    /// loop). The Jacobian is [G_u^A] (eq 32), so the step is Δu = -[G_u^A]⁻¹ r, applied as a
    /// pose increment; angle differences are wrapped. Never panics: a non-finite input or an
    /// unreachable guess gives `converged = false`.
    ///
    /// The closure equations have up to 16 solutions (§II.2); this finds the one connected to
    /// the guess, so a cold start far from the answer may report no convergence (or, rarely, a
    /// different assembly mode). Per-update limits on the step keep it on its branch.
    pub fn fk_motors(&self, q_a: &[f64; 6], guess: &Pose, settings: &MotorFkSettings) -> MotorFk {
        let out = MotorFk {
            pose: *guess,
            converged: false,
            iterations: 0,
            residual: f64::INFINITY,
            ik: None,
        };
        if q_a.iter().any(|v| !v.is_finite()) {
            return out;
        }
        let Ok(ik) = self.ik(guess) else {
            return out;
        };
        self.fk_motors_from(q_a, guess, ik, settings)
    }

    /// [`Device::fk_motors`] with the inverse kinematics at the guess already known.
    fn fk_motors_from(
        &self,
        q_a: &[f64; 6],
        guess: &Pose,
        mut ik: IkSolution,
        settings: &MotorFkSettings,
    ) -> MotorFk {
        let mut out = MotorFk {
            pose: *guess,
            converged: false,
            iterations: 0,
            residual: f64::INFINITY,
            ik: None,
        };
        let mut pose = *guess;
        let (mut r, mut res) = closure_residual(&ik, q_a);
        out.ik = Some(ik);
        out.residual = res;
        while res > settings.tolerance && out.iterations < settings.max_iterations {
            let Ok(g) = self.g_u_a(&pose, &ik) else {
                break;
            };
            let Some(delta) = g.lu().solve(&r) else {
                break;
            };
            let mut delta = -delta;
            let (nv, nw) = (
                delta.fixed_rows::<3>(0).norm(),
                delta.fixed_rows::<3>(3).norm(),
            );
            let limit = (settings.max_step_position / nv).min(settings.max_step_angle / nw);
            if !(delta.iter().all(|x| x.is_finite())) {
                break;
            }
            if limit < 1.0 {
                delta *= limit;
            }
            let mut alpha = 1.0;
            let mut accepted = false;
            for _ in 0..=settings.max_backtracks {
                let trial = apply_increment(&pose, &delta, alpha);
                if let Ok(trial_ik) = self.ik(&trial) {
                    let (tr, tres) = closure_residual(&trial_ik, q_a);
                    if tres < res {
                        pose = trial;
                        ik = trial_ik;
                        r = tr;
                        res = tres;
                        accepted = true;
                        break;
                    }
                }
                alpha *= 0.5;
            }
            if !accepted {
                break;
            }
            out.iterations += 1;
        }
        out.pose = pose;
        out.ik = Some(ik);
        out.residual = res;
        out.converged = res <= settings.tolerance;
        out
    }
}

// ---------------------------------------------------------------------------------------------
// The servo step
// ---------------------------------------------------------------------------------------------

/// How the singularity scaling measures the isotropy σ_i (eq 39).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum IsotropyEstimate {
    /// σ_min/σ_max from a singular value decomposition of [*G_A^u] (exact, slower).
    Exact,
    /// 1/(‖M‖_F ‖M⁻¹‖_F) with M = \[G_u^A\]\[S\]⁻¹: a bound with σ_i/6 ≤ estimate ≤ σ_i, so it never
    /// overstates the distance from a singularity; costs a few dozen flops given [G_A^u].
    #[default]
    Frobenius,
}

/// Settings of the servo step. Every limit is applied in the step; defaults follow Table 4.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoSettings {
    pub motor_fk: MotorFkSettings,
    /// Use the three θ5 sensors (closed-form FK and the consistency checks). Without them the pose
    /// comes from the motor-only FK alone and no sensor fault can be raised.
    pub use_theta5: bool,
    /// Per-motor torque limits |T_A,n| ≤ limit, N·m, paper order (θ1¹, θ4¹, θ1², θ4², θ1³, θ4³).
    /// When exceeded the whole torque vector is scaled down (its direction kept).
    pub torque_limits: [f64; 6],
    /// Largest rendered force |f|, N (Table 4's payload: 20 N).
    pub max_force: f64,
    /// Largest rendered moment |m|, N·m (Table 4's payload: 1 N·m).
    pub max_moment: f64,
    /// Isotropy at and below which the wanted wrench is scaled to zero.
    pub isotropy_stop: f64,
    /// Isotropy at and above which the wanted wrench is rendered in full; between the two the
    /// scale rises smoothly (C¹ smoothstep).
    pub isotropy_full: f64,
    pub isotropy_estimate: IsotropyEstimate,
    /// l_NL of eq (38), m.
    pub nominal_length: f64,
    /// Sensor fault when the plate-fit residual of the sensor FK exceeds this, m.
    pub max_fit_residual: f64,
    /// Sensor fault when the sensor FK and the motor-only FK positions differ by more, m.
    pub max_disagreement_position: f64,
    /// Sensor fault when their orientations differ by more (angle of R_s R_mᵀ), rad.
    pub max_disagreement_angle: f64,
    /// Add the mass model's gravity torques T^G.
    pub gravity_compensation: bool,
    /// The motor-only FK starts from the sensor pose when that pose's closure residual
    /// max |q_A^ik(u_s) - q_A| is at most this, rad; otherwise from the previous pose (then the
    /// two FK are independent and their disagreement is the sensor check).
    pub sensor_start_residual: f64,
    /// Without θ5 sensors: largest plate displacement between two consecutive steps, m; a
    /// larger jump of the motor-only FK is taken as an assembly-mode change ([`StepStatus::PoseLost`]).
    pub max_pose_step_position: f64,
    /// Without θ5 sensors: largest plate rotation between two consecutive steps, rad.
    pub max_pose_step_angle: f64,
}

impl Default for ServoSettings {
    fn default() -> Self {
        ServoSettings {
            motor_fk: MotorFkSettings::default(),
            use_theta5: true,
            torque_limits: [5.0, 15.0, 5.0, 15.0, 5.0, 15.0],
            max_force: 20.0,
            max_moment: 1.0,
            isotropy_stop: 0.002,
            isotropy_full: 0.01,
            isotropy_estimate: IsotropyEstimate::default(),
            nominal_length: NOMINAL_LENGTH,
            max_fit_residual: 2e-4,
            max_disagreement_position: 5e-4,
            max_disagreement_angle: 5e-3,
            gravity_compensation: true,
            sensor_start_residual: 1e-3,
            max_pose_step_position: 0.05,
            max_pose_step_angle: 0.5,
        }
    }
}

impl ServoSettings {
    /// Error naming the first setting outside its domain.
    pub fn validate(&self) -> Result<()> {
        self.motor_fk.validate()?;
        const NAMES: [&str; 6] = [
            "torque_limits[0]",
            "torque_limits[1]",
            "torque_limits[2]",
            "torque_limits[3]",
            "torque_limits[4]",
            "torque_limits[5]",
        ];
        for (name, v) in NAMES.iter().zip(self.torque_limits) {
            if !(v.is_finite() && v >= 0.0) {
                return Err(invalid(name, v, "a finite torque >= 0 N·m"));
            }
        }
        let non_negative = [
            ("max_force", self.max_force),
            ("max_moment", self.max_moment),
            ("isotropy_stop", self.isotropy_stop),
            ("max_fit_residual", self.max_fit_residual),
            ("max_disagreement_position", self.max_disagreement_position),
            ("max_disagreement_angle", self.max_disagreement_angle),
            ("sensor_start_residual", self.sensor_start_residual),
        ];
        let positive = [
            ("max_pose_step_position", self.max_pose_step_position),
            ("max_pose_step_angle", self.max_pose_step_angle),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(name, v, "a finite value > 0"));
            }
        }
        for (name, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(invalid(name, v, "a finite value >= 0"));
            }
        }
        if !(self.isotropy_full.is_finite() && self.isotropy_full > self.isotropy_stop) {
            return Err(invalid(
                "isotropy_full",
                self.isotropy_full,
                "finite and > isotropy_stop",
            ));
        }
        if !(self.nominal_length.is_finite() && self.nominal_length > 0.0) {
            return Err(invalid(
                "nominal_length",
                self.nominal_length,
                "a finite length > 0 m",
            ));
        }
        Ok(())
    }
}

/// Outcome of one servo step. Every status other than `Ok` is a fault: the torques are zero.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[repr(u32)]
pub enum StepStatus {
    /// Torques computed (possibly limited, see [`StepFlags`]).
    #[default]
    Ok = 0,
    /// An encoder, a θ5 reading or the wanted wrench is NaN or infinite.
    NonFiniteInput = 1,
    /// θ5 sensors inconsistent: no assembly, plate-fit residual too large, or sensor FK and
    /// motor-only FK disagree.
    SensorInconsistent = 2,
    /// The motor-only FK did not converge (pose unknown).
    MotorFkNotConverged = 3,
    /// [G_u^A] singular at the pose (serial or parallel singularity), or a torque not finite.
    Singular = 4,
    /// Without θ5 sensors: the pose is no longer known to be the one continuously connected to
    /// the trusted start (an assembly-mode change: the sign of det [G_u^A] or the branch
    /// signature of a leg changed, or the pose jumped beyond `max_pose_step_*`; or the
    /// motor-only FK was lost). Latched: every step reports it with zero torque until the servo
    /// is re-seeded with [`Servo::reset`] (device at the homing pose) or
    /// [`Servo::set_previous_pose`] (a known pose).
    PoseLost = 5,
}

impl StepStatus {
    /// Every status in code order (`StepStatus as u32` is the index).
    pub const ALL: [StepStatus; 6] = [
        StepStatus::Ok,
        StepStatus::NonFiniteInput,
        StepStatus::SensorInconsistent,
        StepStatus::MotorFkNotConverged,
        StepStatus::Singular,
        StepStatus::PoseLost,
    ];

    /// The statuses' names in code order (the bindings' and the report's).
    pub const NAMES: [&'static str; 6] = [
        "ok",
        "non_finite_input",
        "sensor_inconsistent",
        "motor_fk_not_converged",
        "singular",
        "pose_lost",
    ];

    /// This status's name ([`StepStatus::NAMES`]).
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }
}

/// Bit flags of a step (informational; not faults).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct StepFlags(pub u32);

impl StepFlags {
    /// The wanted force or moment exceeded `max_force` / `max_moment` and was scaled down.
    pub const WRENCH_LIMITED: u32 = 1;
    /// A motor torque exceeded its limit: the torque vector was scaled down.
    pub const TORQUE_LIMITED: u32 = 1 << 1;
    /// The isotropy is below `isotropy_full`: the wanted wrench was scaled by s < 1.
    pub const NEAR_SINGULAR: u32 = 1 << 2;
    /// No previous pose (first step or after a pose loss): nothing to warm-start from.
    pub const COLD_START: u32 = 1 << 3;

    #[inline]
    pub fn contains(&self, bit: u32) -> bool {
        self.0 & bit != 0
    }
}

/// Inputs of one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepInput {
    /// Motor angles, paper order, rad.
    pub q_a: [f64; 6],
    /// θ5 sensor readings of legs 1-3, rad (ignored when `use_theta5` is false).
    pub theta5: [f64; 3],
    /// Wanted plate wrench (f_x, f_y, f_z N, m_x, m_y, m_z N·m), {B}, about the plate centre.
    pub wrench: [f64; 6],
}

/// Outputs of one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOutput {
    pub status: StepStatus,
    pub flags: StepFlags,
    /// Motor torques to command, N·m, paper order. Always finite and within the limits; zero
    /// on a fault.
    pub torques: [f64; 6],
    /// The gravity part T^G before limiting, N·m (zero without a mass model).
    pub gravity_torques: [f64; 6],
    /// The plate wrench the commanded torques render beyond gravity compensation,
    /// [G_u^A]ᵀ T_A - T_u^G (eq 34).
    pub wrench: [f64; 6],
    /// Pose (motor-only FK, cross-checked by the sensors); the last known pose on a fault.
    pub pose: Pose,
    /// σ_i as measured by `isotropy_estimate` (0 when unknown).
    pub isotropy: f64,
    /// Singularity scale s applied to the wanted wrench.
    pub wrench_scale: f64,
    /// Scale applied to the torque vector by the torque limits (1 when within limits).
    pub torque_scale: f64,
    /// Plate-fit residual of the sensor FK, m (NaN when the sensors are unused or failed).
    pub fit_residual: f64,
    /// |p_sensor - p_motor|, m (NaN when not compared).
    pub disagreement_position: f64,
    /// Rotation angle between the two orientations, rad (NaN when not compared).
    pub disagreement_angle: f64,
    /// Newton updates of the motor-only FK.
    pub fk_iterations: u32,
}

impl Default for StepOutput {
    fn default() -> Self {
        StepOutput {
            status: StepStatus::Ok,
            flags: StepFlags::default(),
            torques: [0.0; 6],
            gravity_torques: [0.0; 6],
            wrench: [0.0; 6],
            pose: Pose::home(),
            isotropy: 0.0,
            wrench_scale: 0.0,
            torque_scale: 1.0,
            fit_residual: f64::NAN,
            disagreement_position: f64::NAN,
            disagreement_angle: f64::NAN,
            fk_iterations: 0,
        }
    }
}

/// C¹ smoothstep from 0 at `lo` to 1 at `hi`.
#[inline]
fn smoothstep(lo: f64, hi: f64, x: f64) -> f64 {
    let t = ((x - lo) / (hi - lo)).clamp(0.0, 1.0);
    if t.is_nan() {
        return 0.0;
    }
    t * t * (3.0 - 2.0 * t)
}

/// Rotation angle of R_a R_bᵀ, rad.
#[inline]
fn rotation_distance(a: &Pose, b: &Pose) -> f64 {
    let m = a.rotation() * b.rotation().transpose();
    // atan2(sin, cos) of the rotation angle: accurate near zero, unlike acos of the trace.
    let s = 0.5
        * Vector3::new(
            m[(2, 1)] - m[(1, 2)],
            m[(0, 2)] - m[(2, 0)],
            m[(1, 0)] - m[(0, 1)],
        )
        .norm();
    s.atan2(0.5 * (m.trace() - 1.0))
}

/// Frobenius isotropy estimate 1/(‖M‖_F ‖M⁻¹‖_F), M = [G_u^A][S]⁻¹, M⁻¹ = [S][G_A^u].
#[inline]
fn frobenius_isotropy(g_u_a: &Matrix6<f64>, g_a_u: &Matrix6<f64>, l_nl: f64) -> f64 {
    let mut m2 = 0.0;
    let mut inv2 = 0.0;
    for j in 0..6 {
        let s = if j < 3 { 1.0 } else { 1.0 / l_nl };
        for i in 0..6 {
            m2 += (g_u_a[(i, j)] * s).powi(2);
            // Row j of [S][G_A^u]: scaled like column j of M.
            inv2 += (g_a_u[(j, i)] / s).powi(2);
        }
    }
    let v = 1.0 / (m2 * inv2).sqrt();
    if v.is_finite() {
        v
    } else {
        0.0
    }
}

/// What [`Servo::sense`] established and [`Servo::actuate`] uses: the pose, [G_A^u]ᵀ and the
/// gravity wrench at that pose.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Sensed {
    /// [G_u^A] (eq 32).
    g_u_a: Matrix6<f64>,
    /// ([G_u^A]ᵀ)⁻¹ = [G_A^u]ᵀ (eq 33).
    g_a_u_t: Matrix6<f64>,
    /// T_u^G at the pose (zero without gravity compensation).
    w_g: Vector6<f64>,
}

/// The servo loop of one device: constant description, the previous pose (the warm start) and
/// what the last [`Servo::sense`] found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Servo {
    device: Device,
    mass: MassModel,
    settings: ServoSettings,
    previous: Option<Pose>,
    /// Without θ5 sensors: the assembly mode of the trusted pose (None until known).
    mode: Option<AssemblyMode>,
    /// Without θ5 sensors: the pose was lost; latched until re-seeded.
    lost: bool,
    /// The last sense: its report and, when it succeeded, the matrices for actuate.
    last: (StepOutput, Option<Sensed>),
}

/// What tells the assembly modes of the closure equations apart along a continuous motion
/// (model.md §5-6): the sign of det [G_u^A] (it changes only through a parallel singularity)
/// and, per leg, on which side of the line F→E the lower contact point D lies in the lower arm
/// plane (which of the two circle-sphere intersections of eq 3-4 the pose uses).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct AssemblyMode {
    det_positive: bool,
    branches: [bool; 3],
}

impl AssemblyMode {
    fn of(ik: &IkSolution, g_u_a: &Matrix6<f64>) -> Option<Self> {
        let det = g_u_a.determinant();
        if !(det.is_finite() && det != 0.0) {
            return None;
        }
        let branches = ik.legs.map(|l| {
            let normal = l.h.cross(&l.n);
            (l.d - l.f).cross(&(l.e - l.f)).dot(&normal) > 0.0
        });
        Some(AssemblyMode {
            det_positive: det > 0.0,
            branches,
        })
    }

    fn at(device: &Device, pose: &Pose) -> Option<Self> {
        let ik = device.ik(pose).ok()?;
        let g = device.g_u_a(pose, &ik).ok()?;
        AssemblyMode::of(&ik, &g)
    }
}

/// Zero torque and a fault status.
#[inline]
fn fault(mut out: StepOutput, status: StepStatus) -> StepOutput {
    out.status = status;
    out.torques = [0.0; 6];
    out.wrench = [0.0; 6];
    out
}

impl Servo {
    /// A servo loop; validates the mass model and the settings.
    pub fn new(device: Device, mass: MassModel, settings: ServoSettings) -> Result<Self> {
        mass.validate()?;
        settings.validate()?;
        Ok(Servo {
            device,
            mass,
            settings,
            previous: None,
            mode: None,
            lost: false,
            last: (
                fault(StepOutput::default(), StepStatus::MotorFkNotConverged),
                None,
            ),
        })
    }

    pub fn device(&self) -> &Device {
        &self.device
    }

    pub fn mass(&self) -> &MassModel {
        &self.mass
    }

    pub fn settings(&self) -> &ServoSettings {
        &self.settings
    }

    /// The warm start of the next step (None before the first step or after a pose loss).
    pub fn previous_pose(&self) -> Option<Pose> {
        self.previous
    }

    /// Forget the warm start and the last sense: the next step starts from the sensor FK, or
    /// without θ5 sensors from the homing pose [`Pose::home`] (so call it with the device there).
    /// Clears a latched [`StepStatus::PoseLost`].
    pub fn reset(&mut self) {
        self.previous = None;
        self.mode = None;
        self.lost = false;
        self.last = (
            fault(StepOutput::default(), StepStatus::MotorFkNotConverged),
            None,
        );
    }

    /// Set the warm start explicitly (for a device started at a known pose without θ5 sensors):
    /// the trusted start of the next steps. Clears a latched [`StepStatus::PoseLost`]; `None`
    /// is [`Servo::reset`]'s homing start.
    pub fn set_previous_pose(&mut self, pose: Option<Pose>) {
        self.previous = pose.filter(|p| p.check_finite().is_ok());
        self.mode = self
            .previous
            .and_then(|p| AssemblyMode::at(&self.device, &p));
        self.lost = false;
    }

    /// Without θ5 sensors: the pose was lost and the servo faults until re-seeded.
    pub fn pose_lost(&self) -> bool {
        self.lost
    }

    /// One servo step: [`Servo::sense`] then [`Servo::actuate`] with the wanted wrench.
    /// Allocation-free, lock-free and panic-free. On any fault the torques are zero.
    pub fn step(&mut self, input: &StepInput) -> StepOutput {
        let sensed = self.sense(&input.q_a, &input.theta5);
        if input.wrench.iter().any(|v| !v.is_finite()) {
            return fault(sensed, StepStatus::NonFiniteInput);
        }
        if sensed.status != StepStatus::Ok {
            return sensed;
        }
        self.actuate(&input.wrench)
    }

    /// First half of a step: the pose from the encoders (motor-only FK warm-started from the
    /// previous pose, cross-checked against the closed-form FK with the θ5 sensors), [G_u^A],
    /// its inverse, the isotropy and the gravity wrench. Returns the report with zero torques;
    /// a renderer computes its wrench from `pose` and then calls [`Servo::actuate`].
    pub fn sense(&mut self, q_a: &[f64; 6], theta5: &[f64; 3]) -> StepOutput {
        let (out, sensed) = self.sense_inner(q_a, theta5);
        self.last = (out, sensed);
        out
    }

    fn sense_inner(&mut self, q_a: &[f64; 6], theta5: &[f64; 3]) -> (StepOutput, Option<Sensed>) {
        let mut out = StepOutput {
            pose: self.previous.unwrap_or_else(Pose::home),
            ..StepOutput::default()
        };
        let st = &self.settings;
        let dev = &self.device;
        // 0. Without θ5 sensors a lost pose stays lost until re-seeded.
        if self.lost {
            return (fault(out, StepStatus::PoseLost), None);
        }
        // 1. Inputs.
        let theta5_bad = st.use_theta5 && theta5.iter().any(|v| !v.is_finite());
        if q_a.iter().any(|v| !v.is_finite()) || theta5_bad {
            return (fault(out, StepStatus::NonFiniteInput), None);
        }
        // 2. Closed-form FK with the θ5 sensors (eq 3-7).
        let sensor = if st.use_theta5 {
            match dev.fk(q_a, theta5) {
                Ok(s) => {
                    out.fit_residual = s.residual;
                    Some(s)
                }
                Err(_) => return (fault(out, StepStatus::SensorInconsistent), None),
            }
        } else {
            None
        };
        // 3. Motor-only FK. When the sensor pose nearly closes the motor loops (max |r| ≤
        //    sensor_start_residual) Newton starts there (usually 0 updates); otherwise from the
        //    previous pose, independently of the sensors.
        let from_sensor = sensor.as_ref().and_then(|s| {
            let ik = dev.ik(&s.pose).ok()?;
            (closure_residual(&ik, q_a).1 <= st.sensor_start_residual).then_some((s.pose, ik))
        });
        let cold = self.previous.is_none();
        if cold {
            out.flags.0 |= StepFlags::COLD_START;
        }
        let mfk = match (from_sensor, self.previous) {
            (Some((start, ik)), _) => dev.fk_motors_from(q_a, &start, ik, &st.motor_fk),
            (None, Some(previous)) => dev.fk_motors(q_a, &previous, &st.motor_fk),
            (None, None) => {
                let start = sensor.map(|s| s.pose).unwrap_or_else(Pose::home);
                dev.fk_motors(q_a, &start, &st.motor_fk)
            }
        };
        out.fk_iterations = mfk.iterations;
        let ik = match (mfk.converged, mfk.ik) {
            (true, Some(ik)) => ik,
            _ => {
                self.previous = None;
                if !st.use_theta5 {
                    // Nothing can re-seed a motor-only servo but the caller.
                    self.lost = true;
                }
                return (fault(out, StepStatus::MotorFkNotConverged), None);
            }
        };
        let pose = mfk.pose;
        // 3b. Without θ5 sensors, the pose must be the one continuously connected to the trusted
        //     start: a step no larger than max_pose_step_* from the previous pose.
        if !st.use_theta5 {
            if let Some(previous) = self.previous.filter(|_| !cold) {
                if (pose.p - previous.p).norm() > st.max_pose_step_position
                    || rotation_distance(&pose, &previous) > st.max_pose_step_angle
                {
                    self.lost = true;
                    self.previous = None;
                    return (fault(out, StepStatus::PoseLost), None);
                }
            }
        }
        let prior = out.pose;
        out.pose = pose;
        self.previous = Some(pose);
        // 4. Sensor consistency.
        if let Some(s) = &sensor {
            out.disagreement_position = (s.pose.p - pose.p).norm();
            out.disagreement_angle = rotation_distance(&s.pose, &pose);
            if !(s.residual <= st.max_fit_residual
                && out.disagreement_position <= st.max_disagreement_position
                && out.disagreement_angle <= st.max_disagreement_angle)
            {
                return (fault(out, StepStatus::SensorInconsistent), None);
            }
        }
        // 5. Jacobian (eq 32) with the gravity wrench when compensating (one pass), its inverse
        //    (eq 33) and the isotropy (eq 39).
        let gravity = st.gravity_compensation && !self.mass.is_zero();
        let jac = if gravity {
            dev.g_u_a_and_gravity_wrench(&pose, &ik, &self.mass)
        } else {
            dev.g_u_a(&pose, &ik).map(|g| (g, Vector6::zeros()))
        };
        let Ok((g_u_a, w_g)) = jac else {
            return (fault(out, StepStatus::Singular), None);
        };
        // 5b. Without θ5 sensors: the same assembly mode as the trusted start (home after
        //     new/reset). A singular pose keeps the last known mode.
        if !st.use_theta5 {
            let reference = match self.mode {
                Some(m) => Some(m),
                None if cold => AssemblyMode::at(dev, &Pose::home()),
                None => None,
            };
            if let Some(mode) = AssemblyMode::of(&ik, &g_u_a) {
                if reference.is_some_and(|r| r != mode) {
                    self.lost = true;
                    self.previous = None;
                    out.pose = prior;
                    return (fault(out, StepStatus::PoseLost), None);
                }
                self.mode = Some(mode);
            }
        }
        let Some(g_a_u_t) = g_u_a.transpose().lu().try_inverse() else {
            return (fault(out, StepStatus::Singular), None);
        };
        if g_a_u_t.iter().any(|x| !x.is_finite()) {
            return (fault(out, StepStatus::Singular), None);
        }
        out.isotropy = match st.isotropy_estimate {
            IsotropyEstimate::Exact => crate::indices::inverse_isotropy(&g_u_a, st.nominal_length),
            IsotropyEstimate::Frobenius => {
                frobenius_isotropy(&g_u_a, &g_a_u_t.transpose(), st.nominal_length)
            }
        };
        out.wrench_scale = smoothstep(st.isotropy_stop, st.isotropy_full, out.isotropy);
        if out.wrench_scale < 1.0 {
            out.flags.0 |= StepFlags::NEAR_SINGULAR;
        }
        // 6. Gravity torques T^G (virtual work).
        let t_g = g_a_u_t * w_g;
        out.gravity_torques = t_g.into();
        (
            out,
            Some(Sensed {
                g_u_a,
                g_a_u_t,
                w_g,
            }),
        )
    }

    /// Second half of a step: the torques for the wanted plate wrench at the pose of the last
    /// [`Servo::sense`], T_A = [G_A^u]ᵀ (s T_u + T_u^G) (eq 34), with the payload limits, the
    /// singularity scale s and the per-motor torque limits. Zero torque with the sense's fault
    /// status when that sense failed, or `NonFiniteInput` for a non-finite wrench.
    pub fn actuate(&mut self, wrench: &[f64; 6]) -> StepOutput {
        let (mut out, sensed) = self.last;
        let Some(sensed) = sensed else {
            return out;
        };
        let st = &self.settings;
        if wrench.iter().any(|v| !v.is_finite()) {
            return fault(out, StepStatus::NonFiniteInput);
        }
        // 7. Wanted wrench: payload limits, then the singularity scale.
        let mut w = Vector6::from_column_slice(wrench);
        let (f, m) = (w.fixed_rows::<3>(0).norm(), w.fixed_rows::<3>(3).norm());
        if f > st.max_force {
            w.fixed_rows_mut::<3>(0).scale_mut(st.max_force / f);
            out.flags.0 |= StepFlags::WRENCH_LIMITED;
        }
        if m > st.max_moment {
            w.fixed_rows_mut::<3>(3).scale_mut(st.max_moment / m);
            out.flags.0 |= StepFlags::WRENCH_LIMITED;
        }
        w *= out.wrench_scale;
        // 8. eq (34) and the torque limits: scale the whole vector, keeping its direction.
        let mut t = sensed.g_a_u_t * (w + sensed.w_g);
        let mut scale = 1.0f64;
        for k in 0..6 {
            let lim = st.torque_limits[k];
            let a = t[k].abs();
            if a > lim {
                scale = scale.min(lim / a);
            }
        }
        if !scale.is_finite() || t.iter().any(|x| !x.is_finite()) {
            return fault(out, StepStatus::Singular);
        }
        if scale < 1.0 {
            out.flags.0 |= StepFlags::TORQUE_LIMITED;
            t *= scale;
        }
        out.torque_scale = scale;
        // Final guard: every torque finite and within its limit.
        for k in 0..6 {
            let lim = st.torque_limits[k];
            out.torques[k] = t[k].clamp(-lim, lim);
        }
        let rendered =
            sensed.g_u_a.transpose() * Vector6::from_column_slice(&out.torques) - sensed.w_g;
        out.wrench = rendered.into();
        out
    }
}
