//! `dualarm model --model FILE`: what a model file loads into, for a user checking an import
//! (which joints a URDF's chain took, their ranges and speed limits, where the tool is at zero).

use anyhow::Result;
use clap::Args;
use dualarm::kinematics::KinematicsData;
use dualarm::model::{JointKind, SerialChain};
use std::fmt::Write as _;

use crate::kinematics::ModelFile;

#[derive(Args)]
pub struct ModelArgs {
    #[command(flatten)]
    file: ModelFile,
}

pub fn run_model(args: &ModelArgs) -> Result<()> {
    let chain = args.file.load()?;
    print!(
        "{}",
        describe(&args.file.model.display().to_string(), &chain)?
    );
    Ok(())
}

/// What `model` prints: the joints base to tool, the tool at q = 0, an upper bound on the reach.
fn describe(file: &str, chain: &SerialChain) -> Result<String> {
    let mut out = String::new();
    let n = chain.dof();
    let _ = writeln!(
        out,
        "{file}: {}, {n} joint{}, base to tool:",
        chain.name(),
        if n == 1 { "" } else { "s" }
    );
    let width = chain
        .joints()
        .iter()
        .map(|j| j.name.chars().count())
        .max()
        .unwrap_or(0)
        .max(4);
    let _ = writeln!(
        out,
        "  {:>2}  {:<width$}  {:<9}  {:<24}  max speed",
        "#", "name", "kind", "range"
    );
    for (i, joint) in chain.joints().iter().enumerate() {
        let (kind, unit) = match joint.kind {
            JointKind::Revolute => ("revolute", "rad"),
            JointKind::Prismatic => ("prismatic", "m"),
        };
        let range = if joint.range.lower.is_finite() || joint.range.upper.is_finite() {
            format!(
                "[{}, {}] {unit}",
                short(joint.range.lower),
                short(joint.range.upper)
            )
        } else {
            "unbounded".to_string()
        };
        let speed = joint
            .max_velocity
            .map_or_else(|| "none".to_string(), |v| format!("{} {unit}/s", short(v)));
        let _ = writeln!(
            out,
            "  {:>2}  {:<width$}  {:<9}  {:<24}  {speed}",
            i + 1,
            joint.name,
            kind,
            range
        );
    }
    let mut data = KinematicsData::new(chain);
    data.update(chain, &vec![0.0; n])?;
    let tool = data.base_from_tool();
    let (roll, pitch, yaw) = tool.rotation.euler_angles();
    let p = tool.translation.vector;
    let _ = writeln!(
        out,
        "tool at q = 0, in the base frame: xyz [{}, {}, {}] m, rpy [{}, {}, {}] rad",
        short(p.x),
        short(p.y),
        short(p.z),
        short(roll),
        short(pitch),
        short(yaw)
    );
    let _ = writeln!(
        out,
        "reach: the tool stays within {} m of the base (the fixed transforms' lengths{})",
        short(reach(chain)),
        if chain
            .joints()
            .iter()
            .any(|j| j.kind == JointKind::Prismatic)
        {
            " and the prismatic joints' ranges"
        } else {
            ""
        }
    );
    Ok(out)
}

/// An upper bound on the distance of the tool from the base over every configuration: the sum of
/// the fixed transforms' translations, plus the largest travel of each prismatic joint (infinite
/// for an unbounded one).
fn reach(chain: &SerialChain) -> f64 {
    let mut sum = chain.last_from_tool().translation.vector.norm();
    for joint in chain.joints() {
        sum += joint.previous_from_joint.translation.vector.norm();
        if joint.kind == JointKind::Prismatic {
            let travel = joint.sign * joint.range.lower + joint.offset;
            let other = joint.sign * joint.range.upper + joint.offset;
            sum += travel.abs().max(other.abs());
        }
    }
    sum
}

/// `x` to six significant digits, in its shortest form; below 1e-12 in size (rounding in a pose
/// of metres and radians) 0.
fn short(x: f64) -> f64 {
    if x.abs() < 1e-12 {
        return 0.0; // also no "-0"
    }
    dualarm::range::round_significant(x, 6)
}
