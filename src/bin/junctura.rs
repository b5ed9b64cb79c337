//! The `junctura` command line: batch analysis of mesh files and the PSB evaluation.

use clap::{Parser, Subcommand};
use junctura::analysis::{AnalyzeParams, Denoise, DescriptorKind, analyze as analyze_mesh};
use junctura::batch::junctions_json;
use junctura::eval::{
    FIND_DISTANCE_REL, InvarianceTable, JunctionRigScore, LoopsFile, MERGE_DISTANCE_REL, ModelLoops, ModelTruth, Psb,
    Rig, SkeletonScore, Table, Variant, human_agreement, model_invariance, rigged_characters, score_loops_file,
};
use junctura::junction::{CutModel, ExtractParams, Method};
use junctura::mesh::denoise::{NOISE_SEED, with_normal_noise};
use junctura::mesh::read_mesh;
use junctura::progress_bar::{StageBar, counter};
use junctura::sdf::{Aggregate, Sample, SdfParams};
use junctura::{JuncturaError, TriMesh, progress::Silent};
use serde_json::json;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// `println!` that ends the process quietly (status 0) when stdout is a closed pipe, as in
/// `junctura evaluate ... | head`, where `println!` would panic.
macro_rules! out {
    () => { print_line(format_args!("")) };
    ($($arg:tt)*) => { print_line(format_args!($($arg)*)) };
}

fn print_line(args: std::fmt::Arguments<'_>) {
    use std::io::Write;
    let mut stdout = std::io::stdout().lock();
    if let Err(e) = stdout.write_fmt(args).and_then(|()| stdout.write_all(b"\n")) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("junctura: error: cannot write to standard output: {e}");
        std::process::exit(1);
    }
}

#[derive(Parser)]
#[command(name = "junctura", version, about = "Junction-aware shape descriptor for articulated meshes")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(clap::Args, Clone)]
struct AnalysisArgs {
    /// Rays per vertex.
    #[arg(long, default_value_t = 30)]
    ray_count: u32,
    /// Full cone opening in degrees.
    #[arg(long, default_value_t = 120.0)]
    cone_angle: f32,
    /// "median" or "weighted_mean".
    #[arg(long, default_value = "median")]
    aggregate: String,
    /// Neighbours of the junction descriptor.
    #[arg(long, default_value_t = 20)]
    k_neighbors: usize,
    /// Seed of the rays' rotation per vertex: another seed, another sample of the cone
    /// (the spread of scores over seeds is the ray noise's share).
    #[arg(long, default_value_t = 0)]
    ray_seed: u32,
    /// Which vertices cast rays: "auto" (a subset above 50,000 vertices, the rest
    /// interpolated along the surface), "all" or "sparse" (always the subset).
    #[arg(long, default_value = "auto")]
    sample: String,
}

impl AnalysisArgs {
    /// The library's defaults (the built-in demo's settings).
    fn library_defaults() -> Self {
        let s = SdfParams::default();
        AnalysisArgs {
            ray_count: s.ray_count,
            cone_angle: s.cone_angle,
            aggregate: s.aggregate.name().into(),
            k_neighbors: AnalyzeParams::new().k_neighbors,
            ray_seed: s.ray_seed,
            sample: s.sample.name().into(),
        }
    }

    /// The shape-radius parameters these flags ask for, checked.
    fn sdf_params(&self) -> Result<SdfParams, JuncturaError> {
        let params = SdfParams {
            ray_count: self.ray_count,
            cone_angle: self.cone_angle,
            aggregate: self.aggregate.parse::<Aggregate>()?,
            ray_seed: self.ray_seed,
            sample: self.sample.parse::<Sample>()?,
            ..SdfParams::default()
        };
        params.validate()?;
        Ok(params)
    }
}

