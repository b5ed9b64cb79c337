//! Times the junction extraction at scale: the whole `analysis::analyze` once (its stage
//! timings), then `analysis::extract` (the re-extraction from cached fields behind the
//! Python `extract_junctions` and the add-on's threshold slider) a few times.
//!
//! ```text
//! cargo run --release --example extraction_time -- articulated 708 1414   # 1,001,114 vertices
//! cargo run --release --example extraction_time -- ../shared/psb/off/161.off
//! ```
//! The mesh is a file or the articulated shape of `scripts/bench.py` (`articulated_mesh`,
//! written again here: a body, a head and five limbs on a latitude-longitude grid of
//! `n_lat` × `n_lon` + 2 vertices). The fields of the first analysis are kept in
//! `$TMPDIR/junctura-fields-<name>.bin`, so a second run re-extracts without casting rays
//! (`--fresh` casts them again). `--repeat N` sets the re-extractions (default 3), each made
//! twice: with `analysis::extract`, which prepares the surface every time, and on the surface
//! kept by `surface::cached` (the Python API's path, the add-on's slider).
#![allow(clippy::unwrap_used, clippy::expect_used, reason = "a development tool: a panic is a failure")]

use junctura::TriMesh;
use junctura::analysis::{AnalyzeParams, Denoise, analyze, extract, extract_on};
use junctura::progress::Silent;
use junctura::surface::cached;
use std::time::Instant;

/// `scripts/bench.py`'s `articulated_mesh(n_lat, n_lon)`, in f64 then rounded to f32.
fn articulated_mesh(n_lat: usize, n_lon: usize) -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
    use std::f64::consts::PI;
    let mut dirs: Vec<[f64; 3]> = vec![[0.0, 1.0, 0.0]];
    for i in 0..n_lat {
        let theta = PI * (i + 1) as f64 / (n_lat + 1) as f64;
        for j in 0..n_lon {
            let phi = 2.0 * PI * j as f64 / n_lon as f64;
            dirs.push([theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin()]);
        }
    }
    dirs.push([0.0, -1.0, 0.0]);
    let limbs: [([f64; 3], f64, f64); 6] = [
        ([0.0, 0.0, 1.0], 0.55, 1.9),
        ([0.9, -0.1, -0.3], 0.30, 2.6),
        ([-0.9, -0.1, -0.3], 0.30, 2.6),
        ([0.35, -0.35, -0.85], 0.38, 2.4),
        ([-0.35, -0.35, -0.85], 0.38, 2.4),
        ([0.0, 0.8, -0.6], 0.22, 2.3),
    ];
    let sharp = 12.0f64;
    let v: Vec<[f32; 3]> = dirs
        .iter()
        .map(|d| {
            let mut terms = vec![1.0f64];
            for (axis, rho, length) in limbs {
                let l = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
                let c = (d[0] * axis[0] + d[1] * axis[1] + d[2] * axis[2]) / l;
                let side = rho / (1.0 - c * c).max(1e-12).sqrt();
                let tip = if c > 1e-6 { length / c.max(1e-6) } else { 0.0 };
                let r = -((-sharp * side).exp() + (-sharp * tip).exp()).ln() / sharp;
                terms.push(if c > 0.0 { r } else { 0.0 });
            }
            let top = terms.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let radius = top + terms.iter().map(|t| (sharp * (t - top)).exp()).sum::<f64>().ln() / sharp;
            d.map(|x| (x * radius) as f32)
        })
        .collect();
    let idx = |i: usize, j: usize| (1 + i * n_lon + j % n_lon) as u32;
    let mut t = Vec::with_capacity(2 * n_lat * n_lon);
    for j in 0..n_lon {
        t.push([0, idx(0, j + 1), idx(0, j)]);
    }
    for i in 0..n_lat - 1 {
        for j in 0..n_lon {
            t.push([idx(i, j), idx(i, j + 1), idx(i + 1, j)]);
        }
    }
    for i in 0..n_lat - 1 {
        for j in 0..n_lon {
            t.push([idx(i, j + 1), idx(i + 1, j + 1), idx(i + 1, j)]);
        }
    }
    let south = (v.len() - 1) as u32;
    for j in 0..n_lon {
        t.push([south, idx(n_lat - 1, j), idx(n_lat - 1, j + 1)]);
    }
    (v, t)
}

/// Little-endian f32 values.
fn write_f32(path: &std::path::Path, a: &[f32], b: &[f32]) {
    let mut bytes = Vec::with_capacity(8 * a.len() + 8);
    bytes.extend((a.len() as u64).to_le_bytes());
    for x in a.iter().chain(b) {
        bytes.extend(x.to_le_bytes());
    }
    std::fs::write(path, bytes).unwrap();
}

fn read_f32(path: &std::path::Path, n: usize) -> Option<(Vec<f32>, Vec<f32>)> {
    let bytes = std::fs::read(path).ok()?;
    let len = u64::from_le_bytes(bytes.get(..8)?.try_into().ok()?) as usize;
    if len != n || bytes.len() != 8 + 8 * n {
        return None;
    }
    let x: Vec<f32> = bytes[8..].chunks_exact(4).map(|c| f32::from_le_bytes(c.try_into().unwrap())).collect();
    Some((x[..n].to_vec(), x[n..].to_vec()))
}

