//! Shape radius and junction descriptor on shapes with known answers.

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "test code: a panic is a failure")]

use glam::{Quat, Vec3};
use junctura::bvh::MeshBvh;
use junctura::descriptor::{KnnGraph, junction_descriptor};
use junctura::sdf::{Aggregate, SdfContext, SdfParams, compute_shape_radius};
use junctura::shapes::{self, Figure};
use junctura::{JuncturaError, TriMesh};

fn mesh((v, t): shapes::Shape) -> TriMesh {
    TriMesh::new(v, t).expect("valid test mesh")
}

fn median(x: &[f32]) -> f32 {
    let mut y = x.to_vec();
    y.sort_by(f32::total_cmp);
    y[y.len() / 2]
}

/// Asserts |a - b| <= tol, printing both, the tolerance and a context string.
macro_rules! assert_close {
    ($a:expr, $b:expr, $tol:expr, $($ctx:tt)*) => {{
        let (a, b, tol) = ($a as f64, $b as f64, $tol as f64);
        assert!((a - b).abs() <= tol, "{} = {a} vs {b} (tolerance {tol}): {}", stringify!($a), format!($($ctx)*));
    }};
}

#[test]
fn sphere_median_radius_is_three_quarters_r() {
    // A ray at angle α to the inward normal of a sphere of radius r has length 2r·cos α; with
    // a 120° cone sampled uniformly in solid angle, cos α is uniform in [0.5, 1], so the
    // median diameter is 1.5 r and f = 0.75 r (no cone correction).
    let r = 3.0;
    let m = mesh(shapes::icosphere(r, 4, [1.0, -2.0, 0.5]));
    assert!(m.vertex_count() >= 2000);
    let f = compute_shape_radius(&m, &SdfParams::default()).unwrap();
    assert_eq!(f.filled_vertices, 0);
    assert_close!(median(&f.radius_per_vertex), 0.75 * r, 0.02 * 0.75 * r, "median f on the sphere");
    for (i, &x) in f.radius_per_vertex.iter().enumerate() {
        assert_close!(x, 0.75 * r, 0.05 * r, "vertex {i}");
    }
    // A 60° cone: cos α uniform in [cos 30°, 1], median diameter r (1 + cos 30°).
    let p = SdfParams { cone_angle: 60.0, ..SdfParams::default() };
    let f = compute_shape_radius(&m, &p).unwrap();
    let expect = 0.5 * r * (1.0 + 30f32.to_radians().cos());
    assert_close!(median(&f.radius_per_vertex), expect, 0.02 * expect, "60 degree cone");
}

/// Another ray seed rotates every vertex's ray spiral: other rays, the same estimate within
/// the ray noise; a seed always gives the same bits.
#[test]
fn a_ray_seed_is_another_sample_of_the_same_radius() {
    let r = 0.5;
    let m = mesh(shapes::cylinder(r, 12.0, 48, 120));
    let base = compute_shape_radius(&m, &SdfParams::default()).unwrap().radius_per_vertex;
    let p = SdfParams { ray_seed: 7, ..SdfParams::default() };
    let other = compute_shape_radius(&m, &p).unwrap().radius_per_vertex;
    assert_eq!(other, compute_shape_radius(&m, &p).unwrap().radius_per_vertex);
    let changed = base.iter().zip(&other).filter(|(a, b)| a != b).count();
    assert!(changed > base.len() / 2, "only {changed} of {} vertices changed", base.len());
    let (mean_a, mean_b) =
        (base.iter().sum::<f32>() / base.len() as f32, other.iter().sum::<f32>() / other.len() as f32);
    assert_close!(mean_b, mean_a, 0.01 * mean_a, "mean shape radius over seeds");
}

#[test]
fn cylinder_radius_is_r_away_from_the_caps() {
    let r = 0.5;
    let len = 12.0;
    let m = mesh(shapes::cylinder(r, len, 96, 240));
    for agg in [Aggregate::Median, Aggregate::WeightedMean] {
        let f = compute_shape_radius(&m, &SdfParams { aggregate: agg, ..SdfParams::default() }).unwrap();
        let mid: Vec<f32> = (0..m.vertex_count())
            .filter(|&i| (m.position(i).z - len / 2.0).abs() < len / 4.0)
            .map(|i| f.radius_per_vertex[i])
            .collect();
        assert!(mid.len() > 1000);
        assert_close!(median(&mid), r, 0.03 * r, "{agg:?} median over the middle half");
    }
}

