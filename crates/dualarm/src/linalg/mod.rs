//! Small dense linear algebra for the control step: pseudo-inverses of task Jacobians, applied
//! without forming them ([`RowInverse`] for at most six rows with fixed-size kernels,
//! [`DenseInverse`] for any height, behind [`TaskInverse`]), and the strict task hierarchy
//! ([`Hierarchy`]) over levels of either kind ([`TaskMatrix`]).

pub mod bounded;
pub mod dense;
pub mod hierarchy;
pub mod inverse;
pub mod matrix;

pub use bounded::{LevelOutcome, VelocityBox};
pub use dense::DenseInverse;
pub use hierarchy::{BoundedSolve, Hierarchy, HierarchyError, HierarchyForm, Level, LevelReport};
pub use inverse::{InverseError, InverseMethod, InverseReport, RowInverse};
pub use matrix::{LevelShape, TaskInverse, TaskMatrix};