/// CPU seconds (user and system, every thread) of this process so far, from
/// `/proc/self/stat` (0 where there is none): on a loaded machine a steadier measure than
/// wall time.
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let fields: Vec<&str> = stat.rsplit(')').next().unwrap_or("").split_whitespace().collect();
    let ticks = |i: usize| fields.get(i).and_then(|x| x.parse::<f64>().ok()).unwrap_or(0.0);
    // utime and stime, fields 14 and 15 of stat(5), in clock ticks of 1/100 s.
    (ticks(11) + ticks(12)) / 100.0
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let fresh = args.iter().any(|a| a == "--fresh");
    let repeat = args.iter().position(|a| a == "--repeat").map_or(3, |i| args[i + 1].parse().unwrap());
    let t0 = Instant::now();
    let (name, (v, t)) = match args.first().map(String::as_str) {
        Some("articulated") => {
            let (a, b): (usize, usize) = (args[1].parse().unwrap(), args[2].parse().unwrap());
            (format!("articulated-{a}x{b}"), articulated_mesh(a, b))
        }
        Some(path) => (
            std::path::Path::new(path).file_stem().unwrap().to_string_lossy().into_owned(),
            junctura::mesh::read_mesh(path).unwrap(),
        ),
        None => panic!("usage: extraction_time (articulated N_LAT N_LON | MESH) [--fresh] [--repeat N]"),
    };
    let mesh = TriMesh::new(v.clone(), t.clone()).unwrap();
    println!(
        "{name}: {} vertices, {} faces, read and validated in {:.3} s, {} threads",
        mesh.vertex_count(),
        mesh.face_count(),
        t0.elapsed().as_secs_f64(),
        rayon::current_num_threads()
    );
    let cache = std::env::temp_dir().join(format!("junctura-fields-{name}.bin"));
    let params = AnalyzeParams::new();
    let (f, d) = match read_f32(&cache, mesh.vertex_count()).filter(|_| !fresh) {
        Some(fields) => {
            println!("fields from {}", cache.display());
            fields
        }
        None => {
            let t0 = Instant::now();
            let a = analyze(&mesh, &params, &Silent).unwrap();
            println!("analyze {:.3} s", t0.elapsed().as_secs_f64());
            for (stage, s) in &a.timings {
                println!("  {stage:<16} {s:8.3} s");
            }
            println!("  {} junctions", a.extraction.junctions.len());
            write_f32(&cache, &a.shape_radius, &a.descriptor);
            (a.shape_radius, a.descriptor)
        }
    };
    let (mut wall, mut cpu) = (Vec::new(), Vec::new());
    for round in 0..repeat {
        let (t0, c0) = (Instant::now(), cpu_seconds());
        let (e, _, timings) = extract(&mesh, &f, &d, &params.extract, Denoise::Auto, &Silent).unwrap();
        wall.push(t0.elapsed().as_secs_f64());
        cpu.push(cpu_seconds() - c0);
        let stages: Vec<String> = timings.iter().map(|(s, x)| format!("{s} {x:.3}")).collect();
        println!(
            "extract {:.3} s ({}): {} junctions, {} labelled vertices",
            t0.elapsed().as_secs_f64(),
            stages.join(", "),
            e.junctions.len(),
            e.junction_per_vertex.iter().filter(|&&j| j >= 0).count()
        );
        if round == 0 {
            let counters: Vec<String> = e.counters.iter().map(|(k, v)| format!("{k} {v}")).collect();
            println!("  {}", counters.join(", "));
        }
    }
    let median = |x: &mut Vec<f64>| {
        x.sort_by(f64::total_cmp);
        x[x.len() / 2]
    };
    if repeat > 0 {
        println!("extract median of {repeat}: {:.4} s wall, {:.3} s cpu", median(&mut wall), median(&mut cpu));
    }
    // The Python API's path: the surface kept by `surface::cached` from the first call on.
    let (mut wall, mut cpu) = (Vec::new(), Vec::new());
    for round in 0..=repeat {
        let (t0, c0) = (Instant::now(), cpu_seconds());
        let (kept, took) = cached(v.clone(), t.clone(), params.extract.method, Denoise::Auto, &Silent).unwrap();
        let (e, _, timings) = extract_on(&kept.surface, took, &f, &d, &params.extract).unwrap();
        let stages: Vec<String> = timings.iter().map(|(s, x)| format!("{s} {x:.3}")).collect();
        println!(
            "{} {:.3} s ({}): {} junctions",
            if round == 0 { "cached surface made, extract" } else { "cached surface kept, extract" },
            t0.elapsed().as_secs_f64(),
            stages.join(", "),
            e.junctions.len()
        );
        if round > 0 {
            wall.push(t0.elapsed().as_secs_f64());
            cpu.push(cpu_seconds() - c0);
        }
    }
    if repeat > 0 {
        println!(
            "extract on the kept surface, median of {repeat}: {:.4} s wall, {:.3} s cpu (the arrays given again \
             included: copied and compared)",
            median(&mut wall),
            median(&mut cpu)
        );
    }
}
