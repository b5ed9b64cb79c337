//! Criterion benchmarks of every pipeline stage, and of the Morton vertex order.
//!
//! `cargo bench --bench stages` (about 2-3 minutes on 2 cores). Groups, one per stage, each
//! on icospheres of 2-6 subdivisions (162 to 40,962 vertices), on the built-in articulated
//! figure ([`Figure::humanoid`], grid cell 0.05: 22,004 vertices), and on the teddy (PSB 161, `../shared/psb/off/161.off`, or `$JUNCTURA_PSB`) when
//! it exists:
//! - `validate`: [`TriMesh::new`] (the input vectors are cloned outside the timing, with
//!   `iter_batched`); throughput in faces.
//! - `bvh`: [`MeshBvh::new`]; faces.
//! - `shape_radius`: [`SdfContext::compute`] with the default 30 rays, the BVH built outside
//!   the timing; throughput in **rays**, so criterion's `elem/s` is rays per second.
//! - `rays_one_thread`: the BVH traversal alone ([`MeshBvh::closest_exit`]) on the same
//!   rays, precomputed, cast sequentially on one thread (meshes under 20,000 vertices);
//!   rays.
//! - `descriptor_paper` ([`junction_descriptor`], [JASD] Eq. 2) and `descriptor_junctura`
//!   ([`junctura_descriptor`], smoothed log f); vertices.
//! - `extract_paper`, `extract_junctura`: [`extract_junctions`] from precomputed fields;
//!   vertices. On a sphere there is no junction to find, so these are the floor cost; the
//!   figure and the teddy are the realistic cases.
//! - `analyze`: the whole [`analyze`] (BVH, shape radius, descriptor, junctions); vertices.
//!
//! After the criterion groups, a plain table (not criterion: its minimum of 10 samples per
//! case would take minutes) times the Morton vertex order on a 1,022,978-vertex body with a
//! limb ([`body_with_limb`]), 4 rays per vertex, best of 3 interleaved rounds:
//! [`SdfContext::compute`] (which always walks vertices in Morton order, so only the memory
//! layout changes) on the vertices shuffled and Morton-sorted, and a copy of its per-vertex
//! loop walking the vertices in index order (generated ring-by-ring order, shuffled order)
//! or in Morton order. Set `JUNCTURA_BENCH_LARGE=0` to skip it; a criterion filter that
//! does not contain "morton" skips it too.

#![allow(missing_docs, reason = "criterion_group! generates an undocumented function")]
#![allow(
    clippy::unwrap_used,
    reason = "benchmark inputs are built-in shapes and fixed files; a failure should stop the run"
)]

use criterion::measurement::WallTime;
use criterion::{BatchSize, BenchmarkGroup, BenchmarkId, Criterion, SamplingMode, Throughput, criterion_group};
use glam::Vec3;
use junctura::TriMesh;
use junctura::analysis::{AnalyzeParams, analyze};
use junctura::bvh::MeshBvh;
use junctura::descriptor::junction_descriptor;
use junctura::junction::improved::junctura_descriptor;
use junctura::junction::{ExtractParams, Method, Rng, extract_junctions};
use junctura::mesh::read_mesh;
use junctura::progress::Silent;
use junctura::sdf::{
    ConeSamples, SdfContext, SdfParams, aggregate_lengths, hashed_angle, morton_order, orthonormal_basis,
};
use junctura::shapes::{Figure, Shape, body_with_limb, icosphere};
use rayon::prelude::*;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Neighbours of both descriptors (the API default).
const K: usize = 20;
/// Profile samples and segments of the 1M-vertex body with a limb: 999 rings of 1024
/// vertices plus the poles = 1,022,978 vertices (generated in a fraction of a second).
const LARGE_RINGS: u32 = 1000;
const LARGE_SEGMENTS: u32 = 1024;
/// `rays_one_thread` runs on the meshes below this size only (it is single-threaded).
const RAYS_MAX_VERTICES: usize = 20_000;
/// Rays per vertex in the Morton table (few, so that it takes seconds).
const MORTON_RAYS: u32 = 4;
/// Interleaved rounds of the Morton table.
const MORTON_ROUNDS: usize = 3;

/// A benchmark input: a name for the report and the mesh arrays.
struct Input {
    name: String,
    shape: Shape,
}

/// Icospheres of 2-6 subdivisions, the figure, and the teddy when the PSB folder exists.
fn inputs() -> Vec<Input> {
    let mut out: Vec<Input> =
        (2..=6).map(|s| Input { name: format!("icosphere{s}"), shape: icosphere(1.0, s, [0.0; 3]) }).collect();
    out.push(Input { name: "figure".into(), shape: Figure::humanoid(0.3, 0.0).mesh(0.05) });
    match teddy() {
        Some(shape) => out.push(Input { name: "teddy161".into(), shape }),
        None => eprintln!("stages: no PSB folder (../shared/psb or $JUNCTURA_PSB): the teddy (PSB 161) is skipped"),
    }
    out
}

