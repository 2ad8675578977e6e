//! Serial chains from Denavit-Hartenberg tables in TOML, in the standard (classic) or the
//! modified (Craig) convention.
//!
//! ```toml
//! name = "planar_3r"
//! convention = "standard"        # or "modified"
//! base = { xyz = [0, 0, 0], rpy = [0, 0, 0] }   # optional: DH frame 0 in the chain's base frame
//! tool = { xyz = [0, 0, 0], rpy = [0, 0, 0] }   # optional: tool frame in the last DH frame
//!
//! [[joints]]
//! name = "q1"            # optional, default "joint1", ...
//! type = "revolute"      # or "prismatic"; default revolute
//! a = 1.0                # m
//! alpha = 0.0            # rad
//! d = 0.0                # m
//! theta = 0.0            # rad
//! sign = 1               # optional, 1 or -1
//! lower = -3.14          # optional range of q (rad or m); omit both for a continuous joint
//! upper = 3.14
//! max_velocity = 1.92    # optional speed limit |q̇| (rad/s or m/s); omit it for none
//! ```
//!
//! **Standard** (Denavit-Hartenberg 1955, as in Siciliano et al.): joint i's link transform is
//! `A_i = Rz(θ_i)·Tz(d_i)·Tx(a_i)·Rx(α_i)`, row i holds `(a_i, α_i, d_i, θ_i)`.
//! **Modified** (Craig): `A_i = Rx(α_{i-1})·Tx(a_{i-1})·Rz(θ_i)·Tz(d_i)`, and row i holds
//! `(a_{i-1}, α_{i-1}, d_i, θ_i)` as Craig's tables print them.
//!
//! **Ranges** ([`crate::range`]): `a`, `d` and `xyz` within ±1000 m; `alpha`, `theta` and `rpy`
//! within ±1000 rad; `lower`, `upper` within ±1000 (rad or m; omit a bound for none);
//! `max_velocity` in (0, 1000] (rad/s or m/s; omit it for none); at most
//! [`MAX_JOINTS`] rows; the file at most 4 MiB (`files::MAX_MODEL_FILE_BYTES`, with `loaders`).
//! A value outside is an error naming its key (`joints[2].a`).
//!
//! In both, the joint variable q (what a driver reports) enters as `θ_i = sign·q + theta` for a
//! revolute joint and `d_i = sign·q + d` for a prismatic one: `theta` and `d` are the constant
//! parts (the manufacturer's zero offset). `base_from_tool = base · A_1 ··· A_n · tool`.
//!
//! **In code** (no file): the same table from [`DhTable::new`] and [`DhRow::revolute`] /
//! [`DhRow::prismatic`], checked by [`DhTable::build`] with the file's ranges:
//!
//! ```
//! use dualarm::model::dh::{DhConvention, DhRow, DhTable, XyzRpy};
//! use std::f64::consts::FRAC_PI_2;
//!
//! // A 3-joint arm: a vertical axis, then two parallel ones (a in m, α θ in rad).
//! let arm = DhTable::new(
//!     "my_arm",
//!     DhConvention::Standard,
//!     vec![
//!         DhRow::revolute(0.0, FRAC_PI_2, 0.3, 0.0).with_range(-2.9, 2.9).with_max_velocity(2.0),
//!         DhRow::revolute(0.4, 0.0, 0.0, 0.0).with_range(-2.0, 2.0),
//!         DhRow::revolute(0.3, 0.0, 0.0, 0.0).named("wrist"),
//!     ],
//! )
//! .with_tool(XyzRpy { xyz: [0.05, 0.0, 0.0], rpy: [0.0; 3] })
//! .build()
//! .unwrap();
//! assert_eq!(arm.dof(), 3);
//! assert!(DhTable::new("bad", DhConvention::Standard, vec![DhRow::revolute(f64::NAN, 0.0, 0.0, 0.0)])
//!     .build()
//!     .is_err());
//! ```

use std::path::Path;

use nalgebra::{Rotation3, Translation3, Vector3};

use crate::model::{Joint, JointKind, JointRange, ModelError, SerialChain};
use crate::range::{ValueRange, ANGLE_RAD, JOINT_POSITION, JOINT_VELOCITY, LENGTH_M, MAX_JOINTS};
use crate::spatial::{pose_from_xyz_rpy, Pose};

