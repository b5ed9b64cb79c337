//! Batch runs: many mesh files, one result file each, and a summary.
//!
//! [`plan`] lists the meshes (OFF, OBJ, PLY files, and such files anywhere under the folders
//! given) with the result file of each; [`run_item`] analyses one and writes its result:
//! - `json`: the junctions (centre, normal, radius, loop, vertices, weights, score, parts),
//!   the skeleton (joints, parents, names, bones) and the diagnostics;
//! - `npz`: the same JSON as the member `result.json`, and the per-vertex and per-face
//!   arrays as NumPy `.npy` members (`shape_radius`, `descriptor`, `junction_per_vertex`,
//!   `part_per_face`, `skin_bones`, `skin_weights`, `joints`), readable with `numpy.load`.
//!
//! Every file is written under a temporary name beside its target and then renamed, so an
//! interrupted run leaves no half-written file; a finished result is skipped by the next
//! run unless it is forced ([`Outcome::Skipped`]), so a batch resumes where it stopped. A
//! failure on one mesh is its [`Outcome::Failed`], and the batch goes on.

use crate::analysis::{AnalyzeParams, analyze};
use crate::blender::{Blender, is_blender_file};
use crate::error::{JuncturaError, Result};
use crate::junction::Extraction;
use crate::mesh::{TriMesh, read_mesh};
use crate::progress::Silent;
use serde_json::json;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The result file's format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// One JSON file.
    Json,
    /// A NumPy `.npz` archive with the JSON inside.
    Npz,
}

impl std::str::FromStr for Format {
    type Err = JuncturaError;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "json" => Ok(Format::Json),
            "npz" => Ok(Format::Npz),
            _ => Err(JuncturaError::invalid("format", format!("{s:?}"), "\"json\" or \"npz\"")),
        }
    }
}

impl Format {
    fn extension(self) -> &'static str {
        match self {
            Format::Json => "json",
            Format::Npz => "npz",
        }
    }
}

/// One mesh of a batch and its result file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Item {
    /// The mesh file.
    pub input: PathBuf,
    /// Its result file.
    pub output: PathBuf,
}

/// What became of one mesh.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// Analysed and written.
    Done {
        /// Vertices of the mesh.
        vertices: usize,
        /// Junctions found.
        junctions: usize,
        /// Joints of the skeleton.
        joints: usize,
        /// Seconds for reading, analysing, rigging and writing.
        seconds: f64,
    },
    /// Its result was there already.
    Skipped,
    /// It could not be read, analysed or written: why.
    Failed(String),
}

fn is_mesh(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| matches!(e.to_ascii_lowercase().as_str(), "off" | "obj" | "ply"))
}

fn walk(dir: &Path, blender: bool, out: &mut Vec<PathBuf>) -> Result<()> {
    let io = |e: std::io::Error| JuncturaError::Io { path: dir.display().to_string(), reason: e.to_string() };
    let mut entries: Vec<PathBuf> =
        std::fs::read_dir(dir).map_err(io)?.map(|e| e.map(|e| e.path())).collect::<std::io::Result<_>>().map_err(io)?;
    entries.sort();
    for p in entries {
        if p.is_dir() {
            walk(&p, blender, out)?;
        } else if is_mesh(&p) || (blender && is_blender_file(&p)) {
            out.push(p);
        }
    }
    Ok(())
}

/// The meshes of `inputs` (files as given, folders searched for OFF, OBJ and PLY files),
/// each with its result file in `out_dir`: the file's name (its path below the folder it
/// was found in, `/` as `__`) with `.junctura.json` or `.junctura.npz` for its extension.
///
/// # Errors
/// [`JuncturaError::Io`] for an input that does not exist or a folder that cannot be read;
/// [`JuncturaError::InvalidParameter`] when two meshes would write the same result file.
pub fn plan(inputs: &[PathBuf], out_dir: &Path, format: Format) -> Result<Vec<Item>> {
    plan_with(inputs, out_dir, format, false)
}