#[derive(Subcommand)]
enum Command {
    /// Analyse one mesh (OFF, OBJ, PLY): print a summary, optionally write per-vertex arrays.
    Analyze {
        /// The mesh file.
        mesh: PathBuf,
        /// Write the summary and the per-vertex arrays as JSON to this file.
        #[arg(long)]
        json: Option<PathBuf>,
        #[command(flatten)]
        args: AnalysisArgs,
    },
    /// Run `analyze` on every model of a PSB-like folder and score the loops (EVALUATION.md).
    Evaluate {
        /// The folder (models.tsv, off/, seg/), e.g. ../shared/psb.
        #[arg(long)]
        psb: PathBuf,
        /// Categories to run (all when omitted), e.g. --categories Teddy Ant.
        #[arg(long, num_args = 1..)]
        categories: Vec<String>,
        /// The field to extract from: junction, shape_radius, mean_curvature, saliency, random.
        #[arg(long, default_value = "junction")]
        descriptor: String,
        /// The extraction method: junctura or paper.
        #[arg(long, default_value = "junctura")]
        method: String,
        /// Gaussian noise along vertex normals, standard deviation as a fraction of the
        /// bounding-box diagonal (0.01 = 1 %), fixed seed (see --noise-seed).
        #[arg(long, default_value_t = 0.0)]
        noise: f32,
        /// The seed of that noise (another seed is another noisy copy of every model).
        #[arg(long, default_value_t = NOISE_SEED)]
        noise_seed: u64,
        /// Also print the human-agreement table.
        #[arg(long)]
        human: bool,
        /// Write the loops (EVALUATION.md's loops.json format).
        #[arg(long)]
        loops_json: Option<PathBuf>,
        /// Write the category table as JSON.
        #[arg(long)]
        json: Option<PathBuf>,
        /// Candidate quantile of the descriptor.
        #[arg(long, default_value_t = 0.5)]
        threshold_quantile: f32,
        /// Never smooth rough (noisy) meshes first (`method junctura` does by default).
        #[arg(long)]
        no_denoise: bool,
        /// Models to run, by id (all of --categories when omitted), e.g. --models 1 21 281:
        /// a cross-validation fold's held-out models.
        #[arg(long, num_args = 1..)]
        models: Vec<u32>,
        /// Score `method junctura`'s candidate cuts with this classifier instead of the
        /// compiled one: the JSON of `scripts/fit_cut_model.py --json` (a cross-validation
        /// fold's trees, `make cross-validate`).
        #[arg(long, value_name = "FILE.json")]
        cut_model: Option<PathBuf>,
        #[command(flatten)]
        args: AnalysisArgs,
    },
    /// Analyse and rig many meshes (OFF, OBJ, PLY files, or folders searched for them; glTF,
    /// GLB, FBX and .blend files too with --blender): one
    /// result file per mesh in OUT (`<name>.junctura.json`, or `.npz` with the per-vertex
    /// arrays), `summary.json` and `summary.csv`. Finished results are skipped unless
    /// `--force`; a mesh that fails is recorded and the batch goes on; a progress bar with
    /// ETA shows on a terminal.
    Batch {
        /// Mesh files and folders.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// Threads; meshes are analysed side by side on them, and each analysis splits its
        /// own work across them too. 0 (the default): one per core.
        #[arg(long, default_value_t = 0)]
        workers: usize,
        /// "json" or "npz".
        #[arg(long, default_value = "json")]
        format: String,
        /// Analyse again meshes whose result is there.
        #[arg(long)]
        force: bool,
        /// Also read glTF, GLB, FBX and .blend files (and find them in folders) through
        /// Blender: each is imported, its meshes joined in world space and triangulated.
        #[arg(long)]
        blender: bool,
        /// The Blender of --blender (implies it): a `blender` executable, or a Python that
        /// can import bpy. Default: `blender` on PATH, else a python3 on PATH with bpy.
        #[arg(long, value_name = "PROGRAM")]
        blender_program: Option<PathBuf>,
        #[command(flatten)]
        args: AnalysisArgs,
    },
    /// Rig one mesh (OFF, OBJ, PLY): junctions, parts, a skeleton and skin weights, written
    /// in RigNet's text format (`joints NAME x y z`, `root NAME`, `hier PARENT CHILD`,
    /// `skin VERTEX JOINT w ...`, a bone's weights under its head joint).
    Rig {
        /// The mesh file.
        mesh: PathBuf,
        /// The rig file to write.
        #[arg(long)]
        out: PathBuf,
        /// The part the skeleton's root is in (-1: the central part).
        #[arg(long, default_value_t = -1, allow_negative_numbers = true)]
        root_part: i64,
        #[command(flatten)]
        args: AnalysisArgs,
    },
    /// Run `analyze` on every character of a folder of artist rigs in RigNet's format
    /// (`<id>_ori.obj` with `<id>_ori_rig.txt`, e.g. ../shared/rigged) and score the junction
    /// centres against the artist's attachment joints (shoulders, hips, neck, finger bases).
    EvaluateRig {
        /// The folder.
        #[arg(long)]
        rigs: PathBuf,
        /// Write the per-character scores as JSON, with the predicted and the (merged) artist joints.
        #[arg(long)]
        json: Option<PathBuf>,
        #[command(flatten)]
        args: AnalysisArgs,
    },
    /// Remesh, rescale and perturbation invariance on a PSB-like folder: every model
    /// analysed as it is and as variants of the same shape (subdivided once, decimated to
    /// half its faces, scaled by 1e-3 and 1e3, perturbed by 1e-6 of the diagonal); each
    /// variant's loops scored against the original's loops taken as cuts (EVALUATION.md's
    /// matching), F1 per category and variant, and the models whose junction count changed.
    EvaluateInvariance {
        /// The folder (models.tsv, off/), e.g. ../shared/psb.
        #[arg(long)]
        psb: PathBuf,
        /// Categories to run (all when omitted), e.g. --categories Teddy Ant.
        #[arg(long, num_args = 1..)]
        categories: Vec<String>,
        /// Model ids to run (all of the categories when omitted), e.g. --models 1 81 161.
        #[arg(long, num_args = 1..)]
        models: Vec<u32>,
        /// Variants: subdivided, subdivided-N (N in 1..=4), decimated, scaled-F (F > 0),
        /// perturbed.
        #[arg(long, num_args = 1.., default_values_t = Variant::DEFAULT.map(|v| v.to_string()))]
        variants: Vec<String>,
        /// Write the table and the per-model scores as JSON.
        #[arg(long)]
        json: Option<PathBuf>,
        #[command(flatten)]
        args: AnalysisArgs,
    },
    /// Score an existing loops.json against a PSB-like folder.
    Score {
        /// The loops file.
        loops: PathBuf,
        /// The folder.
        #[arg(long)]
        psb: PathBuf,
        /// Categories (all when omitted).
        #[arg(long, num_args = 1..)]
        categories: Vec<String>,
        /// Write the category table as JSON.
        #[arg(long)]
        json: Option<PathBuf>,
    },
    /// Analyse the built-in articulated figure and write the result into a folder.
    Demo {
        /// Output folder.
        #[arg(long, default_value = "demo")]
        out: PathBuf,
    },
}

