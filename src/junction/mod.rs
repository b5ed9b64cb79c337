//! Junction extraction: from per-vertex shape radius and descriptor to junctions — the
//! vertices of each junction with weights, a closed handle loop cutting it, and a joint
//! position (centre, normal, radius).
//!
//! [JASD] §4.4.1–4.4.2. Two methods share the output types:
//! - [`Method::Paper`], the paper's steps as written ([`paper`]): vertices with a descriptor
//!   above a quantile; clusters (connected parts, split where their reference points form
//!   separate modes, or K-means++ [Arthur07] with a given K); refinement around the densest
//!   reference point; a robust-PCA plane through the region cut with the mesh.
//! - [`Method::Junctura`], the default ([`improved`]): candidate cuts from descriptor peaks
//!   (a limb axis from the thin side, a cut orthogonal to it where the cross-section's
//!   perimeter drops) and from a level-set skeleton (branches, necks, bends), measured and
//!   kept by a classifier of the cuts people make.
//!
//! Extraction runs from values already computed ([`extract_junctions`]), so changing the
//! threshold never casts rays again.
//!
//! Symbols → code: λ (threshold) → [`ExtractParams::threshold_quantile`] (as a quantile of the
//! descriptor), reference point r = p − f(p)·n → [`reference_points`], handle loop →
//! [`Junction::loop_points`].

mod axis_necks;
mod cut_classifier;
mod cut_model;
mod graph;
pub mod improved;
mod kept_candidates;
pub mod paper;
mod skeleton;
mod weights;

pub use cut_classifier::CutModel;
pub use graph::{Rng, connected_parts, dijkstra, kmeans_pp, quantile, vertex_areas};
pub use kept_candidates::CandidateCache;
pub use weights::junction_weights;

use crate::error::{JuncturaError, Result};
use crate::loops::Polyline;
use crate::mesh::TriMesh;
use glam::Vec3;
use std::str::FromStr;

/// Which extraction to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// junctura's method (the default): candidate cuts kept by a classifier.
    #[default]
    Junctura,
    /// The paper's steps as written.
    Paper,
}

impl FromStr for Method {
    type Err = JuncturaError;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "junctura" => Ok(Method::Junctura),
            "paper" => Ok(Method::Paper),
            _ => Err(JuncturaError::invalid("method", format!("{s:?}"), "\"junctura\" or \"paper\"")),
        }
    }
}

impl Method {
    /// The name used in the Python API and the CLI.
    pub fn name(self) -> &'static str {
        match self {
            Method::Junctura => "junctura",
            Method::Paper => "paper",
        }
    }
}

/// Parameters of [`extract_junctions`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExtractParams {
    /// Candidate vertices have a descriptor above this quantile of all descriptor values.
    /// Default 0.5 (the paper's median), range [0, 1). The junctura method seeds at the
    /// peaks above `max(threshold_quantile, 0.7)`.
    pub threshold_quantile: f32,
    /// Force exactly this many junctions (K-means++ with K, as in the paper), or choose
    /// automatically with `None` (the default).
    pub junction_count: Option<usize>,
    /// Which method.
    pub method: Method,
    /// The root-mean-square amplitude of the noise smoothed off the mesh before the
    /// extraction, over its bounding-box diagonal
    /// ([`crate::mesh::denoise::Denoised::removed`]); 0, the default, for a mesh analysed as
    /// given. [`crate::analysis::analyze`] sets it. The junctura method trusts a cut less
    /// the closer its radius is to this amplitude, and keeps no skeleton bend whatever its
    /// classifier says on such a mesh ([`improved::cut_score`]); the paper's method ignores it.
    pub removed_noise: f32,
    /// The junctura method's cut classifier: [`CutModel::compiled`], the default, or another
    /// fit of it (a cross-validation fold's, `junctura evaluate --cut-model`); the paper's
    /// method ignores it.
    pub cut_model: &'static CutModel,
}

impl Default for ExtractParams {
    fn default() -> Self {
        ExtractParams {
            threshold_quantile: 0.5,
            junction_count: None,
            method: Method::Junctura,
            removed_noise: 0.0,
            cut_model: CutModel::compiled(),
        }
    }
}