/// [`plan`], and with `blender` the folders' glTF, GLB, FBX and `.blend` files too.
///
/// # Errors
/// As [`plan`].
pub fn plan_with(inputs: &[PathBuf], out_dir: &Path, format: Format, blender: bool) -> Result<Vec<Item>> {
    let mut items = Vec::new();
    for input in inputs {
        let found: Vec<(PathBuf, String)> = if input.is_dir() {
            let mut files = Vec::new();
            walk(input, blender, &mut files)?;
            files
                .into_iter()
                .map(|f| {
                    let rel = f.strip_prefix(input).unwrap_or(&f).with_extension("");
                    let name = rel.components().map(|c| c.as_os_str().to_string_lossy()).collect::<Vec<_>>().join("__");
                    (f, name)
                })
                .collect()
        } else if input.is_file() {
            let name = input.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
            vec![(input.clone(), name)]
        } else {
            return Err(JuncturaError::Io {
                path: input.display().to_string(),
                reason: "no such file or folder".into(),
            });
        };
        for (f, name) in found {
            let output = out_dir.join(format!("{name}.junctura.{}", format.extension()));
            items.push(Item { input: f, output });
        }
    }
    let mut outputs: Vec<&PathBuf> = items.iter().map(|i| &i.output).collect();
    outputs.sort();
    if let Some(w) = outputs.windows(2).find(|w| w[0] == w[1]) {
        return Err(JuncturaError::invalid(
            "inputs",
            format!("two meshes named for {}", w[0].display()),
            "meshes whose names differ (give their folder instead)",
        ));
    }
    Ok(items)
}

/// Writes `bytes` to `path` through a temporary file beside it, renamed at the end.
///
/// # Errors
/// [`JuncturaError::Io`].
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    let io = |e: std::io::Error| JuncturaError::Io { path: path.display().to_string(), reason: e.to_string() };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.partial-{}", std::process::id()));
    std::fs::write(&tmp, bytes).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io(e)
    })
}

/// A little-endian `.npy` (format 1.0) of `data` with `shape`; `descr` is NumPy's type code.
fn npy(descr: &str, shape: &[usize], data: &[u8]) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(usize::to_string).collect();
    let shape = if dims.len() == 1 { format!("({},)", dims[0]) } else { format!("({})", dims.join(", ")) };
    let mut header = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    // Magic (6) + version (2) + length (2) + header + newline: a multiple of 64.
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + data.len());
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.extend_from_slice(data);
    out
}

fn f32_bytes(x: impl IntoIterator<Item = f32>) -> Vec<u8> {
    x.into_iter().flat_map(f32::to_le_bytes).collect()
}

fn i32_bytes(x: impl IntoIterator<Item = i32>) -> Vec<u8> {
    x.into_iter().flat_map(i32::to_le_bytes).collect()
}

/// Analyses and rigs one mesh with `params` and writes its result (unless it is there and
/// not `force`d).
pub fn run_item(item: &Item, params: &AnalyzeParams, format: Format, force: bool) -> Outcome {
    run_item_with(item, params, format, force, None)
}

/// [`run_item`], reading a glTF, GLB, FBX or `.blend` input through `blender` (converted
/// into a temporary PLY, deleted afterwards); without one such an input fails.
pub fn run_item_with(
    item: &Item,
    params: &AnalyzeParams,
    format: Format,
    force: bool,
    blender: Option<&Blender>,
) -> Outcome {
    if !force && item.output.is_file() {
        return Outcome::Skipped;
    }
    let t0 = Instant::now();
    let written = if is_blender_file(&item.input) {
        match blender {
            Some(b) => {
                static COUNT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
                let k = COUNT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let ply = std::env::temp_dir().join(format!("junctura-blender-{}-{k}.ply", std::process::id()));
                let r = b.convert(&item.input, &ply).and_then(|()| analyse_and_write(item, &ply, params, format));
                let _ = std::fs::remove_file(&ply);
                r
            }
            None => Err(JuncturaError::Io {
                path: item.input.display().to_string(),
                reason: "glTF, FBX and .blend files are read through Blender: run in Blender mode \
                         (junctura batch --blender, junctura.batch(..., blender=True))"
                    .into(),
            }),
        }
    } else {
        analyse_and_write(item, &item.input, params, format)
    };
    match written {
        Ok((vertices, junctions, joints)) => {
            Outcome::Done { vertices, junctions, joints, seconds: t0.elapsed().as_secs_f64() }
        }
        Err(e) => Outcome::Failed(e.to_string()),
    }
}

