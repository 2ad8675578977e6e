//! `dualarm kinematics` and `dualarm relative`.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::Args;
use dualarm::kinematics::{Arm, DualArm, DualArmData, KinematicsData};
use dualarm::model::{load_model, ChainSelection, SerialChain};
use dualarm::range::{ANGLE_RAD, JOINT_POSITION, LENGTH_M};
use dualarm::spatial::{pose_from_xyz_rpy, Pose};
use nalgebra::Matrix6xX;
use serde::Serialize;

/// Parses a comma-separated list of finite numbers (`-0.5,1.2,0`).
pub fn parse_list(text: &str, what: &str) -> Result<Vec<f64>> {
    if text.trim().is_empty() {
        return Ok(Vec::new());
    }
    text.split(',')
        .enumerate()
        .map(|(i, item)| {
            let item = item.trim();
            let value: f64 = item
                .parse()
                .with_context(|| format!("{what}: value {} ('{item}') is not a number", i + 1))?;
            if !value.is_finite() {
                bail!("{what}: value {} ('{item}') is not finite", i + 1);
            }
            Ok(value)
        })
        .collect()
}

/// One model file and, for a URDF, the chain in it (`kinematics`, `model`).
#[derive(Args)]
pub struct ModelFile {
    /// Model file: a DH table (.toml) or a URDF (.urdf).
    #[arg(long)]
    pub model: PathBuf,
    /// URDF only: the base link (default: the root link).
    #[arg(long)]
    base_link: Option<String>,
    /// URDF only: the tip link (default: the only leaf).
    #[arg(long)]
    tip_link: Option<String>,
}

impl ModelFile {
    /// The chain it names.
    pub fn load(&self) -> Result<SerialChain> {
        load(&self.model, &self.base_link, &self.tip_link)
    }
}

#[derive(Args)]
pub struct KinematicsArgs {
    #[command(flatten)]
    file: ModelFile,
    /// Joint positions, comma-separated (rad or m), e.g. `--q -0.5,1.2,0`.
    #[arg(long, allow_hyphen_values = true)]
    q: String,
}

#[derive(Serialize)]
struct KinematicsOutput {
    position: [f64; 3],
    rotation: [[f64; 3]; 3],
    jacobian: Vec<Vec<f64>>,
}

fn load(
    model: &Path,
    base_link: &Option<String>,
    tip_link: &Option<String>,
) -> Result<SerialChain> {
    let selection = ChainSelection {
        base_link: base_link.clone(),
        tip_link: tip_link.clone(),
    };
    Ok(load_model(model, &selection)?)
}

/// The joint values of `--q`/`--qa`/`--qb`: one per joint, each within the range a scenario
/// file accepts for joint positions (`|q| ≤ 1000` rad or m); a value outside the model's range
/// of its joint is computed as asked, with a note on stderr.
fn joint_values(text: &str, what: &str, model: &SerialChain) -> Result<Vec<f64>> {
    let q = parse_list(text, what)?;
    if q.len() != model.dof() {
        bail!(
            "{what}: the model '{}' has {} joint{}, got {} value{}",
            model.name(),
            model.dof(),
            if model.dof() == 1 { "" } else { "s" },
            q.len(),
            if q.len() == 1 { "" } else { "s" }
        );
    }
    for (i, (value, joint)) in q.iter().zip(model.joints()).enumerate() {
        if let Err(message) = JOINT_POSITION.check(*value) {
            bail!("{what}: value {} (joint '{}') {message}", i + 1, joint.name);
        }
        let range = joint.range;
        if *value < range.lower || *value > range.upper {
            eprintln!(
                "note: {what}: value {} = {value} lies outside the range [{}, {}] of joint '{}'",
                i + 1,
                range.lower,
                range.upper,
                joint.name
            );
        }
    }
    Ok(q)
}

fn rows(j: &Matrix6xX<f64>) -> Vec<Vec<f64>> {
    (0..6).map(|r| j.row(r).iter().copied().collect()).collect()
}

fn position(p: &Pose) -> [f64; 3] {
    let v = p.translation.vector;
    [v.x, v.y, v.z]
}

fn rotation(p: &Pose) -> [[f64; 3]; 3] {
    let m = p.rotation.matrix();
    [0, 1, 2].map(|r| [m[(r, 0)], m[(r, 1)], m[(r, 2)]])
}

/// Refuses a result with a number that is not finite (JSON would print it as `null`), naming the
/// first one and what it was computed from.
fn check_finite(
    position: &[f64; 3],
    rotation: &[[f64; 3]; 3],
    jacobian: (&str, &[Vec<f64>]),
    inputs: &str,
) -> Result<()> {
    let mut values: Vec<(String, f64)> = Vec::new();
    values.extend(
        position
            .iter()
            .enumerate()
            .map(|(i, v)| (format!("position[{i}]"), *v)),
    );
    for (r, row) in rotation.iter().enumerate() {
        values.extend(
            row.iter()
                .enumerate()
                .map(|(c, v)| (format!("rotation[{r}][{c}]"), *v)),
        );
    }
    let (name, rows) = jacobian;
    for (r, row) in rows.iter().enumerate() {
        values.extend(
            row.iter()
                .enumerate()
                .map(|(c, v)| (format!("{name}[{r}][{c}]"), *v)),
        );
    }
    if let Some((key, value)) = values.into_iter().find(|(_, v)| !v.is_finite()) {
        bail!(
            "the result is not finite ({key} = {value}): {inputs} are too large for floating-point \
             arithmetic (a finite result needs joint values and lengths far below 1e308)"
        );
    }
    Ok(())
}

