//! PyO3 bindings of the parahaptic core: thin wrappers only.
//!
//! Each binding borrows numpy arrays, converts them to core types while holding the GIL, runs the
//! core's batch function with the GIL released, and converts the results back. Core errors map to
//! Python exceptions in one place ([`CoreError`]); shape problems raise `ValueError`. The public,
//! documented API is the Python package `parahaptic`; this module (`parahaptic._core`) is private.

mod runtime;

use numpy::ndarray::{Array1, Array2, Array3, Array4};
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArray3, PyArray4, PyArrayMethods, PyReadonlyArray2,
};
use parahaptic::{
    batch, Design, Device, Error, LowerMotor, MassModel, OrientationBox, Pose,
    SingularityTolerance, SizingSettings, WorkspaceSettings,
};
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

create_exception!(
    parahaptic,
    DesignError,
    PyValueError,
    "An invalid design: names the parameter, its value and what was expected."
);

/// The one conversion of core errors into Python exceptions.
pub struct CoreError(pub Error);

impl From<Error> for CoreError {
    fn from(e: Error) -> Self {
        CoreError(e)
    }
}

impl From<CoreError> for PyErr {
    fn from(e: CoreError) -> PyErr {
        match e.0 {
            Error::InvalidDesign { .. } => DesignError::new_err(e.0.to_string()),
            other => PyValueError::new_err(other.to_string()),
        }
    }
}

type CoreResult<T> = Result<T, CoreError>;

/// Rows of a (N, k) float64 array as fixed-size arrays; `what` names the argument.
pub fn rows<const K: usize>(
    arr: &PyReadonlyArray2<'_, f64>,
    what: &str,
) -> PyResult<Vec<[f64; K]>> {
    let view = arr.as_array();
    if view.ncols() != K {
        return Err(PyValueError::new_err(format!(
            "{what} must have shape (N, {K}), got {:?}",
            view.shape()
        )));
    }
    if let Ok(flat) = arr.as_slice() {
        // C-contiguous (what the Python facade passes): copy row blocks directly.
        return Ok(flat
            .chunks_exact(K)
            .map(|c| std::array::from_fn(|k| c[k]))
            .collect());
    }
    Ok(view
        .rows()
        .into_iter()
        .map(|r| std::array::from_fn(|k| r[k]))
        .collect())
}

/// Two row-aligned inputs must have as many rows as each other.
pub fn same_rows(a: (&str, usize), b: (&str, usize)) -> PyResult<()> {
    if a.1 == b.1 {
        Ok(())
    } else {
        Err(PyValueError::new_err(format!(
            "{} and {} must have the same number of rows, got {} and {}",
            a.0, b.0, a.1, b.1
        )))
    }
}

/// Poses from a (N, 6) array.
pub fn poses(arr: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<Pose>> {
    Ok(rows::<6>(arr, "poses")?
        .iter()
        .map(Pose::from_array)
        .collect())
}

fn array2<const K: usize>(data: Vec<[f64; K]>) -> Array2<f64> {
    let n = data.len();
    Array2::from_shape_vec((n, K), data.into_flattened()).expect("length n*K by construction")
}

/// (N, A, B) from rows of A·B values in row-major order.
fn array3<T, const K: usize>(data: Vec<[T; K]>, a: usize, b: usize) -> Array3<T> {
    let n = data.len();
    Array3::from_shape_vec((n, a, b), data.into_flattened()).expect("K = a*b by construction")
}

/// A 6×6 matrix in row-major order.
fn row_major(m: &nalgebra::Matrix6<f64>) -> [f64; 36] {
    std::array::from_fn(|k| m[(k / 6, k % 6)])
}

/// Design parameters in metres (Table 1); validated on construction.
#[pyclass(name = "Design", module = "parahaptic._core", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyDesign {
    pub inner: Design,
}