impl ExtractParams {
    /// Checks the ranges.
    ///
    /// # Errors
    /// [`JuncturaError::InvalidParameter`] naming the field.
    pub fn validate(&self) -> Result<()> {
        if !(0.0..1.0).contains(&self.threshold_quantile) {
            return Err(JuncturaError::invalid("threshold_quantile", self.threshold_quantile, "a quantile in [0, 1)"));
        }
        if !(self.removed_noise.is_finite() && self.removed_noise >= 0.0) {
            return Err(JuncturaError::invalid("removed_noise", self.removed_noise, "a finite amplitude >= 0"));
        }
        if self.junction_count == Some(0) {
            return Err(JuncturaError::invalid("junction_count", 0, "a count >= 1, or None for automatic"));
        }
        Ok(())
    }
}

/// One junction.
#[derive(Debug, Clone, PartialEq)]
pub struct Junction {
    /// Joint position, inside the limb on its axis: for [`Method::Junctura`] the loop's
    /// centroid slid toward the body while the cross-sections keep the loop's perimeter
    /// (`improved::joint_of`: the base of the limb); the centroid on a uniform tube and for
    /// [`Method::Paper`].
    pub center: Vec3,
    /// Unit normal of the loop's best-fitting plane, pointing from the thicker side to the thinner one.
    pub normal: Vec3,
    /// Mean distance of the loop from its centroid.
    pub radius: f32,
    /// The closed handle loop (first point not repeated), on the surface.
    pub loop_points: Vec<[f32; 3]>,
    /// The junction's vertices, ascending.
    pub vertices: Vec<u32>,
    /// Weight per vertex of `vertices`: 1 on the loop, falling smoothly to 0 at the border.
    pub weights: Vec<f32>,
    /// The score that ranked it (descriptor value at its seed or cluster mean).
    pub score: f32,
}

/// The junctions of a mesh and a label per vertex.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Extraction {
    /// Junction id per vertex (the junction with the highest weight there), −1 elsewhere.
    pub junction_per_vertex: Vec<i32>,
    /// The junctions, by id.
    pub junctions: Vec<Junction>,
    /// Counters for diagnostics: `(name, value)`.
    pub counters: Vec<(&'static str, f64)>,
}

impl Extraction {
    /// The junctions of a prepared surface ([`crate::mesh::Prepared`]) on its input: points
    /// and radii in the input's unit, vertex lists and labels on the input's vertices
    /// (every copy of a welded vertex).
    /// `score_unit` multiplies the scores (the descriptor's unit for [`Method::Paper`], whose
    /// scores are descriptor values; 1 for the classifier's).
    pub fn to_input(self, prepared: &crate::mesh::Prepared<'_>, score_unit: f32) -> Extraction {
        let s = prepared.scale;
        let junctions = self
            .junctions
            .into_iter()
            .map(|j| {
                let (vertices, weights) = prepared.list_to_input(&j.vertices, &j.weights);
                Junction {
                    center: j.center * s,
                    radius: j.radius * s,
                    loop_points: j.loop_points.into_iter().map(|p| p.map(|c| c * s)).collect(),
                    vertices,
                    weights,
                    score: j.score * score_unit,
                    ..j
                }
            })
            .collect();
        Extraction {
            junction_per_vertex: prepared.to_input(&self.junction_per_vertex),
            junctions,
            counters: self.counters,
        }
    }
}

impl Extraction {
    /// The junctions found on a refined copy of `base` ([`crate::mesh::refine`]) on `base`
    /// itself: vertex lists and labels for its vertices only (the refined mesh's first ones;
    /// the loops lie on the same surface). A junction left without vertices (a loop crossing
    /// faces whose corners are all new) takes the vertices of `base` within its radius of the
    /// loop, weighted by nearness, the nearest at 1.
    pub fn to_base(self, refined: &crate::mesh::refine::Refined, base: &TriMesh) -> Extraction {
        let n = refined.base_vertices;
        let junctions: Vec<Junction> = self
            .junctions
            .into_iter()
            .map(|j| {
                let (mut vertices, mut weights): (Vec<u32>, Vec<f32>) = j
                    .vertices
                    .iter()
                    .zip(&j.weights)
                    .filter(|(v, _)| (**v as usize) < n)
                    .map(|(v, w)| (*v, *w))
                    .unzip();
                let top = weights.iter().copied().fold(0.0f32, f32::max);
                if top <= 0.0 {
                    (vertices, weights) = near_loop(base, &j.loop_points, j.radius);
                } else {
                    // The vertices next to the loop may all be new ones: the nearest kept gets 1.
                    for w in &mut weights {
                        *w /= top;
                    }
                }
                Junction { vertices, weights, ..j }
            })
            .collect();
        let mut best = vec![(-1i32, 0.0f32); n];
        for (id, j) in junctions.iter().enumerate() {
            for (&v, &w) in j.vertices.iter().zip(&j.weights) {
                let b = &mut best[v as usize];
                if b.0 < 0 || w > b.1 {
                    *b = (id as i32, w);
                }
            }
        }
        Extraction { junction_per_vertex: best.into_iter().map(|b| b.0).collect(), junctions, counters: self.counters }
    }
}

