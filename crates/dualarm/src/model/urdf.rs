//! Serial chains from URDF files.
//!
//! The chain runs from a base link down to a tip link of the URDF's kinematic tree:
//! * the base link defaults to the root (the link that is no joint's child), the tip link to the
//!   only leaf below the base; with several leaves the selection must name the tip
//!   ([`ModelError::SeveralLeaves`]);
//! * the chain's base frame is the base link's frame, its tool frame the tip link's frame;
//! * `fixed` joints on the way are folded into the fixed transforms; `revolute`, `continuous` and
//!   `prismatic` joints become [`Joint`]s with `q` = the URDF joint position (sign 1, offset 0);
//!   `floating`, `planar` and `spherical` joints, and `mimic` joints, in the chain are errors;
//! * everything else is ignored: branches off the chain (gripper fingers), visual, collision and
//!   inertial elements, mesh files (they need not exist), materials.
//!
//! **Joint axes.** A URDF joint moves its child by `origin · Rot(axis, q)` (or `Trans(axis·q)`),
//! with `axis` any direction in the joint frame (URDF's default when `<axis>` is omitted:
//! `1 0 0`). [`SerialChain`] moves every joint about its local z axis, so the loader writes
//! `Rot(axis, q) = R·Rz(q)·Rᵀ` with `R = rotation_z_to(axis)` (`R·e_z = axis`): the joint's fixed
//! transform becomes `origin·R`, and `Rᵀ` is put in front of the next fixed transform (or the tool
//! transform after the last joint). The link frames between joints are therefore not those of the
//! URDF, but the tip (tool) frame and all joint axes are.
//!
//! **The tree.** Every link is defined once and is the child of at most one joint, and no chain of
//! parent links leads back to where it started: a file with a cycle anywhere (on the chain or off
//! it) is refused, naming the joints of the cycle.
//!
//! **Values** ([`crate::range`]): on the chain, `<origin xyz>` within ±1000 m and `rpy` within
//! ±1000 rad; `<axis>` any non-zero finite vector (normalised with scaling, so `0.6e200 0 0.8e200`
//! is the direction `0.6 0 0.8`); written `<limit>` bounds within ±1000 (rad or m).
//!
//! **Ranges.** `continuous` joints are unbounded. For `revolute` and `prismatic` joints the range
//! is `<limit lower upper>`; urdf-rs reads an omitted `<limit>` (or omitted bounds) as `[0, 0]` in
//! URDF 1.0/1.1 and as `(-∞, +∞)` from URDF 1.2 on. A range `[0, 0]` is rejected: it is almost
//! always a missing `<limit>`, and a joint that cannot move should be `fixed`.
//!
//! **Speed limits.** `<limit velocity>` (rad/s, or m/s for a prismatic joint) becomes the joint's
//! [`Joint::max_velocity`]: it must lie in (0, 1000] ([`crate::range::JOINT_VELOCITY`]); a zero,
//! negative or non-number value is an error naming the joint and the attribute. No speed limit:
//! `velocity="inf"` or, from URDF 1.2 on, an omitted `velocity`; and a `continuous` joint without
//! `<limit>` (urdf-rs reads that as `velocity = 0`, which therefore means "none" on a continuous
//! joint only: a revolute or prismatic joint needs its `<limit>` anyway).

use std::collections::{BTreeSet, HashMap};
use std::path::Path;

use nalgebra::{Translation3, Vector3};

use crate::model::{ChainSelection, Joint, JointKind, JointRange, ModelError, SerialChain};
use crate::range::{short, ANGLE_RAD, JOINT_POSITION, JOINT_VELOCITY, LENGTH_M};
use crate::spatial::{pose_from_xyz_rpy, rotation_z_to, unit_vector, Pose};

/// Parses a URDF document and builds the chain from the selected base link to the tip link.
///
/// `origin` names the file in messages. See the [module documentation](self) for the defaults,
/// what becomes a joint and how joint axes are handled.
pub fn parse_urdf(
    text: &str,
    origin: &Path,
    selection: &ChainSelection,
) -> Result<SerialChain, ModelError> {
    let robot = urdf_rs::read_from_string(text).map_err(|e| {
        let message = e.to_string();
        let place = locate_parse_error(text, &message)
            .map(|(line, what)| format!(" ({what}, line {line})"))
            .unwrap_or_default();
        ModelError::Urdf {
            path: origin.to_path_buf(),
            message: format!("not a valid URDF document{place}: {message}"),
        }
    })?;
    build_chain(&robot, origin, selection)
}

