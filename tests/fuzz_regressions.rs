//! Inputs the pipeline fuzzer (`make fuzz`, `docs/fuzzing.md`) found to crash, hang or give
//! non-finite output, each cut down to a few vertices and kept as a test. Each test names
//! the stage and says what went wrong before its fix.

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "test code: a panic is a failure")]

mod fuzz_harness;

use fuzz_harness::check_extraction;
use junctura::TriMesh;
use junctura::descriptor::junction_descriptor;
use junctura::junction::{ExtractParams, Method, extract_junctions};
use junctura::shapes;
use std::time::Instant;

/// Every case here took milliseconds after its fix; the hangs took 17 s to forever.
const SECONDS: f64 = 5.0;

fn assert_finite(name: &str, x: &[f32]) {
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        panic!("{name}[{i}] = {} (of {:?})", x[i], x);
    }
}

/// Runs `extract_junctions`, which must finish in time; an `Ok` must pass the fuzzer's checks.
fn extract_in_time(mesh: &TriMesh, f: &[f32], d: &[f32], params: &ExtractParams, what: &str) {
    let t0 = Instant::now();
    let result = extract_junctions(mesh, f, d, params);
    let took = t0.elapsed().as_secs_f64();
    assert!(took < SECONDS, "{what}: {took:.1} s");
    if let Ok(e) = result {
        check_extraction(what, &e, mesh.vertex_count()).unwrap();
    }
}

/// Junction descriptor: a vertex 1e30 away made a squared distance overflow to infinity,
/// so σ = ∞ and every weight exp(-d² / 2σ²) was exp(-0 · ∞) or exp(-∞ / ∞) = NaN.
#[test]
fn descriptor_with_a_far_vertex_is_finite() {
    let v = [[1e30, -4.76e-38, -4.76e-38], [-4.76e-38, -4.76e-38, 0.0], [0.0, 0.0, 0.0]];
    let d = junction_descriptor(&v, &[-0.76, -0.76, -0.76], 40).unwrap();
    assert_finite("descriptor", &d);
    assert_eq!(d, vec![0.0; 3], "a constant field has no variation");
}

/// Junction descriptor: two coincident points and one 1e-20 away gave σ = 5e-21, 2σ²
/// underflowed to 0 and the weight of the coincident neighbour was exp(-0 · ∞) = NaN.
#[test]
fn descriptor_with_coincident_and_very_near_vertices_is_finite() {
    let v = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [1e-20, 0.0, 0.0]];
    let d = junction_descriptor(&v, &[1.0, 2.0, 4.0], 2).unwrap();
    assert_finite("descriptor", &d);
}

/// Junction descriptor: radii of ±3e38 made |f(x) − f(p)| overflow f32 to infinity.
#[test]
fn descriptor_of_radii_near_f32_max_is_finite() {
    let v = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let d = junction_descriptor(&v, &[3e38, -3e38, 3e38, 3e38], 3).unwrap();
    assert_finite("descriptor", &d);
    assert!(d.iter().all(|&x| x > 1e38), "{d:?}");
}

/// junctura's level-set skeleton: levels are spaced a quarter of the median shape radius
/// apart, so a given radius of 1e-6 on a unit mesh asked for millions of levels (17 s for
/// 24 vertices). Now at most 4096.
#[test]
fn skeleton_with_a_tiny_given_radius_finishes() {
    let mut s = shapes::icosphere(1.0, 0, [0.0; 3]);
    let (v, t) = shapes::icosphere(0.05, 0, [0.0; 3]);
    let off = s.0.len() as u32;
    s.0.extend(v);
    s.1.extend(t.into_iter().map(|f| f.map(|i| i + off)));
    let mesh = TriMesh::new(s.0, s.1).unwrap();
    let n = mesh.vertex_count();
    let f = vec![9.394_117_3e-7; n];
    let mut d = f.clone();
    d[n - 1] = 1e-8;
    let params = ExtractParams { threshold_quantile: 0.99, junction_count: Some(1), ..ExtractParams::default() };
    extract_in_time(&mesh, &f, &d, &params, "nested spheres, f = 1e-6");
}

/// junctura's face grid: cells are sized by the median shape radius, 1e-30 here, so the
/// cell indices of a unit mesh saturate at i32's ends, and a cylinder query over that range
/// overflowed counting its cells: the fuzzer's input, which panicked with overflow checks
/// (without them its count wrapped to a harmless value; the face grid's own test in
/// `src/junction/improved.rs` has a query whose count wrapped to 0, a loop over 2^96 cells).
#[test]
fn face_grid_query_over_a_huge_cell_range_finishes() {
    // A fan: twelve triangles around the edge 13-12 (the fuzzer's coordinates).
    let v = vec![
        [0.866_025_6, -0.499_999_76, 0.5],
        [0.500_000_36, -0.866_025_2, 0.5],
        [1.192_488_1e-8, -1.0, 0.5],
        [-0.499_999_9, -0.866_025_45, 0.5],
        [-0.866_025_27, -0.500_000_2, 0.5],
        [-1.0, -8.742_278e-8, 0.5],
        [-0.866_025_5, 0.499_999_82, 0.5],
        [-0.500_000_06, 0.866_025_4, 0.5],
        [-4.371_139e-8, 1.0, 0.5],
        [0.499_999_97, 0.866_025_45, 0.5],
        [0.866_025_4, 0.5, 0.5],
        [1.0, 0.0, 0.5],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, 0.0],
    ];
    let t: Vec<[u32; 3]> = (0..12).rev().map(|i| [13, 12, i]).collect();
    let mesh = TriMesh::new(v, t).unwrap();
    let f = vec![1e-30; 14];
    let params =
        ExtractParams { threshold_quantile: 0.309_494_14, junction_count: Some(8), ..ExtractParams::default() };
    extract_in_time(&mesh, &f, &f, &params, "fan, f = 1e-30");
}