struct Report {
    summary: serde_json::Value,
    junctions: serde_json::Value,
    arrays: serde_json::Value,
}

fn stats(x: &[f32]) -> serde_json::Value {
    let mut s = x.to_vec();
    s.sort_by(f32::total_cmp);
    let q = |p: f32| s[((s.len() - 1) as f32 * p).round() as usize];
    let mean = s.iter().map(|&v| f64::from(v)).sum::<f64>() / s.len() as f64;
    json!({"min": q(0.0), "p05": q(0.05), "median": q(0.5), "p95": q(0.95), "max": q(1.0), "mean": mean})
}

/// `analyze` and `demo`: the whole analysis of one mesh (shape radius, descriptor,
/// junctions), with a progress bar on a terminal.
fn analyze(
    name: &str,
    v: Vec<[f32; 3]>,
    t: Vec<[u32; 3]>,
    a: &AnalysisArgs,
    t_read: f64,
) -> Result<Report, JuncturaError> {
    let params = AnalyzeParams { sdf: a.sdf_params()?, k_neighbors: a.k_neighbors, ..AnalyzeParams::new() };
    let t0 = Instant::now();
    let mesh = TriMesh::new(v, t)?;
    let t_validate = t0.elapsed().as_secs_f64();
    let bar = StageBar::new();
    let result = analyze_mesh(&mesh, &params, &bar);
    bar.finish();
    let r = result?;
    let mut seconds = serde_json::Map::new();
    seconds.insert("read".into(), json!(t_read));
    seconds.insert("validate".into(), json!(t_validate));
    for (stage, s) in &r.timings {
        seconds.insert((*stage).to_string(), json!(s));
    }
    let t_rays = r.timings.iter().find(|(k, _)| *k == "shape_radius").map_or(0.0, |(_, s)| *s);
    let d = mesh.diagnostics();
    let counters: serde_json::Map<String, serde_json::Value> =
        r.extraction.counters.iter().map(|(k, v)| ((*k).to_string(), json!(v))).collect();
    let summary = json!({
        "mesh": name,
        "vertices": d.vertex_count,
        "faces": d.face_count,
        "diagnostics": d,
        "welded_vertices": r.welded_vertices,
        "filled_vertices": r.filled_vertices,
        "rays": r.rays.0,
        "rays_missed": r.rays.1,
        "sampled_vertices": r.sampled_vertices,
        "rays_per_second": if t_rays > 0.0 { r.rays.0 as f64 / t_rays } else { 0.0 },
        "seconds": seconds,
        "shape_radius": stats(&r.shape_radius),
        "descriptor": stats(&r.descriptor),
        "extraction": counters,
    });
    let junctions = json!(junctions_json(&r.extraction, None));
    let arrays = json!({
        "shape_radius": r.shape_radius,
        "descriptor": r.descriptor,
        "junction_per_vertex": r.extraction.junction_per_vertex,
    });
    Ok(Report { summary, junctions, arrays })
}

fn print_summary(s: &serde_json::Value) {
    out!("{}: {} vertices, {} faces", s["mesh"].as_str().unwrap_or("?"), s["vertices"], s["faces"]);
    let d = &s["diagnostics"];
    out!(
        "  mesh: {} components, {} flipped, {} boundary edges, {} non-manifold edges, {} degenerate faces; {} vertices welded",
        d["components"],
        d["flipped_components"],
        d["boundary_edges"],
        d["non_manifold_edges"],
        d["degenerate_faces"],
        s["welded_vertices"]
    );
    let t = &s["seconds"];
    let sec = |k: &str| t[k].as_f64().unwrap_or(0.0);
    out!(
        "  seconds: read {:.3}, validate {:.3}, BVH {:.3}, shape radius {:.3} ({:.2} M rays/s), descriptor {:.3}, junctions {:.3}",
        sec("read"),
        sec("validate"),
        sec("bvh"),
        sec("shape_radius"),
        s["rays_per_second"].as_f64().unwrap_or(0.0) / 1e6,
        sec("descriptor"),
        sec("junctions")
    );
    out!("  filled vertices: {}, rays missed: {} of {}", s["filled_vertices"], s["rays_missed"], s["rays"]);
    for key in ["shape_radius", "descriptor"] {
        let x = &s[key];
        out!(
            "  {key}: min {:.5} median {:.5} p95 {:.5} max {:.5}",
            x["min"].as_f64().unwrap_or(0.0),
            x["median"].as_f64().unwrap_or(0.0),
            x["p95"].as_f64().unwrap_or(0.0),
            x["max"].as_f64().unwrap_or(0.0)
        );
    }
}

