//! The paper's junction extraction, as written ([JASD] §4.4.1–4.4.2).
//!
//! 1. Candidates: vertices with F above the `threshold_quantile` of F (median by default).
//! 2. Clusters: with `junction_count = K`, K-means++ [Arthur07] on the candidates' positions
//!    (as in the paper). Without it (the paper never says how K is chosen): connected parts of
//!    the candidates on the mesh graph, each split in two by 2-means on its reference points
//!    while the two halves' reference centroids lie farther apart than the sum of their median
//!    shape radii (separate medial balls). Clusters whose area is below f² (f the cluster's
//!    median shape radius) are dropped as too small to be a junction.
//! 3. Refinement: the junction centre is the reference point of highest density in the
//!    cluster (Gaussian kernel density over the cluster's reference points, bandwidth half the
//!    median shape radius); the refined region is every vertex whose reference point lies
//!    within f(centre) of the centre (adding missing ones, removing far ones), restricted to
//!    its connected part that contains the most cluster vertices.
//! 4. Handle loop: a plane from the robust PCA ([`crate::loops::robust_pca`], reweighted MCD)
//!    of the region's vertices (normal = least-variance axis), cut with the region's faces;
//!    the closed, non-self-intersecting loop encircling the centre's projection is kept.
//!
//! Deviations (the paper leaves these open): the automatic K, the size rule, the density
//! kernel, the "near the centre" radius, the connectivity rule, and which loop is kept.

use super::graph::{Rng, connected_parts, kmeans_pp, quantile, vertex_areas};
use super::{Cut, ExtractParams, Found, reference_points};
use crate::loops::{pick_encircling, robust_pca, slice_mesh};
use crate::mesh::TriMesh;
use glam::Vec3;

const SEED: u64 = 0x6A75_6E63_7475_7261;

fn median_of(idx: &[u32], f: &[f32]) -> f32 {
    let v: Vec<f32> = idx.iter().map(|&i| f[i as usize]).collect();
    quantile(&v, 0.5)
}

fn centroid(idx: &[u32], pts: &[Vec3]) -> Vec3 {
    idx.iter().map(|&i| pts[i as usize]).sum::<Vec3>() / idx.len().max(1) as f32
}

/// Splits a cluster by 2-means on reference points while the halves are separate modes.
fn split_modes(part: Vec<u32>, refs: &[Vec3], f: &[f32], rng: &mut Rng, depth: u32, out: &mut Vec<Vec<u32>>) {
    if depth < 4 && part.len() >= 40 {
        let pts: Vec<Vec3> = part.iter().map(|&i| refs[i as usize]).collect();
        let labels = kmeans_pp(&pts, 2, rng);
        let a: Vec<u32> = part.iter().zip(&labels).filter(|(_, l)| **l == 0).map(|(i, _)| *i).collect();
        let b: Vec<u32> = part.iter().zip(&labels).filter(|(_, l)| **l != 0).map(|(i, _)| *i).collect();
        if a.len() >= 10 && b.len() >= 10 {
            let gap = centroid(&a, refs).distance(centroid(&b, refs));
            if gap > median_of(&a, f) + median_of(&b, f) {
                split_modes(a, refs, f, rng, depth + 1, out);
                split_modes(b, refs, f, rng, depth + 1, out);
                return;
            }
        }
    }
    out.push(part);
}

/// The paper's clusters of candidate vertices.
pub fn clusters(mesh: &TriMesh, shape_radius: &[f32], descriptor: &[f32], params: &ExtractParams) -> Vec<Vec<u32>> {
    let threshold = quantile(descriptor, params.threshold_quantile);
    let member: Vec<bool> = descriptor.iter().map(|&d| d > threshold).collect();
    let refs = reference_points(mesh, shape_radius);
    let mut rng = Rng::new(SEED);
    let mut out = Vec::new();
    match params.junction_count {
        Some(k) => {
            let cand: Vec<u32> = (0..member.len() as u32).filter(|&i| member[i as usize]).collect();
            // K-means++ makes at most one cluster per candidate (a K of 10^18 allocates nothing).
            let k = k.min(cand.len());
            let pts: Vec<Vec3> = cand.iter().map(|&i| mesh.position(i as usize)).collect();
            let labels = kmeans_pp(&pts, k, &mut rng);
            let mut groups = vec![Vec::new(); k];
            for (&v, &l) in cand.iter().zip(&labels) {
                groups[l as usize].push(v);
            }
            out = groups.into_iter().filter(|g| !g.is_empty()).collect();
        }
        None => {
            let area = vertex_areas(mesh);
            for part in connected_parts(mesh, &member) {
                let fm = median_of(&part, shape_radius);
                let a: f32 = part.iter().map(|&i| area[i as usize]).sum();
                if a < fm * fm {
                    continue;
                }
                split_modes(part, &refs, shape_radius, &mut rng, 0, &mut out);
            }
        }
    }
    out
}

