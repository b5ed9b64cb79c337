//! Handle loops: the closed curves where a plane cuts the mesh around a limb, and the
//! geometry to choose, measure and fit them.
//!
//! \[JASD\] §4.4.2 step 3: "we first use robust principal component analysis \[28\] for these
//! vertices on each refined junction region to compute a plane. Then the intersection curve
//! between the plane and the junction region forms the handle loops." This module gives the
//! pieces; the junction pipeline assembles them.
//! - [`slice_mesh`]: the polylines where a plane cuts a mesh or a subset of its faces
//!   (`(k, 3)` f32 points, each on a mesh edge, [`Site`] says which); robust to vertices on
//!   the plane (symbolic perturbation \[Edelsbrunner90\]), boundaries and non-manifold edges.
//! - [`Polyline`]: perimeter, length-weighted centroid, mean radius, winding number and
//!   [`Polyline::encircles`], planar self-intersection, resampling; [`pick_encircling`]
//!   chooses the loop around a point.
//! - [`robust_pca`]: the plane fit, a reweighted MCD covariance \[Rousseeuw99\] (the choice for
//!   "robust principal component analysis \[28\]" is argued in its docs), on
//!   [`symmetric_eigen`], a Jacobi solver exact for repeated eigenvalues.
//! - [`AxisScanner`]: cross-sections orthogonal to a limb axis at many offsets, for the
//!   cut-where-the-perimeter-drops method; a slice there costs a few tens of
//!   microseconds. [`SectionTree`] gives the same sections of any cylinder of a mesh from
//!   one tree of its faces, without preparing a scanner per cylinder.
//!
//! Symbols: the region's plane (centre, normal) → [`Pca::mean`], [`Pca::normal`]; the handle
//! loop → the [`Polyline`] chosen by [`pick_encircling`].
//!
//! **Deviations from the paper.** The paper cuts "the junction region"; here the caller
//! chooses the faces (`faces` of [`slice_mesh`], [`faces_near`], or the cylinder of
//! [`AxisScanner::new`]), and of the resulting polylines the closed one encircling the
//! junction centre and closest to it is kept (the paper does not say how one loop is chosen).

mod crease;
mod eigen;
mod pca;
mod polyline;
mod scan;
mod section_tree;
mod slice;

pub use crease::{CreaseParams, crease_loop};
pub use eigen::{SymmetricEigen, symmetric_eigen};
pub use pca::{Pca, RobustPcaParams, pca, robust_pca, robust_pca_with};
pub use polyline::{Polyline, Site, pick_encircling};
pub use scan::{AxisScanner, ScanSample};
pub use section_tree::{SectionTree, TreeScanner};
pub use slice::{faces_near, slice_mesh};