/// One line per junction: where its joint is, how wide its loop is, how many vertices it weights.
fn print_junctions(junctions: &serde_json::Value) {
    let list = junctions.as_array().map_or(&[][..], Vec::as_slice);
    out!("  junctions: {}", list.len());
    for j in list {
        let c: Vec<f64> =
            j["center"].as_array().map_or_else(Vec::new, |c| c.iter().filter_map(serde_json::Value::as_f64).collect());
        let [x, y, z] = [0, 1, 2].map(|i| c.get(i).copied().unwrap_or(f64::NAN));
        out!(
            "    {:>2}: joint ({x:.4}, {y:.4}, {z:.4}), loop radius {:.4}, {} loop points, {} vertices, score {:.4}",
            j["index"],
            j["radius"].as_f64().unwrap_or(f64::NAN),
            j["loop"].as_array().map_or(0, Vec::len),
            j["vertices"].as_array().map_or(0, Vec::len),
            j["score"].as_f64().unwrap_or(f64::NAN)
        );
    }
}

/// `evaluate --cut-model`: the classifier of a JSON file, kept for the whole run.
fn read_cut_model(path: &std::path::Path) -> Result<(PathBuf, &'static CutModel), JuncturaError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| JuncturaError::Io { path: path.display().to_string(), reason: e.to_string() })?;
    let model = CutModel::from_json(&text)?;
    Ok((path.to_owned(), Box::leak(Box::new(model))))
}

fn write_json(path: &PathBuf, value: &serde_json::Value) -> Result<(), JuncturaError> {
    let io = |e: std::io::Error| JuncturaError::Io { path: path.display().to_string(), reason: e.to_string() };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    std::fs::write(path, serde_json::to_vec(value).unwrap_or_default()).map_err(io)
}

fn run(cli: Cli) -> Result<(), JuncturaError> {
    match cli.command {
        Command::Analyze { mesh, json, args } => {
            let t0 = Instant::now();
            let (v, t) = read_mesh(&mesh)?;
            let r = analyze(&mesh.display().to_string(), v, t, &args, t0.elapsed().as_secs_f64())?;
            print_summary(&r.summary);
            print_junctions(&r.junctions);
            if let Some(path) = json {
                write_json(&path, &json!({"summary": r.summary, "junctions": r.junctions, "per_vertex": r.arrays}))?;
                out!("wrote {}", path.display());
            }
        }
        Command::Evaluate {
            psb,
            categories,
            descriptor,
            method,
            noise,
            noise_seed,
            human,
            loops_json,
            json,
            threshold_quantile,
            no_denoise,
            models,
            cut_model,
            args,
        } => {
            let cut_model = cut_model.as_deref().map(read_cut_model).transpose()?;
            evaluate(
                &psb,
                &categories,
                &descriptor,
                &method,
                noise,
                noise_seed,
                human,
                loops_json,
                json,
                threshold_quantile,
                Denoise::from(!no_denoise),
                &models,
                cut_model,
                &args,
            )?;
        }
        Command::EvaluateRig { rigs, json, args } => evaluate_rig(&rigs, json, &args)?,
        Command::EvaluateInvariance { psb, categories, models, variants, json, args } => {
            evaluate_invariance(&psb, &categories, &models, &variants, json, &args)?;
        }
        Command::Rig { mesh, out, root_part, args } => rig(&mesh, &out, root_part, &args)?,
        Command::Batch { inputs, out, workers, format, force, blender, blender_program, args } => {
            let blender = if blender || blender_program.is_some() {
                Some(junctura::blender::Blender::find(blender_program.as_deref())?)
            } else {
                None
            };
            batch(&inputs, &out, workers, &format, force, blender.as_ref(), &args)?;
        }
        Command::Score { loops, psb, categories, json } => {
            let psb = Psb::open(&psb)?;
            let file = LoopsFile::read(&loops)?;
            let table = score_loops_file(&psb, &file, &categories)?;
            out!("{table}");
            if let Some(path) = json {
                write_json(&path, &serde_json::to_value(&table).unwrap_or_default())?;
                out!("wrote {}", path.display());
            }
        }
        Command::Demo { out } => {
            let (v, t) = junctura::shapes::Figure::humanoid(0.3, 0.0).mesh(0.03);
            let args = AnalysisArgs::library_defaults();
            let r = analyze("built-in humanoid figure", v, t, &args, 0.0)?;
            print_summary(&r.summary);
            print_junctions(&r.junctions);
            let path = out.join("junctura_demo.json");
            write_json(&path, &json!({"summary": r.summary, "junctions": r.junctions, "per_vertex": r.arrays}))?;
            out!("wrote {}", path.display());
        }
    }
    Ok(())
}

