//! Bindings of the core's servo runtime (`parahaptic::runtime`, `parahaptic::gravity`) for
//! prototyping: motor-only FK and wrench → torques over batches (GIL released), and the servo
//! step itself as a `ServoLoop` class. Thin: numpy in, numpy out, errors → `ValueError`.
//!
//! | Python (`parahaptic._core`) | core |
//! |-----------------------------|------|
//! | `fk_motors(device, q_a (N,6), guess (N,6) or None)` | [`parahaptic::Device::fk_motors`] |
//! | `torques(device, poses (N,6), wrenches (N,6))` | [`parahaptic::Device::torques`] (eq 34) |
//! | `gravity_torques(device, poses (N,6), mass (6,))` | [`parahaptic::Device::gravity_torques`] |
//! | `ServoLoop(device, ...)` | [`parahaptic::Servo`] |

use crate::{poses, rows, same_rows, PyDevice};
use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use parahaptic::{
    batch, Device, IsotropyEstimate, MassModel, MotorFkSettings, Pose, Servo, ServoSettings,
    StepInput, StepOutput, StepStatus,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// (values (N, 6), ok (N,)) as returned by the batch functions.
type RowsAndOk<'py> = PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<bool>>)>;

fn value_error(e: parahaptic::Error) -> PyErr {
    PyValueError::new_err(e.to_string())
}

fn mass_model(mass: Option<PyReadonlyArray1<'_, f64>>) -> PyResult<MassModel> {
    let Some(m) = mass else {
        return Ok(MassModel::default());
    };
    let m = m.as_array();
    if m.len() != 6 {
        return Err(PyValueError::new_err(format!(
            "mass must be (plate, l1, l2, l3, l4, l5) in kg, got {} values",
            m.len()
        )));
    }
    MassModel::new(m[0], m[1], m[2], m[3], m[4], m[5]).map_err(value_error)
}

fn flat<const K: usize>(n: usize, data: impl Iterator<Item = [f64; K]>) -> Array2<f64> {
    Array2::from_shape_vec((n, K), data.flatten().collect()).expect("n*K values")
}

/// Motor-only FK of (N, 6) motor angles from (N, 6) guesses (None: home) ->
/// (pose (N, 6), converged (N,), iterations (N,), residual (N,)).
#[pyfunction]
#[pyo3(signature = (device, q_a, guess=None, max_iterations=None, tolerance=None))]
#[allow(clippy::type_complexity)]
pub fn fk_motors<'py>(
    py: Python<'py>,
    device: &PyDevice,
    q_a: PyReadonlyArray2<'py, f64>,
    guess: Option<PyReadonlyArray2<'py, f64>>,
    max_iterations: Option<u32>,
    tolerance: Option<f64>,
) -> PyResult<(
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<u32>>,
    Bound<'py, PyArray1<f64>>,
)> {
    let q = rows::<6>(&q_a, "q_a")?;
    let g = match guess {
        Some(g) => poses(&g)?,
        None => vec![Pose::home(); q.len()],
    };
    same_rows(("q_a", q.len()), ("guess", g.len()))?;
    let mut st = MotorFkSettings::default();
    if let Some(n) = max_iterations {
        st.max_iterations = n;
    }
    if let Some(t) = tolerance {
        st.tolerance = t;
    }
    st.validate().map_err(value_error)?;
    let dev: Device = device.inner;
    let pairs: Vec<([f64; 6], Pose)> = q.into_iter().zip(g).collect();
    let out = py.allow_threads(|| batch::map(&pairs, |(q, g)| dev.fk_motors(q, g, &st)));
    let n = out.len();
    let pose = flat(n, out.iter().map(|m| m.pose.to_array()));
    let conv = Array1::from_iter(out.iter().map(|m| m.converged));
    let iters = Array1::from_iter(out.iter().map(|m| m.iterations));
    let res = Array1::from_iter(out.iter().map(|m| m.residual));
    Ok((
        pose.into_pyarray(py),
        conv.into_pyarray(py),
        iters.into_pyarray(py),
        res.into_pyarray(py),
    ))
}

