//! `dualarm.load_model`, `dualarm.Model` and `dualarm.Kinematics`.

use std::path::PathBuf;

use dualarm::kinematics::KinematicsData;
use dualarm::model::{load_model as load_chain, ChainSelection, JointKind, SerialChain};
use dualarm::spatial::Pose;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

use crate::arrays::{self, Block};
use crate::errors::{kinematics_error, model_error};

/// An arm: an immutable serial chain of revolute and prismatic joints from its base frame to its
/// tool frame, loaded by `dualarm.load_model`, with buffers for one configuration.
///
/// Joint variables `q` are the model's own (rad for revolute joints, m for prismatic ones), in
/// joint order from the base; the geometry uses `θ = sign·q + offset` per joint.
#[pyclass(module = "dualarm", name = "Model")]
pub struct Model {
    pub(crate) chain: SerialChain,
    data: KinematicsData,
    q: Vec<f64>,
    path: Option<PathBuf>,
}

impl Model {
    pub(crate) fn new(chain: SerialChain, path: Option<PathBuf>) -> Model {
        Model {
            data: KinematicsData::new(&chain),
            q: vec![0.0; chain.dof()],
            chain,
            path,
        }
    }
}

/// The tool pose and the tool's geometric Jacobian of one arm at one configuration, in the arm's
/// base frame (SI units).
///
/// Attributes:
///     position: (3,) float64, the tool frame's origin in the base frame (m).
///     rotation: (3, 3) float64, the tool frame's axes in the base frame (columns x, y, z):
///         `base_from_tool`'s rotation, `p_base = rotation @ p_tool + position`.
///     jacobian: (6, n) float64, the geometric Jacobian in the base frame, rows
///         `[vx, vy, vz, ωx, ωy, ωz]` (m/s and rad/s per unit joint velocity), `v` the velocity of
///         the tool frame's origin, columns in joint order.
#[pyclass(module = "dualarm", name = "Kinematics", frozen)]
pub struct Kinematics {
    /// (3,) float64: the tool frame's origin in the base frame (m).
    #[pyo3(get)]
    position: Py<PyArray1<f64>>,
    /// (3, 3) float64: the tool frame's axes (columns) in the base frame, `base_from_tool`.
    #[pyo3(get)]
    rotation: Py<PyArray2<f64>>,
    /// (6, n) float64: the geometric Jacobian in the base frame, rows `[vx, vy, vz, ωx, ωy, ωz]`
    /// (`v` of the tool frame's origin), columns in joint order.
    #[pyo3(get)]
    jacobian: Py<PyArray2<f64>>,
    /// The pose itself, for `transform` (the arrays above are the caller's to change).
    pose: Pose,
}

#[pymethods]
impl Kinematics {
    /// The tool pose as a (4, 4) homogeneous transform `base_from_tool` (m).
    #[getter]
    fn transform<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        arrays::pose_matrix(py, &self.pose)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "Kinematics(position={}, n={})",
            self.position.bind(py).repr()?,
            self.jacobian.bind(py).getattr("shape")?.get_item(1)?
        ))
    }
}

#[pymethods]
impl Model {
    /// The model's name (from the file: the DH table's `name`, the URDF robot's name).
    #[getter]
    fn name(&self) -> &str {
        self.chain.name()
    }

    /// The number of joints n (the length of `q`).
    #[getter]
    fn dof(&self) -> usize {
        self.chain.dof()
    }