/// The junctions of an extraction as the result files write them: `index`, `center` (the
/// joint), `normal`, `radius`, `loop`, `vertices`, `weights`, `score`, and with `parts`
/// (the rig's [`crate::rig::Rig::junction_parts`]) the two parts each one joins.
pub fn junctions_json(extraction: &Extraction, parts: Option<&[[u32; 2]]>) -> Vec<serde_json::Value> {
    extraction
        .junctions
        .iter()
        .enumerate()
        .map(|(k, j)| {
            let mut v = json!({
                "index": k, "center": j.center.to_array(), "normal": j.normal.to_array(), "radius": j.radius,
                "loop": j.loop_points, "vertices": j.vertices, "weights": j.weights, "score": j.score,
            });
            if let Some(p) = parts {
                v["parts"] = json!(p.get(k));
            }
            v
        })
        .collect()
}

/// Reads the mesh from `source` (the input, or its conversion), analyses, rigs and writes it.
fn analyse_and_write(
    item: &Item,
    source: &Path,
    params: &AnalyzeParams,
    format: Format,
) -> Result<(usize, usize, usize)> {
    let (v, t) = read_mesh(source)?;
    let mesh = TriMesh::new(v, t)?;
    let a = analyze(&mesh, params, &Silent)?;
    let rig = crate::rig::build_rig(&mesh, &a.extraction, &a.shape_radius, None)?;
    let sk = &rig.skeleton;
    let junctions = junctions_json(&a.extraction, Some(&rig.junction_parts));
    let counters: serde_json::Map<String, serde_json::Value> =
        a.extraction.counters.iter().chain(&rig.counters).map(|(k, v)| ((*k).to_string(), json!(v))).collect();
    let result = json!({
        "mesh": item.input.display().to_string(),
        "vertices": mesh.vertex_count(),
        "faces": mesh.face_count(),
        "welded_vertices": a.welded_vertices,
        "junctions": junctions,
        "parts": rig.parts.iter().map(|p| json!({"faces": p.faces, "area": p.area, "center": p.center.to_array(), "junctions": p.junctions})).collect::<Vec<_>>(),
        "skeleton": {
            "joints": sk.joints.iter().map(|p| p.to_array()).collect::<Vec<_>>(),
            "parents": sk.parent, "names": sk.names,
            "bones": sk.bones.iter().map(|b| [b.head, b.tail]).collect::<Vec<_>>(),
            "bone_names": sk.bones.iter().map(|b| b.name.as_str()).collect::<Vec<_>>(),
            "root_part": sk.root_part,
        },
        "diagnostics": counters,
        "timings": a.timings.iter().map(|(k, s)| ((*k).to_string(), json!(s))).collect::<serde_json::Map<_, _>>(),
    });
    let text = serde_json::to_vec(&result)
        .map_err(|e| JuncturaError::Io { path: item.output.display().to_string(), reason: e.to_string() })?;
    match format {
        Format::Json => write_atomically(&item.output, &text)?,
        Format::Npz => {
            let n = mesh.vertex_count();
            let members: Vec<(&str, Vec<u8>)> = vec![
                ("result.json", text),
                ("shape_radius.npy", npy("<f4", &[n], &f32_bytes(a.shape_radius.iter().copied()))),
                ("descriptor.npy", npy("<f4", &[n], &f32_bytes(a.descriptor.iter().copied()))),
                (
                    "junction_per_vertex.npy",
                    npy("<i4", &[n], &i32_bytes(a.extraction.junction_per_vertex.iter().copied())),
                ),
                (
                    "part_per_face.npy",
                    npy("<i4", &[mesh.face_count()], &i32_bytes(rig.part_per_face.iter().map(|&p| p as i32))),
                ),
                ("skin_bones.npy", npy("<i4", &[n, 4], &i32_bytes(rig.skin.bones.iter().flatten().copied()))),
                ("skin_weights.npy", npy("<f4", &[n, 4], &f32_bytes(rig.skin.weights.iter().flatten().copied()))),
                (
                    "joints.npy",
                    npy("<f4", &[sk.joints.len(), 3], &f32_bytes(sk.joints.iter().flat_map(|p| p.to_array()))),
                ),
            ];
            let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
            let options = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
            let zerr = |e: String| JuncturaError::Io { path: item.output.display().to_string(), reason: e };
            for (name, bytes) in members {
                zip.start_file(name, options).map_err(|e| zerr(e.to_string()))?;
                zip.write_all(&bytes).map_err(|e| zerr(e.to_string()))?;
            }
            let bytes = zip.finish().map_err(|e| zerr(e.to_string()))?.into_inner();
            write_atomically(&item.output, &bytes)?;
        }
    }
    Ok((mesh.vertex_count(), a.extraction.junctions.len(), sk.joints.len()))
}

