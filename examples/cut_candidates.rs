//! Writes every candidate cut of the junctura method on a PSB folder, with its classifier
//! features and its agreement with each human segmentation, one JSON line per model: the
//! input of `scripts/fit_cut_model.py` (`make fit-cuts`).
//!
//! `cargo run --release --example cut_candidates -- <psb dir> <out.jsonl> [--output-loops] [--noise S --seed N] [category ...]`
//!
//! A candidate's agreement is that of its planar section, the labels the compiled
//! classifier was fitted on (from an earlier candidate set; `make fit-cuts` fits trees from
//! them). With
//! `--output-loops` it is that of the loop `analyze` would output (the section moved onto the
//! crease), which is what the approximate F1 of a selection should be measured with.
//!
//! With `--noise S`, every mesh first gets Gaussian noise along its normals of standard
//! deviation S × its bounding-box diagonal (seed N; pick one other than the evaluation's,
//! so that the fit does not see the noise it is scored on) and is smoothed as `analyze`
//! smooths it; each line then records the noise amplitude the smoothing removed.
#![allow(clippy::unwrap_used, clippy::expect_used, reason = "a development tool: a panic is a failure")]
use junctura::TriMesh;
use junctura::eval::{ModelTruth, PointSet, Psb, resample_loop, symmetric_mean_distance};
use junctura::junction::improved::{
    BESIDE_AXES, CANDIDATE_QUANTILE, CUT_DUPLICATE, CUT_THRESHOLD, JOINT_BEND_SCORE, STEP_SCORE, candidate_cuts,
    cut_features, handle_loop, is_joint_bend, junctura_descriptor,
};
use junctura::sdf::{SdfParams, compute_shape_radius};
use std::io::Write;

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let output_loops = args.iter().any(|a| a == "--output-loops");
    args.retain(|a| a != "--output-loops");
    let [psb_dir, out, rest @ ..] = args.as_slice() else {
        eprintln!("usage: cut_candidates <psb dir> <out.jsonl> [--output-loops] [--noise S --seed N] [category ...]");
        std::process::exit(2);
    };
    let (noise, seed, categories) = match rest {
        [flag, s, seed_flag, n, categories @ ..] if flag == "--noise" && seed_flag == "--seed" => {
            (s.parse::<f32>().expect("a noise fraction"), n.parse::<u64>().expect("a seed"), categories)
        }
        _ => (0.0, 0, rest),
    };
    let psb = Psb::open(psb_dir).expect("a PSB folder");
    let mut file = std::io::BufWriter::new(std::fs::File::create(out).expect("the output file"));
    for entry in psb.select(categories).expect("known categories") {
        let model = psb.load(entry.id).unwrap();
        let truth = ModelTruth::new(&model).unwrap();
        let mut mesh = TriMesh::new(model.vertices.clone(), model.triangles.clone()).unwrap();
        let mut removed = 0.0;
        if noise > 0.0 {
            use junctura::analysis::{Denoise, analysed_mesh};
            let noisy = junctura::mesh::denoise::with_normal_noise(&mesh, noise, seed).unwrap();
            // The surface `analyze` would measure.
            let (smoothed, info) =
                analysed_mesh(&noisy, junctura::junction::Method::Junctura, Denoise::Auto, &junctura::progress::Silent)
                    .unwrap();
            removed = info.removed;
            mesh = smoothed.unwrap_or(noisy);
        }
        let f = compute_shape_radius(&mesh, &SdfParams::default()).unwrap().radius_per_vertex;
        let d = junctura_descriptor(&mesh, &f, 20).unwrap();
        let diagonal = mesh.bbox_diagonal();
        // The crease loops' edge costs, needed only to label the output loops.
        let h = if output_loops { junctura::baselines::mean_curvature(&mesh) } else { Vec::new() };
        let cuts: Vec<Vec<(PointSet, f64)>> = truth
            .segmentations
            .iter()
            .map(|s| s.cuts.iter().map(|c| (PointSet::new(c.points.clone()), c.radius())).collect())
            .collect();
        let rows: Vec<serde_json::Value> = candidate_cuts(&mesh, &f, &d, CANDIDATE_QUANTILE)
            .iter()
            .map(|c| {
                // Agreement of the planar section, or of the loop the method would output.
                let labelled = if output_loops { handle_loop(&mesh, &h, c) } else { c.ring.clone() };
                let loop_set = PointSet::new(resample_loop(&labelled.points, truth.spacing()));
                // Per segmentation: the closest cut (index, distance in cut radii), or -1.
                let (best, dr): (Vec<i64>, Vec<f64>) = cuts
                    .iter()
                    .map(|s| {
                        s.iter()
                            .enumerate()
                            .map(|(k, (set, r))| (k as i64, symmetric_mean_distance(&loop_set, set) / r))
                            .min_by(|a, b| a.1.total_cmp(&b.1))
                            .unwrap_or((-1, 1e9))
                    })
                    .unzip();
                serde_json::json!({
                    "kind": format!("{:?}", c.kind),
                    "joint_bend": is_joint_bend(c),
                    "center": c.center.to_array(),
                    "axis": c.toward_thin.to_array(),
                    "r": c.radius,
                    "x": cut_features(c, diagonal),
                    "best": best,
                    "dr": dr,
                })
            })
            .collect();
        let counts: Vec<usize> = cuts.iter().map(Vec::len).collect();
        let line = serde_json::json!({
            "id": entry.id,
            "cat": entry.category,
            "threshold": CUT_THRESHOLD,
            "duplicate": CUT_DUPLICATE,
            "beside_axes": BESIDE_AXES,
            "joint_bend_score": JOINT_BEND_SCORE,
            "step_score": STEP_SCORE,
            "labels": if output_loops { "output loops" } else { "planar sections" },
            "cuts": counts,
            "noise": noise,
            "removed": removed,
            "cands": rows,
        });
        writeln!(file, "{line}").unwrap();
        eprintln!("{} {}: {} candidates", entry.id, entry.category, rows.len());
    }
}