#[pymethods]
impl PyDesign {
    #[new]
    #[pyo3(signature = (l1, l3, l4, l5, r_t, r_b2, h_b, r_b1=0.05, l12=0.25))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        l1: f64,
        l3: f64,
        l4: f64,
        l5: f64,
        r_t: f64,
        r_b2: f64,
        h_b: f64,
        r_b1: f64,
        l12: f64,
    ) -> CoreResult<Self> {
        Ok(PyDesign {
            inner: Design::new(l1, l3, l4, l5, r_t, r_b2, h_b, r_b1, l12)?,
        })
    }

    /// Table 2: the paper's optimum design.
    #[staticmethod]
    fn paper() -> Self {
        PyDesign {
            inner: Design::paper(),
        }
    }

    /// Table 1: {name: (min, max)} of the seven design variables, metres.
    #[staticmethod]
    fn bounds(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let d = PyDict::new(py);
        for (name, b) in Design::bounds().named() {
            d.set_item(name, b)?;
        }
        Ok(d)
    }

    #[getter]
    fn l1(&self) -> f64 {
        self.inner.l1
    }
    #[getter]
    fn l2(&self) -> f64 {
        self.inner.l2()
    }
    #[getter]
    fn l3(&self) -> f64 {
        self.inner.l3
    }
    #[getter]
    fn l4(&self) -> f64 {
        self.inner.l4
    }
    #[getter]
    fn l5(&self) -> f64 {
        self.inner.l5
    }
    #[getter]
    fn r_t(&self) -> f64 {
        self.inner.r_t
    }
    #[getter]
    fn r_b2(&self) -> f64 {
        self.inner.r_b2
    }
    #[getter]
    fn h_b(&self) -> f64 {
        self.inner.h_b
    }
    #[getter]
    fn r_b1(&self) -> f64 {
        self.inner.r_b1
    }
    #[getter]
    fn l12(&self) -> f64 {
        self.inner.l12
    }

    /// {name: value} in metres, in constructor order.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, v) in self.inner.named() {
            d.set_item(name, v)?;
        }
        Ok(d)
    }

    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let vals: Vec<f64> = slf.get().inner.named().iter().map(|(_, v)| *v).collect();
        Ok((slf.get_type().into_any(), PyTuple::new(py, vals)?))
    }

    fn __repr__(&self) -> String {
        let parts: Vec<String> = self
            .inner
            .named()
            .iter()
            .map(|(n, v)| format!("{n}={v}"))
            .collect();
        format!("Design({})", parts.join(", "))
    }
}

/// The device: a design and the lower-motor variant ("vertical" or "horizontal").
#[pyclass(name = "Device", module = "parahaptic._core", frozen)]
#[derive(Clone)]
pub struct PyDevice {
    pub inner: Device,
}

fn lower_motor_name(lm: LowerMotor) -> &'static str {
    match lm {
        LowerMotor::Vertical => "vertical",
        LowerMotor::Horizontal => "horizontal",
    }
}

#[pymethods]
impl PyDevice {
    #[new]
    #[pyo3(signature = (design, lower_motor="vertical"))]
    fn new(design: &PyDesign, lower_motor: &str) -> CoreResult<Self> {
        Ok(PyDevice {
            inner: Device::new(design.inner, lower_motor.parse()?)?,
        })
    }

    #[getter]
    fn design(&self) -> PyDesign {
        PyDesign {
            inner: *self.inner.design(),
        }
    }

