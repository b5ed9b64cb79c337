//! Denoising before analysis: a scanned or perturbed surface has vertex normals that point
//! every way, so the shape radius's inward rays leave through the next bump and the cross
//! sections are jagged. [`denoise`] measures how rough a mesh is ([`roughness`]) and which
//! way it bends ([`concave_share`]) and, only when it is rough *and* folds both ways like
//! noise, runs Taubin's λ|μ smoothing with μ = −λ (a low-pass filter that does not shrink
//! the shape the way plain averaging does, and with μ = −λ amplifies nothing either;
//! G. Taubin, "A signal processing approach to fair surface design", SIGGRAPH 1995).
//!
//! A clean mesh is returned untouched: every mesh of `../shared/psb` measures at most 0.018
//! against [`ROUGH`] = 0.03, and the marching-tetrahedra figure at most 0.005. A coarse
//! clean mesh can be rougher (the PSB meshes decimated to a fiftieth in Blender measure up
//! to 0.30) but bends mostly outward (concave share at most 0.35, against [`NOISY_SHARE`]
//! = 0.4), so it is not smoothed either. Normal noise of 1 % of the bounding-box diagonal
//! measures 0.24-0.53 and 0.44-0.50 (`docs/quality-log.md`).

use super::TriMesh;
use crate::error::Result;
use crate::progress::{Monitor, checkpoint};
use glam::Vec3;
use rayon::prelude::*;

/// Meshes rougher than this may be noisy: the median over interior edges of `1 − n_f · n_g`
/// for the two faces f, g on the edge (0.03 is a median dihedral angle of 14°).
pub const ROUGH: f32 = 0.03;
/// A rough mesh is taken for noisy when more than this share of its bending is concave
/// ([`concave_share`]: 0.44-0.5 under normal noise of 1 % of the diagonal, at most 0.35 on
/// clean PSB meshes decimated to between a fifth and a fiftieth).
pub const NOISY_SHARE: f32 = 0.4;
/// The shrinking step of a smoothing pass.
const LAMBDA: f32 = 0.5;
/// The inflating step: exactly −[`LAMBDA`]. A pass then scales a mode of the uniform
/// Laplacian with eigenvalue k (0 to 2) by `(1 − λk)(1 + λk) = 1 − λ²k²`, which is never
/// above 1. Taubin's usual μ = −0.53 (pass band k ≈ 0.11) scales the modes near k = 0.057
/// (a wavelength of some 13 edges) by 1.00085 per pass: nothing in tens of passes, but
/// ×1.11-1.53 over the 125-500 passes (median 250) a mesh under noise of 5 % of the diagonal
/// took. At the same extent (5 times the passes to a clean roughness), μ = −λ lifted that
/// noise row from 49.1 to 59.4 (`docs/quality-log.md`, v3.8).
const MU: f32 = -LAMBDA;
/// Smoothing passes between two roughness checks.
const CHECK_EVERY: usize = 5;
/// A rough mesh is smoothed for this many times the passes that bring it to [`ROUGH`].
const EXTENT: usize = 20;
/// The default cap on the passes of [`denoise`] (the PSB models under noise of 5 % of the
/// diagonal take 400-1,400).
pub const MAX_PASSES: usize = 3000;

/// Vertices sampled by [`roughness`] (every k-th vertex, for at most this many).
const SAMPLES: usize = 2048;

