//! The physical design (model.md §11) as frozen Python classes with the core's defaults:
//! [`PyJointLimits`], [`PyLinkGeometry`], [`PyMasses`], [`PyMotors`], [`PyPhysical`]. Like the
//! settings classes (`settings_class!`): validated on construction (the core's `validate`, a
//! `ValueError` naming the field), compare by value, hash, pickle, `to_dict()` and
//! `replace(**changes)`. Ranges, `[upper, lower]` pairs and principal moments are tuples.

use crate::settings::{
    hash_bits, plain, reduce, replaced, repr_fields, settings_class, PyMassModel,
};
use crate::CoreResult;
use parahaptic::model::UNLIMITED;
use parahaptic::{JointLimits, LinkGeometry, Masses, Motors, Physical, Range};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

type T2 = (f64, f64);
type T3 = (f64, f64, f64);

fn t2(a: [f64; 2]) -> T2 {
    (a[0], a[1])
}

fn t3(a: [f64; 3]) -> T3 {
    (a[0], a[1], a[2])
}

fn bits(values: &[f64]) -> u64 {
    let v: Vec<u64> = values.iter().map(|x| x.to_bits()).collect();
    hash_bits(&v)
}

/// Joint ranges of every leg, rad: `theta1` … `theta6` as (lower, upper), (-inf, inf)
/// unlimited; `cone_c`, `cone_d` the spherical-joint half-angles at C (from the socket axis
/// −z_T) and D (from the lever continued E→D), pi = no limit. Default: no limits.
#[pyclass(name = "JointLimits", module = "parahaptic._core", frozen)]
#[derive(Clone)]
pub struct PyJointLimits {
    pub inner: JointLimits,
}

settings_class!(PyJointLimits, "JointLimits", {
    #[new]
    #[pyo3(signature = (
        theta1 = [UNLIMITED.0, UNLIMITED.1],
        theta2 = [UNLIMITED.0, UNLIMITED.1],
        theta3 = [UNLIMITED.0, UNLIMITED.1],
        theta4 = [UNLIMITED.0, UNLIMITED.1],
        theta5 = [UNLIMITED.0, UNLIMITED.1],
        theta6 = [UNLIMITED.0, UNLIMITED.1],
        cone_c = JointLimits::default().cone_c,
        cone_d = JointLimits::default().cone_d,
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        theta1: [f64; 2],
        theta2: [f64; 2],
        theta3: [f64; 2],
        theta4: [f64; 2],
        theta5: [f64; 2],
        theta6: [f64; 2],
        cone_c: f64,
        cone_d: f64,
    ) -> CoreResult<Self> {
        let inner = JointLimits {
            theta1: t2(theta1),
            theta2: t2(theta2),
            theta3: t2(theta3),
            theta4: t2(theta4),
            theta5: t2(theta5),
            theta6: t2(theta6),
            cone_c,
            cone_d,
        };
        inner.validate()?;
        Ok(PyJointLimits { inner })
    }
    #[getter]
    fn theta1(&self) -> Range {
        self.inner.theta1
    }
    #[getter]
    fn theta2(&self) -> Range {
        self.inner.theta2
    }
    #[getter]
    fn theta3(&self) -> Range {
        self.inner.theta3
    }
    #[getter]
    fn theta4(&self) -> Range {
        self.inner.theta4
    }
    #[getter]
    fn theta5(&self) -> Range {
        self.inner.theta5
    }
    #[getter]
    fn theta6(&self) -> Range {
        self.inner.theta6
    }
    #[getter]
    fn cone_c(&self) -> f64 {
        self.inner.cone_c
    }
    #[getter]
    fn cone_d(&self) -> f64 {
        self.inner.cone_d
    }
    /// No joint is limited.
    fn is_unlimited(&self) -> bool {
        self.inner.is_unlimited()
    }
});

