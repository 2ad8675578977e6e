//! Reading TOML files into closed schemas with errors that name the key path and the line.

use serde::de::DeserializeOwned;

/// A TOML document that does not fit its schema.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TomlError {
    /// The key path of the offending value, e.g. `joints[2].alpha`; `(document)` when the
    /// document itself does not parse before any key.
    pub key: String,
    /// What is wrong, with the line number where known.
    pub message: String,
}

impl std::fmt::Display for TomlError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.key, self.message)
    }
}

/// Deserializes TOML text into `T`, reporting the key path of the first error.
///
/// The schemas of this crate deny unknown fields, so a misspelled key is an error naming it and
/// the valid choices.
pub fn from_toml_str<T: DeserializeOwned>(text: &str) -> Result<T, TomlError> {
    let line_of = |span: Option<std::ops::Range<usize>>| {
        span.map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1)
    };
    let deserializer = match toml::Deserializer::parse(text) {
        Ok(d) => d,
        Err(e) => {
            return Err(TomlError {
                key: "(document)".into(),
                message: with_line(e.message(), line_of(e.span())),
            })
        }
    };
    serde_path_to_error::deserialize(deserializer).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        TomlError {
            key: if path == "." || path.is_empty() {
                "(document)".into()
            } else {
                path
            },
            message: with_line(inner.message(), line_of(inner.span())),
        }
    })
}

fn with_line(message: &str, line: Option<usize>) -> String {
    let message = message.trim();
    match line {
        Some(l) => format!("{message} (line {l})"),
        None => message.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Inner {
        alpha: f64,
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Outer {
        joints: Vec<Inner>,
    }

    #[test]
    fn misspelled_key_names_its_path() {
        let e = from_toml_str::<Outer>("[[joints]]\nalpha = 1.0\n[[joints]]\nalpah = 2.0\n")
            .unwrap_err();
        assert!(e.key.starts_with("joints[1]"), "{e:?}");
        assert!(e.message.contains("alpah"), "{e:?}");
    }

    #[test]
    fn wrong_type_names_its_path_and_line() {
        let e = from_toml_str::<Outer>("[[joints]]\nalpha = \"x\"\n").unwrap_err();
        assert_eq!(e.key, "joints[0].alpha", "{e:?}");
        assert!(e.message.contains("line 2"), "{e:?}");
    }

    #[test]
    fn syntax_error_gives_a_line() {
        let e = from_toml_str::<Outer>("[[joints]\nalpha = 1.0\n").unwrap_err();
        assert!(e.message.contains("line 1"), "{e:?}");
    }
}