    /// The joint names, base to tool.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.chain.joints().iter().map(|j| j.name.clone()).collect()
    }

    /// The joint kinds, base to tool: `"revolute"` (q in rad) or `"prismatic"` (q in m).
    #[getter]
    fn joint_kinds(&self) -> Vec<&'static str> {
        self.chain
            .joints()
            .iter()
            .map(|j| match j.kind {
                JointKind::Revolute => "revolute",
                JointKind::Prismatic => "prismatic",
            })
            .collect()
    }

    /// The joint ranges as an (n, 2) float64 array of `[lower, upper]` rows, in the joint
    /// variables `q` (rad or m); a continuous joint has `[-inf, inf]`.
    #[getter]
    fn joint_ranges<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let rows: Vec<[f64; 2]> = self.chain.ranges().map(|r| [r.lower, r.upper]).collect();
        arrays::pairs(py, &rows)
    }

    /// The joints' speed limits from the model (URDF `<limit velocity>`, DH `max_velocity`) as an
    /// (n,) float64 array, rad/s (m/s for a prismatic joint); `inf` where the model gives none.
    /// Hard joint bounds (`dualarm.JointBounds`) keep every joint below it.
    #[getter]
    fn max_velocities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let values: Vec<f64> = self
            .chain
            .max_velocities()
            .map(|v| v.unwrap_or(f64::INFINITY))
            .collect();
        arrays::new_vector(py, &values)
    }

    /// The file the model was loaded from, or None.
    #[getter]
    fn path(&self) -> Option<String> {
        self.path.as_ref().map(|p| p.display().to_string())
    }

    /// Forward kinematics and the tool's geometric Jacobian at joint positions `q`.
    ///
    /// Args:
    ///     q: (n,) joint positions (rad or m), float64 or anything numpy converts to it.
    ///
    /// Returns:
    ///     Kinematics: `position` (3,) m and `rotation` (3, 3) of the tool frame in the base frame,
    ///     `jacobian` (6, n) with rows `[vx, vy, vz, ωx, ωy, ωz]` in the base frame; the same values
    ///     as `dualarm kinematics`, bit for bit.
    ///
    /// Raises:
    ///     dualarm.InputError: `q` does not have shape (n,), or a value is NaN or infinite.
    ///     TypeError: `q` is not an array of real numbers.
    #[pyo3(signature = (q))]
    fn kinematics(&mut self, py: Python<'_>, q: &Bound<'_, PyAny>) -> PyResult<Kinematics> {
        arrays::read_vector(q, "q", &mut self.q)?;
        self.data
            .update(&self.chain, &self.q)
            .map_err(|e| kinematics_error(&e, "q"))?;
        let tool = self.data.base_from_tool();
        let j = self.data.jacobian_in_base();
        Ok(Kinematics {
            position: arrays::vector3(py, &tool.translation.vector).unbind(),
            rotation: arrays::matrix3(py, tool.rotation.matrix()).unbind(),
            jacobian: arrays::jacobian(
                py,
                j.ncols(),
                &[Block {
                    jacobian: j,
                    from: 0,
                    to: 0,
                    count: j.ncols(),
                }],
            )
            .unbind(),
            pose: *tool,
        })
    }

    fn __repr__(&self) -> String {
        match &self.path {
            Some(p) => format!(
                "Model({:?}, dof={}, path={:?})",
                self.chain.name(),
                self.chain.dof(),
                p.display().to_string()
            ),
            None => format!("Model({:?}, dof={})", self.chain.name(), self.chain.dof()),
        }
    }
}

/// Loads an arm from a model file: a DH table (`.toml`, see the repository's `models/`) or a URDF
/// (`.urdf`).
///
/// Args:
///     path: the file (str or os.PathLike).
///     base_link: URDF only, the link whose frame is the chain's base frame (default: the root
///         link).
///     tip_link: URDF only, the link whose frame is the tool frame (default: the only leaf link).
///
/// Returns:
///     Model: `dof`, `joint_names`, `joint_kinds`, `joint_ranges`, `max_velocities` and
///     `kinematics(q)`.
///
/// Raises:
///     dualarm.ModelError: the file cannot be read, does not parse, or makes no chain; the message
///         names the file and the key path (`joints[2].alpha`) or the URDF element, and the
///         exception's `path` and `key` attributes hold them.
#[pyfunction]
#[pyo3(signature = (path, base_link = None, tip_link = None))]
pub fn load_model(
    path: PathBuf,
    base_link: Option<String>,
    tip_link: Option<String>,
) -> PyResult<Model> {
    let selection = ChainSelection {
        base_link,
        tip_link,
    };
    let chain = load_chain(&path, &selection).map_err(|e| model_error(&e, &path))?;
    Ok(Model::new(chain, Some(path)))
}