impl PyJointLimits {
    fn fields<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, r) in self.inner.ranges() {
            d.set_item(name, r)?;
        }
        for (name, v) in self.inner.cones() {
            d.set_item(name, v)?;
        }
        Ok(d)
    }
    fn hash_key(&self) -> u64 {
        let mut v: Vec<f64> = self
            .inner
            .ranges()
            .iter()
            .flat_map(|(_, r)| [r.0, r.1])
            .collect();
        v.extend(self.inner.cones().iter().map(|(_, c)| *c));
        bits(&v)
    }
}

/// Collision solids, m: capsule radii `l1` (A–E), `lever` (C–D), `l3` (B–F), `l4` (F–D); the
/// plate disc (`plate_radius`, `plate_thickness`); the base disc z in [−`base_thickness`, 0]
/// (`base_radius`); lower-motor housings below B (`motor_radius`, `motor_length`). Default 0.
#[pyclass(name = "LinkGeometry", module = "parahaptic._core", frozen)]
#[derive(Clone)]
pub struct PyLinkGeometry {
    pub inner: LinkGeometry,
}

settings_class!(PyLinkGeometry, "LinkGeometry", {
    #[new]
    #[pyo3(signature = (
        l1 = 0.0, lever = 0.0, l3 = 0.0, l4 = 0.0, plate_radius = 0.0, plate_thickness = 0.0,
        base_radius = 0.0, base_thickness = 0.0, motor_radius = 0.0, motor_length = 0.0,
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        l1: f64,
        lever: f64,
        l3: f64,
        l4: f64,
        plate_radius: f64,
        plate_thickness: f64,
        base_radius: f64,
        base_thickness: f64,
        motor_radius: f64,
        motor_length: f64,
    ) -> CoreResult<Self> {
        let inner = LinkGeometry {
            l1,
            lever,
            l3,
            l4,
            plate_radius,
            plate_thickness,
            base_radius,
            base_thickness,
            motor_radius,
            motor_length,
        };
        inner.validate()?;
        Ok(PyLinkGeometry { inner })
    }
    #[getter]
    fn l1(&self) -> f64 {
        self.inner.l1
    }
    #[getter]
    fn lever(&self) -> f64 {
        self.inner.lever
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
    fn plate_radius(&self) -> f64 {
        self.inner.plate_radius
    }
    #[getter]
    fn plate_thickness(&self) -> f64 {
        self.inner.plate_thickness
    }
    #[getter]
    fn base_radius(&self) -> f64 {
        self.inner.base_radius
    }
    #[getter]
    fn base_thickness(&self) -> f64 {
        self.inner.base_thickness
    }
    #[getter]
    fn motor_radius(&self) -> f64 {
        self.inner.motor_radius
    }
    #[getter]
    fn motor_length(&self) -> f64 {
        self.inner.motor_length
    }
});

impl PyLinkGeometry {
    fn fields<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, v) in self.inner.named() {
            d.set_item(name, v)?;
        }
        Ok(d)
    }
    fn hash_key(&self) -> u64 {
        let v: Vec<f64> = self.inner.named().iter().map(|(_, x)| *x).collect();
        bits(&v)
    }
}

/// Masses (kg) and principal moments (kg·m², in {T} about the plate centre): `plate`,
/// `plate_inertia`, `handle`, `handle_inertia`; the links `l1`, `l2`, `l5`, `l3`, `l4` as
/// uniform slender rods. Default 0 (massless).
#[pyclass(name = "Masses", module = "parahaptic._core", frozen)]
#[derive(Clone)]
pub struct PyMasses {
    pub inner: Masses,
}