/// [`roughness`] and [`concave_share`] of the mesh's connectivity with vertices at
/// `positions`, over the edges from every k-th vertex to its higher-numbered neighbours.
/// The two faces on edge (i, j) are taken as (i, j, a) and (j, i, b) for the two common
/// neighbours a, b of i and j (edges with another count are skipped), so the measure needs
/// no face adjacency; their normals are turned outward by `normals[i]`.
fn bending(mesh: &TriMesh, positions: &[[f32; 3]], normals: &[[f32; 3]]) -> (f32, f32) {
    use std::cmp::Ordering;
    let adj = mesh.adjacency();
    let n = positions.len();
    let p = |i: u32| Vec3::from(positions[i as usize]);
    let stride = n.div_ceil(SAMPLES).max(1);
    let mut per = Vec::with_capacity(3 * SAMPLES);
    let (mut concave, mut total) = (0.0f64, 0.0f64);
    for i in (0..n).step_by(stride) {
        let ni = adj.neighbors(i);
        let outward = Vec3::from(normals[i]);
        for &j in ni.iter().filter(|&&j| j as usize > i) {
            let nj = adj.neighbors(j as usize);
            let (mut a, mut b, mut count) = (0, 0, 0);
            let mut apex = [0u32; 2];
            while a < ni.len() && b < nj.len() && count <= 2 {
                match ni[a].cmp(&nj[b]) {
                    Ordering::Less => a += 1,
                    Ordering::Greater => b += 1,
                    Ordering::Equal => {
                        if count < 2 {
                            apex[count] = ni[a];
                        }
                        count += 1;
                        a += 1;
                        b += 1;
                    }
                }
            }
            if count != 2 {
                continue;
            }
            let (pi, e) = (p(i as u32), p(j) - p(i as u32));
            let mut n1 = e.cross(p(apex[0]) - pi).normalize_or_zero();
            let mut n2 = (p(apex[1]) - pi).cross(e).normalize_or_zero();
            if n1 == Vec3::ZERO || n2 == Vec3::ZERO {
                continue;
            }
            if n1.dot(outward) + n2.dot(outward) < 0.0 {
                (n1, n2) = (-n1, -n2);
            }
            let bend = 1.0 - n1.dot(n2);
            per.push(bend);
            // Concave when the second face's apex lies above the first face's plane.
            let angle = f64::from(n1.dot(n2).clamp(-1.0, 1.0).acos());
            total += angle;
            if (p(apex[1]) - pi).dot(n1) > 0.0 {
                concave += angle;
            }
        }
    }
    if per.is_empty() {
        return (0.0, 0.0);
    }
    let mid = per.len() / 2;
    let median = *per.select_nth_unstable_by(mid, f32::total_cmp).1;
    (median, if total > 0.0 { (concave / total) as f32 } else { 0.0 })
}

/// The share of the bending (dihedral angles summed over edges) that is concave: about 0.5
/// on a surface whose bumps are noise (neighbouring edges fold both ways), about 0.15-0.4 on
/// clean meshes, however coarse (a closed surface bends mostly outward).
pub fn concave_share(mesh: &TriMesh) -> f32 {
    bending(mesh, mesh.vertices(), mesh.vertex_normals()).1
}

/// [`bending`] of the mesh's connectivity with its vertices moved to `positions`, oriented by
/// the area-weighted normals there ([`TriMesh::new`]'s, on the same faces).
fn bending_at(mesh: &TriMesh, positions: &[[f32; 3]]) -> (f32, f32) {
    let normals = super::area_weighted_normals(
        positions,
        mesh.triangles(),
        &mesh.degenerate,
        super::unit_scale(mesh.bbox_diagonal()),
    );
    bending(mesh, positions, &normals)
}

/// The median over interior edges of `1 − n_f · n_g` for the two faces f, g on the edge
/// (0 on a plane; at most 0.018 on the clean PSB meshes, 0.2-0.5 with normal noise of 1 % of
/// the bounding-box diagonal); 0 for a mesh without interior edges.
pub fn roughness(mesh: &TriMesh) -> f32 {
    bending(mesh, mesh.vertices(), mesh.vertex_normals()).0
}

