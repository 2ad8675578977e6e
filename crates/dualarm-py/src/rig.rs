//! `dualarm.Rig` (arms placed in one world frame) and `dualarm.Relative` (the relative pose and
//! relative Jacobian of one arm's tool in another's, eq. 2-4).

use dualarm::kinematics::{
    Arm, KinematicsError, Rig as LibRig, RigData, RigError, RigKinematicsError,
};
use dualarm::spatial::{pose_from_xyz_rpy, Pose};
use nalgebra::{Matrix3, Matrix6xX};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyString;

use crate::arrays::{self, Block};
use crate::errors::input_error;
use crate::model::Model;

/// How far a given base rotation may be from a rotation (‖RᵀR − I‖ and |det R − 1|, elementwise).
const ROTATION_TOLERANCE: f64 = 1e-9;

/// Reads a base pose: None (identity), `(6,)` `[x, y, z, roll, pitch, yaw]` (m, rad;
/// `R = Rz(yaw)·Ry(pitch)·Rx(roll)`, as in scenario files and `dualarm relative --base-b`), or a
/// `(4, 4)` homogeneous transform `world_from_base`.
pub fn read_pose(obj: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Pose> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(Pose::identity());
    };
    let shape = arrays::shape_of(obj);
    let pose = match shape.as_deref() {
        Some([4, 4]) => {
            let pose = arrays::read_pose_matrix(obj, name)?;
            let r = pose.rotation.matrix();
            let off = (r.transpose() * r - Matrix3::identity()).amax();
            let det = r.determinant();
            if off > ROTATION_TOLERANCE || (det - 1.0).abs() > ROTATION_TOLERANCE {
                return Err(input_error(format!(
                    "{name}: the upper-left 3x3 block is not a rotation (|RᵀR − I| = {off:.3e}, det = {det})"
                )));
            }
            pose
        }
        _ => {
            let mut v = [0.0; 6];
            arrays::read_vector(obj, name, &mut v).map_err(|e| {
                Python::attach(|py| {
                    if e.is_instance_of::<crate::errors::InputError>(py) {
                        input_error(format!(
                            "{name}: expected [x, y, z, roll, pitch, yaw] (shape (6,)) or a (4, 4) \
                             homogeneous transform, got shape {}",
                            shape
                                .as_deref()
                                .map(|s| format!("{s:?}"))
                                .unwrap_or_else(|| "none".into())
                        ))
                    } else {
                        e
                    }
                })
            })?;
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(input_error(format!("{name}: value {i} is not finite")));
            }
            pose_from_xyz_rpy([v[0], v[1], v[2]], [v[3], v[4], v[5]])
        }
    };
    Ok(pose)
}

/// Arms placed in one world frame W: each a `dualarm.Model` with the pose of its base,
/// `world_from_base`. Joint vectors of the rig stack the arms' joints in the order given
/// (`q = [q_0; q_1; …]`, `dof` in all), as every Jacobian over the rig orders its columns.
///
/// Args:
///     models: the arms (`dualarm.Model`), at least one.
///     bases: one base pose per arm, each None (the world frame), `[x, y, z, roll, pitch, yaw]`
///         (m, rad; `R = Rz(yaw)·Ry(pitch)·Rx(roll)`, as in scenario files) or a (4, 4)
///         homogeneous transform `world_from_base`. Default: every base at the world frame.
///     names: one name per arm (default `"a"`, `"b"`, `"c"`, …); arms are chosen by index or name.
///
/// Raises:
///     dualarm.InputError: no arm, lengths that differ, duplicate or empty names, a base that is
///         not a rigid transform.
#[pyclass(module = "dualarm", name = "Rig")]
pub struct Rig {
    pub(crate) rig: LibRig,
    data: RigData,
    q: Vec<f64>,
    jacobian: Matrix6xX<f64>,
}

impl Rig {
    pub(crate) fn from_rig(rig: LibRig) -> Rig {
        Rig {
            data: RigData::new(&rig),
            q: vec![0.0; rig.dof()],
            jacobian: Matrix6xX::zeros(rig.dof()),
            rig,
        }
    }

    /// Reads the stacked `q` and updates the kinematics of every arm.
    fn update(&mut self, q: &Bound<'_, PyAny>) -> PyResult<()> {
        arrays::read_vector(q, "q", &mut self.q)?;
        self.data
            .update(&self.rig, &self.q)
            .map_err(|e| rig_kinematics_error(&self.rig, &e, "q"))
    }
}

/// A stacked joint vector that does not fit `rig`, naming the entry, its arm and joint.
pub fn rig_kinematics_error(rig: &LibRig, error: &RigKinematicsError, name: &str) -> PyErr {
    match error {
        RigKinematicsError::Arm {
            arm,
            error: KinematicsError::NonFinite { joint },
        } => input_error(format!(
            "{name}[{}] (arm '{}', joint {joint}) is not finite",
            rig.offset(*arm) + joint - 1,
            rig.name(*arm).unwrap_or("?")
        )),
        other => input_error(format!("{name}: {other}")),
    }
}