/// PSB 161 from `$JUNCTURA_PSB` or `../shared/psb` beside the project.
fn teddy() -> Option<Shape> {
    let dir = std::env::var_os("JUNCTURA_PSB")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/psb"));
    let path = dir.join("off/161.off");
    if !path.exists() {
        return None;
    }
    match read_mesh(&path) {
        Ok(shape) => Some(shape),
        Err(e) => {
            eprintln!("stages: cannot read {}: {e}", path.display());
            None
        }
    }
}

/// A group with few samples and short times, so the whole run stays within minutes.
fn group<'c>(c: &'c mut Criterion, name: &str) -> BenchmarkGroup<'c, WallTime> {
    let mut g = c.benchmark_group(name);
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(100))
        .measurement_time(Duration::from_millis(400))
        .sampling_mode(SamplingMode::Flat);
    g
}

/// Per-stage groups over every input.
fn stages(c: &mut Criterion) {
    let inputs = inputs();
    let meshes: Vec<(String, TriMesh)> = inputs
        .iter()
        .map(|i| {
            let m = TriMesh::new(i.shape.0.clone(), i.shape.1.clone()).unwrap();
            eprintln!("stages: {} has {} vertices, {} faces", i.name, m.vertex_count(), m.face_count());
            (i.name.clone(), m)
        })
        .collect();
    let params = SdfParams::default();

    let mut g = group(c, "validate");
    for i in &inputs {
        g.throughput(Throughput::Elements(i.shape.1.len() as u64));
        g.bench_function(BenchmarkId::from_parameter(&i.name), |b| {
            b.iter_batched(|| i.shape.clone(), |(v, t)| TriMesh::new(v, t).unwrap(), BatchSize::LargeInput)
        });
    }
    g.finish();

    let mut g = group(c, "bvh");
    for (name, m) in &meshes {
        g.throughput(Throughput::Elements(m.face_count() as u64));
        g.bench_function(BenchmarkId::from_parameter(name), |b| b.iter(|| MeshBvh::new(m)));
    }
    g.finish();

    // Per-vertex fields computed once, outside every timing.
    let fields: Vec<(Vec<f32>, Vec<f32>, Vec<f32>)> = meshes
        .iter()
        .map(|(_, m)| {
            let f = SdfContext::new(m).compute(&params, &Silent).unwrap().radius_per_vertex;
            let paper = junction_descriptor(m.vertices(), &f, K).unwrap();
            let ours = junctura_descriptor(m, &f, K).unwrap();
            (f, paper, ours)
        })
        .collect();

    let mut g = group(c, "shape_radius");
    for (name, m) in &meshes {
        let ctx = SdfContext::new(m);
        g.throughput(Throughput::Elements(m.vertex_count() as u64 * u64::from(params.ray_count)));
        g.bench_function(BenchmarkId::from_parameter(name), |b| b.iter(|| ctx.compute(&params, &Silent).unwrap()));
    }
    g.finish();

    // The BVH traversal alone: the same rays as the shape radius, precomputed, cast one
    // after the other on one thread (no per-vertex work, no rayon).
    let mut g = group(c, "rays_one_thread");
    for (name, m) in meshes.iter().filter(|(_, m)| m.vertex_count() < RAYS_MAX_VERTICES) {
        let ctx = SdfContext::new(m);
        let rays = cone_rays(m, &params);
        let eps = params.origin_offset_rel * m.bbox_diagonal();
        g.throughput(Throughput::Elements(rays.len() as u64));
        g.bench_function(BenchmarkId::from_parameter(name), |b| {
            b.iter(|| rays.iter().filter_map(|&(p, d)| ctx.bvh().closest_exit(p, d, eps)).map(|h| h.t).sum::<f32>())
        });
    }
    g.finish();

    let mut g = group(c, "descriptor_paper");
    for ((name, m), (f, _, _)) in meshes.iter().zip(&fields) {
        g.throughput(Throughput::Elements(m.vertex_count() as u64));
        g.bench_function(BenchmarkId::from_parameter(name), |b| {
            b.iter(|| junction_descriptor(m.vertices(), f, K).unwrap())
        });
    }
    g.finish();

    let mut g = group(c, "descriptor_junctura");
    for ((name, m), (f, _, _)) in meshes.iter().zip(&fields) {
        g.throughput(Throughput::Elements(m.vertex_count() as u64));
        g.bench_function(BenchmarkId::from_parameter(name), |b| b.iter(|| junctura_descriptor(m, f, K).unwrap()));
    }
    g.finish();

    for method in [Method::Paper, Method::Junctura] {
        let mut g = group(c, &format!("extract_{}", method.name()));
        let ep = ExtractParams { method, ..ExtractParams::default() };
        for ((name, m), (f, paper, ours)) in meshes.iter().zip(&fields) {
            let d = if method == Method::Paper { paper } else { ours };
            g.throughput(Throughput::Elements(m.vertex_count() as u64));
            g.bench_function(BenchmarkId::from_parameter(name), |b| {
                b.iter(|| extract_junctions(m, f, d, &ep).unwrap())
            });
        }
        g.finish();
    }

    let mut g = group(c, "analyze");
    let ap = AnalyzeParams::new();
    for (name, m) in &meshes {
        g.throughput(Throughput::Elements(m.vertex_count() as u64));
        g.bench_function(BenchmarkId::from_parameter(name), |b| b.iter(|| analyze(m, &ap, &Silent).unwrap()));
    }
    g.finish();
}