#[test]
fn scale_and_rigid_motion_invariance() {
    let (v, t) = shapes::body_with_limb(1.0, 0.35, 3.0, 160, 40);
    let base = mesh((v.clone(), t.clone()));
    let f0 = compute_shape_radius(&base, &SdfParams::default()).unwrap().radius_per_vertex;
    let d0 = junction_descriptor(base.vertices(), &f0, 20).unwrap();
    let q = Quat::from_euler(glam::EulerRot::XYZ, 0.7, -1.1, 2.3);
    let s = 3.5f32;
    let moved: Vec<[f32; 3]> =
        v.iter().map(|p| (q * Vec3::from(*p) * s + Vec3::new(10.0, -4.0, 2.0)).to_array()).collect();
    let m1 = mesh((moved, t));
    let f1 = compute_shape_radius(&m1, &SdfParams::default()).unwrap().radius_per_vertex;
    let d1 = junction_descriptor(m1.vertices(), &f1, 20).unwrap();
    // Floating-point rounding changes a few rays, so compare robust statistics per vertex.
    let mut rel: Vec<f32> = f0.iter().zip(&f1).map(|(a, b)| (b / (s * a) - 1.0).abs()).collect();
    rel.sort_by(f32::total_cmp);
    assert!(rel[rel.len() / 2] < 1e-3, "median relative change {}", rel[rel.len() / 2]);
    assert!(rel[rel.len() * 99 / 100] < 0.05, "99th percentile {}", rel[rel.len() * 99 / 100]);
    let sum0: f32 = d0.iter().sum();
    let sum1: f32 = d1.iter().sum();
    assert_close!(sum1 / (s * sum0), 1.0, 0.01, "total descriptor scales linearly");
}

#[test]
fn thread_count_does_not_change_results() {
    let (v, t) = Figure::humanoid(0.2, 0.3).mesh(0.06);
    let m = mesh((v, t));
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let f = compute_shape_radius(&m, &SdfParams::default()).unwrap().radius_per_vertex;
            let d = junction_descriptor(m.vertices(), &f, 20).unwrap();
            (f, d)
        })
    };
    let (f1, d1) = run(1);
    let (f2, d2) = run(2);
    assert!(f1.iter().zip(&f2).all(|(a, b)| a.to_bits() == b.to_bits()), "shape radius differs");
    assert!(d1.iter().zip(&d2).all(|(a, b)| a.to_bits() == b.to_bits()), "descriptor differs");
}

#[test]
fn descriptor_peaks_at_the_junction_of_a_thick_body_and_thin_limb() {
    let (body, limb, length) = (1.0f32, 0.3f32, 3.5f32);
    let m = mesh(shapes::body_with_limb(body, limb, length, 300, 48));
    let f = compute_shape_radius(&m, &SdfParams::default()).unwrap().radius_per_vertex;
    let d = junction_descriptor(m.vertices(), &f, 20).unwrap();
    let z_join = (body * body - limb * limb).sqrt();
    // Mean F over slices of height 0.1 along the axis.
    let slices: Vec<(f32, f32)> = (0..45)
        .map(|b| {
            let lo = -body + b as f32 * 0.1;
            let idx: Vec<usize> =
                (0..m.vertex_count()).filter(|&i| (lo..lo + 0.1).contains(&m.position(i).z)).collect();
            (lo + 0.05, idx.iter().map(|&i| d[i]).sum::<f32>() / idx.len().max(1) as f32)
        })
        .collect();
    let (z_peak, peak) = slices.iter().copied().fold((0.0, 0.0), |a, s| if s.1 > a.1 { s } else { a });
    assert!((z_peak - z_join).abs() < 0.2, "descriptor peaks at z = {z_peak}, the junction is at {z_join}");
    for &(z, mean) in &slices {
        let far = z < -0.5 * body || (z > z_join + 0.5 && z < length - 0.6);
        if far {
            assert!(mean < 0.15 * peak, "slice at z = {z}: mean F {mean} vs peak {peak} at {z_peak}");
        }
    }
}