/// The DH convention of a table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "loaders", derive(serde::Deserialize))]
#[cfg_attr(feature = "loaders", serde(rename_all = "lowercase"))]
pub enum DhConvention {
    /// `A_i = Rz(θ_i)·Tz(d_i)·Tx(a_i)·Rx(α_i)`.
    Standard,
    /// `A_i = Rx(α_{i-1})·Tx(a_{i-1})·Rz(θ_i)·Tz(d_i)` (Craig).
    Modified,
}

/// A pose in a file: translation (m) and roll-pitch-yaw (rad), `R = Rz(yaw)·Ry(pitch)·Rx(roll)`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "loaders", derive(serde::Deserialize))]
#[cfg_attr(feature = "loaders", serde(deny_unknown_fields))]
pub struct XyzRpy {
    /// Translation (m).
    #[cfg_attr(feature = "loaders", serde(default))]
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw (rad).
    #[cfg_attr(feature = "loaders", serde(default))]
    pub rpy: [f64; 3],
}

impl XyzRpy {
    /// The pose.
    pub fn pose(&self) -> Pose {
        pose_from_xyz_rpy(self.xyz, self.rpy)
    }
}

/// The kind of a DH joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "loaders", derive(serde::Deserialize))]
#[cfg_attr(feature = "loaders", serde(rename_all = "lowercase"))]
pub enum DhJointType {
    /// The variable is θ.
    #[default]
    Revolute,
    /// The variable is d.
    Prismatic,
}

/// One row of a DH table, as written in the file.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "loaders", derive(serde::Deserialize))]
#[cfg_attr(feature = "loaders", serde(deny_unknown_fields))]
pub struct DhRow {
    /// Joint name; default `joint<i>` (from 1).
    pub name: Option<String>,
    /// Revolute (default) or prismatic.
    #[cfg_attr(feature = "loaders", serde(default, rename = "type"))]
    pub kind: DhJointType,
    /// Link length a (m).
    pub a: f64,
    /// Link twist α (rad).
    pub alpha: f64,
    /// Link offset d (m); the constant part of d for a prismatic joint.
    pub d: f64,
    /// Joint angle θ (rad); the constant part of θ for a revolute joint.
    pub theta: f64,
    /// Sign of q in the joint variable: 1 (default) or -1.
    #[cfg_attr(feature = "loaders", serde(default = "one"))]
    pub sign: f64,
    /// Lower bound of q (rad or m); omitted: unbounded.
    pub lower: Option<f64>,
    /// Upper bound of q (rad or m); omitted: unbounded.
    pub upper: Option<f64>,
    /// The joint's speed limit `|q̇|` (rad/s or m/s), in (0, 1000]; omitted: none.
    #[cfg_attr(feature = "loaders", serde(default))]
    pub max_velocity: Option<f64>,
}

impl DhRow {
    /// A revolute joint's row `(a, α, d, θ)` (m, rad): sign 1, no range (continuous), no speed
    /// limit; add them with [`DhRow::with_range`] and [`DhRow::with_max_velocity`].
    pub fn revolute(a: f64, alpha: f64, d: f64, theta: f64) -> DhRow {
        DhRow {
            name: None,
            kind: DhJointType::Revolute,
            a,
            alpha,
            d,
            theta,
            sign: 1.0,
            lower: None,
            upper: None,
            max_velocity: None,
        }
    }

    /// A prismatic joint's row `(a, α, d, θ)` (m, rad; `d` the constant part of d), as
    /// [`DhRow::revolute`].
    pub fn prismatic(a: f64, alpha: f64, d: f64, theta: f64) -> DhRow {
        DhRow {
            kind: DhJointType::Prismatic,
            ..DhRow::revolute(a, alpha, d, theta)
        }
    }

    /// The same row with the range `[lower, upper]` of q (rad or m).
    pub fn with_range(self, lower: f64, upper: f64) -> DhRow {
        DhRow {
            lower: Some(lower),
            upper: Some(upper),
            ..self
        }
    }