/// The index of the arm `obj` (an index, negative from the end, or a name) in `rig`.
pub fn arm_index(rig: &LibRig, obj: &Bound<'_, PyAny>, what: &str) -> PyResult<usize> {
    if let Ok(name) = obj.cast::<PyString>() {
        let name: String = name.extract()?;
        return rig.index_of(&name).ok_or_else(|| {
            input_error(format!(
                "{what}: no arm named '{name}'; the arms are: {}",
                rig.names().join(", ")
            ))
        });
    }
    if obj.is_instance_of::<pyo3::types::PyBool>() {
        return Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "{what}: expected an arm index (int) or name (str), got bool"
        )));
    }
    let i: isize = obj.extract().map_err(|_| {
        pyo3::exceptions::PyTypeError::new_err(format!(
            "{what}: expected an arm index (int) or name (str), got {}",
            arrays::type_name(obj)
        ))
    })?;
    let n = rig.arm_count() as isize;
    let index = if i < 0 { i + n } else { i };
    if index < 0 || index >= n {
        return Err(input_error(format!(
            "{what}: arm index {i} is out of range for {n} arms"
        )));
    }
    Ok(index as usize)
}

/// The pose and relative Jacobian of one arm's tool frame `O_e` in a master arm's tool frame
/// `M_e`, at one configuration of a rig (eq. 2-4 of the paper).
///
/// Attributes:
///     position: (3,) float64, `P_R`: the origin of `O_e` in `M_e` (m).
///     rotation: (3, 3) float64, `R_R`: the axes of `O_e` in `M_e` (`M_e ← O_e`).
///     jacobian: (6, dof) float64, the relative Jacobian `J_R` over the rig's stacked joint
///         vector: rows `[vx, vy, vz, ωx, ωy, ωz]` in `M_e`, `v` the rate of change of `P_R` in
///         `M_e`'s coordinates and `ω` the angular velocity of `O_e` relative to `M_e`; zero
///         columns for the arms not involved. For a two-arm rig (master 0, other 1) it is
///         `dualarm relative`'s `relative_jacobian`, bit for bit.
#[pyclass(module = "dualarm", name = "Relative", frozen)]
pub struct Relative {
    /// (3,) float64: `P_R`, the other tool's origin in the master's tool frame (m).
    #[pyo3(get)]
    position: Py<PyArray1<f64>>,
    /// (3, 3) float64: `R_R`, the other tool's axes in the master's tool frame.
    #[pyo3(get)]
    rotation: Py<PyArray2<f64>>,
    /// (6, dof) float64: `J_R` over the rig's stacked joints, rows `[vx, vy, vz, ωx, ωy, ωz]` in
    /// the master's tool frame; zero columns for the arms not involved.
    #[pyo3(get)]
    jacobian: Py<PyArray2<f64>>,
    /// The pose itself, for `transform` (the arrays above are the caller's to change).
    pose: Pose,
}

#[pymethods]
impl Relative {
    /// The relative pose as a (4, 4) homogeneous transform `master_tool_from_tool` (m).
    #[getter]
    fn transform<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        arrays::pose_matrix(py, &self.pose)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "Relative(position={})",
            self.position.bind(py).repr()?
        ))
    }
}

#[pymethods]
impl Rig {
    #[new]
    #[pyo3(signature = (models, bases = None, names = None))]
    fn new(
        models: Vec<PyRef<'_, Model>>,
        bases: Option<Vec<Bound<'_, PyAny>>>,
        names: Option<Vec<String>>,
    ) -> PyResult<Rig> {
        let n = models.len();
        if n == 0 {
            return Err(input_error("models: a rig needs at least one arm"));
        }
        if let Some(b) = &bases {
            if b.len() != n {
                return Err(input_error(format!(
                    "bases: expected one base per arm ({n}), got {}",
                    b.len()
                )));
            }
        }
        let names = match names {
            Some(names) if names.len() != n => {
                return Err(input_error(format!(
                    "names: expected one name per arm ({n}), got {}",
                    names.len()
                )))
            }
            Some(names) => names,
            None => (0..n)
                .map(|i| match u8::try_from(i) {
                    Ok(i) if i < 26 => char::from(b'a' + i).to_string(),
                    _ => format!("arm{i}"),
                })
                .collect(),
        };
        let mut arms = Vec::with_capacity(n);
        for (i, (model, name)) in models.iter().zip(names).enumerate() {
            let base = bases.as_ref().map(|b| &b[i]);
            let world_from_base = read_pose(base, &format!("bases[{i}]"))?;
            arms.push((
                name,
                Arm {
                    model: model.chain.clone(),
                    world_from_base,
                },
            ));
        }
        let rig = LibRig::new(arms).map_err(|e| match e {
            RigError::DuplicateName(name) => input_error(format!("names: '{name}' names two arms")),
            other => input_error(format!("names: {other}")),
        })?;
        Ok(Rig::from_rig(rig))
    }