/// `passes` rounds of λ|μ smoothing (a λ step toward the one-ring mean, then a μ = −λ step
/// away from it, uniform weights: a low-pass filter that amplifies no shape, however many
/// passes); vertices without neighbours stay put.
pub fn taubin_smooth(mesh: &TriMesh, positions: &[[f32; 3]], passes: usize) -> Vec<[f32; 3]> {
    let adj = mesh.adjacency();
    let mut a: Vec<Vec3> = positions.iter().map(|&p| Vec3::from(p)).collect();
    let mut b = a.clone();
    for _ in 0..passes {
        for w in [LAMBDA, MU] {
            b.par_iter_mut().enumerate().for_each(|(i, out)| {
                let nb = adj.neighbors(i);
                *out = if nb.is_empty() {
                    a[i]
                } else {
                    let mean = nb.iter().map(|&j| a[j as usize]).sum::<Vec3>() / nb.len() as f32;
                    a[i] + (mean - a[i]) * w
                };
            });
            std::mem::swap(&mut a, &mut b);
        }
    }
    a.iter().map(Vec3::to_array).collect()
}

/// The seed of the evaluation's noise (`junctura evaluate --noise`).
pub const NOISE_SEED: u64 = 0x006e_6f69_7365;

/// A copy of `mesh` with every vertex moved along its normal by Gaussian noise of standard
/// deviation `sigma` × the bounding-box diagonal, from the generator seeded with `seed`: the
/// perturbation of [JASD] §4.2 that [`denoise`] undoes (the evaluation uses [`NOISE_SEED`]).
///
/// # Errors
/// Those of [`TriMesh::new`] on the moved vertices (none for a finite `sigma`).
pub fn with_normal_noise(mesh: &TriMesh, sigma: f32, seed: u64) -> Result<TriMesh> {
    let s = sigma * mesh.bbox_diagonal();
    let mut rng = crate::junction::Rng::new(seed);
    let moved = (0..mesh.vertex_count()).map(|i| (mesh.position(i) + mesh.normal(i) * (s * rng.normal())).to_array());
    TriMesh::new(moved.collect(), mesh.triangles().to_vec())
}

/// What [`denoise`] did.
#[derive(Debug, Clone)]
pub struct Denoised {
    /// The smoothed mesh (same vertices and triangles, moved), or `None` when the input was
    /// not rough.
    pub mesh: Option<TriMesh>,
    /// Taubin passes run.
    pub passes: usize,
    /// [`roughness`] before and after.
    pub roughness: (f32, f32),
    /// The input's [`concave_share`].
    pub concave_share: f32,
    /// How far the smoothing moved the vertices: the root mean square of their
    /// displacements over the smoothed mesh's bounding-box diagonal (0 when the mesh was not
    /// smoothed). On a noisy mesh it measures the noise: σ = 1 % / 5 % / 10 % of the clean
    /// diagonal along the normals gives medians of 0.010 / 0.050 / 0.100 over the PSB models
    /// (`junctura evaluate --noise`, which prints it per model to a tenth of a per cent).
    pub removed: f32,
}

