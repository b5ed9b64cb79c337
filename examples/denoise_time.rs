//! Times `mesh::denoise::denoise` on noisy icospheres of growing size: how long a large noisy
//! scan spends in the smoothing before its analysis (README, "Noise").
//!
//! `cargo run --release --example denoise_time`
#![allow(clippy::unwrap_used, clippy::expect_used, reason = "a development tool: a panic is a failure")]

use junctura::TriMesh;
use junctura::mesh::denoise::{MAX_PASSES, denoise, with_normal_noise};
use std::time::Instant;

fn main() {
    println!("{} threads", rayon::current_num_threads());
    for (subdivisions, sigma) in [(6u32, 0.01f32), (7, 0.01), (7, 0.05)] {
        let (v, t) = junctura::shapes::icosphere(1.0, subdivisions, [0.0; 3]);
        let noisy = with_normal_noise(&TriMesh::new(v, t).unwrap(), sigma, 3).unwrap();
        let t0 = Instant::now();
        let d = denoise(&noisy, MAX_PASSES, &junctura::progress::Silent).unwrap();
        println!(
            "{} vertices, σ {:.0} % of the diagonal: {} passes, {:.2} s, removed {:.4}",
            noisy.vertex_count(),
            100.0 * sigma,
            d.passes,
            t0.elapsed().as_secs_f64(),
            d.removed
        );
    }
}