/// (origin, direction) of every ray of the shape radius, vertex by vertex in Morton order,
/// with the fixed [`orthonormal_basis`] frame.
fn cone_rays(mesh: &TriMesh, params: &SdfParams) -> Vec<(Vec3, Vec3)> {
    let samples = ConeSamples::new(params.ray_count, params.cone_angle);
    let mut out = Vec::with_capacity(mesh.vertex_count() * samples.len());
    for v in morton_order(mesh) {
        let axis = -mesh.normal(v as usize);
        let (b1, b2) = orthonormal_basis(axis);
        let phi0 = hashed_angle(v, 0);
        for i in 0..samples.len() {
            out.push((mesh.position(v as usize), samples.direction(i, axis, b1, b2, phi0)));
        }
    }
    out
}

/// The mesh with its vertices renumbered: new vertex `i` is old vertex `order[i]`.
fn permuted(shape: &Shape, order: &[u32]) -> Shape {
    let mut new_index = vec![0u32; order.len()];
    for (new, &old) in order.iter().enumerate() {
        new_index[old as usize] = new as u32;
    }
    let v = order.iter().map(|&old| shape.0[old as usize]).collect();
    let t = shape.1.iter().map(|t| t.map(|i| new_index[i as usize])).collect();
    (v, t)
}

/// A seeded Fisher-Yates permutation of `0..n`.
fn shuffled_order(n: usize, seed: u64) -> Vec<u32> {
    let mut rng = Rng::new(seed);
    let mut order: Vec<u32> = (0..n as u32).collect();
    for i in (1..n).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        order.swap(i, j);
    }
    order
}

/// The per-vertex loop of `SdfContext::compute` (rays, outlier rule, median), walking the
/// vertices in `order`, in blocks of 4096 as `compute` does. The tangent frame is the
/// fixed [`orthonormal_basis`] instead of the mesh-following one: the rays differ, the cost
/// does not. Returns the summed diameters (so nothing is optimised away).
fn ray_loop(mesh: &TriMesh, bvh: &MeshBvh, samples: &ConeSamples, order: &[u32]) -> f64 {
    let eps = 1e-5 * mesh.bbox_diagonal();
    let params = SdfParams::default();
    order
        .chunks(4096)
        .map(|block| {
            block
                .par_iter()
                .map_init(Vec::new, |scratch: &mut Vec<(f32, f32)>, &v| {
                    let v = v as usize;
                    let axis = -mesh.normal(v);
                    let (b1, b2) = orthonormal_basis(axis);
                    let phi0 = hashed_angle(v as u32, 0);
                    let p = mesh.position(v);
                    scratch.clear();
                    for i in 0..samples.len() {
                        let d = samples.direction(i, axis, b1, b2, phi0);
                        if let Some(h) = bvh.closest_exit(p, d, eps) {
                            scratch.push((h.t, samples.theta(i)));
                        }
                    }
                    f64::from(aggregate_lengths(scratch, params.aggregate).unwrap_or(0.0))
                })
                .sum::<f64>()
        })
        .sum()
}

/// Seconds of one call of `f`.
fn seconds<T>(f: impl FnOnce() -> T) -> f64 {
    let t0 = Instant::now();
    std::hint::black_box(f());
    t0.elapsed().as_secs_f64()
}