#[test]
fn knn_matches_brute_force() {
    let (v, _) = Figure::humanoid(0.0, 0.0).mesh(0.08);
    let k = 12;
    let g = KnnGraph::new(&v, k).unwrap();
    for i in (0..v.len()).step_by(37) {
        let p = Vec3::from(v[i]);
        let mut all: Vec<(f32, usize)> =
            (0..v.len()).filter(|&j| j != i).map(|j| ((Vec3::from(v[j]) - p).length_squared(), j)).collect();
        all.sort_by(|a, b| a.0.total_cmp(&b.0));
        let got: Vec<f32> = g.neighbors(i).iter().map(|&(_, d2)| d2).collect();
        let want: Vec<f32> = all[..k].iter().map(|&(d2, _)| d2).collect();
        for (a, b) in got.iter().zip(&want) {
            assert_close!(*a, *b, 1e-6 * b.max(1e-6), "vertex {i}");
        }
        assert!(g.neighbors(i).iter().all(|&(j, _)| j as usize != i), "vertex {i} is its own neighbour");
    }
}

#[test]
fn duplicate_vertices_are_neighbours_not_self() {
    let v = vec![[0.0f32; 3], [0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]];
    let g = KnnGraph::new(&v, 1).unwrap();
    assert_eq!(g.neighbors(0), &[(1, 0.0)]);
    assert_eq!(g.neighbors(1), &[(0, 0.0)]);
}

#[test]
fn bvh_exit_hits_match_brute_force() {
    let m = mesh(Figure::humanoid(0.4, 0.6).mesh(0.1));
    let bvh = MeshBvh::new(&m);
    let eps = 1e-5 * m.bbox_diagonal();
    let mut hits = 0;
    for i in (0..m.vertex_count()).step_by(7) {
        let p = m.position(i);
        let n = m.normal(i);
        // Inward, oblique and outward-going directions (none axis-aligned: the figure's
        // vertices lie on grid lines, where an axis-aligned ray grazes triangle edges).
        let dirs = [-n, (-n + Vec3::new(0.3, 0.2, -0.1)).normalize(), Vec3::new(0.8, 0.1, 0.3).normalize(), n];
        for (k, d) in dirs.into_iter().enumerate() {
            let a = bvh.closest_exit(p, d, eps);
            let b = bvh.closest_exit_brute_force(p, d, eps, junctura::bvh::OPEN_GROUP);
            match (a, b) {
                (Some(a), Some(b)) => {
                    assert_close!(a.t, b.t, 1e-5 * m.bbox_diagonal(), "vertex {i} ray {k}");
                    hits += 1;
                }
                (None, None) => {}
                _ => panic!("vertex {i} ray {k}: bvh {a:?} brute force {b:?}"),
            }
        }
    }
    assert!(hits > 500, "{hits}");
}

#[test]
fn open_mesh_vertices_are_filled_and_a_sheet_has_no_interior() {
    // A hemisphere-ish open cap: remove the faces of the top of an icosphere.
    let (v, t) = shapes::icosphere(1.0, 3, [0.0; 3]);
    let t: Vec<[u32; 3]> = t.into_iter().filter(|f| f.iter().all(|&i| v[i as usize][2] < 0.8)).collect();
    let m = TriMesh::new(v, t).unwrap();
    assert!(m.diagnostics().boundary_edges > 0);
    let f = compute_shape_radius(&m, &SdfParams::default()).unwrap();
    assert!(f.radius_per_vertex.iter().all(|x| x.is_finite() && *x > 0.0));
    // Rays from the rim that escape through the hole are missed; some vertices lose all rays.
    assert!(f.rays_missed > 0);
    let sheet = TriMesh::new(vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], vec![[0, 1, 2]]).unwrap();
    let e = SdfContext::new(&sheet).compute(&SdfParams::default(), &junctura::progress::Silent).unwrap_err();
    assert!(matches!(e, JuncturaError::NoInterior { vertex_count: 3 }), "{e}");
}