    #[getter]
    fn lower_motor(&self) -> &'static str {
        lower_motor_name(self.inner.lower_motor())
    }

    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (PyDesign, &'static str))> {
        let me = slf.get();
        Ok((slf.get_type().into_any(), (me.design(), me.lower_motor())))
    }

    /// IK of (N, 6) poses -> (q_a (N, 6), passive (N, 3, 4), reachable (N,), chain_reach (N, 3, 2)).
    #[allow(clippy::type_complexity)]
    fn ik<'py>(
        &self,
        py: Python<'py>,
        poses_in: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray3<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray3<bool>>,
    )> {
        let ps = poses(&poses_in)?;
        let dev = self.inner;
        let out = py.allow_threads(|| {
            batch::map(&ps, |p| match dev.ik(p) {
                Ok(sol) => {
                    let passive: [f64; 12] = std::array::from_fn(|k| sol.passive()[k / 4][k % 4]);
                    (sol.q_a(), passive, [true; 6])
                }
                Err(_) => {
                    let r = dev.reach(p);
                    let reach: [bool; 6] = std::array::from_fn(|k| r[k / 2][k % 2]);
                    ([f64::NAN; 6], [f64::NAN; 12], reach)
                }
            })
        });
        let n = out.len();
        let mut q = Vec::with_capacity(n);
        let mut passive = Vec::with_capacity(n);
        let mut reach = Vec::with_capacity(n);
        for (qa, pa, r) in out {
            q.push(qa);
            passive.push(pa);
            reach.push(r);
        }
        let ok: Vec<bool> = reach.iter().map(|r| r.iter().all(|&b| b)).collect();
        Ok((
            array2(q).into_pyarray(py),
            array3(passive, 3, 4).into_pyarray(py),
            Array1::from_vec(ok).into_pyarray(py),
            array3(reach, 3, 2).into_pyarray(py),
        ))
    }

    /// FK with sensors: q_a (N, 6), theta5 (N, 3) -> (pose (N, 6), residual (N,), valid (N,)).
    #[allow(clippy::type_complexity)]
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q_a: PyReadonlyArray2<'py, f64>,
        theta5: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
    )> {
        let q = rows::<6>(&q_a, "q_a")?;
        let t5 = rows::<3>(&theta5, "theta5")?;
        same_rows(("q_a", q.len()), ("theta5", t5.len()))?;
        let inputs: Vec<([f64; 6], [f64; 3])> = q.into_iter().zip(t5).collect();
        let dev = self.inner;
        let out = py.allow_threads(|| batch::fk(&dev, &inputs));
        let mut pose = Vec::with_capacity(out.len());
        let mut residual = Vec::with_capacity(out.len());
        let mut valid = Vec::with_capacity(out.len());
        for r in out {
            match r {
                Ok(s) => {
                    pose.push(s.pose.to_array());
                    residual.push(s.residual);
                    valid.push(true);
                }
                Err(_) => {
                    pose.push([f64::NAN; 6]);
                    residual.push(f64::NAN);
                    valid.push(false);
                }
            }
        }
        Ok((
            array2(pose).into_pyarray(py),
            Array1::from_vec(residual).into_pyarray(py),
            Array1::from_vec(valid).into_pyarray(py),
        ))
    }

    /// G_u^A of (N, 6) poses -> (N, 6, 6), NaN where unreachable or serially singular.
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        poses_in: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let ps = poses(&poses_in)?;
        let dev = self.inner;
        let out = py.allow_threads(|| {
            batch::map(&ps, |p| {
                dev.ik(p)
                    .and_then(|sol| dev.g_u_a(p, &sol))
                    .map(|g| row_major(&g))
                    .unwrap_or([f64::NAN; 36])
            })
        });
        Ok(array3(out, 6, 6).into_pyarray(py))
    }

    /// Local indices (N, 6): isotropy, isotropy_t, isotropy_r, force_ratio, force_ratio_t,
    /// force_ratio_r; NaN rows where unreachable.
    #[pyo3(signature = (poses_in, nominal_length=0.15))]
    fn indices<'py>(
        &self,
        py: Python<'py>,
        poses_in: PyReadonlyArray2<'py, f64>,
        nominal_length: f64,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        check_nominal_length(nominal_length)?;
        let ps = poses(&poses_in)?;
        let dev = self.inner;
        let out = py.allow_threads(|| batch::indices(&dev, &ps, nominal_length));
        let data = out
            .into_iter()
            .map(|r| r.map(|ix| ix.to_array()).unwrap_or([f64::NAN; 6]))
            .collect();
        Ok(array2(data).into_pyarray(py))
    }

    /// IK + G_u^A + indices in one pass -> one (N, 49) table per pose: q_a (6), G_u^A row-major
    /// (36), det (1), indices (6); NaN rows where unreachable. One table filled in parallel and
    /// handed to numpy without a copy; the Python facade takes views of its columns.
    #[pyo3(signature = (poses_in, nominal_length=0.15))]
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        poses_in: PyReadonlyArray2<'py, f64>,
        nominal_length: f64,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        check_nominal_length(nominal_length)?;
        let ps = poses(&poses_in)?;
        let dev = self.inner;
        // Filled in place, every row written once (NaN where the pose is not evaluated).
        let table = PyArray2::<f64>::zeros(py, [ps.len(), 49], false);
        {
            let mut rw = table.readwrite();
            let flat = rw.as_slice_mut().expect("a new array is contiguous");
            py.allow_threads(|| {
                batch::summarize_into(&dev, &ps, nominal_length, flat, 49, |r, row| {
                    if let Ok(ev) = r {
                        row[..6].copy_from_slice(&ev.q_a);
                        row[6..42].copy_from_slice(&row_major(&ev.g_u_a));
                        row[42] = ev.det;
                        row[43..].copy_from_slice(&ev.indices.to_array());
                    } else {
                        row.fill(f64::NAN);
                    }
                })
            });
        }
        Ok(table)
    }

    /// Singularities -> (serial (N, 3, 2), margin (N, 3, 2), det (N,), parallel (N,)); unreachable
    /// rows have NaN margins and det and False flags.
    #[pyo3(signature = (poses_in, serial_margin=1e-9, parallel_isotropy=1e-6, nominal_length=0.15))]
    #[allow(clippy::type_complexity)]
    fn singularities<'py>(
        &self,
        py: Python<'py>,
        poses_in: PyReadonlyArray2<'py, f64>,
        serial_margin: f64,
        parallel_isotropy: f64,
        nominal_length: f64,
    ) -> PyResult<(
        Bound<'py, PyArray3<bool>>,
        Bound<'py, PyArray3<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
    )> {
        check_nominal_length(nominal_length)?;
        let ps = poses(&poses_in)?;
        let dev = self.inner;
        let tol = SingularityTolerance {
            serial_margin,
            parallel_isotropy,
        };
        let out = py.allow_threads(|| {
            batch::map(&ps, |p| {
                dev.ik(p)
                    .ok()
                    .map(|s| dev.singularities(p, &s, &tol, nominal_length))
            })
        });
        let n = out.len();
        let mut serial = Array3::from_elem((n, 3, 2), false);
        let mut margin = Array3::from_elem((n, 3, 2), f64::NAN);
        let mut det = Array1::from_elem(n, f64::NAN);
        let mut parallel = Array1::from_elem(n, false);
        for (k, s) in out.iter().enumerate() {
            if let Some(s) = s {
                for m in 0..3 {
                    for c in 0..2 {
                        serial[(k, m, c)] = s.serial[m][c];
                        margin[(k, m, c)] = s.margin[m][c];
                    }
                }
                det[k] = s.det;
                parallel[k] = s.parallel;
            }
        }
        Ok((
            serial.into_pyarray(py),
            margin.into_pyarray(py),
            det.into_pyarray(py),
            parallel.into_pyarray(py),
        ))
    }

    /// eq (34): plate wrench T_u = G_u^Aᵀ T_A for (N, 6) poses and (N, 6) motor torques.
    fn statics<'py>(
        &self,
        py: Python<'py>,
        poses_in: PyReadonlyArray2<'py, f64>,
        torques: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let ps = poses(&poses_in)?;
        let ts = rows::<6>(&torques, "torques")?;
        same_rows(("poses", ps.len()), ("torques", ts.len()))?;
        let dev = self.inner;
        let pairs: Vec<(Pose, [f64; 6])> = ps.into_iter().zip(ts).collect();
        let out = py.allow_threads(|| {
            batch::map(&pairs, |(p, t)| {
                dev.ik(p)
                    .and_then(|s| dev.g_u_a(p, &s))
                    .map(|g| {
                        let w = Device::statics(&g, &nalgebra::Vector6::from_column_slice(t));
                        std::array::from_fn(|k| w[k])
                    })
                    .unwrap_or([f64::NAN; 6])
            })
        });
        Ok(array2(out).into_pyarray(py))
    }
}