impl Outcome {
    /// The summary's name of this outcome: `"done"`, `"skipped"` or `"failed"`.
    pub fn status(&self) -> &'static str {
        match self {
            Outcome::Done { .. } => "done",
            Outcome::Skipped => "skipped",
            Outcome::Failed(_) => "failed",
        }
    }
}

/// One row of the summary: `mesh`, `result`, `status` (`done`, `skipped`, `failed`),
/// `vertices`, `junctions`, `joints`, `seconds` (null unless done) and `error` (null
/// unless failed).
pub fn summary_row(item: &Item, outcome: &Outcome) -> serde_json::Value {
    let (v, j, k, s, err) = match outcome {
        Outcome::Done { vertices, junctions, joints, seconds } => {
            (Some(*vertices), Some(*junctions), Some(*joints), Some(*seconds), None)
        }
        Outcome::Skipped => (None, None, None, None, None),
        Outcome::Failed(e) => (None, None, None, None, Some(e.as_str())),
    };
    json!({
        "mesh": item.input.display().to_string(), "result": item.output.display().to_string(),
        "status": outcome.status(), "vertices": v, "junctions": j, "joints": k, "seconds": s, "error": err,
    })
}

/// The summary of a batch, as JSON (`summary.json`) and CSV (`summary.csv`) in `out_dir`,
/// one [`summary_row`] per mesh.
///
/// # Errors
/// [`JuncturaError::Io`].
pub fn write_summary(out_dir: &Path, rows: &[(Item, Outcome)]) -> Result<()> {
    let mut csv = String::from("mesh,result,status,vertices,junctions,joints,seconds,error\n");
    let mut list = Vec::new();
    for (item, outcome) in rows {
        let row = summary_row(item, outcome);
        let cell = |key: &str| match &row[key] {
            serde_json::Value::Null => String::new(),
            serde_json::Value::Number(x) if key == "seconds" => format!("{:.3}", x.as_f64().unwrap_or(0.0)),
            x => x.to_string(),
        };
        let quoted = |s: &str| format!("\"{}\"", s.replace('"', "\"\""));
        csv.push_str(&format!(
            "{},{},{},{},{},{},{},{}\n",
            quoted(&item.input.display().to_string()),
            quoted(&item.output.display().to_string()),
            outcome.status(),
            cell("vertices"),
            cell("junctions"),
            cell("joints"),
            cell("seconds"),
            row["error"].as_str().map(quoted).unwrap_or_default(),
        ));
        list.push(row);
    }
    let text = serde_json::to_vec_pretty(&json!({ "meshes": list }))
        .map_err(|e| JuncturaError::Io { path: out_dir.display().to_string(), reason: e.to_string() })?;
    write_atomically(&out_dir.join("summary.json"), &text)?;
    write_atomically(&out_dir.join("summary.csv"), csv.as_bytes())
}