/// The paper's refinement of one cluster: (centre vertex, refined region).
pub fn refine(mesh: &TriMesh, shape_radius: &[f32], refs: &[Vec3], cluster: &[u32]) -> (u32, Vec<u32>) {
    let h = 0.5 * median_of(cluster, shape_radius);
    let inv = 1.0 / (2.0 * h * h).max(f32::MIN_POSITIVE);
    // Kernel density of every cluster reference point (subsampled beyond 1500 points).
    let step = cluster.len().div_ceil(1500).max(1);
    let sample: Vec<Vec3> = cluster.iter().step_by(step).map(|&i| refs[i as usize]).collect();
    let center = *cluster
        .iter()
        .max_by(|&&a, &&b| {
            let da: f32 = sample.iter().map(|q| (-(refs[a as usize] - *q).length_squared() * inv).exp()).sum();
            let db: f32 = sample.iter().map(|q| (-(refs[b as usize] - *q).length_squared() * inv).exp()).sum();
            da.total_cmp(&db).then(b.cmp(&a))
        })
        .unwrap_or(&cluster[0]);
    let c = refs[center as usize];
    let reach = shape_radius[center as usize];
    let member: Vec<bool> = refs.iter().map(|r| r.distance(c) <= reach).collect();
    let mut in_cluster = vec![false; refs.len()];
    for &v in cluster {
        in_cluster[v as usize] = true;
    }
    let region = connected_parts(mesh, &member)
        .into_iter()
        .max_by_key(|p| (p.iter().filter(|&&v| in_cluster[v as usize]).count(), p.len()))
        .unwrap_or_default();
    (center, region)
}

/// [JASD] §4.4.2: clusters, refinement, robust-PCA plane, handle loop.
pub(crate) fn extract(mesh: &TriMesh, shape_radius: &[f32], descriptor: &[f32], params: &ExtractParams) -> Found {
    let refs = reference_points(mesh, shape_radius);
    let clusters = clusters(mesh, shape_radius, descriptor, params);
    let mut cuts = Vec::new();
    let mut no_loop = 0usize;
    for cluster in &clusters {
        let (center, region) = refine(mesh, shape_radius, &refs, cluster);
        if region.len() < 3 {
            no_loop += 1;
            continue;
        }
        let pts: Vec<Vec3> = region.iter().map(|&i| mesh.position(i as usize)).collect();
        let Ok(pca) = robust_pca(&pts, None) else {
            no_loop += 1;
            continue;
        };
        let normal = pca.normal();
        let mut in_region = vec![false; mesh.vertex_count()];
        for &v in &region {
            in_region[v as usize] = true;
        }
        let faces: Vec<u32> = (0..mesh.face_count() as u32)
            .filter(|&f| mesh.triangles()[f as usize].iter().any(|&v| in_region[v as usize]))
            .collect();
        let Ok(polys) = slice_mesh(mesh, pca.mean, normal, Some(&faces)) else {
            no_loop += 1;
            continue;
        };
        let closed: Vec<_> = polys.into_iter().filter(|p| p.closed && p.len() >= 3 && !p.self_intersects()).collect();
        let axis_point = refs[center as usize] - normal * (refs[center as usize] - pca.mean).dot(normal);
        let Some(i) = pick_encircling(&closed, axis_point, normal) else {
            no_loop += 1;
            continue;
        };
        // Thin side: the side of the plane where the region's shape radius is smaller.
        let (mut pos, mut neg) = ((0.0f32, 0u32), (0.0f32, 0u32));
        for &v in &region {
            let s = (mesh.position(v as usize) - pca.mean).dot(normal);
            let slot = if s >= 0.0 { &mut pos } else { &mut neg };
            slot.0 += shape_radius[v as usize];
            slot.1 += 1;
        }
        let mean = |s: (f32, u32)| if s.1 > 0 { s.0 / s.1 as f32 } else { f32::INFINITY };
        let toward_thin = if mean(pos) <= mean(neg) { normal } else { -normal };
        let score = cluster.iter().map(|&v| descriptor[v as usize]).sum::<f32>() / cluster.len() as f32;
        cuts.push(Cut { ring: closed[i].clone(), region, toward_thin, score, joint: None });
    }
    cuts.sort_by(|a, b| b.score.total_cmp(&a.score));
    Found { cuts, counters: vec![("clusters", clusters.len() as f64), ("clusters_without_loop", no_loop as f64)] }
}