/// Morton order against generated, shuffled and sorted vertex layouts on a ~1M-vertex mesh:
/// a plain timed table (criterion's minimum of 10 samples per case would take minutes),
/// the cases interleaved round by round so a change of machine load hits them alike.
fn morton() {
    let t0 = Instant::now();
    let generated = body_with_limb(1.0, 0.35, 3.0, LARGE_RINGS, LARGE_SEGMENTS);
    let n = generated.0.len();
    let shuffled = permuted(&generated, &shuffled_order(n, 7));
    let shuffled_mesh = TriMesh::new(shuffled.0.clone(), shuffled.1.clone()).unwrap();
    let sorted = permuted(&shuffled, &morton_order(&shuffled_mesh));
    drop(shuffled_mesh);
    let params = SdfParams { ray_count: MORTON_RAYS, ..SdfParams::default() };
    let samples = ConeSamples::new(params.ray_count, params.cone_angle);
    let meshes: Vec<(&str, TriMesh)> = [("generated", &generated), ("shuffled", &shuffled), ("sorted", &sorted)]
        .into_iter()
        .map(|(name, (v, t))| (name, TriMesh::new(v.clone(), t.clone()).unwrap()))
        .collect();
    let contexts: Vec<SdfContext> = meshes.iter().map(|(_, m)| SdfContext::new(m)).collect();
    let orders: Vec<Vec<u32>> = meshes.iter().map(|(_, m)| morton_order(m)).collect();
    let index: Vec<u32> = (0..n as u32).collect();
    eprintln!(
        "\nmorton_order: body with a limb, {n} vertices, {} faces, {MORTON_RAYS} rays per vertex, {} rayon threads (set up in {:.1} s)",
        generated.1.len(),
        rayon::current_num_threads(),
        t0.elapsed().as_secs_f64()
    );
    // (label, mesh, how): how 0 = SdfContext::compute, 1 = loop in index order, 2 = loop in Morton order.
    let cases: [(&str, usize, u8); 5] = [
        ("compute, shuffled layout", 1, 0),
        ("compute, Morton-sorted layout", 2, 0),
        ("loop in index order, generated layout", 0, 1),
        ("loop in index order, shuffled layout", 1, 1),
        ("loop in Morton order, shuffled layout", 1, 2),
    ];
    let mut times = vec![Vec::new(); cases.len()];
    for _ in 0..MORTON_ROUNDS {
        for (c, &(_, m, how)) in cases.iter().enumerate() {
            let (mesh, ctx) = (&meshes[m].1, &contexts[m]);
            times[c].push(match how {
                0 => seconds(|| ctx.compute(&params, &Silent).unwrap()),
                1 => seconds(|| ray_loop(mesh, ctx.bvh(), &samples, &index)),
                _ => seconds(|| ray_loop(mesh, ctx.bvh(), &samples, &orders[m])),
            });
        }
    }
    let best: Vec<f64> = times.iter().map(|t| t.iter().copied().fold(f64::INFINITY, f64::min)).collect();
    let rays = (n as u64 * u64::from(MORTON_RAYS)) as f64;
    eprintln!("{:<40} {:>9} {:>9} {:>8}", "case (best of rounds)", "seconds", "Mrays/s", "ratio");
    for (c, &(label, _, how)) in cases.iter().enumerate() {
        // Ratio to the reference of its kind: compute vs Morton-sorted compute, loops vs the
        // Morton-order loop.
        let reference = if how == 0 { best[1] } else { best[4] };
        eprintln!("{label:<40} {:>9.3} {:>9.2} {:>8.2}", best[c], rays / best[c] / 1e6, best[c] / reference);
    }
    eprintln!(
        "Morton order effect: index-order loop on the shuffled layout / Morton-order loop = {:.2}x\n",
        best[3] / best[4]
    );
}

/// Whether the plain Morton table should run: not with `--list`, not with
/// `JUNCTURA_BENCH_LARGE=0`, and only when the filter (if any) mentions "morton".
fn morton_selected() -> bool {
    if std::env::var("JUNCTURA_BENCH_LARGE").is_ok_and(|v| v == "0") {
        eprintln!("stages: JUNCTURA_BENCH_LARGE=0: the 1M-vertex morton_order table is skipped");
        return false;
    }
    let args: Vec<String> = std::env::args().skip(1).collect();
    // `cargo bench` passes --bench; `cargo test --all-targets` runs this binary without it
    // (a smoke test), where the 1M-vertex table would only cost time.
    if args.iter().any(|a| a == "--list") || !args.iter().any(|a| a == "--bench") {
        return false;
    }
    let filters: Vec<&String> = args.iter().filter(|a| !a.starts_with('-')).collect();
    filters.is_empty() || filters.iter().any(|f| f.contains("morton"))
}

criterion_group!(benches, stages);

fn main() {
    benches();
    if morton_selected() {
        morton();
    }
    Criterion::default().configure_from_args().final_summary();
}
