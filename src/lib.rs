//! junctura: a junction-aware shape descriptor for articulated meshes.
//!
//! Stages, each a public function over plain slices:
//! 1. [`TriMesh::new`] validates a mesh and repairs its orientation.
//! 2. [`sdf::compute_shape_radius`] casts rays into the solid for the shape radius f(p).
//! 3. [`descriptor::junction_descriptor`] measures the local variation of f (Eq. 2 of [Lin21]).
//!
//! References (keys used in the module docs) are listed in README.md and docs/method.md.

pub mod baselines;
pub mod error;
pub mod eval;
pub mod loops;
pub mod mesh;
pub mod shapes;

pub use error::{JuncturaError, Result};
pub use mesh::{MeshDiagnostics, TriMesh};
pub mod analysis;
pub mod batch;
pub mod blender;
pub mod bvh;
pub mod descriptor;
pub mod junction;
pub mod progress;
#[cfg(feature = "cli")]
pub mod progress_bar;
#[cfg(feature = "python")]
mod python;
pub mod rig;
pub mod sdf;
pub mod surface;