    /// The total number of joints, the length of the rig's stacked joint vector.
    #[getter]
    fn dof(&self) -> usize {
        self.rig.dof()
    }

    /// The arms' names, in order.
    #[getter]
    fn names(&self) -> Vec<String> {
        self.rig.names().to_vec()
    }

    /// The arms' numbers of joints, in order.
    #[getter]
    fn arm_dofs(&self) -> Vec<usize> {
        self.rig.arms().iter().map(|a| a.model.dof()).collect()
    }

    /// Where each arm's joints start in the stacked joint vector.
    #[getter]
    fn offsets(&self) -> Vec<usize> {
        (0..self.rig.arm_count())
            .map(|i| self.rig.offset(i))
            .collect()
    }

    /// The stacked index of joint `joint` (from 0) of arm `arm` (index or name).
    fn joint_index(&self, arm: &Bound<'_, PyAny>, joint: usize) -> PyResult<usize> {
        let i = arm_index(&self.rig, arm, "arm")?;
        let n = self.rig.joints(i).len();
        if joint >= n {
            return Err(input_error(format!(
                "joint: arm '{}' has {n} joints (0..{n}), got {joint}",
                self.rig.name(i).unwrap_or("?")
            )));
        }
        Ok(self.rig.offset(i) + joint)
    }

    /// The base pose of arm `arm` (index or name) as a (4, 4) homogeneous transform
    /// `world_from_base` (m).
    fn base<'py>(
        &self,
        py: Python<'py>,
        arm: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let i = arm_index(&self.rig, arm, "arm")?;
        Ok(arrays::pose_matrix(py, &self.rig.arms()[i].world_from_base))
    }

    /// The pose of arm `arm`'s tool frame in the world at the stacked joint positions `q`, as a
    /// (4, 4) homogeneous transform `world_from_tool` (m).
    ///
    /// Raises:
    ///     dualarm.InputError: `q` does not have shape (dof,), a value is not finite, an unknown
    ///         arm.
    fn world_from_tool<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        arm: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let i = arm_index(&self.rig, arm, "arm")?;
        self.update(q)?;
        Ok(arrays::pose_matrix(py, self.data.world_from_tool(i)))
    }

    /// The pose of arm `arm`'s tool frame in arm `master`'s tool frame and their relative
    /// Jacobian (eq. 2-4), as `dualarm relative` computes them with `--model-a` the master.
    ///
    /// Args:
    ///     q: (dof,) the rig's stacked joint positions (rad or m), arms in the rig's order.
    ///     arm: the other arm, index or name (default 1).
    ///     master: the arm whose tool frame the result is expressed in, index or name (default 0).
    ///
    /// Returns:
    ///     Relative: `position` (3,) m, `rotation` (3, 3), `jacobian` (6, dof).
    ///
    /// Raises:
    ///     dualarm.InputError: `q` does not have shape (dof,), a value is not finite, an unknown
    ///         arm, or `arm` equal to `master`.
    #[pyo3(signature = (q, arm = None, master = None))]
    fn relative(
        &mut self,
        py: Python<'_>,
        q: &Bound<'_, PyAny>,
        arm: Option<&Bound<'_, PyAny>>,
        master: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Relative> {
        let other = match arm {
            Some(a) => arm_index(&self.rig, a, "arm")?,
            None => 1,
        };
        let master = match master {
            Some(m) => arm_index(&self.rig, m, "master")?,
            None => 0,
        };
        if other >= self.rig.arm_count() {
            return Err(input_error("arm: a one-arm rig has no relative pose"));
        }
        if other == master {
            return Err(input_error(format!(
                "arm and master are the same arm ('{}')",
                self.rig.name(master).unwrap_or("?")
            )));
        }
        self.update(q)?;
        let pose = self.data.relative_pose(master, other);
        self.jacobian.fill(0.0);
        self.data
            .write_relative_jacobian(&self.rig, master, other, &pose, &mut self.jacobian);
        let n = self.rig.dof();
        Ok(Relative {
            position: arrays::vector3(py, &pose.translation.vector).unbind(),
            rotation: arrays::matrix3(py, pose.rotation.matrix()).unbind(),
            jacobian: arrays::jacobian(
                py,
                n,
                &[Block {
                    jacobian: &self.jacobian,
                    from: 0,
                    to: 0,
                    count: n,
                }],
            )
            .unbind(),
            pose,
        })
    }

    fn __repr__(&self) -> String {
        let arms: Vec<String> = self
            .rig
            .names()
            .iter()
            .zip(self.rig.arms())
            .map(|(n, a)| format!("{n}: {:?} ({} joints)", a.model.name(), a.model.dof()))
            .collect();
        format!("Rig({})", arms.join(", "))
    }
}