/// Motor torques T_A = [G_A^u]ᵀ T_u (eq 34) of (N, 6) wrenches at (N, 6) poses ->
/// (torques (N, 6), ok (N,)); rows that are unreachable or singular are NaN with ok = False.
#[pyfunction]
pub fn torques<'py>(
    py: Python<'py>,
    device: &PyDevice,
    poses_in: PyReadonlyArray2<'py, f64>,
    wrenches: PyReadonlyArray2<'py, f64>,
) -> RowsAndOk<'py> {
    let ps = poses(&poses_in)?;
    let ws = rows::<6>(&wrenches, "wrenches")?;
    same_rows(("poses", ps.len()), ("wrenches", ws.len()))?;
    let dev: Device = device.inner;
    let pairs: Vec<(Pose, [f64; 6])> = ps.into_iter().zip(ws).collect();
    let out: Vec<Option<[f64; 6]>> = py.allow_threads(|| {
        batch::map(&pairs, |(p, w)| {
            let ik = dev.ik(p).ok()?;
            let g = dev.g_u_a(p, &ik).ok()?;
            Device::torques(&g, &(*w).into()).ok().map(Into::into)
        })
    });
    let n = out.len();
    let t = flat(n, out.iter().map(|t| t.unwrap_or([f64::NAN; 6])));
    let ok = Array1::from_iter(out.iter().map(Option::is_some));
    Ok((t.into_pyarray(py), ok.into_pyarray(py)))
}

/// Gravity torques T^G (model.md §9) at (N, 6) poses for mass (plate, l1, l2, l3, l4, l5) kg ->
/// (torques (N, 6), ok (N,)).
#[pyfunction]
pub fn gravity_torques<'py>(
    py: Python<'py>,
    device: &PyDevice,
    poses_in: PyReadonlyArray2<'py, f64>,
    mass: PyReadonlyArray1<'py, f64>,
) -> RowsAndOk<'py> {
    let ps = poses(&poses_in)?;
    let m = mass_model(Some(mass))?;
    let dev: Device = device.inner;
    let out: Vec<Option<[f64; 6]>> = py.allow_threads(|| {
        batch::map(&ps, |p| {
            let ik = dev.ik(p).ok()?;
            dev.gravity_torques(p, &ik, &m).ok().map(Into::into)
        })
    });
    let n = out.len();
    let t = flat(n, out.iter().map(|t| t.unwrap_or([f64::NAN; 6])));
    let ok = Array1::from_iter(out.iter().map(Option::is_some));
    Ok((t.into_pyarray(py), ok.into_pyarray(py)))
}

fn status_name(s: StepStatus) -> &'static str {
    match s {
        StepStatus::Ok => "ok",
        StepStatus::NonFiniteInput => "non_finite_input",
        StepStatus::SensorInconsistent => "sensor_inconsistent",
        StepStatus::MotorFkNotConverged => "motor_fk_not_converged",
        StepStatus::Singular => "singular",
    }
}

fn step_dict<'py>(py: Python<'py>, o: &StepOutput) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("status", status_name(o.status))?;
    d.set_item("flags", o.flags.0)?;
    d.set_item("torques", o.torques.to_vec().into_pyarray(py))?;
    d.set_item(
        "gravity_torques",
        o.gravity_torques.to_vec().into_pyarray(py),
    )?;
    d.set_item("wrench", o.wrench.to_vec().into_pyarray(py))?;
    d.set_item("pose", o.pose.to_array().to_vec().into_pyarray(py))?;
    d.set_item("isotropy", o.isotropy)?;
    d.set_item("wrench_scale", o.wrench_scale)?;
    d.set_item("torque_scale", o.torque_scale)?;
    d.set_item("fit_residual", o.fit_residual)?;
    d.set_item("disagreement_position", o.disagreement_position)?;
    d.set_item("disagreement_angle", o.disagreement_angle)?;
    d.set_item("fk_iterations", o.fk_iterations)?;
    Ok(d)
}

fn fixed<const K: usize>(a: &PyReadonlyArray1<'_, f64>, what: &str) -> PyResult<[f64; K]> {
    let v = a.as_array();
    if v.len() != K {
        return Err(PyValueError::new_err(format!(
            "{what} must have {K} values, got {}",
            v.len()
        )));
    }
    Ok(std::array::from_fn(|k| v[k]))
}

/// The servo loop of one device (allocation-free step in the core; here for prototyping).
#[pyclass(name = "ServoLoop", module = "parahaptic._core")]
pub struct PyServoLoop {
    inner: Servo,
}

