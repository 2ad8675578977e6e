//! Serial chains from URDF files (in progress).

use std::path::Path;

use crate::model::{ChainSelection, ModelError, SerialChain};

/// Parses a URDF document and builds the chain from the selected base link to the tip link.
pub fn parse_urdf(
    _text: &str,
    origin: &Path,
    _selection: &ChainSelection,
) -> Result<SerialChain, ModelError> {
    Err(ModelError::Urdf {
        path: origin.to_path_buf(),
        message: "URDF loading is not implemented yet".into(),
    })
}