settings_class!(PyMasses, "Masses", {
    #[new]
    #[pyo3(signature = (
        plate = 0.0, plate_inertia = [0.0; 3], handle = 0.0, handle_inertia = [0.0; 3],
        l1 = 0.0, l2 = 0.0, l5 = 0.0, l3 = 0.0, l4 = 0.0,
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        plate: f64,
        plate_inertia: [f64; 3],
        handle: f64,
        handle_inertia: [f64; 3],
        l1: f64,
        l2: f64,
        l5: f64,
        l3: f64,
        l4: f64,
    ) -> CoreResult<Self> {
        let inner = Masses {
            plate,
            plate_inertia,
            handle,
            handle_inertia,
            l1,
            l2,
            l5,
            l3,
            l4,
        };
        inner.validate()?;
        Ok(PyMasses { inner })
    }
    #[getter]
    fn plate(&self) -> f64 {
        self.inner.plate
    }
    #[getter]
    fn plate_inertia(&self) -> T3 {
        t3(self.inner.plate_inertia)
    }
    #[getter]
    fn handle(&self) -> f64 {
        self.inner.handle
    }
    #[getter]
    fn handle_inertia(&self) -> T3 {
        t3(self.inner.handle_inertia)
    }
    #[getter]
    fn l1(&self) -> f64 {
        self.inner.l1
    }
    #[getter]
    fn l2(&self) -> f64 {
        self.inner.l2
    }
    #[getter]
    fn l5(&self) -> f64 {
        self.inner.l5
    }
    #[getter]
    fn l3(&self) -> f64 {
        self.inner.l3
    }
    #[getter]
    fn l4(&self) -> f64 {
        self.inner.l4
    }
    /// The gravity point masses (model.md §9): plate + handle at the plate centre, each rod at
    /// its middle.
    fn mass_model(&self) -> PyMassModel {
        PyMassModel {
            inner: self.inner.mass_model(),
        }
    }
    /// Every mass is zero.
    fn is_zero(&self) -> bool {
        self.inner.is_zero()
    }
});

impl PyMasses {
    fn fields<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = &self.inner;
        let d = PyDict::new(py);
        d.set_item("plate", m.plate)?;
        d.set_item("plate_inertia", t3(m.plate_inertia))?;
        d.set_item("handle", m.handle)?;
        d.set_item("handle_inertia", t3(m.handle_inertia))?;
        for (name, v) in [
            ("l1", m.l1),
            ("l2", m.l2),
            ("l5", m.l5),
            ("l3", m.l3),
            ("l4", m.l4),
        ] {
            d.set_item(name, v)?;
        }
        Ok(d)
    }
    fn hash_key(&self) -> u64 {
        let m = &self.inner;
        let mut v: Vec<f64> = m.named().iter().map(|(_, x)| *x).collect();
        v.extend(m.plate_inertia);
        v.extend(m.handle_inertia);
        bits(&v)
    }
}

/// Motors per kind, each a tuple (upper θ1, lower θ4), all legs alike, at the joint:
/// `continuous_torque`, `peak_torque` (N·m, inf unlimited), `encoder_counts` (per motor turn,
/// inf continuous), `gear_ratio` (motor turns per joint turn), `rotor_inertia` (kg·m² at the
/// motor shaft), `stiffness` (N·m/rad, inf rigid). Default: ideal motors.
#[pyclass(name = "Motors", module = "parahaptic._core", frozen)]
#[derive(Clone)]
pub struct PyMotors {
    pub inner: Motors,
}

settings_class!(PyMotors, "Motors", {
    #[new]
    #[pyo3(signature = (
        continuous_torque = Motors::default().continuous_torque,
        peak_torque = Motors::default().peak_torque,
        encoder_counts = Motors::default().encoder_counts,
        gear_ratio = Motors::default().gear_ratio,
        rotor_inertia = Motors::default().rotor_inertia,
        stiffness = Motors::default().stiffness,
    ))]
    fn new(
        continuous_torque: [f64; 2],
        peak_torque: [f64; 2],
        encoder_counts: [f64; 2],
        gear_ratio: [f64; 2],
        rotor_inertia: [f64; 2],
        stiffness: [f64; 2],
    ) -> CoreResult<Self> {
        let inner = Motors {
            continuous_torque,
            peak_torque,
            encoder_counts,
            gear_ratio,
            rotor_inertia,
            stiffness,
        };
        inner.validate()?;
        Ok(PyMotors { inner })
    }
    #[getter]
    fn continuous_torque(&self) -> T2 {
        t2(self.inner.continuous_torque)
    }
    #[getter]
    fn peak_torque(&self) -> T2 {
        t2(self.inner.peak_torque)
    }
    #[getter]
    fn encoder_counts(&self) -> T2 {
        t2(self.inner.encoder_counts)
    }
    #[getter]
    fn gear_ratio(&self) -> T2 {
        t2(self.inner.gear_ratio)
    }
    #[getter]
    fn rotor_inertia(&self) -> T2 {
        t2(self.inner.rotor_inertia)
    }
    #[getter]
    fn stiffness(&self) -> T2 {
        t2(self.inner.stiffness)
    }
    /// The joint step of one encoder count, 2π/(counts·g), rad, (upper, lower).
    fn joint_step(&self) -> T2 {
        t2(self.inner.joint_step())
    }
});