impl Extraction {
    /// This extraction of a proxy of `base` ([`crate::mesh::proxy`]) on `base` itself:
    /// every vertex takes the label and the weights of its nearest proxy vertex, and every
    /// loop point moves onto the nearest face of `base` (within the proxy's error of it).
    /// Centres, normals, radii and scores stay.
    pub fn from_proxy(self, proxy: &crate::mesh::proxy::Proxy, base: &TriMesh) -> Extraction {
        use crate::mesh::proxy::onto_surface;
        use kiddo::SquaredEuclidean;
        let n = base.vertex_count();
        let (members, faces_of, tree) = (&proxy.members, &proxy.faces_of, &proxy.tree);
        let junctions: Vec<Junction> = self
            .junctions
            .into_iter()
            .map(|j| {
                let mut pairs: Vec<(u32, f32)> = j
                    .vertices
                    .iter()
                    .zip(&j.weights)
                    .flat_map(|(&k, &w)| members.get(k as usize).iter().map(move |&v| (v, w)))
                    .collect();
                pairs.sort_unstable_by_key(|x| x.0);
                let (vertices, weights) = pairs.into_iter().unzip();
                let loop_points = j
                    .loop_points
                    .iter()
                    .map(|&q| {
                        let Some(tree) = tree else { return q };
                        let nearest = tree.query(&q).nearest_one::<SquaredEuclidean<f32>>().execute().item;
                        onto_surface(base, faces_of, nearest, Vec3::from(q)).to_array()
                    })
                    .collect();
                Junction { vertices, weights, loop_points, ..j }
            })
            .collect();
        let junction_per_vertex = (0..n).map(|v| self.junction_per_vertex[proxy.nearest[v] as usize]).collect();
        let mut counters = self.counters;
        counters.push(("proxy_vertices", proxy.mesh.vertex_count() as f64));
        Extraction { junction_per_vertex, junctions, counters }
    }
}

/// The vertices of `mesh` within `radius` of a loop's points, weighted 1 − d / radius and
/// scaled so that the nearest has 1 (the nearest alone when none is within reach).
fn near_loop(mesh: &TriMesh, loop_points: &[[f32; 3]], radius: f32) -> (Vec<u32>, Vec<f32>) {
    let d: Vec<f32> = (0..mesh.vertex_count())
        .map(|i| {
            let p = mesh.position(i);
            loop_points.iter().map(|q| p.distance(Vec3::from(*q))).fold(f32::INFINITY, f32::min)
        })
        .collect();
    let nearest = (0..d.len()).min_by(|&a, &b| d[a].total_cmp(&d[b])).unwrap_or(0);
    let (vertices, mut weights): (Vec<u32>, Vec<f32>) =
        (0..d.len()).filter(|&i| d[i] < radius).map(|i| (i as u32, 1.0 - d[i] / radius)).unzip();
    if vertices.is_empty() {
        return (vec![nearest as u32], vec![1.0]);
    }
    let top = weights.iter().copied().fold(0.0f32, f32::max).max(f32::MIN_POSITIVE);
    for w in &mut weights {
        *w /= top;
    }
    (vertices, weights)
}

/// Reference points r = p − f(p)·n ([JASD] §4.4.2 step 2): vertices pushed inward by their
/// shape radius, near the medial axis.
pub fn reference_points(mesh: &TriMesh, shape_radius: &[f32]) -> Vec<Vec3> {
    (0..mesh.vertex_count()).map(|i| mesh.position(i) - mesh.normal(i) * shape_radius[i]).collect()
}