/// Where in `text` the parser's `message` points, when that can be found (urdf-rs names neither
/// element nor line): a number that does not parse in a numeric attribute, or the one attribute
/// value that the message quotes (`` `revolut` ``, `[1.0 0]`). The line (from 1) and what is there.
fn locate_parse_error(text: &str, message: &str) -> Option<(usize, String)> {
    const NUMERIC: [&str; 11] = [
        "xyz", "rpy", "lower", "upper", "velocity", "effort", "value", "radius", "length", "size",
        "scale",
    ];
    let line_of = |offset: usize| text[..offset].matches('\n').count() + 1;
    // Every attribute `name="value"` (or single-quoted) with its offset.
    let mut attributes = Vec::new();
    let mut i = 0;
    while let Some(eq) = text[i..].find('=').map(|k| k + i) {
        let quote = text[eq + 1..].chars().next();
        let (Some(q @ ('"' | '\'')), true) = (quote, eq > 0) else {
            i = eq + 1;
            continue;
        };
        let name_end = text[..eq].trim_end().len();
        // An attribute's name: back to a space or `<`, at most 64 characters (a malformed file of
        // `a="1"` without spaces must not make this quadratic).
        let name_start = text[..name_end]
            .char_indices()
            .rev()
            .take(64)
            .find(|(_, c)| c.is_whitespace() || matches!(c, '<' | '"' | '\'' | '>'))
            .map_or(name_end, |(k, c)| k + c.len_utf8());
        let value_start = eq + 2;
        let Some(len) = text[value_start..].find(q) else {
            break;
        };
        attributes.push((
            &text[name_start..name_end],
            &text[value_start..value_start + len],
            name_start,
        ));
        i = value_start + len + 1;
        if i >= text.len() {
            break;
        }
    }
    if message.contains("float") {
        for (name, value, at) in &attributes {
            if NUMERIC.contains(name) && value.split_whitespace().any(|v| v.parse::<f64>().is_err())
            {
                return Some((line_of(*at), format!("{name}=\"{value}\"")));
            }
        }
    }
    // A value the message quotes between backticks (an unknown variant, an invalid value), or
    // `for [...]` (a vector of the wrong length); not the names of missing fields or elements.
    if !["unknown variant", "invalid value", " for ["]
        .iter()
        .any(|m| message.contains(m))
    {
        return None;
    }
    let quoted = message.split('`').nth(1).map(str::to_string).or_else(|| {
        let start = message.find(" for [")? + 6;
        let end = message[start..].find(']')? + start;
        Some(message[start..end].to_string())
    })?;
    let mut found = attributes
        .iter()
        .filter(|(_, value, _)| value.trim() == quoted.trim());
    match (found.next(), found.next()) {
        (Some((name, value, at)), None) => Some((line_of(*at), format!("{name}=\"{value}\""))),
        _ => None,
    }
}