#[allow(clippy::too_many_arguments, reason = "one per CLI flag")]
fn evaluate(
    psb_dir: &PathBuf,
    categories: &[String],
    descriptor: &str,
    method: &str,
    noise: f32,
    noise_seed: u64,
    human: bool,
    loops_json: Option<PathBuf>,
    json_out: Option<PathBuf>,
    threshold_quantile: f32,
    denoise: Denoise,
    model_ids: &[u32],
    cut_model: Option<(PathBuf, &'static CutModel)>,
    a: &AnalysisArgs,
) -> Result<(), JuncturaError> {
    let psb = Psb::open(psb_dir)?;
    if let Some(id) = model_ids.iter().find(|id| psb.category_of(**id).is_none()) {
        return Err(JuncturaError::invalid("models", id, "model ids listed in models.tsv"));
    }
    let compiled = CutModel::compiled();
    let params = AnalyzeParams {
        sdf: a.sdf_params()?,
        k_neighbors: a.k_neighbors,
        descriptor: descriptor.parse::<DescriptorKind>()?,
        extract: ExtractParams {
            threshold_quantile,
            method: method.parse::<Method>()?,
            cut_model: cut_model.as_ref().map_or(compiled, |m| m.1),
            ..ExtractParams::default()
        },
        denoise,
    };
    if !(0.0..1.0).contains(&noise) {
        return Err(JuncturaError::invalid("noise", noise, "a fraction of the diagonal in [0, 1)"));
    }
    let mut models = BTreeMap::new();
    let mut scores = Vec::new();
    let mut entries = psb.select(categories)?;
    if !model_ids.is_empty() {
        entries.retain(|e| model_ids.contains(&e.id));
    }
    let bar = counter(entries.len());
    for entry in entries {
        let model = psb.load(entry.id)?;
        let truth = ModelTruth::new(&model)?;
        let mut mesh = TriMesh::new(model.vertices.clone(), model.triangles.clone())?;
        if noise > 0.0 {
            // [JASD] §4.2's perturbation, with a fixed seed (the evaluation's by default).
            mesh = with_normal_noise(&mesh, noise, noise_seed)?;
        }
        // The seconds are `analyze`'s.
        let t0 = Instant::now();
        let result = analyze_mesh(&mesh, &params, &Silent)?;
        let seconds = t0.elapsed().as_secs_f64();
        let passes = result.denoise.passes;
        let loops: Vec<Vec<[f32; 3]>> = result.extraction.junctions.into_iter().map(|j| j.loop_points).collect();
        let score = truth.score_loops(&loops, seconds)?;
        let smoothed = if passes > 0 {
            format!("  smoothed {passes} passes (moved {:.1} % of the diagonal)", 100.0 * result.denoise.removed)
        } else {
            String::new()
        };
        bar.suspend(|| {
            eprintln!(
                "{:>4} {:<10} loops {:>2}  cuts {:>5.1}  matched {:>5.1}  {:.2}s{smoothed}",
                entry.id,
                entry.category,
                loops.len(),
                score.cuts,
                score.matched,
                seconds
            );
        });
        bar.set_message(format!("{} {}", entry.id, entry.category));
        bar.inc(1);
        scores.push(score);
        models.insert(entry.id, ModelLoops { loops, seconds });
    }
    bar.finish_and_clear();
    let table = Table::from_models(&scores, &psb.categories());
    let noise_seed_shown =
        if noise > 0.0 && noise_seed != NOISE_SEED { format!(" noise_seed={noise_seed}") } else { String::new() };
    let cut_model_shown = match &cut_model {
        Some((path, m)) => format!(" cut_model={} ({} trees)", path.display(), m.trees()),
        None => String::new(),
    };
    out!(
        "descriptor={descriptor} method={method} noise={noise}{noise_seed_shown}{cut_model_shown} ray_count={} ray_seed={} k_neighbors={}",
        a.ray_count,
        a.ray_seed,
        a.k_neighbors
    );
    out!("{table}");
    if human {
        out!("human agreement:");
        out!("{}", human_agreement(&psb, categories)?);
    }
    if let Some(path) = loops_json {
        let mut p = serde_json::Map::new();
        p.insert("descriptor".into(), json!(descriptor));
        p.insert("noise".into(), json!(noise));
        p.insert("noise_seed".into(), json!(noise_seed));
        p.insert("ray_count".into(), json!(a.ray_count));
        p.insert("ray_seed".into(), json!(a.ray_seed));
        p.insert("cone_angle".into(), json!(a.cone_angle));
        p.insert("aggregate".into(), json!(a.aggregate));
        p.insert("k_neighbors".into(), json!(a.k_neighbors));
        p.insert("threshold_quantile".into(), json!(threshold_quantile));
        p.insert("denoise".into(), json!(denoise == Denoise::Auto));
        if let Some((path, _)) = &cut_model {
            p.insert("cut_model".into(), json!(path.display().to_string()));
        }
        let file = LoopsFile { method: method.to_owned(), params: p, models };
        file.write(&path)?;
        out!("wrote {}", path.display());
    }
    if let Some(path) = json_out {
        write_json(&path, &serde_json::to_value(&table).unwrap_or_default())?;
        out!("wrote {}", path.display());
    }
    Ok(())
}

/// `batch`: many meshes, one result each, a summary; resumable.
fn batch(
    inputs: &[PathBuf],
    out: &std::path::Path,
    workers: usize,
    format: &str,
    force: bool,
    blender: Option<&junctura::blender::Blender>,
    a: &AnalysisArgs,
) -> Result<(), JuncturaError> {
    use junctura::batch::{Format, Outcome, plan_with, run_item_with, write_summary};
    use rayon::prelude::*;
    let format: Format = format.parse()?;
    let workers = if workers == 0 { std::thread::available_parallelism().map_or(1, usize::from) } else { workers };
    let params = AnalyzeParams { sdf: a.sdf_params()?, k_neighbors: a.k_neighbors, ..AnalyzeParams::new() };
    let items = plan_with(inputs, out, format, blender.is_some())?;
    let bar = counter(items.len());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(workers)
        .build()
        .map_err(|e| JuncturaError::invalid("workers", workers, &format!("a thread count the system allows ({e})")))?;
    let t0 = Instant::now();
    let outcomes: Vec<Outcome> = pool.install(|| {
        items
            .par_iter()
            .map(|item| {
                let o = run_item_with(item, &params, format, force, blender);
                if let Some(name) = item.input.file_name() {
                    bar.set_message(name.to_string_lossy().into_owned());
                }
                bar.inc(1);
                o
            })
            .collect()
    });
    bar.finish_and_clear();
    let rows: Vec<_> = items.into_iter().zip(outcomes).collect();
    write_summary(out, &rows)?;
    let count = |f: fn(&Outcome) -> bool| rows.iter().filter(|(_, o)| f(o)).count();
    let (done, skipped, failed) = (
        count(|o| matches!(o, Outcome::Done { .. })),
        count(|o| matches!(o, Outcome::Skipped)),
        count(|o| matches!(o, Outcome::Failed(_))),
    );
    let seconds = t0.elapsed().as_secs_f64();
    out!(
        "{} meshes: {done} analysed, {skipped} skipped (already there), {failed} failed, in {seconds:.1} s ({:.1} meshes per minute)",
        rows.len(),
        if seconds > 0.0 { 60.0 * done as f64 / seconds } else { 0.0 }
    );
    for (item, o) in &rows {
        if let Outcome::Failed(e) = o {
            out!("  failed: {}: {e}", item.input.display());
        }
    }
    out!("wrote {}", out.join("summary.json").display());
    Ok(())
}

/// `rig`: junctions, parts, skeleton and skin of one mesh, in RigNet's format.
fn rig(path: &std::path::Path, out: &std::path::Path, root_part: i64, a: &AnalysisArgs) -> Result<(), JuncturaError> {
    let root = match root_part {
        -1 => None,
        r if r >= 0 => Some(r as usize),
        r => return Err(JuncturaError::invalid("root-part", r, "a part index >= 0, or -1 for the central part")),
    };
    let params = AnalyzeParams { sdf: a.sdf_params()?, k_neighbors: a.k_neighbors, ..AnalyzeParams::new() };
    let (v, t) = read_mesh(path)?;
    let mesh = TriMesh::new(v, t)?;
    let t0 = Instant::now();
    let result = analyze_mesh(&mesh, &params, &Silent)?;
    let t_analyze = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let built = junctura::rig::build_rig(&mesh, &result.extraction, &result.shape_radius, root)?;
    let t_rig = t0.elapsed().as_secs_f64();
    let text = built.to_rignet().to_text();
    let io = |e: std::io::Error| JuncturaError::Io { path: out.display().to_string(), reason: e.to_string() };
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    // Written beside the target, then renamed: an interrupted run leaves no half a file.
    let tmp = out.with_extension("txt.partial");
    std::fs::write(&tmp, text).map_err(io)?;
    std::fs::rename(&tmp, out).map_err(io)?;
    let sk = &built.skeleton;
    out!(
        "{}: {} junctions, {} parts (root part {}), {} joints, {} bones; analyze {t_analyze:.2} s, rig {t_rig:.2} s",
        path.display(),
        result.extraction.junctions.len(),
        built.parts.len(),
        sk.root_part,
        sk.joints.len(),
        sk.bones.len()
    );
    out!("wrote {}", out.display());
    Ok(())
}

/// The kind of a skeleton joint by its name ([`junctura::rig::Skeleton::names`]).
fn joint_kind(name: &str) -> &'static str {
    if name.ends_with("_tip") {
        "tip"
    } else if name.contains("_bend") {
        "bend"
    } else if name.starts_with("contact_") {
        "contact"
    } else if name.starts_with("joint_") {
        "junction"
    } else {
        "torso"
    }
}

