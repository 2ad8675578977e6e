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