    /// The same row with the speed limit `|q̇| ≤ max_velocity` (rad/s or m/s).
    pub fn with_max_velocity(self, max_velocity: f64) -> DhRow {
        DhRow {
            max_velocity: Some(max_velocity),
            ..self
        }
    }

    /// The same row with `q` entering with the sign `sign` (1 or −1).
    pub fn with_sign(self, sign: f64) -> DhRow {
        DhRow { sign, ..self }
    }

    /// The same row with a joint name (default `joint<i>`, from 1).
    pub fn named(self, name: &str) -> DhRow {
        DhRow {
            name: Some(name.to_string()),
            ..self
        }
    }
}

#[cfg(feature = "loaders")]
fn one() -> f64 {
    1.0
}

/// A DH table file.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "loaders", derive(serde::Deserialize))]
#[cfg_attr(feature = "loaders", serde(deny_unknown_fields))]
pub struct DhTable {
    /// Model name.
    pub name: String,
    /// Standard or modified.
    pub convention: DhConvention,
    /// Optional notes (sources, frames); ignored by the loader.
    pub notes: Option<String>,
    /// Pose of DH frame 0 in the chain's base frame; default identity.
    pub base: Option<XyzRpy>,
    /// Pose of the tool frame in the last DH frame; default identity.
    pub tool: Option<XyzRpy>,
    /// The rows, base to tool.
    pub joints: Vec<DhRow>,
}

impl DhTable {
    /// A table in code: its rows base to tool, DH frame 0 at the chain's base, the tool frame at
    /// the last DH frame (change them with [`DhTable::with_base`] and [`DhTable::with_tool`]).
    pub fn new(name: &str, convention: DhConvention, joints: Vec<DhRow>) -> DhTable {
        DhTable {
            name: name.to_string(),
            convention,
            notes: None,
            base: None,
            tool: None,
            joints,
        }
    }

    /// The same table with DH frame 0 at `base` in the chain's base frame.
    pub fn with_base(self, base: XyzRpy) -> DhTable {
        DhTable {
            base: Some(base),
            ..self
        }
    }

    /// The same table with the tool frame at `tool` in the last DH frame.
    pub fn with_tool(self, tool: XyzRpy) -> DhTable {
        DhTable {
            tool: Some(tool),
            ..self
        }
    }

    /// Builds the chain of a table made in code, checked as a file is (its errors name the table:
    /// `DH table 'NAME'`).
    pub fn build(&self) -> Result<SerialChain, ModelError> {
        self.to_chain(Path::new(&format!("DH table '{}'", self.name)))
    }