fn build_chain(
    robot: &urdf_rs::Robot,
    origin: &Path,
    selection: &ChainSelection,
) -> Result<SerialChain, ModelError> {
    let urdf_error = |message: String| ModelError::Urdf {
        path: origin.to_path_buf(),
        message,
    };
    let selection_error = |message: String| ModelError::Selection {
        path: origin.to_path_buf(),
        message,
    };
    let model_name = if robot.name.is_empty() {
        origin
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "urdf".into())
    } else {
        robot.name.clone()
    };

    // The tree: every link once, every link the child of at most one joint.
    let mut links = BTreeSet::new();
    for link in &robot.links {
        if !links.insert(link.name.as_str()) {
            return Err(urdf_error(format!(
                "<link name=\"{}\"> is defined twice",
                link.name
            )));
        }
    }
    let mut joint_names = BTreeSet::new();
    let mut parent_joint: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
    let mut child_joints: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
    for joint in &robot.joints {
        if !joint_names.insert(joint.name.as_str()) {
            return Err(urdf_error(format!(
                "<joint name=\"{}\"> is defined twice",
                joint.name
            )));
        }
        for (role, link) in [("parent", &joint.parent.link), ("child", &joint.child.link)] {
            if !links.contains(link.as_str()) {
                return Err(urdf_error(format!(
                    "<joint name=\"{}\">: {role} link '{link}' is not a <link> of the file",
                    joint.name
                )));
            }
        }
        if let Some(other) = parent_joint.insert(joint.child.link.as_str(), joint) {
            return Err(urdf_error(format!(
                "link '{}' is the child of two joints, <joint name=\"{}\"> and <joint name=\"{}\">: \
                 a URDF is a tree",
                joint.child.link, other.name, joint.name
            )));
        }
        child_joints
            .entry(joint.parent.link.as_str())
            .or_default()
            .push(joint);
    }
    if links.is_empty() {
        return Err(urdf_error("the file has no <link>".into()));
    }
    if let Some(cycle) = find_cycle(&links, &parent_joint) {
        return Err(urdf_error(format!(
            "the joints {} form a cycle: a URDF is a tree",
            cycle.join(", ")
        )));
    }

    let known = |link: &str| -> Result<(), ModelError> {
        if links.contains(link) {
            Ok(())
        } else {
            Err(ModelError::UnknownLink {
                path: origin.to_path_buf(),
                link: link.to_string(),
                valid: links.iter().map(|s| s.to_string()).collect(),
            })
        }
    };

    let base_link: &str = match &selection.base_link {
        Some(name) => {
            known(name)?;
            name
        }
        None => {
            let roots: Vec<&str> = links
                .iter()
                .copied()
                .filter(|l| !parent_joint.contains_key(l))
                .collect();
            match roots.as_slice() {
                [root] => root,
                [] => {
                    return Err(urdf_error(
                        "every link is the child of a joint (the joints form a cycle): \
                         no root link"
                            .into(),
                    ))
                }
                _ => {
                    return Err(selection_error(format!(
                        "the file has several root links ({}); choose the base link",
                        roots.join(", ")
                    )))
                }
            }
        }
    };

    let tip_link: &str = match &selection.tip_link {
        Some(name) => {
            known(name)?;
            name
        }
        None => {
            // The leaves of the subtree below the base (at most links.len() visits: a tree).
            let mut leaves = Vec::new();
            let mut stack = vec![base_link];
            let mut visits = 0;
            while let Some(link) = stack.pop() {
                visits += 1;
                if visits > links.len() {
                    return Err(urdf_error(format!(
                        "the joints below link '{base_link}' form a cycle"
                    )));
                }
                match child_joints.get(link) {
                    Some(children) => stack.extend(children.iter().map(|j| j.child.link.as_str())),
                    None => leaves.push(link),
                }
            }
            leaves.sort_unstable();
            match leaves.as_slice() {
                [leaf] => leaf,
                _ => {
                    return Err(ModelError::SeveralLeaves {
                        path: origin.to_path_buf(),
                        base_link: base_link.to_string(),
                        leaves: leaves.iter().map(|s| s.to_string()).collect(),
                    })
                }
            }
        }
    };

    // Walk up from the tip to the base.
    let mut chain: Vec<&urdf_rs::Joint> = Vec::new();
    let mut link = tip_link;
    while link != base_link {
        match parent_joint.get(link) {
            Some(joint) if chain.len() < robot.joints.len() => {
                chain.push(joint);
                link = joint.parent.link.as_str();
            }
            Some(_) => {
                return Err(urdf_error(format!(
                    "the joints above link '{tip_link}' form a cycle"
                )))
            }
            None => {
                return Err(selection_error(format!(
                    "tip link '{tip_link}' is not below base link '{base_link}': going up from \
                     '{tip_link}' ends at the root link '{link}' without passing '{base_link}'"
                )))
            }
        }
    }
    chain.reverse();

    let mut joints = Vec::new();
    // The fixed transform accumulated since the last joint's moved frame (or the base).
    let mut pending = Pose::identity();
    for joint in chain {
        let element = || format!("<joint name=\"{}\">", joint.name);
        let xyz = joint.origin.xyz.0;
        let rpy = joint.origin.rpy.0;
        for (attribute, values, range) in [("xyz", xyz, &LENGTH_M), ("rpy", rpy, &ANGLE_RAD)] {
            for v in values {
                if let Err(m) = range.check(v) {
                    return Err(urdf_error(format!(
                        "{}: <origin {attribute}=\"{} {} {}\">: each value {m}",
                        element(),
                        short(values[0]),
                        short(values[1]),
                        short(values[2])
                    )));
                }
            }
        }
        let joint_origin = pose_from_xyz_rpy(xyz, rpy);
        let (kind, range) = match joint.joint_type {
            urdf_rs::JointType::Fixed => {
                pending *= joint_origin;
                continue;
            }
            urdf_rs::JointType::Revolute => (JointKind::Revolute, limit_range(joint)),
            urdf_rs::JointType::Continuous => (JointKind::Revolute, Ok(JointRange::UNBOUNDED)),
            urdf_rs::JointType::Prismatic => (JointKind::Prismatic, limit_range(joint)),
            ref other => {
                let kind = match other {
                    urdf_rs::JointType::Floating => "floating",
                    urdf_rs::JointType::Planar => "planar",
                    _ => "spherical",
                };
                return Err(urdf_error(format!(
                    "{}: a {kind} joint cannot be part of a serial chain (only revolute, \
                     continuous, prismatic and fixed joints can)",
                    element()
                )));
            }
        };
        let range = range.map_err(urdf_error)?;
        let continuous = joint.joint_type == urdf_rs::JointType::Continuous;
        let max_velocity = limit_velocity(joint, continuous).map_err(urdf_error)?;
        if joint.mimic.is_some() {
            return Err(urdf_error(format!(
                "{}: a mimic joint cannot be part of the chain (its position is not a free \
                 joint variable)",
                element()
            )));
        }
        let axis = Vector3::from(joint.axis.xyz.0);
        let Some(axis) = unit_vector(&axis) else {
            return Err(urdf_error(format!(
                "{}: <axis xyz=\"{} {} {}\"> must be a non-zero finite vector",
                element(),
                axis.x,
                axis.y,
                axis.z
            )));
        };
        let joint_from_z_frame = rotation_z_to(&axis);
        joints.push(Joint {
            name: joint.name.clone(),
            kind,
            previous_from_joint: pending
                * joint_origin
                * Pose::from_parts(Translation3::identity(), joint_from_z_frame),
            sign: 1.0,
            offset: 0.0,
            range,
            max_velocity,
        });
        pending = Pose::from_parts(Translation3::identity(), joint_from_z_frame.inverse());
    }
    if joints.is_empty() {
        return Err(ModelError::NoMovableJoint { model: model_name });
    }
    SerialChain::new(model_name, joints, pending)
}

/// The joints of a cycle, if the parent links of some link lead back to it: `None` for a tree
/// (or a forest). Each link has at most one parent joint, so going up from any link either ends at
/// a root or enters a cycle.
fn find_cycle(
    links: &BTreeSet<&str>,
    parent_joint: &HashMap<&str, &urdf_rs::Joint>,
) -> Option<Vec<String>> {
    // 1: on the current walk; 2: known to reach a root.
    let mut state: HashMap<&str, u8> = HashMap::with_capacity(links.len());
    for &start in links {
        let mut walk: Vec<&str> = Vec::new();
        let mut link = start;
        loop {
            match state.get(link) {
                Some(2) => break,
                Some(_) => {
                    let first = walk.iter().position(|l| *l == link).unwrap_or(0);
                    return Some(
                        walk[first..]
                            .iter()
                            .rev()
                            .filter_map(|l| parent_joint.get(l))
                            .map(|j| format!("'{}' ({} → {})", j.name, j.parent.link, j.child.link))
                            .collect(),
                    );
                }
                None => {}
            }
            state.insert(link, 1);
            walk.push(link);
            match parent_joint.get(link) {
                Some(joint) => link = joint.parent.link.as_str(),
                None => break,
            }
        }
        for l in walk {
            state.insert(l, 2);
        }
    }
    None
}