pub fn run_kinematics(args: &KinematicsArgs) -> Result<()> {
    let model = args.file.load()?;
    let q = joint_values(&args.q, "--q", &model)?;
    let mut data = KinematicsData::new(&model);
    data.update(&model, &q)?;
    let out = KinematicsOutput {
        position: position(data.base_from_tool()),
        rotation: rotation(data.base_from_tool()),
        jacobian: rows(data.jacobian_in_base()),
    };
    check_finite(
        &out.position,
        &out.rotation,
        ("jacobian", &out.jacobian),
        &format!("--q {} on model '{}'", args.q, model.name()),
    )?;
    println!("{}", serde_json::to_string(&out)?);
    Ok(())
}

#[derive(Args)]
pub struct RelativeArgs {
    /// Model file of arm A (the master): .toml (DH) or .urdf.
    #[arg(long)]
    model_a: PathBuf,
    /// URDF only: base link of arm A.
    #[arg(long)]
    base_link_a: Option<String>,
    /// URDF only: tip link of arm A.
    #[arg(long)]
    tip_link_a: Option<String>,
    /// Pose of A's base in the world: x,y,z,roll,pitch,yaw (m, rad; R = Rz·Ry·Rx).
    #[arg(long, allow_hyphen_values = true)]
    base_a: Option<String>,
    /// Model file of arm B.
    #[arg(long)]
    model_b: PathBuf,
    /// URDF only: base link of arm B.
    #[arg(long)]
    base_link_b: Option<String>,
    /// URDF only: tip link of arm B.
    #[arg(long)]
    tip_link_b: Option<String>,
    /// Pose of B's base in the world: x,y,z,roll,pitch,yaw.
    #[arg(long, allow_hyphen_values = true)]
    base_b: Option<String>,
    /// Joint positions of arm A, comma-separated.
    #[arg(long, allow_hyphen_values = true)]
    qa: String,
    /// Joint positions of arm B, comma-separated.
    #[arg(long, allow_hyphen_values = true)]
    qb: String,
}

#[derive(Serialize)]
struct RelativeOutput {
    position: [f64; 3],
    rotation: [[f64; 3]; 3],
    relative_jacobian: Vec<Vec<f64>>,
}

fn base_pose(text: &Option<String>, what: &str) -> Result<Pose> {
    let Some(text) = text else {
        return Ok(Pose::identity());
    };
    let v = parse_list(text, what)?;
    if v.len() != 6 {
        bail!(
            "{what}: expected 6 values x,y,z,roll,pitch,yaw, got {}",
            v.len()
        );
    }
    // The ranges of a scenario file's base poses: |xyz| ≤ 1000 m, |rpy| ≤ 1000 rad.
    for (i, value) in v.iter().enumerate() {
        let range = if i < 3 { &LENGTH_M } else { &ANGLE_RAD };
        if let Err(message) = range.check(*value) {
            let name = ["x", "y", "z", "roll", "pitch", "yaw"][i];
            bail!("{what}: {name} (value {}) {message}", i + 1);
        }
    }
    Ok(pose_from_xyz_rpy([v[0], v[1], v[2]], [v[3], v[4], v[5]]))
}

pub fn run_relative(args: &RelativeArgs) -> Result<()> {
    let model_a = load(&args.model_a, &args.base_link_a, &args.tip_link_a)?;
    let model_b = load(&args.model_b, &args.base_link_b, &args.tip_link_b)?;
    let q_a = joint_values(&args.qa, "--qa", &model_a)?;
    let q_b = joint_values(&args.qb, "--qb", &model_b)?;
    let arms = DualArm {
        a: Arm {
            model: model_a,
            world_from_base: base_pose(&args.base_a, "--base-a")?,
        },
        b: Arm {
            model: model_b,
            world_from_base: base_pose(&args.base_b, "--base-b")?,
        },
    };
    let mut data = DualArmData::new(&arms);
    data.update(&arms, &q_a, &q_b)?;
    let out = RelativeOutput {
        position: position(data.a_tool_from_b_tool()),
        rotation: rotation(data.a_tool_from_b_tool()),
        relative_jacobian: rows(data.relative_jacobian_in_a_tool()),
    };
    check_finite(
        &out.position,
        &out.rotation,
        ("relative_jacobian", &out.relative_jacobian),
        "the joint values (--qa, --qb) and base poses (--base-a, --base-b)",
    )?;
    println!("{}", serde_json::to_string(&out)?);
    Ok(())
}