#[pymethods]
impl PyServoLoop {
    #[new]
    #[pyo3(signature = (
        device, mass=None, *, use_theta5=true, torque_limits=None, max_force=20.0,
        max_moment=1.0, isotropy_stop=None, isotropy_full=None, isotropy_exact=false,
        gravity_compensation=true, max_fit_residual=None, max_disagreement_position=None,
        max_disagreement_angle=None
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        device: &PyDevice,
        mass: Option<PyReadonlyArray1<'_, f64>>,
        use_theta5: bool,
        torque_limits: Option<PyReadonlyArray1<'_, f64>>,
        max_force: f64,
        max_moment: f64,
        isotropy_stop: Option<f64>,
        isotropy_full: Option<f64>,
        isotropy_exact: bool,
        gravity_compensation: bool,
        max_fit_residual: Option<f64>,
        max_disagreement_position: Option<f64>,
        max_disagreement_angle: Option<f64>,
    ) -> PyResult<Self> {
        let d = ServoSettings::default();
        let st = ServoSettings {
            use_theta5,
            torque_limits: match torque_limits {
                Some(t) => fixed::<6>(&t, "torque_limits")?,
                None => d.torque_limits,
            },
            max_force,
            max_moment,
            isotropy_stop: isotropy_stop.unwrap_or(d.isotropy_stop),
            isotropy_full: isotropy_full.unwrap_or(d.isotropy_full),
            isotropy_estimate: if isotropy_exact {
                IsotropyEstimate::Exact
            } else {
                IsotropyEstimate::Frobenius
            },
            gravity_compensation,
            max_fit_residual: max_fit_residual.unwrap_or(d.max_fit_residual),
            max_disagreement_position: max_disagreement_position
                .unwrap_or(d.max_disagreement_position),
            max_disagreement_angle: max_disagreement_angle.unwrap_or(d.max_disagreement_angle),
            ..d
        };
        Ok(PyServoLoop {
            inner: Servo::new(device.inner, mass_model(mass)?, st).map_err(value_error)?,
        })
    }

    /// One step: q_a (6,), theta5 (3,), wrench (6,) -> dict of the step's outputs.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        q_a: PyReadonlyArray1<'py, f64>,
        theta5: PyReadonlyArray1<'py, f64>,
        wrench: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let input = StepInput {
            q_a: fixed::<6>(&q_a, "q_a")?,
            theta5: fixed::<3>(&theta5, "theta5")?,
            wrench: fixed::<6>(&wrench, "wrench")?,
        };
        let out = self.inner.step(&input);
        step_dict(py, &out)
    }

    /// Steps over a recorded trajectory, GIL released: q_a (N, 6), theta5 (N, 3),
    /// wrenches (N, 6) -> (torques (N, 6), poses (N, 6), status codes (N,), flags (N,)).
    #[allow(clippy::type_complexity)]
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        q_a: PyReadonlyArray2<'py, f64>,
        theta5: PyReadonlyArray2<'py, f64>,
        wrenches: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray1<u32>>,
        Bound<'py, PyArray1<u32>>,
    )> {
        let q = rows::<6>(&q_a, "q_a")?;
        let t5 = rows::<3>(&theta5, "theta5")?;
        let w = rows::<6>(&wrenches, "wrenches")?;
        if q.len() != t5.len() || q.len() != w.len() {
            return Err(PyValueError::new_err(
                "q_a, theta5 and wrenches need the same rows",
            ));
        }
        let mut servo = self.inner;
        let out: Vec<StepOutput> = py.allow_threads(|| {
            (0..q.len())
                .map(|k| {
                    servo.step(&StepInput {
                        q_a: q[k],
                        theta5: t5[k],
                        wrench: w[k],
                    })
                })
                .collect()
        });
        self.inner = servo;
        let n = out.len();
        Ok((
            flat(n, out.iter().map(|o| o.torques)).into_pyarray(py),
            flat(n, out.iter().map(|o| o.pose.to_array())).into_pyarray(py),
            Array1::from_iter(out.iter().map(|o| o.status as u32)).into_pyarray(py),
            Array1::from_iter(out.iter().map(|o| o.flags.0)).into_pyarray(py),
        ))
    }

    /// Forget the warm start.
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// The status names indexed by the codes of `run`.
    #[staticmethod]
    fn status_names() -> Vec<&'static str> {
        [
            StepStatus::Ok,
            StepStatus::NonFiniteInput,
            StepStatus::SensorInconsistent,
            StepStatus::MotorFkNotConverged,
            StepStatus::Singular,
        ]
        .map(status_name)
        .to_vec()
    }

    /// Per-motor torque limits, N·m.
    #[getter]
    fn torque_limits(&self) -> Vec<f64> {
        self.inner.settings().torque_limits.to_vec()
    }
}

/// Add the runtime bindings to the compiled module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(fk_motors, m)?)?;
    m.add_function(wrap_pyfunction!(torques, m)?)?;
    m.add_function(wrap_pyfunction!(gravity_torques, m)?)?;
    m.add_class::<PyServoLoop>()?;
    Ok(())
}