/// `evaluate-rig`: junction centres against the attachment joints of artist rigs.
fn evaluate_rig(dir: &std::path::Path, json_out: Option<PathBuf>, a: &AnalysisArgs) -> Result<(), JuncturaError> {
    let params = AnalyzeParams { sdf: a.sdf_params()?, k_neighbors: a.k_neighbors, ..AnalyzeParams::new() };
    let mut rows = Vec::new();
    let mut skeleton_rows: Vec<(String, SkeletonScore, f64)> = Vec::new();
    let (mut found, mut attachments, mut near, mut centres) = (0, 0, 0, 0);
    // Per kind of predicted joint: (near an artist joint, all).
    let mut kinds: std::collections::BTreeMap<&'static str, (usize, usize)> = Default::default();
    out!(
        "{:<8} {:>6} {:>5} {:>9} {:>11} {:>11} {:>7}",
        "id",
        "verts",
        "parts",
        "junctions",
        "attachments",
        "near joint",
        "seconds"
    );
    for (id, mesh_path, rig_path) in rigged_characters(dir)? {
        let (v, t) = read_mesh(&mesh_path)?;
        let rig = Rig::read(&rig_path)?;
        let mesh = TriMesh::new(v, t)?;
        let t0 = Instant::now();
        let result = analyze_mesh(&mesh, &params, &Silent)?;
        let seconds = t0.elapsed().as_secs_f64();
        let c: Vec<glam::Vec3> = result.extraction.junctions.iter().map(|j| j.center).collect();
        let s = JunctionRigScore::new(&rig, &c, mesh.bbox_diagonal());
        let t1 = Instant::now();
        let built = junctura::rig::build_rig(&mesh, &result.extraction, &result.shape_radius, None)?;
        let rig_seconds = t1.elapsed().as_secs_f64();
        let sk = &built.skeleton;
        let parents: Vec<Option<usize>> = sk.parent.iter().map(|&p| usize::try_from(p).ok()).collect();
        let k = SkeletonScore::new(&rig, &sk.joints, &parents, mesh.bbox_diagonal());
        let merged = rig.merged(MERGE_DISTANCE_REL * mesh.bbox_diagonal());
        for (name, &near) in sk.names.iter().zip(&k.predicted_near) {
            let e = kinds.entry(joint_kind(name)).or_insert((0, 0));
            *e = (e.0 + usize::from(near), e.1 + 1);
        }
        skeleton_rows.push((id.clone(), k.clone(), seconds + rig_seconds));
        out!(
            "{id:<8} {:>6} {:>5} {:>9} {:>7}/{:<3} {:>7}/{:<3} {seconds:>7.2}",
            mesh.vertex_count(),
            mesh.diagnostics().components,
            s.centres,
            s.attachments_found,
            s.attachments,
            s.centres_near_joint,
            s.centres
        );
        (found, attachments, near, centres) = (
            found + s.attachments_found,
            attachments + s.attachments,
            near + s.centres_near_joint,
            centres + s.centres,
        );
        rows.push(json!({
            "id": id, "vertices": mesh.vertex_count(), "diagonal": mesh.bbox_diagonal(), "junctions": s.centres, "seconds": seconds,
            "attachments": s.attachments, "attachments_found": s.attachments_found,
            "centres_near_joint": s.centres_near_joint, "attachment_distance": s.attachment_distance,
            "attachment_names": s.attachment_names, "centres": c.iter().map(|p| p.to_array()).collect::<Vec<_>>(),
            "skeleton": {
                "cd_j2j": k.cd_j2j, "cd_j2b": k.cd_j2b, "cd_b2b": k.cd_b2b,
                "joints": k.joints.0, "joints_found": k.joints.1,
                "predicted_joints": k.predicted.0, "predicted_near_joint": k.predicted.1,
                "attachments_found_by_joints": k.attachments.1, "rig_seconds": rig_seconds,
                "names": sk.names, "parents": sk.parent,
                "positions": sk.joints.iter().map(|p| p.to_array()).collect::<Vec<_>>(),
                "near_joint": k.predicted_near,
            },
            "artist": {
                "names": merged.names, "parents": merged.parent,
                "positions": merged.joints.iter().map(|p| p.to_array()).collect::<Vec<_>>(),
                "attachments": merged.attachment_joints(),
            },
        }));
    }
    let pct = |a: usize, b: usize| if b == 0 { 100.0 } else { 100.0 * a as f64 / b as f64 };
    out!(
        "all: attachment joints found {found}/{attachments} ({:.1} %), junction centres near a joint {near}/{centres} ({:.1} %), within {} % of the diagonal",
        pct(found, attachments),
        pct(near, centres),
        100.0 * FIND_DISTANCE_REL
    );
    out!();
    out!(
        "{:<8} {:>7} {:>7} {:>7} {:>13} {:>13} {:>13} {:>7}",
        "skeleton",
        "CD-J2J",
        "CD-J2B",
        "CD-B2B",
        "joint recall",
        "precision",
        "attachments",
        "seconds"
    );
    let (mut jr, mut jn, mut pr, mut pn, mut ar, mut an) = (0, 0, 0, 0, 0, 0);
    let (mut j2j, mut j2b, mut b2b) = (0.0, 0.0, 0.0);
    for (id, k, secs) in &skeleton_rows {
        out!(
            "{id:<8} {:>6.2}% {:>6.2}% {:>6.2}% {:>9}/{:<3} {:>9}/{:<3} {:>9}/{:<3} {secs:>7.2}",
            100.0 * k.cd_j2j,
            100.0 * k.cd_j2b,
            100.0 * k.cd_b2b,
            k.joints.1,
            k.joints.0,
            k.predicted.1,
            k.predicted.0,
            k.attachments.1,
            k.attachments.0
        );
        (jr, jn, pr, pn, ar, an) = (
            jr + k.joints.1,
            jn + k.joints.0,
            pr + k.predicted.1,
            pn + k.predicted.0,
            ar + k.attachments.1,
            an + k.attachments.0,
        );
        (j2j, j2b, b2b) = (j2j + k.cd_j2j, j2b + k.cd_j2b, b2b + k.cd_b2b);
    }
    let m = skeleton_rows.len().max(1) as f64;
    out!(
        "all: CD-J2J {:.2} %, CD-J2B {:.2} %, CD-B2B {:.2} % of the diagonal (mean over characters); joints found {jr}/{jn} ({:.1} %), predicted joints near an artist joint {pr}/{pn} ({:.1} %), attachment joints found by a joint {ar}/{an} ({:.1} %)",
        100.0 * j2j / m,
        100.0 * j2b / m,
        100.0 * b2b / m,
        pct(jr, jn),
        pct(pr, pn),
        pct(ar, an)
    );
    let by_kind: Vec<String> = kinds.iter().map(|(k, (a, b))| format!("{k} {a}/{b}")).collect();
    out!("predicted joints near an artist joint, by kind: {}", by_kind.join(", "));
    if let Some(path) = json_out {
        write_json(
            &path,
            &json!({"characters": rows, "recall": pct(found, attachments) / 100.0, "precision": pct(near, centres) / 100.0}),
        )?;
        out!("wrote {}", path.display());
    }
    Ok(())
}