/// junctura's peak suppression: a peak whose (smoothed) radius is 1e30 times the median
/// searched (4·10^30)^3 grid cells around it, with i32 cell indices that overflowed. Here
/// the peak is on a loose tetrahedron of radius 1e30 beside a sphere of radius 0.5, so the
/// smoothing on the mesh does not dilute it.
#[test]
fn peak_suppression_with_a_huge_radius_finishes() {
    let (mut v, mut t) = shapes::icosphere(1.0, 2, [0.0; 3]);
    let sphere = v.len();
    v.extend([[3.0, 0.0, 0.0], [4.0, 0.0, 0.0], [3.0, 1.0, 0.0], [3.0, 0.0, 1.0]]);
    let o = sphere as u32;
    t.extend([[o, o + 2, o + 1], [o, o + 1, o + 3], [o, o + 3, o + 2], [o + 1, o + 2, o + 3]]);
    let mesh = TriMesh::new(v, t).unwrap();
    let n = mesh.vertex_count();
    let f: Vec<f32> = (0..n).map(|i| if i < sphere { 0.5 } else { 1e30 }).collect();
    let mut d = vec![0.0; n];
    d[sphere] = 1.0;
    d[0] = 0.5;
    extract_in_time(&mesh, &f, &d, &ExtractParams::default(), "sphere and a tetrahedron of radius 1e30");
}

/// The paper's clusters: `junction_count` sized a vector of clusters before K-means++
/// clamped K to the candidates, so a K of 2^64 − 1 panicked (capacity overflow) and one
/// of 10^12 ran out of memory.
#[test]
fn paper_clusters_with_a_huge_junction_count_allocate_nothing() {
    let (v, t) = shapes::body_with_limb(1.0, 0.4, 2.5, 24, 12);
    let mesh = TriMesh::new(v, t).unwrap();
    let n = mesh.vertex_count();
    let f: Vec<f32> = (0..n).map(|i| 0.2 + 0.1 * (i as f32 * 0.37).sin().abs()).collect();
    for k in [usize::MAX, 1 << 40] {
        let params = ExtractParams { junction_count: Some(k), method: Method::Paper, ..ExtractParams::default() };
        extract_in_time(&mesh, &f, &f, &params, &format!("paper, junction_count {k}"));
    }
}

/// TriMesh::new: a vertex at f32::MAX (here the corner of two cubes sharing an edge)
/// passed validation, and obvhs's CWBVH build then indexed past a node's children (its
/// boxes' centres and areas overflow). Coordinates beyond ±1e15 are refused now.
#[test]
fn vertex_near_f32_max_is_refused_before_the_bvh() {
    let mut v: Vec<[f32; 3]> = (0..8u32).map(|i| [(i & 1) as f32, ((i >> 1) & 1) as f32, (i >> 2) as f32]).collect();
    v[0] = [f32::MAX, 0.0, 0.0];
    let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
    let t: Vec<[u32; 3]> = quads.iter().flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]).collect();
    let e = TriMesh::new(v.clone(), t.clone()).unwrap_err();
    assert!(matches!(e, junctura::JuncturaError::HugeCoordinate { vertex: 0, .. }), "{e}");
    assert!(e.to_string().starts_with("vertex 0 has a coordinate beyond ±1e15"), "{e}");
    // An offset of 2e38 (each box spans 1): the same refusal.
    let shifted: Vec<[f32; 3]> = v.iter().skip(1).map(|p| [p[0] + 2e38, p[1], p[2]]).collect();
    let e = TriMesh::new(shifted, vec![[0, 1, 2]]).unwrap_err();
    assert!(matches!(e, junctura::JuncturaError::HugeCoordinate { .. }), "{e}");
    // At the limit the whole pipeline runs.
    let (v, t) = shapes::icosphere(1.0, 1, [0.0; 3]);
    let big: Vec<[f32; 3]> = v.iter().map(|p| p.map(|c| c * junctura::mesh::MAX_COORDINATE)).collect();
    let mesh = TriMesh::new(big, t).unwrap();
    let _ = junctura::analysis::analyze(&mesh, &junctura::analysis::AnalyzeParams::new(), &junctura::progress::Silent);
}
