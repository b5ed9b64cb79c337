//! Shape radius f(p): half the Shape Diameter Function at every vertex, `(n,)` f32 in mesh units.
//!
//! After [Shapira08] (Shapira, Shamir, Cohen-Or, "Consistent mesh partitioning and
//! skeletonisation using the shape diameter function", The Visual Computer 24(4), 2008,
//! doi:10.1007/s00371-007-0197-5), as used by [JASD] section 3.2.1: rays are cast inside a
//! cone around the inward normal, outliers are dropped, the remaining lengths are
//! aggregated, and f is half the result.
//!
//! Symbols → code: cone opening → [`SdfParams::cone_angle`] (full angle, degrees), number of
//! rays → [`SdfParams::ray_count`], median / weighted average → [`SdfParams::aggregate`].
//!
//! # Deviations from the papers
//! - Per vertex, not per face: the ray origin is the vertex, the axis its area-weighted
//!   inward normal (CGAL casts from face centroids).
//! - Directions are uniform in solid angle on a golden-angle spiral, rotated per vertex by a
//!   hashed angle (CGAL uses one centre-biased Vogel disk for every face; [Shapira08] a
//!   Gaussian weighting).
//! - A ray counts only where it *leaves* the solid (outward face normal · direction > 0);
//!   faces it enters are skipped and traversal goes on (CGAL drops a ray whose nearest hit
//!   is a front face).
//! - Outliers: lengths farther than 1.5 median absolute deviations from the median are
//!   dropped (CGAL's rule; [Shapira08] uses one standard deviation).
//! - The weighted mean weighs a ray by 1/θ, θ its angle to the axis, as in [Shapira08].
//! - No correction for the cone: on a sphere of radius r a ray at angle α has length
//!   2r·cos α, so with the default 120° cone the median diameter is 1.5 r and f = 0.75 r.
//! - Vertices with no valid ray are filled from their mesh neighbours (CGAL fills faces).
//!
//! # Examples
//! ```
//! use junctura::{TriMesh, sdf, shapes};
//! let (v, t) = shapes::icosphere(2.0, 3, [0.0; 3]);
//! let mesh = TriMesh::new(v, t).unwrap();
//! let f = sdf::compute_shape_radius(&mesh, &sdf::SdfParams::default()).unwrap();
//! let mean = f.radius_per_vertex.iter().sum::<f32>() / f.radius_per_vertex.len() as f32;
//! assert!((mean - 0.75 * 2.0).abs() < 0.05, "{mean}");
//! ```

mod compute;
mod params;
mod sampling;
mod subset;

pub use compute::{SdfContext, SdfResult, aggregate_lengths, morton_order};
pub use params::{Aggregate, Sample, SdfParams};
pub use sampling::{ConeSamples, hashed_angle, orthonormal_basis};
pub use subset::{COARSEST, FINEST_EDGES, FINEST_SHARE, RELAX_PASSES, SPACING, VARIATION};

use crate::error::Result;
use crate::mesh::TriMesh;
use crate::progress::Silent;

/// Shape radius of every vertex of `mesh` (builds a fresh [`SdfContext`]).
///
/// # Errors
/// See [`SdfContext::compute`].
pub fn compute_shape_radius(mesh: &TriMesh, params: &SdfParams) -> Result<SdfResult> {
    SdfContext::new(mesh).compute(params, &Silent)
}