#[test]
fn parameters_out_of_range_are_errors() {
    let m = mesh(shapes::icosphere(1.0, 1, [0.0; 3]));
    for p in [
        SdfParams { ray_count: 0, ..SdfParams::default() },
        SdfParams { cone_angle: 0.0, ..SdfParams::default() },
        SdfParams { cone_angle: 180.0, ..SdfParams::default() },
        SdfParams { cone_angle: f32::NAN, ..SdfParams::default() },
    ] {
        let e = compute_shape_radius(&m, &p).unwrap_err();
        assert!(matches!(e, JuncturaError::InvalidParameter { .. }), "{e}");
    }
    let e = junction_descriptor(m.vertices(), &vec![1.0; m.vertex_count()], 0).unwrap_err();
    assert!(e.to_string().starts_with("k_neighbors = 0 is invalid"), "{e}");
}

#[test]
fn cancel_flag_stops_the_run() {
    struct CancelAfter(std::sync::atomic::AtomicU32);
    impl junctura::progress::Monitor for CancelAfter {
        fn report(&self, _: f32, _: &str) {
            self.0.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        }
        fn is_cancelled(&self) -> bool {
            self.0.load(std::sync::atomic::Ordering::Relaxed) >= 2
        }
    }
    let m = mesh(shapes::icosphere(1.0, 5, [0.0; 3]));
    let mon = CancelAfter(0.into());
    let e = SdfContext::new(&m).compute(&SdfParams::default(), &mon).unwrap_err();
    assert_eq!(e, JuncturaError::Cancelled);
}

#[test]
#[ignore = "prints the descriptor profile along the two-radius shape"]
fn print_profile() {
    let (body, limb, length) = (1.0f32, 0.3f32, 3.5f32);
    let m = mesh(shapes::body_with_limb(body, limb, length, 300, 48));
    let f = compute_shape_radius(&m, &SdfParams::default()).unwrap().radius_per_vertex;
    let d = junction_descriptor(m.vertices(), &f, 20).unwrap();
    for b in 0..45 {
        let lo = -1.0 + b as f32 * 0.1;
        let idx: Vec<usize> = (0..m.vertex_count()).filter(|&i| (lo..lo + 0.1).contains(&m.position(i).z)).collect();
        if idx.is_empty() {
            continue;
        }
        let mf = idx.iter().map(|&i| f[i]).sum::<f32>() / idx.len() as f32;
        let md = idx.iter().map(|&i| d[i]).sum::<f32>() / idx.len() as f32;
        println!("z {lo:5.2} n {:4} f {mf:.4} F {md:.4}", idx.len());
    }
}

mod common;
use common::psb_dir;

#[test]
fn psb_shape_radius_equals_a_brute_force_reference() {
    let Some(dir) = psb_dir() else { return };
    for id in [161, 281] {
        let (v, t) = junctura::mesh::read_mesh(dir.join(format!("off/{id}.off"))).unwrap();
        let m = TriMesh::new(v, t).unwrap();
        let ctx = SdfContext::new(&m);
        let params = SdfParams::default();
        let f = ctx.compute(&params, &junctura::progress::Silent).unwrap();
        assert!(f.radius_per_vertex.iter().all(|x| x.is_finite() && *x > 0.0), "model {id}: non-finite radius");
        let (mut same, mut total) = (0, 0);
        for i in (0..m.vertex_count()).step_by(m.vertex_count() / 300) {
            let reference =
                ctx.vertex_radius_brute_force(i, &params).expect("every vertex of a closed PSB mesh has rays");
            total += 1;
            if reference.to_bits() == f.radius_per_vertex[i].to_bits() {
                same += 1;
            } else {
                // A ray grazing an edge may hit a neighbour triangle at the same distance.
                assert_close!(f.radius_per_vertex[i], reference, 1e-4 * reference, "model {id} vertex {i}");
            }
        }
        assert!(same * 100 >= total * 99, "model {id}: only {same} of {total} vertices bit-identical");
    }
}
