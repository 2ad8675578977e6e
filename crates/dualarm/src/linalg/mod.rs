//! Small dense linear algebra for the control step: pseudo-inverses of task Jacobians with at most
//! six rows ([`RowInverse`]) and the strict task hierarchy ([`Hierarchy`]).

pub mod hierarchy;
pub mod inverse;

pub use hierarchy::{Hierarchy, HierarchyForm, Level, LevelReport};
pub use inverse::{InverseMethod, InverseReport, RowInverse};
