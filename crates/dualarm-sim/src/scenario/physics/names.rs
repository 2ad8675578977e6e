//! The names of the physics model's MuJoCo elements: written once here, used by the MJCF generator
//! (`crate::sim::mujoco::mjcf`), by the plant that looks them up (`crate::sim::mujoco::plant`) and by
//! the scenario's validation, which refuses arm names that would give two elements of one kind the
//! same name (MuJoCo refuses such a model).
//!
//! For the arm named `a`, joints numbered from 1: body `a_link{i}` (moved by joint i), joint
//! `a_q{i}`, actuators `a_q{i}_position` and `a_q{i}_velocity` (its servo), site `a_tool` (the
//! tool frame), site `object_grasp_a` (the object's grasp frame of that arm) and the weld
//! `grasp_a` between the two sites; the object is the body and the free joint `object`.
//!
//! MuJoCo's names are unique per kind of element (a body and a joint may share one). Arm names
//! (a lower-case letter, then lower-case letters, digits and `_`, not ending in a digit) cannot
//! make two joints, bodies, actuators or welds share a name: each of those names ends with the
//! arm's name and a fixed suffix, or starts with a fixed prefix and the arm's name, so it gives the
//! arm back. The two sites of different arms can: arm `object_grasp_x`'s tool site and arm
//! `x_tool`'s grasp site are both `object_grasp_x_tool` ([`first_clash`] finds it).

/// The object's body and its free joint.
pub const OBJECT: &str = "object";

/// Joint `joint` (from 1) of arm `arm`: `{arm}_q{joint}`.
pub fn joint(arm: &str, joint: usize) -> String {
    format!("{arm}_q{joint}")
}

/// The body moved by joint `joint` (from 1) of arm `arm`: `{arm}_link{joint}`.
pub fn link(arm: &str, joint: usize) -> String {
    format!("{arm}_link{joint}")
}

/// The position actuator of joint `joint` (from 1) of arm `arm`: `{arm}_q{joint}_position`.
pub fn position_actuator(arm: &str, joint: usize) -> String {
    format!("{}_position", self::joint(arm, joint))
}

/// The velocity actuator of joint `joint` (from 1) of arm `arm`: `{arm}_q{joint}_velocity`.
pub fn velocity_actuator(arm: &str, joint: usize) -> String {
    format!("{}_velocity", self::joint(arm, joint))
}

/// Arm `arm`'s tool site: `{arm}_tool`.
pub fn tool_site(arm: &str) -> String {
    format!("{arm}_tool")
}

/// The object's site where arm `arm` holds it: `object_grasp_{arm}`.
pub fn grasp_site(arm: &str) -> String {
    format!("object_grasp_{arm}")
}

/// The weld between arm `arm`'s tool site and its grasp site: `grasp_{arm}`.
pub fn weld(arm: &str) -> String {
    format!("grasp_{arm}")
}

/// A kind of MuJoCo element: names are unique within each.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Kind {
    /// `<body>`.
    Body,
    /// `<joint>`, `<freejoint>`.
    Joint,
    /// `<site>`.
    Site,
    /// `<position>`, `<velocity>` (actuators).
    Actuator,
    /// `<weld>` (equality constraints).
    Equality,
}

impl Kind {
    /// The kind in words (plural), for messages.
    pub fn plural(self) -> &'static str {
        match self {
            Kind::Body => "bodies",
            Kind::Joint => "joints",
            Kind::Site => "sites",
            Kind::Actuator => "actuators",
            Kind::Equality => "welds",
        }
    }
}

/// One named element of the model: its kind, its name, the arm it belongs to (`None`: the
/// object's own) and what it is, for messages.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Element {
    /// Its kind.
    pub kind: Kind,
    /// Its name.
    pub name: String,
    /// The arm's index in the given list, `None` for the object's own body and joint.
    pub arm: Option<usize>,
    /// What it is (`"tool site"`, `"joint 2"`, …).
    pub role: String,
}

