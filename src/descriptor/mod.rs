//! Junction descriptor F(p): the Gaussian-weighted mean variation of the shape radius over
//! the k nearest neighbours of every vertex, `(n,)` f32 in mesh units.
//!
//! [JASD] Eq. (2) and Algorithm 1 ("VertexDescriptor"):
//! F(p) = Σ_x |f(x) − f(p)| w(x) / Σ_x w(x), w(x) = exp(−‖x − p‖² / (2σ²)), over the k
//! nearest neighbours x of p (Euclidean, kiddo k-d tree), σ the mean distance from p to them.
//!
//! Symbols → code: k → `k_neighbors`, f → `shape_radius`, σ → computed per vertex.
//!
//! # Deviations from the paper
//! - The vertex itself is excluded by index, not by position, so duplicated vertices count
//!   as neighbours at distance 0.
//! - When all k neighbours coincide with p (σ = 0), the weights are all 1; so they are when
//!   2σ² falls outside f32's range (a neighbour so near that σ² underflows, or so far that
//!   its squared distance overflows), where the Gaussian would give 0/0.
//! - Radii so large (near ±f32::MAX) that the f32 sum overflows are summed again in f64;
//!   the result saturates at f32::MAX.
//!
//! # Examples
//! ```
//! use junctura::descriptor::junction_descriptor;
//! let v = vec![[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]];
//! let f = vec![1.0f32, 1.0, 1.0];
//! let d = junction_descriptor(&v, &f, 2).unwrap();
//! assert_eq!(d, vec![0.0, 0.0, 0.0]); // constant radius: no variation
//! ```

use crate::error::{JuncturaError, Result};
use kiddo::{ImmutableKdTree, SquaredEuclidean};
use rayon::prelude::*;
use std::num::NonZero;

/// The k nearest neighbours of every point, excluding the point itself by index:
/// `(neighbour index, squared distance)`, nearest first, `k.min(n - 1)` per point.
pub struct KnnGraph {
    k: usize,
    items: Vec<(u32, f32)>,
}

impl KnnGraph {
    /// Builds the k-d tree and queries every point (in parallel).
    ///
    /// # Errors
    /// [`JuncturaError::InvalidParameter`] for `k == 0`; [`JuncturaError::EmptyMesh`] with
    /// fewer than two points.
    pub fn new(points: &[[f32; 3]], k: usize) -> Result<Self> {
        if k == 0 {
            return Err(JuncturaError::invalid("k_neighbors", k, "an integer >= 1"));
        }
        if points.len() < 2 {
            return Err(JuncturaError::EmptyMesh { what: "vertices" });
        }
        let k = k.min(points.len() - 1);
        let tree: ImmutableKdTree<f32, 3> = ImmutableKdTree::new_from_slice(points)
            .map_err(|e| JuncturaError::invalid("vertices", e.to_string(), "points a k-d tree accepts"))?;
        let ask = NonZero::new(k + 1).unwrap_or(NonZero::<usize>::MIN);
        let items: Vec<(u32, f32)> = points
            .par_iter()
            .enumerate()
            .flat_map_iter(|(i, p)| {
                let nn = tree.query(p).nearest_n::<SquaredEuclidean<f32>>(ask).execute();
                let mut row: Vec<(u32, f32)> =
                    nn.into_iter().filter(|r| r.item as usize != i).map(|r| (r.item, r.distance)).collect();
                row.truncate(k);
                row
            })
            .collect();
        Ok(KnnGraph { k, items })
    }

    /// Neighbours per point.
    pub fn k(&self) -> usize {
        self.k
    }

    /// The neighbours of point `i`.
    #[inline]
    pub fn neighbors(&self, i: usize) -> &[(u32, f32)] {
        &self.items[i * self.k..(i + 1) * self.k]
    }
}

/// [JASD] Eq. (2) at one point from its neighbour row.
#[inline]
fn descriptor_at(i: usize, row: &[(u32, f32)], f: &[f32]) -> f32 {
    // [JASD] Algorithm 1, line 3: σ = mean Euclidean distance to the neighbours.
    let sigma = row.iter().map(|&(_, d2)| d2.sqrt()).sum::<f32>() / row.len() as f32;
    let inv = 1.0 / (2.0 * sigma * sigma);
    // σ = 0, or 2σ² out of f32's range (σ = ∞ when a squared distance overflowed): equal
    // weights rather than exp(-0 · ∞) = NaN.
    let weight = |d2: f32| if inv > 0.0 && inv.is_finite() { (-d2 * inv).exp() } else { 1.0 };
    let (mut sum, mut norm) = (0.0f32, 0.0f32);
    for &(j, d2) in row {
        // [JASD] Eq. (2)
        let w = weight(d2);
        sum += w * (f[j as usize] - f[i]).abs();
        norm += w;
    }
    let d = sum / norm;
    if d.is_finite() || row.is_empty() {
        return if d.is_finite() { d } else { 0.0 };
    }
    // Radii near ±f32::MAX overflow the f32 sum: again in f64, saturated.
    let (sum, norm) = row.iter().fold((0.0f64, 0.0f64), |(s, n), &(j, d2)| {
        let w = f64::from(weight(d2));
        (s + w * (f64::from(f[j as usize]) - f64::from(f[i])).abs(), n + w)
    });
    (sum / norm).min(f64::from(f32::MAX)) as f32
}

/// F(p) from a prebuilt neighbour graph.
pub fn junction_descriptor_with(graph: &KnnGraph, shape_radius: &[f32]) -> Vec<f32> {
    (0..shape_radius.len()).into_par_iter().map(|i| descriptor_at(i, graph.neighbors(i), shape_radius)).collect()
}

/// F(p) for every point.
///
/// # Errors
/// [`JuncturaError::Shape`] when the lengths differ, [`JuncturaError::NonFinite`] for a
/// non-finite coordinate or shape radius, and the errors of [`KnnGraph::new`].
pub fn junction_descriptor(points: &[[f32; 3]], shape_radius: &[f32], k_neighbors: usize) -> Result<Vec<f32>> {
    if points.len() != shape_radius.len() {
        return Err(JuncturaError::Shape {
            name: "shape_radius".into(),
            got: format!("({},)", shape_radius.len()),
            expected: format!("({},) to match the vertices", points.len()),
        });
    }
    if let Some(i) = points.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
        let p = points[i];
        return Err(JuncturaError::NonFinite { vertex: i, x: p[0], y: p[1], z: p[2] });
    }
    if let Some(i) = shape_radius.iter().position(|x| !x.is_finite()) {
        return Err(JuncturaError::invalid(
            "shape_radius",
            format!("{} at vertex {i}", shape_radius[i]),
            "finite values",
        ));
    }
    let graph = KnnGraph::new(points, k_neighbors)?;
    Ok(junction_descriptor_with(&graph, shape_radius))
}
