//! Model files are bounded before they are read, and their numbers have ranges.

use std::path::Path;

use dualarm::files::MAX_MODEL_FILE_BYTES;
use dualarm::model::{load_model, ChainSelection, ModelError};

fn load(path: &Path) -> Result<dualarm::model::SerialChain, ModelError> {
    load_model(path, &ChainSelection::default())
}

/// A 300 MB DH table aborted the process ("memory allocation failed" under a 2 GiB cap), and
/// `/dev/zero` was read until memory ran out.
#[test]
fn model_files_above_the_size_bound_or_not_regular_are_refused_before_reading() {
    let dir = std::env::temp_dir().join(format!("dualarm-model-size-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (name, len) in [
        ("huge.toml", 300 << 20),
        ("just_above.urdf", MAX_MODEL_FILE_BYTES + 1),
    ] {
        let path = dir.join(name);
        // Sparse: long, but nothing on disk.
        std::fs::File::create(&path).unwrap().set_len(len).unwrap();
        let e = load(&path).unwrap_err();
        let message = e.to_string();
        assert!(matches!(e, ModelError::Io { .. }), "{message}");
        assert!(
            message.contains(name) && message.contains("above the limit of 4194304 bytes"),
            "{message}"
        );
    }
    let dir_as_model = dir.join("arm.toml");
    std::fs::create_dir(&dir_as_model).unwrap();
    for path in [dir_as_model.as_path(), Path::new("/dev/zero")] {
        if path.exists() {
            let message = load(path).unwrap_err().to_string();
            assert!(message.contains("not a regular file"), "{message}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

fn dh_table(rows: usize, a: &str) -> String {
    let mut text = String::from("name = \"t\"\nconvention = \"standard\"\n");
    for _ in 0..rows {
        text.push_str(&format!(
            "[[joints]]\na = {a}\nalpha = 0.0\nd = 0.0\ntheta = 0.0\n"
        ));
    }
    text
}

/// DH `a = 1e308` loaded, and the kinematics printed `null`.
#[test]
fn dh_values_beyond_their_range_are_refused_naming_key_and_line() {
    let parse = |text: &str| dualarm::model::dh::parse_dh_toml(text, Path::new("t.toml"));
    assert!(parse(&dh_table(2, "0.5")).is_ok());
    for (a, words) in [
        ("1e308", "[-1000, 1000] m, got 1e308"),
        ("inf", "got inf"),
        ("nan", "got NaN"),
    ] {
        let message = parse(&dh_table(2, a)).unwrap_err().to_string();
        assert!(
            message.contains("t.toml: joints[0].a: must be in") && message.contains(words),
            "{message}"
        );
        assert!(message.contains("(line 4)"), "{message}");
    }
    let text = dh_table(1, "0.5").replace("theta = 0.0", "theta = 0.0\nlower = -1e9");
    let message = parse(&text).unwrap_err().to_string();
    assert!(
        message.contains("joints[0].lower") && message.contains("omit it for no bound"),
        "{message}"
    );
    let message = parse(&dh_table(65, "0.1")).unwrap_err().to_string();
    assert!(
        message.contains("65 rows, above the limit of 64"),
        "{message}"
    );
}

/// A joint's speed limit: DH `max_velocity`, optional, in (0, 1000] rad/s.
#[test]
fn dh_speed_limits_are_read_and_out_of_range_ones_refused_naming_key_and_line() {
    let parse = |text: &str| dualarm::model::dh::parse_dh_toml(text, Path::new("t.toml"));
    let with = |v: &str| {
        dh_table(2, "0.5")
            .replacen(
                "theta = 0.0\n",
                &format!("theta = 0.0\nmax_velocity = {v}\n"),
                2,
            )
            .replacen(&format!("max_velocity = {v}\n"), "", 1)
    };
    // The second row gets the key; the first has none.
    let chain = parse(&with("1.25")).unwrap();
    assert_eq!(
        chain.max_velocities().collect::<Vec<_>>(),
        [None, Some(1.25)]
    );
    assert_eq!(chain.joints()[1].max_velocity, Some(1.25));
    for (v, words) in [
        ("0.0", "(0, 1000] rad/s or m/s, got 0"),
        ("-2.0", "got -2"),
        ("1e4", "got 1e4"),
        ("inf", "got inf"),
        ("nan", "got NaN"),
    ] {
        let message = parse(&with(v)).unwrap_err().to_string();
        assert!(
            message.contains("t.toml: joints[1].max_velocity: must be in")
                && message.contains(words)
                && message.contains("omit it for no speed limit")
                && message.contains("(line 13)"),
            "{v}: {message}"
        );
    }
    let message = parse(&with("\"fast\"")).unwrap_err().to_string();
    assert!(message.contains("joints[1].max_velocity"), "{message}");
}

fn urdf_arm(version: &str, limit: &str) -> String {
    format!(
        r#"<robot name="r"{version}><link name="a"/><link name="b"/><link name="c"/>
        <joint name="shoulder" type="revolute"><parent link="a"/><child link="b"/>
          <limit lower="-1" upper="1" effort="1" {limit}/></joint>
        <joint name="wrist" type="continuous"><parent link="b"/><child link="c"/></joint>
        </robot>"#
    )
}

/// A joint's speed limit: URDF `<limit velocity>`.
#[test]
fn urdf_speed_limits_are_read_and_bad_ones_refused_naming_joint_and_attribute() {
    let parse = |text: &str| {
        dualarm::model::urdf::parse_urdf(text, Path::new("r.urdf"), &ChainSelection::default())
    };
    // A continuous joint without <limit> has none.
    let chain = parse(&urdf_arm("", r#"velocity="1.5""#)).unwrap();
    assert_eq!(
        chain.max_velocities().collect::<Vec<_>>(),
        [Some(1.5), None]
    );
    // With a <limit>, a continuous joint has one too.
    let text = urdf_arm("", r#"velocity="1.5""#).replace(
        r#"<child link="c"/></joint>"#,
        r#"<child link="c"/><limit effort="1" velocity="0.25"/></joint>"#,
    );
    assert_eq!(
        parse(&text).unwrap().max_velocities().collect::<Vec<_>>(),
        [Some(1.5), Some(0.25)]
    );
    // URDF 1.2: an omitted velocity, or "inf", is no speed limit.
    for (version, limit) in [(r#" version="1.2""#, ""), ("", r#"velocity="inf""#)] {
        let chain = parse(&urdf_arm(version, limit)).unwrap();
        assert_eq!(chain.max_velocities().collect::<Vec<_>>(), [None, None]);
    }
    for (version, value, words) in [
        ("", "0", "got 0"),
        ("", "-1", "got -1"),
        ("", "-inf", "got -inf"),
        ("", "NaN", "got NaN"),
        ("", "2e3", "got 2000"),
        (r#" version="1.2""#, "0", "got 0"),
    ] {
        let message = parse(&urdf_arm(version, &format!(r#"velocity="{value}""#)))
            .unwrap_err()
            .to_string();
        assert!(
            message.contains("r.urdf")
                && message.contains(r#"<joint name="shoulder">: <limit velocity="#)
                && message.contains("must be in (0, 1000] rad/s or m/s")
                && message.contains(words),
            "{value}: {message}"
        );
    }
    // URDF 1.2 refuses a negative velocity itself, naming the joint and the attribute.
    let message = parse(&urdf_arm(r#" version="1.2""#, r#"velocity="-1""#))
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("shoulder") && message.contains("velocity"),
        "{message}"
    );
}

/// A chain built in code checks the speed limits too.
#[test]
fn a_chain_with_a_bad_speed_limit_is_refused_naming_the_joint() {
    let mut joints = dualarm::model::samples::planar(&[1.0, 1.0])
        .joints()
        .to_vec();
    joints[1].max_velocity = Some(0.0);
    let e = dualarm::model::SerialChain::new("p", joints, dualarm::spatial::Pose::identity())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("joint 2 (q2): max_velocity must be in (0, 1000]"),
        "{e}"
    );
}