/// Workspace settings from keyword arguments (the Python facade supplies the defaults).
#[allow(clippy::too_many_arguments)]
fn workspace_settings(
    step: f64,
    box_min: [f64; 3],
    box_max: [f64; 3],
    orientations: (f64, f64, usize, usize),
    min_isotropy: f64,
    criterion: &str,
    nominal_length: f64,
    serial_margin: f64,
) -> CoreResult<WorkspaceSettings> {
    let (tilt, twist, n_tilt, n_twist) = orientations;
    let s = WorkspaceSettings {
        step,
        box_min,
        box_max,
        orientations: OrientationBox {
            tilt,
            twist,
            n_tilt,
            n_twist,
        },
        min_isotropy,
        criterion: criterion.parse()?,
        nominal_length,
        serial_margin,
    };
    s.validate()?;
    Ok(s)
}

/// Orientation samples (M, 3) of the box |θx|, |θy| <= tilt, |θz| <= twist (eq 36).
#[pyfunction]
fn orientation_samples<'py>(
    py: Python<'py>,
    orientations: (f64, f64, usize, usize),
) -> CoreResult<Bound<'py, PyArray2<f64>>> {
    let (tilt, twist, n_tilt, n_twist) = orientations;
    let b = OrientationBox {
        tilt,
        twist,
        n_tilt,
        n_twist,
    };
    b.validate()?;
    let data = b.samples().iter().map(|v| [v.x, v.y, v.z]).collect();
    Ok(array2(data).into_pyarray(py))
}