/// Every named element of the model of arms `arms` (name and joint count each, in the rig's
/// order): each arm's bodies, joints, actuators, sites and weld, then the object's body and joint.
pub fn elements(arms: &[(&str, usize)]) -> Vec<Element> {
    let mut out = Vec::new();
    for (k, &(arm, joints)) in arms.iter().enumerate() {
        let mut push = |kind, name, role: String| {
            out.push(Element {
                kind,
                name,
                arm: Some(k),
                role,
            })
        };
        for i in 1..=joints {
            push(Kind::Body, link(arm, i), format!("link {i}"));
            push(Kind::Joint, joint(arm, i), format!("joint {i}"));
            push(
                Kind::Actuator,
                position_actuator(arm, i),
                format!("joint {i}'s position servo"),
            );
            push(
                Kind::Actuator,
                velocity_actuator(arm, i),
                format!("joint {i}'s velocity servo"),
            );
        }
        push(Kind::Site, tool_site(arm), "tool site".into());
        push(
            Kind::Site,
            grasp_site(arm),
            "grasp site on the object".into(),
        );
        push(Kind::Equality, weld(arm), "weld to the object".into());
    }
    for kind in [Kind::Body, Kind::Joint] {
        out.push(Element {
            kind,
            name: OBJECT.into(),
            arm: None,
            role: "the object's own".into(),
        });
    }
    out
}

/// The first two elements of one kind with the same name (in the order of [`elements`]), if any.
pub fn first_clash(elements: &[Element]) -> Option<(&Element, &Element)> {
    let mut seen = std::collections::BTreeMap::new();
    for e in elements {
        if let Some(first) = seen.insert((e.kind, e.name.as_str()), e) {
            return Some((first, e));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_s_two_arms_give_the_names_of_the_generated_model() {
        let e = elements(&[("a", 2), ("b", 1)]);
        let names = |kind| {
            e.iter()
                .filter(|x| x.kind == kind)
                .map(|x| x.name.as_str())
                .collect::<Vec<_>>()
        };
        assert_eq!(names(Kind::Joint), ["a_q1", "a_q2", "b_q1", "object"]);
        assert_eq!(
            names(Kind::Body),
            ["a_link1", "a_link2", "b_link1", "object"]
        );
        assert_eq!(
            names(Kind::Site),
            ["a_tool", "object_grasp_a", "b_tool", "object_grasp_b"]
        );
        assert_eq!(names(Kind::Equality), ["grasp_a", "grasp_b"]);
        assert_eq!(
            names(Kind::Actuator)[..2],
            ["a_q1_position", "a_q1_velocity"]
        );
        assert!(first_clash(&e).is_none());
    }

    #[test]
    fn an_arm_s_tool_site_can_be_another_arm_s_grasp_site() {
        let e = elements(&[("a_tool", 7), ("object_grasp_a", 6)]);
        let (first, second) = first_clash(&e).unwrap();
        assert_eq!(
            (first.kind, first.name.as_str()),
            (Kind::Site, "object_grasp_a_tool")
        );
        assert_eq!((first.arm, second.arm), (Some(0), Some(1)));
        assert_eq!(
            (first.role.as_str(), second.role.as_str()),
            ("grasp site on the object", "tool site")
        );
    }

    /// Arm names built from the pieces of the scheme's own names: the only clashes are of sites.
    #[test]
    fn random_arm_names_clash_only_in_the_sites() {
        let pieces = [
            "a",
            "b",
            "q",
            "_",
            "1",
            "2",
            "_q",
            "_q1",
            "link",
            "_link",
            "_tool",
            "tool",
            "object",
            "object_grasp_",
            "grasp_",
            "_position",
            "_velocity",
        ];
        let mut rng = dualarm::random::Rng::new(0x2545_f491_4f6c_dd1d);
        let mut next = |n: usize| (rng.next_u64() % n as u64) as usize;
        let mut names = Vec::new();
        while names.len() < 300 {
            let name: String = (0..1 + next(4))
                .map(|_| pieces[next(pieces.len())])
                .collect();
            if crate::scenario::expect::is_arm_name(&name) {
                names.push(name);
            }
        }
        let mut site_clashes = 0;
        for (i, x) in names.iter().enumerate() {
            for y in &names[i + 1..] {
                if x == y {
                    continue;
                }
                let e = elements(&[(x, 3), (y, 2)]);
                if let Some((first, _)) = first_clash(&e) {
                    assert_eq!(first.kind, Kind::Site, "{x} and {y}: {first:?}");
                    site_clashes += 1;
                }
            }
        }
        // The pieces do build the site clash (`object_grasp_…` against `…_tool`).
        assert!(site_clashes > 0);
    }
}
