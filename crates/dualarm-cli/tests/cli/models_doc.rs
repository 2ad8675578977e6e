//! docs/models.md stays true: its DH table loads, `dualarm model` prints for it exactly what the
//! page shows, and the tool at q = 0 is the UR5's closed form (x = a₂ + a₃, y = −(d₄ + d₆),
//! z = d₁ − d₅, the tool frame turned by +90° about x).

use std::path::Path;
use std::process::Command;

/// The fenced blocks of `language` in `text`, in order.
fn blocks<'a>(text: &'a str, language: &str) -> Vec<&'a str> {
    let fence = format!("```{language}\n");
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(start) = rest.find(&fence) {
        let body = &rest[start + fence.len()..];
        let end = body.find("```").expect("a closed block");
        out.push(&body[..end]);
        rest = &body[end + 3..];
    }
    out
}

#[test]
fn the_dh_example_loads_and_prints_what_the_page_shows() {
    let page =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/models.md"))
            .unwrap();
    let table = blocks(&page, "toml");
    let shown = blocks(&page, "text");
    assert_eq!((table.len(), shown.len()), (1, 1));
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("ur5.toml"), table[0]).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_dualarm"))
        .args(["model", "--model", "ur5.toml"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(String::from_utf8_lossy(&o.stdout), shown[0]);

    let chain = dualarm::model::load_model(
        &dir.path().join("ur5.toml"),
        &dualarm::model::ChainSelection::default(),
    )
    .unwrap();
    let mut data = dualarm::kinematics::KinematicsData::new(&chain);
    data.update(&chain, &[0.0; 6]).unwrap();
    let tool = data.base_from_tool();
    let (d1, a2, a3, d4, d5, d6) = (0.089159, -0.425, -0.39225, 0.10915, 0.09465, 0.0823);
    let expected = nalgebra::Vector3::new(a2 + a3, -(d4 + d6), d1 - d5);
    assert!(
        (tool.translation.vector - expected).norm() < 1e-12,
        "{tool:?}"
    );
    let turned = nalgebra::Rotation3::from_axis_angle(
        &nalgebra::Vector3::x_axis(),
        std::f64::consts::FRAC_PI_2,
    );
    assert!(tool.rotation.angle_to(&turned) < 1e-12);
}

/// The page's "In code" snippet, as it is written there (the table from its own block).
#[test]
fn the_in_code_example_builds_its_rig() -> Result<(), Box<dyn std::error::Error>> {
    use dualarm::kinematics::{Arm, Rig};
    use dualarm::model::{load_model, ChainSelection};
    use dualarm::spatial::pose_from_xyz_rpy;

    let page = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/models.md"),
    )?;
    let code = blocks(&page, "rust");
    assert_eq!(code.len(), 1);
    for line in [
        "let ur5 = load_model(\"ur5.toml\".as_ref(), &ChainSelection::default())?;",
        "(\"left\".to_string(), Arm { model: ur5.clone(), world_from_base: pose_from_xyz_rpy([0.0, 0.4, 0.0], [0.0; 3]) }),",
    ] {
        assert!(code[0].contains(line), "the page's snippet changed: update this test");
    }
    let dir = tempfile::tempdir()?;
    std::fs::write(dir.path().join("ur5.toml"), blocks(&page, "toml")[0])?;
    let path = dir.path().join("ur5.toml");
    let ur5 = load_model(&path, &ChainSelection::default())?;
    let rig = Rig::new(vec![
        (
            "left".to_string(),
            Arm {
                model: ur5.clone(),
                world_from_base: pose_from_xyz_rpy([0.0, 0.4, 0.0], [0.0; 3]),
            },
        ),
        (
            "right".to_string(),
            Arm {
                model: ur5,
                world_from_base: pose_from_xyz_rpy([0.0, -0.4, 0.0], [0.0; 3]),
            },
        ),
    ])?;
    assert_eq!((rig.arm_count(), rig.dof()), (2, 12));
    Ok(())
}