/// Dexterous workspace -> dict(points (K, 3), nodes (K, 3), local (K, 6), volume, global (6,),
/// grid_shape, touches_box).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn dexterous_workspace<'py>(
    py: Python<'py>,
    device: &PyDevice,
    step: f64,
    box_min: [f64; 3],
    box_max: [f64; 3],
    orientations: (f64, f64, usize, usize),
    min_isotropy: f64,
    criterion: &str,
    nominal_length: f64,
    serial_margin: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let settings = workspace_settings(
        step,
        box_min,
        box_max,
        orientations,
        min_isotropy,
        criterion,
        nominal_length,
        serial_margin,
    )?;
    let dev = device.inner;
    let ws = py
        .allow_threads(|| dev.dexterous_workspace(&settings))
        .map_err(CoreError)?;
    let d = PyDict::new(py);
    d.set_item("points", array2(ws.points).into_pyarray(py))?;
    let nodes: Vec<i64> = ws.nodes.iter().flatten().map(|&v| v as i64).collect();
    d.set_item(
        "nodes",
        Array2::from_shape_vec((nodes.len() / 3, 3), nodes)
            .expect("3 per node")
            .into_pyarray(py),
    )?;
    let local = ws.local.iter().map(|l| l.to_array()).collect();
    d.set_item("local", array2(local).into_pyarray(py))?;
    d.set_item("volume", ws.volume)?;
    d.set_item("global", ws.global.to_array().to_vec().into_pyarray(py))?;
    d.set_item("grid_shape", ws.grid_shape)?;
    d.set_item("touches_box", ws.touches_box)?;
    Ok(d)
}