/// `evaluate-invariance`: each model's junctions against those of its remeshed, rescaled and
/// perturbed copies.
fn evaluate_invariance(
    psb_dir: &std::path::Path,
    categories: &[String],
    ids: &[u32],
    variants: &[String],
    json_out: Option<PathBuf>,
    a: &AnalysisArgs,
) -> Result<(), JuncturaError> {
    let psb = Psb::open(psb_dir)?;
    let variants: Vec<Variant> = variants.iter().map(|v| v.parse()).collect::<Result<_, _>>()?;
    let params = AnalyzeParams { sdf: a.sdf_params()?, k_neighbors: a.k_neighbors, ..AnalyzeParams::new() };
    let entries: Vec<_> =
        psb.select(categories)?.into_iter().filter(|e| ids.is_empty() || ids.contains(&e.id)).collect();
    if let Some(missing) = ids.iter().find(|id| !entries.iter().any(|e| e.id == **id)) {
        return Err(JuncturaError::invalid("models", missing, "ids of models.tsv (in the categories asked)"));
    }
    let mut models = Vec::with_capacity(entries.len());
    for entry in entries {
        let model = psb.load(entry.id)?;
        let m = model_invariance(
            entry.id,
            &entry.category,
            &model.vertices,
            &model.triangles,
            &variants,
            &params,
            &Silent,
        )?;
        let cells: Vec<String> = m
            .variants
            .iter()
            .map(|v| format!("{} {}/{}/{} ({} faces)", v.variant, v.score.matched, m.loops, v.score.loops, v.faces))
            .collect();
        eprintln!(
            "{:>4} {:<10} loops {:>2}  {:.2}s  matched/original/variant: {}",
            m.id,
            m.category,
            m.loops,
            m.seconds,
            cells.join(", ")
        );
        models.push(m);
    }
    let table = InvarianceTable::new(&models, &psb.categories());
    println!("ray_count={} ray_seed={} k_neighbors={}", a.ray_count, a.ray_seed, a.k_neighbors);
    println!("{table}");
    if let Some(path) = json_out {
        write_json(&path, &json!({"table": table.to_json(), "models": models}))?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("junctura: error: {e}");
            ExitCode::FAILURE
        }
    }
}