/// Smooths a noisy mesh, one rougher than [`ROUGH`] whose bending is more than
/// [`NOISY_SHARE`] concave: Taubin passes until its [`roughness`] is at most [`ROUGH`]
/// (checked every few passes), then [`EXTENT`] times as many in all, at most `max_passes`.
/// Any other mesh comes back as `mesh: None`: a clean one, and a coarse one (a low-poly
/// model is rough too, but it bends outward).
///
/// `monitor` is asked between passes whether to stop (a large noisy mesh takes seconds).
///
/// # Errors
/// [`crate::JuncturaError::Cancelled`] when `monitor` says so; those of [`TriMesh::new`] on
/// the moved vertices (none for finite input).
pub fn denoise(mesh: &TriMesh, max_passes: usize, monitor: &dyn Monitor) -> Result<Denoised> {
    let (before, share) = bending(mesh, mesh.vertices(), mesh.vertex_normals());
    if before <= ROUGH || share <= NOISY_SHARE || max_passes == 0 {
        return Ok(Denoised { mesh: None, passes: 0, roughness: (before, before), concave_share: share, removed: 0.0 });
    }
    let mut positions = mesh.vertices().to_vec();
    let mut passes = 0;
    let mut after = before;
    while passes < max_passes && after > ROUGH {
        checkpoint(monitor, 0.0, "denoise")?;
        let step = CHECK_EVERY.min(max_passes - passes);
        positions = taubin_smooth(mesh, &positions, step);
        passes += step;
        after = bending_at(mesh, &positions).0;
    }
    // Below the threshold the noise is gone at the scale of an edge but not at a few edges:
    // go on for EXTENT times as long.
    let mut extra = (passes * (EXTENT - 1)).min(max_passes - passes);
    while extra > 0 {
        checkpoint(monitor, 0.0, "denoise")?;
        let step = (4 * CHECK_EVERY).min(extra);
        positions = taubin_smooth(mesh, &positions, step);
        passes += step;
        extra -= step;
    }
    after = bending_at(mesh, &positions).0;
    let squares: f64 = (positions.iter().zip(mesh.vertices()))
        .map(|(p, q)| f64::from(Vec3::from(*p).distance_squared(Vec3::from(*q))))
        .sum();
    let count = positions.len() as f64;
    let smoothed = TriMesh::new(positions, mesh.triangles().to_vec())?.with_source_ids_of(mesh);
    // Over the smoothed mesh's diagonal, the mesh the analysis then measures (the noisy
    // one's box is inflated by the noise: by a quarter to a third at σ = 5 %).
    let removed = ((squares / count).sqrt() / f64::from(smoothed.bbox_diagonal())) as f32;
    Ok(Denoised { mesh: Some(smoothed), passes, roughness: (before, after), concave_share: share, removed })
}

#[cfg(test)]
#[allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]
mod tests {
    use super::*;
    use crate::progress::Silent;
    use crate::shapes::icosphere;

    /// A unit icosphere with every vertex moved along its normal by Gaussian noise of
    /// standard deviation `sigma` (absolute; the box diagonal of the unit sphere is 2√3).
    fn noisy_sphere(subdivisions: u32, sigma: f32) -> (TriMesh, TriMesh) {
        let (v, t) = icosphere(1.0, subdivisions, [0.0; 3]);
        let clean = TriMesh::new(v, t).unwrap();
        let noisy = with_normal_noise(&clean, sigma / clean.bbox_diagonal(), 7).unwrap();
        (clean, noisy)
    }

    /// Mean distance of the vertices from the unit sphere.
    fn off_sphere(mesh: &TriMesh) -> f32 {
        (0..mesh.vertex_count()).map(|i| (mesh.position(i).length() - 1.0).abs()).sum::<f32>()
            / mesh.vertex_count() as f32
    }

    #[test]
    fn a_clean_mesh_is_left_alone() {
        let (clean, _) = noisy_sphere(4, 0.0);
        assert!(roughness(&clean) < 0.005, "{}", roughness(&clean));
        let d = denoise(&clean, MAX_PASSES, &Silent).unwrap();
        assert!(d.mesh.is_none());
        assert_eq!(d.passes, 0);
        assert_eq!(d.removed, 0.0);
    }

    #[test]
    fn a_noisy_sphere_is_smoothed_back_without_shrinking() {
        // Mean edge of a 4-times subdivided unit icosphere: about 0.06; noise of one edge.
        let (_, noisy) = noisy_sphere(4, 0.06);
        let before = off_sphere(&noisy);
        let d = denoise(&noisy, MAX_PASSES, &Silent).unwrap();
        assert!(d.roughness.0 > ROUGH && d.roughness.1 <= ROUGH, "{:?}", d.roughness);
        assert!(d.concave_share > NOISY_SHARE, "concave share {}", d.concave_share);
        assert!(d.passes >= EXTENT * CHECK_EVERY && d.passes <= MAX_PASSES, "{} passes", d.passes);
        let smoothed = d.mesh.unwrap();
        let after = off_sphere(&smoothed);
        assert!(after < 0.4 * before, "off the sphere: {before} before, {after} after");
        // Taubin smoothing keeps the size: the mean radius stays within 3 %.
        let mean = (0..smoothed.vertex_count()).map(|i| smoothed.position(i).length()).sum::<f32>()
            / smoothed.vertex_count() as f32;
        assert!((mean - 1.0).abs() < 0.03, "mean radius {mean}");
        // The vertices moved by about the noise's σ (the diagonal of the unit sphere's box
        // is 2√3), a little more (they also slide along the surface).
        let sigma = 0.06 / (2.0 * 3f32.sqrt());
        assert!((0.8 * sigma..1.5 * sigma).contains(&d.removed), "removed {} for σ {sigma}", d.removed);
    }