impl PyMotors {
    fn fields<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, v) in self.inner.named() {
            d.set_item(name, t2(v))?;
        }
        Ok(d)
    }
    fn hash_key(&self) -> u64 {
        let v: Vec<f64> = self.inner.named().iter().flat_map(|(_, x)| *x).collect();
        bits(&v)
    }
}

/// The physical design (model.md §11): `limits`, `links`, `masses`, `motors`. `Physical()` is
/// the paper's idealisation; `Physical.example()` a realistic device (its sources in the Rust
/// docs of `Physical::example` and docs/feel.md).
#[pyclass(name = "Physical", module = "parahaptic._core", frozen)]
#[derive(Clone)]
pub struct PyPhysical {
    pub inner: Physical,
}

impl PyPhysical {
    pub fn from(inner: Physical) -> Self {
        PyPhysical { inner }
    }
}

settings_class!(PyPhysical, "Physical", {
    #[new]
    #[pyo3(signature = (
        limits = PyJointLimits { inner: JointLimits::default() },
        links = PyLinkGeometry { inner: LinkGeometry::default() },
        masses = PyMasses { inner: Masses::default() },
        motors = PyMotors { inner: Motors::default() },
    ))]
    fn new(
        limits: PyJointLimits,
        links: PyLinkGeometry,
        masses: PyMasses,
        motors: PyMotors,
    ) -> CoreResult<Self> {
        let inner = Physical {
            limits: limits.inner,
            links: links.inner,
            masses: masses.inner,
            motors: motors.inner,
        };
        inner.validate()?;
        Ok(PyPhysical { inner })
    }
    /// A realistic device, documented value by value: Table 2's lengths, or `design`'s (its
    /// link masses follow the lengths, ρ·A·L of the example's aluminium tube; the plate,
    /// handle, motors, solids and limits are the example's).
    #[staticmethod]
    #[pyo3(signature = (design=None))]
    fn example(design: Option<PyRef<'_, crate::PyDesign>>) -> Self {
        PyPhysical::from(match design {
            Some(d) => Physical::example_for(&d.inner),
            None => Physical::example(),
        })
    }
    #[getter]
    fn limits(&self) -> PyJointLimits {
        PyJointLimits {
            inner: self.inner.limits,
        }
    }
    #[getter]
    fn links(&self) -> PyLinkGeometry {
        PyLinkGeometry {
            inner: self.inner.links,
        }
    }
    #[getter]
    fn masses(&self) -> PyMasses {
        PyMasses {
            inner: self.inner.masses,
        }
    }
    #[getter]
    fn motors(&self) -> PyMotors {
        PyMotors {
            inner: self.inner.motors,
        }
    }
    /// Every field is the paper's idealisation.
    fn is_paper(&self) -> bool {
        self.inner.is_paper()
    }
});

impl PyPhysical {
    fn fields<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("limits", self.limits())?;
        d.set_item("links", self.links())?;
        d.set_item("masses", self.masses())?;
        d.set_item("motors", self.motors())?;
        Ok(d)
    }
    fn hash_key(&self) -> u64 {
        let v = [
            self.limits().hash_key(),
            self.links().hash_key(),
            self.masses().hash_key(),
            self.motors().hash_key(),
        ];
        hash_bits(&v)
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyJointLimits>()?;
    m.add_class::<PyLinkGeometry>()?;
    m.add_class::<PyMasses>()?;
    m.add_class::<PyMotors>()?;
    m.add_class::<PyPhysical>()?;
    Ok(())
}
