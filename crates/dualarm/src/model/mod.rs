//! Robot models: serial chains ([`SerialChain`]) built from DH tables ([`dh`]), in code or from TOML
//! files, or from URDF files (`urdf`), with `load_model` picking the loader from the file's
//! extension (both behind the default feature `loaders`); and the sample arms of [`samples`], built
//! in code, which need no file at all.

mod chain;
pub mod dh;
pub mod samples;
#[cfg(feature = "loaders")]
pub mod urdf;

pub use chain::{Joint, JointKind, JointRange, SerialChain};

#[cfg(feature = "loaders")]
use std::path::Path;
use std::path::PathBuf;

/// Which part of a model file to use as the arm: for URDF, the base and tip links (defaults: the
/// root link and the only leaf). DH tables describe one chain and reject both.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ChainSelection {
    /// The link whose frame is the chain's base frame.
    pub base_link: Option<String>,
    /// The link whose frame is the chain's tool frame.
    pub tip_link: Option<String>,
}

/// A model that could not be loaded or built. Messages name the file and the key path (TOML) or
/// element (URDF).
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The file could not be read.
    #[error("cannot read model file {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The file's extension is neither `.toml` nor `.urdf`.
    #[error("model file {path}: unknown extension (expected .toml for a DH table or .urdf)")]
    UnknownFormat {
        /// The file.
        path: PathBuf,
    },
    /// A DH TOML file that does not parse or has a bad value.
    #[error("model file {path}: {key}: {message}")]
    Toml {
        /// The file.
        path: PathBuf,
        /// The key path, e.g. `joints[2].alpha`.
        key: String,
        /// What is wrong.
        message: String,
    },
    /// A URDF file that does not parse, or a chain that cannot be built from it.
    #[error("model file {path}: {message}")]
    Urdf {
        /// The file.
        path: PathBuf,
        /// What is wrong, naming the element.
        message: String,
    },
    /// A link name that the URDF does not have.
    #[error("model file {path}: unknown link '{link}'; the links are: {}", valid.join(", "))]
    UnknownLink {
        /// The file.
        path: PathBuf,
        /// The requested name.
        link: String,
        /// The valid names.
        valid: Vec<String>,
    },
    /// A URDF tree with several leaves below the base link and no tip link chosen.
    #[error(
        "model file {path}: the tree below base link '{base_link}' has several leaf links ({}); choose the tip link",
        leaves.join(", ")
    )]
    SeveralLeaves {
        /// The file.
        path: PathBuf,
        /// The base link of the chain.
        base_link: String,
        /// The leaf links below it, sorted.
        leaves: Vec<String>,
    },
    /// A selection that makes no chain (a tip link not below the base link, several root links),
    /// or a selection option that this kind of file does not take.
    #[error("model file {path}: {message}")]
    Selection {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The chain has no revolute, continuous or prismatic joint.
    #[error("model '{model}': the chain has no movable joint")]
    NoMovableJoint {
        /// The model's name.
        model: String,
    },
    /// A value that makes no chain (non-finite transform, sign not ±1, empty range).
    #[error("model '{model}': {message}")]
    Invalid {
        /// The model's name.
        model: String,
        /// What is wrong.
        message: String,
    },
}

#[cfg(feature = "loaders")]
/// Loads a serial chain from a DH table (`.toml`) or a URDF file (`.urdf`).
///
/// The file must be a regular file of at most [`crate::files::MAX_MODEL_FILE_BYTES`]; both are
/// checked before it is read ([`ModelError::Io`] otherwise).
pub fn load_model(path: &Path, selection: &ChainSelection) -> Result<SerialChain, ModelError> {
    let text = crate::files::read_text_file(path, crate::files::MAX_MODEL_FILE_BYTES).map_err(
        |source| ModelError::Io {
            path: path.to_path_buf(),
            source,
        },
    )?;
    match path.extension().and_then(|e| e.to_str()) {
        Some("toml") => {
            if selection.base_link.is_some() || selection.tip_link.is_some() {
                return Err(ModelError::Selection {
                    path: path.to_path_buf(),
                    message: "base and tip links are for URDF files; a DH table is one chain"
                        .into(),
                });
            }
            dh::parse_dh_toml(&text, path)
        }
        Some("urdf") | Some("xml") => urdf::parse_urdf(&text, path, selection),
        _ => Err(ModelError::UnknownFormat {
            path: path.to_path_buf(),
        }),
    }
}