    /// A pass never scales a shape up: a clean sphere keeps its radius through as many passes
    /// as [`denoise`] may run (with Taubin's usual μ = −0.53 its mean radius grows to 1.29,
    /// the radii spreading over 1.14-1.37).
    #[test]
    fn thousands_of_passes_keep_a_sphere_its_size() {
        let (sphere, _) = noisy_sphere(4, 0.0);
        let moved = taubin_smooth(&sphere, sphere.vertices(), MAX_PASSES);
        let radii: Vec<f32> = moved.iter().map(|&p| Vec3::from(p).length()).collect();
        let (lo, hi) = radii.iter().fold((f32::MAX, f32::MIN), |(lo, hi), &r| (lo.min(r), hi.max(r)));
        let mean = radii.iter().sum::<f32>() / radii.len() as f32;
        // The vertices also slide along the surface (uniform weights even out the icosphere's
        // spacing), which moves a few of them off it by under 1 %.
        assert!((mean - 1.0).abs() < 0.01 && lo > 0.98 && hi < 1.02, "radii {lo}..{hi}, mean {mean}");
    }

    /// Low-poly models are rough (large angles between faces) but bend outward: not noise.
    #[test]
    fn a_coarse_clean_mesh_is_not_taken_for_noise() {
        let (v, t) = icosphere(1.0, 1, [0.0; 3]);
        let ico = TriMesh::new(v, t).unwrap();
        let (v, t) = crate::shapes::body_with_limb(1.0, 0.35, 2.5, 10, 6);
        let limb = TriMesh::new(v, t).unwrap();
        for (name, mesh) in [("icosphere", &ico), ("body with limb", &limb)] {
            let (rough, share) = (roughness(mesh), concave_share(mesh));
            assert!(rough > ROUGH, "{name}: roughness {rough}");
            assert!(share < NOISY_SHARE, "{name}: concave share {share}");
            let d = denoise(mesh, MAX_PASSES, &Silent).unwrap();
            assert!(d.mesh.is_none() && d.passes == 0, "{name}: smoothed");
        }
    }

    /// A cancelled monitor stops the smoothing of a noisy mesh.
    #[test]
    fn smoothing_can_be_cancelled() {
        struct Stop;
        impl Monitor for Stop {
            fn report(&self, _: f32, _: &str) {}
            fn is_cancelled(&self) -> bool {
                true
            }
        }
        let (clean, noisy) = noisy_sphere(3, 0.1);
        assert!(matches!(denoise(&noisy, MAX_PASSES, &Stop), Err(crate::JuncturaError::Cancelled)));
        // A clean mesh needs no pass, so there is nothing to cancel.
        assert!(denoise(&clean, MAX_PASSES, &Stop).unwrap().mesh.is_none());
    }

    #[test]
    fn zero_passes_change_nothing() {
        let (_, noisy) = noisy_sphere(2, 0.05);
        assert_eq!(taubin_smooth(&noisy, noisy.vertices(), 0), noisy.vertices());
        let d = denoise(&noisy, 0, &Silent).unwrap();
        assert!(d.mesh.is_none() && d.passes == 0);
    }
}