/// V, Σ_i, Σ_F and the dexterous node count of many designs, evaluated in parallel.
/// `designs` is (M, 9) in Design constructor order (m). Returns (values (M, 4), errors) where
/// errors[k] is None or the reason design k could not be evaluated (its row is NaN).
#[pyfunction]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn design_indices<'py>(
    py: Python<'py>,
    designs: PyReadonlyArray2<'py, f64>,
    lower_motor: &str,
    step: f64,
    box_min: [f64; 3],
    box_max: [f64; 3],
    orientations: (f64, f64, usize, usize),
    min_isotropy: f64,
    criterion: &str,
    nominal_length: f64,
    serial_margin: f64,
) -> PyResult<(Bound<'py, PyArray2<f64>>, Vec<Option<String>>)> {
    let settings = workspace_settings(
        step,
        box_min,
        box_max,
        orientations,
        min_isotropy,
        criterion,
        nominal_length,
        serial_margin,
    )?;
    let lm: LowerMotor = lower_motor.parse().map_err(CoreError)?;
    let rows9 = rows::<9>(&designs, "designs")?;
    let out = py.allow_threads(|| {
        batch::map_chunked(&rows9, 1, |v| {
            Design::new(v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8])
                .and_then(|d| parahaptic::design_indices(&d, lm, &settings))
        })
    });
    let mut values = Vec::with_capacity(out.len());
    let mut errors = Vec::with_capacity(out.len());
    for r in out {
        match r {
            Ok(di) => {
                values.push([
                    di.volume,
                    di.global_isotropy,
                    di.global_force_ratio,
                    di.dexterous_nodes as f64,
                ]);
                errors.push(None);
            }
            Err(e) => {
                values.push([f64::NAN; 4]);
                errors.push(Some(e.to_string()));
            }
        }
    }
    Ok((array2(values).into_pyarray(py), errors))
}

/// Joint points of (N, 6) poses -> (points (N, 3, 6, 3): leg × [A, B, C, D, E, F] × xyz in m,
/// reachable (N,)); NaN rows where a pose is unreachable.
#[pyfunction]
#[allow(clippy::type_complexity)]
fn leg_points<'py>(
    py: Python<'py>,
    device: &PyDevice,
    poses_in: PyReadonlyArray2<'py, f64>,
) -> PyResult<(Bound<'py, PyArray4<f64>>, Bound<'py, PyArray1<bool>>)> {
    let ps = poses(&poses_in)?;
    let dev = device.inner;
    let out = py.allow_threads(|| batch::map(&ps, |p| dev.ik(p).ok().map(|s| dev.leg_points(&s))));
    let n = out.len();
    let mut pts = Array4::from_elem((n, 3, 6, 3), f64::NAN);
    let mut ok = Array1::from_elem(n, false);
    for (k, r) in out.iter().enumerate() {
        if let Some(legs) = r {
            ok[k] = true;
            for (m, leg) in legs.iter().enumerate() {
                for (j, v) in leg.iter().enumerate() {
                    for a in 0..3 {
                        pts[(k, m, j, a)] = v[a];
                    }
                }
            }
        }
    }
    Ok((pts.into_pyarray(py), ok.into_pyarray(py)))
}

/// Sizing settings from keyword arguments; `masses` in MassModel order (plate, l1, l2, l3, l4,
/// l5), kg. The orientations are chosen by the caller (the Python facade), so `over` is unused.
fn sizing_settings(force: f64, moment: f64, masses: [f64; 6]) -> CoreResult<SizingSettings> {
    let [plate, l1, l2, l3, l4, l5] = masses;
    let s = SizingSettings {
        force,
        moment,
        mass: MassModel::new(plate, l1, l2, l3, l4, l5)?,
        ..SizingSettings::default()
    };
    s.validate()?;
    Ok(s)
}