/// The speed limit of a joint from its `<limit velocity>` (module docs, "Speed limits"): `None`
/// for `+∞` (an omitted `velocity` of URDF 1.2) and for 0 on a continuous joint (its omitted
/// `<limit>`); `Err` is a message naming the joint and the attribute.
fn limit_velocity(joint: &urdf_rs::Joint, continuous: bool) -> Result<Option<f64>, String> {
    let v = joint.limit.velocity;
    if v == f64::INFINITY || (continuous && v == 0.0) {
        return Ok(None);
    }
    JOINT_VELOCITY.check(v).map(Some).map_err(|m| {
        format!(
            "<joint name=\"{}\">: <limit velocity=\"{}\">: {m} (omit it, URDF 1.2, or write \"inf\" \
             for no speed limit)",
            joint.name,
            short(v)
        )
    })
}

/// The range of a revolute or prismatic joint from its `<limit>`; `Err` is a message.
fn limit_range(joint: &urdf_rs::Joint) -> Result<JointRange, String> {
    let (lower, upper) = (joint.limit.lower, joint.limit.upper);
    let element = format!("<joint name=\"{}\">", joint.name);
    // ±∞ is how urdf-rs reads an omitted bound of URDF 1.2; a written bound has the range of every
    // joint position.
    for (name, v, unbounded) in [
        ("lower", lower, f64::NEG_INFINITY),
        ("upper", upper, f64::INFINITY),
    ] {
        if v != unbounded {
            JOINT_POSITION.check(v).map_err(|m| {
                format!(
                    "{element}: <limit {name}=\"{}\">: {m} (omit it for no bound)",
                    short(v)
                )
            })?;
        }
    }
    if lower > upper {
        Err(format!(
            "{element}: <limit lower=\"{lower}\" upper=\"{upper}\"> is an empty range"
        ))
    } else if lower == 0.0 && upper == 0.0 {
        Err(format!(
            "{element}: the range is [0, 0]: a revolute or prismatic joint needs \
             <limit lower=\"...\" upper=\"...\">; use type=\"continuous\" for an unbounded \
             revolute joint, type=\"fixed\" for one that does not move"
        ))
    } else {
        Ok(JointRange { lower, upper })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::KinematicsData;
    use nalgebra::{Matrix3, Rotation3};

    fn parse(text: &str) -> Result<SerialChain, ModelError> {
        parse_urdf(text, Path::new("test.urdf"), &ChainSelection::default())
    }

    fn select(
        text: &str,
        base: Option<&str>,
        tip: Option<&str>,
    ) -> Result<SerialChain, ModelError> {
        let selection = ChainSelection {
            base_link: base.map(String::from),
            tip_link: tip.map(String::from),
        };
        parse_urdf(text, Path::new("test.urdf"), &selection)
    }

    fn tool_pose(model: &SerialChain, q: &[f64]) -> Pose {
        let mut data = KinematicsData::new(model);
        data.update(model, q).unwrap();
        *data.base_from_tool()
    }

    fn assert_pose_near(a: &Pose, b: &Pose, tol: f64) {
        let dr = (a.rotation.matrix() - b.rotation.matrix()).norm();
        let dt = (a.translation.vector - b.translation.vector).norm();
        assert!(dr < tol && dt < tol, "{a:?}\nvs\n{b:?}");
    }

    /// A two-joint arm: fixed base offset, revolute about y, a fixed elbow bracket, continuous
    /// about x (URDF default axis), a fixed tool.
    const FOLDED: &str = r#"<robot name="folded">
      <link name="world"/> <link name="base"/> <link name="l1"/> <link name="bracket"/>
      <link name="l2"/> <link name="tool"/>
      <joint name="mount" type="fixed"><parent link="world"/><child link="base"/>
        <origin xyz="0.1 0.2 0.3" rpy="0 0 1.5707963267948966"/></joint>
      <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
        <origin xyz="0 0 0.5" rpy="0.1 0.2 0.3"/><axis xyz="0 2 0"/>
        <limit lower="-1" upper="2" effort="1" velocity="1"/></joint>
      <joint name="elbow_bracket" type="fixed"><parent link="l1"/><child link="bracket"/>
        <origin xyz="0.4 0 0" rpy="0 0.5 0"/></joint>
      <joint name="j2" type="continuous"><parent link="bracket"/><child link="l2"/>
        <origin xyz="0 0 0.3"/></joint>
      <joint name="tool_mount" type="fixed"><parent link="l2"/><child link="tool"/>
        <origin xyz="0 0 0.2" rpy="0.3 0 0"/></joint>
    </robot>"#;

    fn rot(axis: Vector3<f64>, angle: f64) -> Pose {
        Pose::from_parts(
            Translation3::identity(),
            Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle),
        )
    }

    #[test]
    fn fixed_joints_are_folded_and_axes_kept() {
        let model = parse(FOLDED).unwrap();
        assert_eq!(model.name(), "folded");
        assert_eq!(model.dof(), 2);
        assert_eq!(model.joints()[0].name, "j1");
        assert_eq!(model.joints()[1].name, "j2");
        assert_eq!(
            model.joints()[0].range,
            JointRange {
                lower: -1.0,
                upper: 2.0
            }
        );
        assert_eq!(model.joints()[1].range, JointRange::UNBOUNDED);
        for q in [[0.0, 0.0], [0.7, -2.0], [-1.0, 3.0]] {
            // The URDF's own product of origins and axis rotations.
            let expected =
                pose_from_xyz_rpy([0.1, 0.2, 0.3], [0.0, 0.0, std::f64::consts::FRAC_PI_2])
                    * pose_from_xyz_rpy([0.0, 0.0, 0.5], [0.1, 0.2, 0.3])
                    * rot(Vector3::y(), q[0])
                    * pose_from_xyz_rpy([0.4, 0.0, 0.0], [0.0, 0.5, 0.0])
                    * pose_from_xyz_rpy([0.0, 0.0, 0.3], [0.0, 0.0, 0.0])
                    * rot(Vector3::x(), q[1])
                    * pose_from_xyz_rpy([0.0, 0.0, 0.2], [0.3, 0.0, 0.0]);
            assert_pose_near(&tool_pose(&model, &q), &expected, 1e-12);
        }
    }

    #[test]
    fn base_and_tip_can_be_chosen() {
        // From 'base' (skipping the mount) to 'l2' (skipping the tool mount).
        let model = select(FOLDED, Some("base"), Some("l2")).unwrap();
        let q = [0.4, -0.9];
        let expected = pose_from_xyz_rpy([0.0, 0.0, 0.5], [0.1, 0.2, 0.3])
            * rot(Vector3::y(), q[0])
            * pose_from_xyz_rpy([0.4, 0.0, 0.0], [0.0, 0.5, 0.0])
            * pose_from_xyz_rpy([0.0, 0.0, 0.3], [0.0, 0.0, 0.0])
            * rot(Vector3::x(), q[1]);
        assert_pose_near(&tool_pose(&model, &q), &expected, 1e-12);
    }

    #[test]
    fn tip_not_below_base_is_an_error() {
        let e = select(FOLDED, Some("l2"), Some("l1")).unwrap_err();
        let message = e.to_string();
        assert!(matches!(e, ModelError::Selection { .. }), "{e}");
        assert!(
            message.contains("'l1' is not below base link 'l2'"),
            "{message}"
        );
    }

    #[test]
    fn base_equal_to_tip_has_no_movable_joint() {
        let e = select(FOLDED, Some("l1"), Some("bracket")).unwrap_err();
        assert!(matches!(e, ModelError::NoMovableJoint { .. }), "{e}");
    }

    #[test]
    fn continuous_joint_is_unbounded_and_ignores_limit() {
        let text = r#"<robot name="c">
          <link name="a"/><link name="b"/>
          <joint name="spin" type="continuous"><parent link="a"/><child link="b"/>
            <axis xyz="0 0 -1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        </robot>"#;
        let model = parse(text).unwrap();
        assert_eq!(model.joints()[0].range, JointRange::UNBOUNDED);
        assert_eq!(model.joints()[0].kind, JointKind::Revolute);
        // About -z: the tool turns the other way, for any angle (no wrap at ±π).
        let q = [4.0];
        let expected = rot(Vector3::z(), -4.0);
        assert_pose_near(&tool_pose(&model, &q), &expected, 1e-12);
    }

    #[test]
    fn prismatic_joint_translates_along_its_axis() {
        let text = r#"<robot name="p">
          <link name="a"/><link name="b"/><link name="c"/>
          <joint name="slide" type="prismatic"><parent link="a"/><child link="b"/>
            <origin xyz="1 0 0" rpy="0 0 0.5"/><axis xyz="1 1 0"/>
            <limit lower="0" upper="0.3" effort="1" velocity="1"/></joint>
          <joint name="tool" type="fixed"><parent link="b"/><child link="c"/>
            <origin xyz="0 0 0.1" rpy="0 0.2 0"/></joint>
        </robot>"#;
        let model = parse(text).unwrap();
        assert_eq!(model.joints()[0].kind, JointKind::Prismatic);
        assert_eq!(
            model.joints()[0].range,
            JointRange {
                lower: 0.0,
                upper: 0.3
            }
        );
        let q = [0.25];
        let axis = Vector3::new(1.0, 1.0, 0.0).normalize();
        let expected = pose_from_xyz_rpy([1.0, 0.0, 0.0], [0.0, 0.0, 0.5])
            * Pose::from_parts(Translation3::from(axis * 0.25), Rotation3::identity())
            * pose_from_xyz_rpy([0.0, 0.0, 0.1], [0.0, 0.2, 0.0]);
        assert_pose_near(&tool_pose(&model, &q), &expected, 1e-12);
        // The Jacobian column is the axis in the base frame, no angular part.
        let mut data = KinematicsData::new(&model);
        data.update(&model, &q).unwrap();
        let axis_in_base = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.5) * axis;
        let column = data.jacobian_in_base().column(0);
        assert!((column.fixed_rows::<3>(0) - axis_in_base).norm() < 1e-12);
        assert!(column.fixed_rows::<3>(3).norm() < 1e-15);
    }

    #[test]
    fn several_leaves_are_listed() {
        let text = r#"<robot name="y">
          <link name="root"/><link name="arm"/><link name="z_leaf"/><link name="a_leaf"/>
          <joint name="j" type="continuous"><parent link="root"/><child link="arm"/></joint>
          <joint name="f1" type="fixed"><parent link="arm"/><child link="z_leaf"/></joint>
          <joint name="f2" type="fixed"><parent link="arm"/><child link="a_leaf"/></joint>
        </robot>"#;
        match parse(text).unwrap_err() {
            ModelError::SeveralLeaves {
                base_link, leaves, ..
            } => {
                assert_eq!(base_link, "root");
                assert_eq!(leaves, vec!["a_leaf".to_string(), "z_leaf".to_string()]);
            }
            e => panic!("{e}"),
        }
        // Naming the tip resolves it.
        assert_eq!(select(text, None, Some("z_leaf")).unwrap().dof(), 1);
    }

    #[test]
    fn unknown_link_lists_the_links_sorted() {
        let e = select(FOLDED, None, Some("flange")).unwrap_err();
        let message = e.to_string();
        match e {
            ModelError::UnknownLink { link, valid, .. } => {
                assert_eq!(link, "flange");
                assert_eq!(valid, ["base", "bracket", "l1", "l2", "tool", "world"]);
            }
            e => panic!("{e}"),
        }
        assert!(
            message.contains("base, bracket, l1, l2, tool, world"),
            "{message}"
        );
        let e = select(FOLDED, Some("nowhere"), None).unwrap_err();
        assert!(matches!(e, ModelError::UnknownLink { .. }), "{e}");
    }

    #[test]
    fn floating_joint_in_the_chain_is_an_error_naming_it() {
        let text = r#"<robot name="f">
          <link name="world"/><link name="a"/><link name="b"/>
          <joint name="free_base" type="floating"><parent link="world"/><child link="a"/></joint>
          <joint name="j" type="continuous"><parent link="a"/><child link="b"/></joint>
        </robot>"#;
        let e = parse(text).unwrap_err();
        let message = e.to_string();
        assert!(matches!(e, ModelError::Urdf { .. }), "{e}");
        assert!(message.contains("<joint name=\"free_base\">"), "{message}");
        assert!(message.contains("floating"), "{message}");
        // Above the chosen base it does not matter.
        assert_eq!(select(text, Some("a"), None).unwrap().dof(), 1);
        // A planar joint likewise.
        let planar = text.replace("floating", "planar");
        assert!(parse(&planar).unwrap_err().to_string().contains("planar"));
    }

    #[test]
    fn bad_axis_and_missing_limit_are_errors() {
        let zero_axis = r#"<robot name="z">
          <link name="a"/><link name="b"/>
          <joint name="j" type="continuous"><parent link="a"/><child link="b"/>
            <axis xyz="0 0 0"/></joint>
        </robot>"#;
        let message = parse(zero_axis).unwrap_err().to_string();
        assert!(
            message.contains("<joint name=\"j\">") && message.contains("axis"),
            "{message}"
        );

        let no_limit = r#"<robot name="n">
          <link name="a"/><link name="b"/>
          <joint name="j" type="revolute"><parent link="a"/><child link="b"/></joint>
        </robot>"#;
        let message = parse(no_limit).unwrap_err().to_string();
        assert!(
            message.contains("<joint name=\"j\">") && message.contains("limit"),
            "{message}"
        );

        // URDF 1.2: omitted bounds mean no bound.
        let v12 = no_limit.replace("<robot name=\"n\">", "<robot name=\"n\" version=\"1.2\">");
        let v12 = v12.replace("</joint>", "<limit effort=\"1\" velocity=\"1\"/></joint>");
        assert_eq!(
            parse(&v12).unwrap().joints()[0].range,
            JointRange::UNBOUNDED
        );
    }

    /// A regression: a cycle off the default chain (joints a → b and b → a beside the chain
    /// root → x) was accepted, and so was the chain a → b through it.
    #[test]
    fn cycle_off_the_chain_is_refused() {
        let text = r#"<robot name="c">
          <link name="root"/><link name="x"/><link name="a"/><link name="b"/>
          <joint name="j0" type="continuous"><parent link="root"/><child link="x"/></joint>
          <joint name="a_to_b" type="continuous"><parent link="a"/><child link="b"/></joint>
          <joint name="b_to_a" type="continuous"><parent link="b"/><child link="a"/></joint>
        </robot>"#;
        for e in [
            parse(text).unwrap_err(),
            select(text, Some("a"), Some("b")).unwrap_err(),
            select(text, Some("root"), Some("x")).unwrap_err(),
        ] {
            let message = e.to_string();
            assert!(matches!(e, ModelError::Urdf { .. }), "{e}");
            assert!(
                message.contains("cycle")
                    && message.contains("'a_to_b' (a → b)")
                    && message.contains("'b_to_a' (b → a)"),
                "{message}"
            );
        }
        // A longer cycle on the chain itself, and a self-loop.
        let on_chain = r#"<robot name="c">
          <link name="a"/><link name="b"/><link name="c"/>
          <joint name="ab" type="continuous"><parent link="a"/><child link="b"/></joint>
          <joint name="bc" type="continuous"><parent link="b"/><child link="c"/></joint>
          <joint name="ca" type="continuous"><parent link="c"/><child link="a"/></joint>
        </robot>"#;
        let message = select(on_chain, Some("a"), Some("c"))
            .unwrap_err()
            .to_string();
        assert!(
            message.contains("cycle") && message.contains("'ca'"),
            "{message}"
        );
        let self_loop = r#"<robot name="s">
          <link name="a"/><link name="b"/>
          <joint name="j" type="continuous"><parent link="a"/><child link="b"/></joint>
          <joint name="loop" type="continuous"><parent link="b"/><child link="b"/></joint>
        </robot>"#;
        let e = parse(self_loop).unwrap_err().to_string();
        assert!(
            e.contains("'loop' (b → b)") || e.contains("child of two joints"),
            "{e}"
        );
    }

    /// A regression: `<axis xyz="0.6e200 0 0.8e200"/>` was refused as zero (its norm
    /// overflows); a tiny axis likewise.
    #[test]
    fn huge_or_tiny_axis_is_normalised_with_scaling() {
        let arm = |axis: &str| {
            format!(
                r#"<robot name="r"><link name="a"/><link name="b"/>
                <joint name="j" type="continuous"><parent link="a"/><child link="b"/>
                <axis xyz="{axis}"/></joint></robot>"#
            )
        };
        let reference = parse(&arm("0.6 0 0.8")).unwrap();
        for axis in ["0.6e200 0 0.8e200", "0.6e-300 0 0.8e-300", "6e-14 0 8e-14"] {
            let model = parse(&arm(axis)).unwrap_or_else(|e| panic!("{axis}: {e}"));
            assert_pose_near(
                &tool_pose(&model, &[0.7]),
                &tool_pose(&reference, &[0.7]),
                1e-12,
            );
        }
        assert!(parse(&arm("0 0 0")).is_err());
    }

    /// A regression: `<origin xyz="1e308 0 0"/>` loaded, and the kinematics printed `null`.
    #[test]
    fn origin_or_limit_beyond_its_range_is_refused() {
        let arm = |origin: &str, limit: &str| {
            format!(
                r#"<robot name="r"><link name="a"/><link name="b"/>
                <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
                <origin {origin}/><limit {limit} effort="1" velocity="1"/></joint></robot>"#
            )
        };
        assert!(parse(&arm(r#"xyz="1 0 0""#, r#"lower="-1" upper="1""#)).is_ok());
        for (origin, limit, words) in [
            (r#"xyz="1e308 0 0""#, r#"lower="-1" upper="1""#, "xyz"),
            (
                r#"xyz="0 0 -1001""#,
                r#"lower="-1" upper="1""#,
                "[-1000, 1000] m",
            ),
            (r#"rpy="0 1e20 0""#, r#"lower="-1" upper="1""#, "rpy"),
            (r#"xyz="0 0 0""#, r#"lower="-1e308" upper="1""#, "lower"),
        ] {
            let e = parse(&arm(origin, limit)).unwrap_err().to_string();
            assert!(
                e.contains("<joint name=\"j\">") && e.contains(words),
                "{origin} {limit}: {e}"
            );
        }
    }

    #[test]
    fn default_axis_is_x() {
        let text = r#"<robot name="x">
          <link name="a"/><link name="b"/>
          <joint name="j" type="continuous"><parent link="a"/><child link="b"/></joint>
        </robot>"#;
        let model = parse(text).unwrap();
        assert_pose_near(&tool_pose(&model, &[0.8]), &rot(Vector3::x(), 0.8), 1e-12);
    }

    #[test]
    fn parse_error_names_the_file() {
        let e = parse_urdf(
            "<robot name=\"r\"><link name=\"a\">",
            Path::new("models/broken.urdf"),
            &ChainSelection::default(),
        )
        .unwrap_err();
        let message = e.to_string();
        assert!(matches!(e, ModelError::Urdf { .. }), "{e}");
        assert!(message.contains("models/broken.urdf"), "{message}");
    }

    /// urdf-rs's own parse errors name neither element nor line; the attribute they come from is
    /// found where it can be (a number that does not parse, a value the message quotes).
    #[test]
    fn parse_errors_name_the_attribute_and_its_line_where_they_can() {
        let document = |joint: &str| {
            format!(
                "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n\
                 <joint name=\"j\" {joint}\n</joint>\n</robot>"
            )
        };
        let message = |joint: &str| {
            parse_urdf(
                &document(joint),
                Path::new("bad.urdf"),
                &ChainSelection::default(),
            )
            .unwrap_err()
            .to_string()
        };
        let velocity = message(
            "type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>\n\
             <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"abc\"/>",
        );
        assert!(
            velocity.contains("(velocity=\"abc\", line 5)"),
            "{velocity}"
        );
        let origin = message(
            "type=\"continuous\"><parent link=\"a\"/><child link=\"b\"/>\n\
             <origin xyz=\"1.0 0\"/>",
        );
        assert!(origin.contains("(xyz=\"1.0 0\", line 5)"), "{origin}");
        let kind = message("type=\"revolut\"><parent link=\"a\"/><child link=\"b\"/>");
        assert!(kind.contains("(type=\"revolut\", line 4)"), "{kind}");
        // Any text: a place or none, never a panic (a multi-byte space before a name included).
        for text in ["a\u{3000}b=\"x\"", "=", "=\"", "x='1", "\u{3000}=\"1\"", ""] {
            let _ = locate_parse_error(text, "invalid float literal `1`");
            let _ = locate_parse_error(text, "Wrong count for [1");
        }
        // A missing field is not located at an attribute of that name's value.
        assert_eq!(
            locate_parse_error("<link name=\"child\"/>", "missing field `child`"),
            None
        );
        // Linear in the file: a megabyte of attributes without spaces.
        let long = "a=\"1\"".repeat(200_000);
        assert_eq!(locate_parse_error(&long, "unknown variant `2`"), None);
        // An element twice: not an attribute's value; said as urdf-rs says it, without a place.
        let twice = message(
            "type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>\n\
             <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>\n\
             <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>",
        );
        assert!(
            twice.contains("not a valid URDF document: ") && twice.contains("limit"),
            "{twice}"
        );
    }

    /// Like a vendor's description: meshes with `package://` paths that do not exist, inertial
    /// and collision elements, materials, a world link, a gripper with two fingers (a branch with
    /// a mimic joint) and a tool frame link between them.
    const REALISTIC: &str = r#"<?xml version="1.0"?>
    <robot name="acme_arm">
      <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
      <link name="world"/>
      <link name="acme_base_link">
        <inertial><origin xyz="0 0 0.05"/><mass value="2.0"/>
          <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
        <visual><geometry><mesh filename="package://acme_description/meshes/base.dae" scale="0.001 0.001 0.001"/></geometry>
          <material name="grey"/></visual>
        <collision><geometry><mesh filename="package://acme_description/meshes/base_collision.stl"/></geometry></collision>
      </link>
      <link name="acme_link_1">
        <visual><origin xyz="0 0 0.1" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.2"/></geometry></visual>
        <collision><geometry><box size="0.1 0.1 0.2"/></geometry></collision>
      </link>
      <link name="acme_link_2">
        <inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
        <visual><geometry><mesh filename="package://acme_description/meshes/link_2.dae"/></geometry></visual>
      </link>
      <link name="acme_link_3"/>
      <link name="acme_hand"><visual><geometry><sphere radius="0.04"/></geometry></visual></link>
      <link name="acme_tool_frame"/>
      <link name="acme_finger_left"/>
      <link name="acme_finger_right"/>
      <joint name="world_to_base" type="fixed"><parent link="world"/><child link="acme_base_link"/>
        <origin xyz="0 0 0.8" rpy="0 0 0"/></joint>
      <joint name="acme_joint_1" type="revolute"><parent link="acme_base_link"/><child link="acme_link_1"/>
        <origin xyz="0 0 0.15" rpy="0 0 0"/><axis xyz="0 0 1"/>
        <limit lower="-3.0" upper="3.0" effort="40" velocity="2.0"/>
        <dynamics damping="0.1" friction="0.0"/>
        <safety_controller soft_lower_limit="-2.9" soft_upper_limit="2.9" k_position="100" k_velocity="10"/></joint>
      <joint name="acme_joint_2" type="revolute"><parent link="acme_link_1"/><child link="acme_link_2"/>
        <origin xyz="0 0.05 0.2" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
        <limit lower="-2.0" upper="2.0" effort="40" velocity="2.0"/></joint>
      <joint name="acme_joint_3" type="continuous"><parent link="acme_link_2"/><child link="acme_link_3"/>
        <origin xyz="0.3 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/></joint>
      <joint name="acme_wrist_to_hand" type="fixed"><parent link="acme_link_3"/><child link="acme_hand"/>
        <origin xyz="0.1 0 0" rpy="0 1.5707963267948966 0"/></joint>
      <joint name="acme_hand_to_tool" type="fixed"><parent link="acme_hand"/><child link="acme_tool_frame"/>
        <origin xyz="0 0 0.12" rpy="0 0 0"/></joint>
      <joint name="acme_finger_left_joint" type="prismatic"><parent link="acme_hand"/><child link="acme_finger_left"/>
        <origin xyz="0 0.02 0.08"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="5" velocity="0.1"/></joint>
      <joint name="acme_finger_right_joint" type="prismatic"><parent link="acme_hand"/><child link="acme_finger_right"/>
        <origin xyz="0 -0.02 0.08"/><axis xyz="0 -1 0"/><limit lower="0" upper="0.04" effort="5" velocity="0.1"/>
        <mimic joint="acme_finger_left_joint" multiplier="1" offset="0"/></joint>
    </robot>"#;

    #[test]
    fn realistic_urdf_with_meshes_and_gripper_branch() {
        // Three leaves: the tool frame and the two fingers.
        match parse(REALISTIC).unwrap_err() {
            ModelError::SeveralLeaves { leaves, .. } => assert_eq!(
                leaves,
                ["acme_finger_left", "acme_finger_right", "acme_tool_frame"]
            ),
            e => panic!("{e}"),
        }
        let model = select(REALISTIC, Some("acme_base_link"), Some("acme_tool_frame")).unwrap();
        assert_eq!(model.name(), "acme_arm");
        let names: Vec<&str> = model.joints().iter().map(|j| j.name.as_str()).collect();
        assert_eq!(names, ["acme_joint_1", "acme_joint_2", "acme_joint_3"]);
        let q = [0.3, -0.8, 2.0];
        let expected = pose_from_xyz_rpy([0.0, 0.0, 0.15], [0.0; 3])
            * rot(Vector3::z(), q[0])
            * pose_from_xyz_rpy([0.0, 0.05, 0.2], [-std::f64::consts::FRAC_PI_2, 0.0, 0.0])
            * rot(Vector3::z(), q[1])
            * pose_from_xyz_rpy([0.3, 0.0, 0.0], [0.0; 3])
            * rot(-Vector3::y(), q[2])
            * pose_from_xyz_rpy([0.1, 0.0, 0.0], [0.0, std::f64::consts::FRAC_PI_2, 0.0])
            * pose_from_xyz_rpy([0.0, 0.0, 0.12], [0.0; 3]);
        assert_pose_near(&tool_pose(&model, &q), &expected, 1e-12);
        // From the world link, the mount is folded in front of joint 1.
        let from_world = select(REALISTIC, None, Some("acme_tool_frame")).unwrap();
        let expected_world = pose_from_xyz_rpy([0.0, 0.0, 0.8], [0.0; 3]) * expected;
        assert_pose_near(&tool_pose(&from_world, &q), &expected_world, 1e-12);
        // The chain may end on a finger: the finger joint is then part of it.
        let finger = select(REALISTIC, None, Some("acme_finger_left")).unwrap();
        assert_eq!(finger.dof(), 4);
        assert_eq!(finger.joints()[3].kind, JointKind::Prismatic);
        // A mimic joint cannot be a free joint of the chain.
        let e = select(REALISTIC, None, Some("acme_finger_right")).unwrap_err();
        assert!(e.to_string().contains("mimic"), "{e}");
        // The rotation part is orthonormal after the axis rewriting.
        let r: Matrix3<f64> = *tool_pose(&model, &q).rotation.matrix();
        assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-14);
    }
}