    /// Builds the chain. `origin` names the file in messages.
    pub fn to_chain(&self, origin: &Path) -> Result<SerialChain, ModelError> {
        let bad = |key: String, message: String| ModelError::Toml {
            path: origin.to_path_buf(),
            key,
            message,
        };
        let in_range = |range: &ValueRange, value: f64, key: String| {
            range.check(value).map_err(|m| bad(key, m))
        };
        if self.joints.len() > MAX_JOINTS {
            return Err(bad(
                "joints".into(),
                format!(
                    "{} rows, above the limit of {MAX_JOINTS} joints",
                    self.joints.len()
                ),
            ));
        }
        for (key, pose) in [("base", &self.base), ("tool", &self.tool)] {
            if let Some(p) = pose {
                for (i, v) in p.xyz.iter().enumerate() {
                    in_range(&LENGTH_M, *v, format!("{key}.xyz[{i}]"))?;
                }
                for (i, v) in p.rpy.iter().enumerate() {
                    in_range(&ANGLE_RAD, *v, format!("{key}.rpy[{i}]"))?;
                }
            }
        }
        let mut joints = Vec::with_capacity(self.joints.len());
        // The fixed transform accumulated since the last moved frame.
        let mut pending = self.base.map(|b| b.pose()).unwrap_or_else(Pose::identity);
        for (i, row) in self.joints.iter().enumerate() {
            for (field, value, range) in [
                ("a", row.a, &LENGTH_M),
                ("alpha", row.alpha, &ANGLE_RAD),
                ("d", row.d, &LENGTH_M),
                ("theta", row.theta, &ANGLE_RAD),
            ] {
                in_range(range, value, format!("joints[{i}].{field}"))?;
            }
            if row.sign != 1.0 && row.sign != -1.0 {
                return Err(bad(
                    format!("joints[{i}].sign"),
                    format!("must be 1 or -1, got {}", row.sign),
                ));
            }
            for (field, value) in [("lower", row.lower), ("upper", row.upper)] {
                if let Some(Err(m)) = value.map(|v| JOINT_POSITION.check(v)) {
                    return Err(bad(
                        format!("joints[{i}].{field}"),
                        format!("{m} (omit it for no bound)"),
                    ));
                }
            }
            if let Some(Err(m)) = row.max_velocity.map(|v| JOINT_VELOCITY.check(v)) {
                return Err(bad(
                    format!("joints[{i}].max_velocity"),
                    format!("{m} (omit it for no speed limit)"),
                ));
            }
            let lower = row.lower.unwrap_or(f64::NEG_INFINITY);
            let upper = row.upper.unwrap_or(f64::INFINITY);
            if lower > upper {
                return Err(bad(
                    format!("joints[{i}].lower"),
                    format!("range [{lower}, {upper}] is empty"),
                ));
            }
            let (kind, offset) = match row.kind {
                DhJointType::Revolute => (JointKind::Revolute, row.theta),
                DhJointType::Prismatic => (JointKind::Prismatic, row.d),
            };
            let rz_fixed = Pose::from_parts(
                Translation3::identity(),
                Rotation3::from_axis_angle(&Vector3::z_axis(), row.theta),
            );
            let tz_fixed = Pose::translation(0.0, 0.0, row.d);
            let tx_rx = Pose::from_parts(
                Translation3::new(row.a, 0.0, 0.0),
                Rotation3::from_axis_angle(&Vector3::x_axis(), row.alpha),
            );
            // pre: fixed part before the motion; post: fixed part after it.
            let (pre, post) = match (self.convention, kind) {
                (DhConvention::Standard, JointKind::Revolute) => {
                    (Pose::identity(), tz_fixed * tx_rx)
                }
                (DhConvention::Standard, JointKind::Prismatic) => (rz_fixed, tx_rx),
                (DhConvention::Modified, JointKind::Revolute) => (tx_rx_modified(row), tz_fixed),
                (DhConvention::Modified, JointKind::Prismatic) => {
                    (tx_rx_modified(row) * rz_fixed, Pose::identity())
                }
            };
            joints.push(Joint {
                name: row
                    .name
                    .clone()
                    .unwrap_or_else(|| format!("joint{}", i + 1)),
                kind,
                previous_from_joint: pending * pre,
                sign: row.sign,
                offset,
                range: JointRange { lower, upper },
                max_velocity: row.max_velocity,
            });
            pending = post;
        }
        let tool = self.tool.map(|t| t.pose()).unwrap_or_else(Pose::identity);
        if joints.is_empty() {
            return Err(bad(
                "joints".into(),
                "the table has no joint (a chain needs at least one movable joint)".into(),
            ));
        }
        SerialChain::new(self.name.clone(), joints, pending * tool)
    }
}

/// `Rx(α)·Tx(a)` of a modified-DH row (Craig: `Rx(α_{i-1})·Tx(a_{i-1})`).
fn tx_rx_modified(row: &DhRow) -> Pose {
    Pose::from_parts(
        Translation3::identity(),
        Rotation3::from_axis_angle(&Vector3::x_axis(), row.alpha),
    ) * Pose::translation(row.a, 0.0, 0.0)
}

#[cfg(feature = "loaders")]
/// Parses a DH table from TOML text; `origin` names the file in messages, with the key path of a
/// bad value (`joints[2].alpha`).
pub fn parse_dh_toml(text: &str, origin: &Path) -> Result<SerialChain, ModelError> {
    let (table, lines): (DhTable, _) =
        crate::files::parse_toml(text, &[]).map_err(|e| ModelError::Toml {
            path: origin.to_path_buf(),
            key: e.key,
            message: e.message,
        })?;
    table.to_chain(origin).map_err(|e| match e {
        ModelError::Toml { path, key, message } => ModelError::Toml {
            message: lines.annotate(&key, &message),
            path,
            key,
        },
        other => other,
    })
}