/// Checks the per-vertex inputs.
fn check_fields(mesh: &TriMesh, shape_radius: &[f32], descriptor: &[f32]) -> Result<()> {
    let n = mesh.vertex_count();
    for (name, x) in [("shape_radius", shape_radius), ("descriptor", descriptor)] {
        if x.len() != n {
            return Err(JuncturaError::Shape {
                name: name.into(),
                got: format!("({},)", x.len()),
                expected: format!("({n},)"),
            });
        }
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(JuncturaError::invalid(name, format!("{} at vertex {i}", x[i]), "finite values"));
        }
    }
    if let Some(i) = shape_radius.iter().position(|&v| v <= 0.0) {
        return Err(JuncturaError::invalid(
            "shape_radius",
            format!("{} at vertex {i}", shape_radius[i]),
            "positive values",
        ));
    }
    Ok(())
}

/// Junctions from per-vertex values already computed.
///
/// # Errors
/// [`JuncturaError::Shape`] or [`JuncturaError::InvalidParameter`] for arrays of the wrong
/// length, non-finite or non-positive shape radii, or parameters out of range.
pub fn extract_junctions(
    mesh: &TriMesh,
    shape_radius: &[f32],
    descriptor: &[f32],
    params: &ExtractParams,
) -> Result<Extraction> {
    extract_junctions_with(mesh, shape_radius, descriptor, params, None, None)
}

/// [`extract_junctions`], given [`improved::smoothed_log_radius`] of `shape_radius` when the
/// caller has computed it (for junctura's descriptor), so that it is not computed twice, and
/// for junctura's method a [`CandidateCache`] of `mesh` to take its candidate cuts from or
/// keep them in (the same junctions either way).
pub(crate) fn extract_junctions_with(
    mesh: &TriMesh,
    shape_radius: &[f32],
    descriptor: &[f32],
    params: &ExtractParams,
    smoothed_log: Option<&[f32]>,
    cache: Option<&CandidateCache>,
) -> Result<Extraction> {
    params.validate()?;
    check_fields(mesh, shape_radius, descriptor)?;
    let found = match params.method {
        Method::Paper => paper::extract(mesh, shape_radius, descriptor, params),
        Method::Junctura => improved::extract(mesh, shape_radius, smoothed_log, descriptor, params, cache),
    };
    Ok(finish(mesh, shape_radius, found))
}

/// A junction before its vertex set and weights: what each method produces.
#[derive(Debug, Clone)]
pub(crate) struct Cut {
    pub ring: Polyline,
    /// Vertices the method assigns to the junction (its refined region), or empty to let
    /// [`finish`] take the vertices near the loop.
    pub region: Vec<u32>,
    /// Direction from the thick side to the thin side (roughly the loop's normal).
    pub toward_thin: Vec3,
    pub score: f32,
    /// The joint position when the method places it ([`Junction::center`]); the loop's
    /// centroid otherwise.
    pub joint: Option<Vec3>,
}

/// Output of a method: cuts plus counters.
pub(crate) struct Found {
    pub cuts: Vec<Cut>,
    pub counters: Vec<(&'static str, f64)>,
}

/// Turns cuts into junctions: joint frame from the loop, vertex sets, weights, labels.
fn finish(mesh: &TriMesh, shape_radius: &[f32], found: Found) -> Extraction {
    let n = mesh.vertex_count();
    let mut junctions = Vec::with_capacity(found.cuts.len());
    for cut in found.cuts {
        let centroid = cut.ring.centroid();
        let center = cut.joint.unwrap_or(centroid);
        let mut normal = cut.ring.plane_normal();
        if normal.dot(cut.toward_thin) < 0.0 {
            normal = -normal;
        }
        let radius = cut.ring.mean_radius(centroid);
        let region = if cut.region.is_empty() {
            weights::vertices_near_loop(mesh, &cut.ring, radius, shape_radius)
        } else {
            cut.region
        };
        let (vertices, w) = junction_weights(mesh, &region, &cut.ring);
        junctions.push(Junction {
            center,
            normal,
            radius,
            loop_points: cut.ring.points,
            vertices,
            weights: w,
            score: cut.score,
        });
    }
    let mut best = vec![(-1i32, 0.0f32); n];
    for (id, j) in junctions.iter().enumerate() {
        for (&v, &w) in j.vertices.iter().zip(&j.weights) {
            let b = &mut best[v as usize];
            if b.0 < 0 || w > b.1 {
                *b = (id as i32, w);
            }
        }
    }
    let mut counters = found.counters;
    counters.push(("junctions", junctions.len() as f64));
    Extraction { junction_per_vertex: best.into_iter().map(|b| b.0).collect(), junctions, counters }
}