/// eq (50-51) at (N, 6) poses -> (required (N, 3, 6), external (N, 3, 6), gravity (N, 6)), N·m,
/// the middle axis the cases force, moment, both; NaN rows where unreachable or singular.
#[pyfunction]
#[allow(clippy::type_complexity)]
fn actuator_torques<'py>(
    py: Python<'py>,
    device: &PyDevice,
    poses_in: PyReadonlyArray2<'py, f64>,
    force: f64,
    moment: f64,
    masses: [f64; 6],
) -> PyResult<(
    Bound<'py, PyArray3<f64>>,
    Bound<'py, PyArray3<f64>>,
    Bound<'py, PyArray2<f64>>,
)> {
    let settings = sizing_settings(force, moment, masses)?;
    let ps = poses(&poses_in)?;
    let dev = device.inner;
    let out = py.allow_threads(|| batch::map(&ps, |p| dev.actuator_torques(p, &settings).ok()));
    let n = out.len();
    let mut req = Array3::from_elem((n, 3, 6), f64::NAN);
    let mut ext = Array3::from_elem((n, 3, 6), f64::NAN);
    let mut grav = Array2::from_elem((n, 6), f64::NAN);
    for (k, r) in out.iter().enumerate() {
        if let Some(t) = r {
            for c in 0..3 {
                for j in 0..6 {
                    req[(k, c, j)] = t.required[c][j];
                    ext[(k, c, j)] = t.external[c][j];
                }
            }
            for j in 0..6 {
                grav[(k, j)] = t.gravity[j];
            }
        }
    }
    Ok((
        req.into_pyarray(py),
        ext.into_pyarray(py),
        grav.into_pyarray(py),
    ))
}

/// Actuator sizing (eq 48-51) over every (position, orientation) pair -> dict(cases: [dict(
/// payload, upper, lower, upper_pose, lower_pose, upper_leg, lower_leg)], poses, skipped).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn size_actuators<'py>(
    py: Python<'py>,
    device: &PyDevice,
    positions: PyReadonlyArray2<'py, f64>,
    orientations: PyReadonlyArray2<'py, f64>,
    force: f64,
    moment: f64,
    masses: [f64; 6],
) -> PyResult<Bound<'py, PyDict>> {
    let settings = sizing_settings(force, moment, masses)?;
    let pos = rows::<3>(&positions, "positions")?;
    let ori: Vec<nalgebra::Vector3<f64>> = rows::<3>(&orientations, "orientations")?
        .into_iter()
        .map(nalgebra::Vector3::from)
        .collect();
    let dev = device.inner;
    let sizing = py
        .allow_threads(|| dev.size_actuators_at(&pos, &ori, &settings))
        .map_err(CoreError)?;
    let d = PyDict::new(py);
    let mut cases = Vec::new();
    for c in sizing.cases.iter() {
        let cd = PyDict::new(py);
        cd.set_item("payload", c.payload.name())?;
        cd.set_item("upper", c.upper.torque)?;
        cd.set_item("lower", c.lower.torque)?;
        cd.set_item("upper_pose", c.upper.pose.to_array().to_vec())?;
        cd.set_item("lower_pose", c.lower.pose.to_array().to_vec())?;
        cd.set_item("upper_leg", c.upper.leg)?;
        cd.set_item("lower_leg", c.lower.leg)?;
        cases.push(cd);
    }
    d.set_item("cases", cases)?;
    d.set_item("poses", sizing.poses)?;
    d.set_item("skipped", sizing.skipped)?;
    Ok(d)
}

fn check_nominal_length(l: f64) -> PyResult<()> {
    if l.is_finite() && l > 0.0 {
        Ok(())
    } else {
        Err(PyValueError::new_err(format!(
            "nominal_length must be a finite length > 0 m, got {l}"
        )))
    }
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyDesign>()?;
    m.add_class::<PyDevice>()?;
    m.add("DesignError", m.py().get_type::<DesignError>())?;
    m.add_function(wrap_pyfunction!(orientation_samples, m)?)?;
    m.add_function(wrap_pyfunction!(dexterous_workspace, m)?)?;
    m.add_function(wrap_pyfunction!(design_indices, m)?)?;
    m.add_function(wrap_pyfunction!(leg_points, m)?)?;
    m.add_function(wrap_pyfunction!(actuator_torques, m)?)?;
    m.add_function(wrap_pyfunction!(size_actuators, m)?)?;
    runtime::register(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
