//! The cut classifier as a parameter: the compiled one written as JSON and read back scores
//! and selects exactly as the compiled constants do, through the library and through
//! `junctura evaluate --cut-model`, and another classifier changes the junctions (the
//! parameter reaches the extraction). The PSB parts skip when `../shared/psb` is absent.

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "test code: a panic is a failure")]

use junctura::TriMesh;
use junctura::analysis::{AnalyzeParams, Denoise, analyze, extract};
use junctura::eval::Psb;
use junctura::junction::{CutModel, ExtractParams};
use junctura::progress::Silent;
use std::path::Path;
use std::process::Command;

const CLI: &str = env!("CARGO_BIN_EXE_junctura");

mod common;
use common::psb_dir;

/// One model of each of a few categories.
fn some_models(psb: &Psb) -> Vec<u32> {
    ["Teddy", "Vase", "Hand"].iter().map(|c| psb.select(&[c]).unwrap()[0].id).collect()
}

fn loops_of(e: &junctura::junction::Extraction) -> Vec<Vec<[f32; 3]>> {
    e.junctions.iter().map(|j| j.loop_points.clone()).collect()
}

#[test]
fn compiled_model_through_json_gives_the_same_junctions() {
    let Some(dir) = psb_dir() else { return };
    let psb = Psb::open(&dir).unwrap();
    let loaded: &'static CutModel = Box::leak(Box::new(CutModel::from_json(&CutModel::compiled().to_json()).unwrap()));
    assert_eq!(loaded, CutModel::compiled());
    // Every tree's leaves raised: the method keeps every candidate with evidence.
    let text = CutModel::compiled().to_json().replacen("\"base\":", "\"base\":1.0,\"was\":", 1);
    let lenient: &'static CutModel = Box::leak(Box::new(CutModel::from_json(&text).unwrap()));
    let mut changed = 0;
    for id in some_models(&psb) {
        let model = psb.load(id).unwrap();
        let mesh = TriMesh::new(model.vertices.clone(), model.triangles.clone()).unwrap();
        let a = analyze(&mesh, &AnalyzeParams::new(), &Silent).unwrap();
        let again = |cut_model| {
            let p = ExtractParams { cut_model, ..ExtractParams::default() };
            extract(&mesh, &a.shape_radius, &a.descriptor, &p, Denoise::Auto, &Silent).unwrap().0
        };
        let compiled = again(CutModel::compiled());
        assert_eq!(loops_of(&compiled), loops_of(&a.extraction), "model {id}: extract repeats analyze");
        let through_json = again(loaded);
        assert_eq!(loops_of(&through_json), loops_of(&compiled), "model {id}");
        assert_eq!(through_json.junctions.len(), compiled.junctions.len());
        let more = again(lenient);
        assert!(more.junctions.len() >= compiled.junctions.len(), "model {id}");
        changed += usize::from(loops_of(&more) != loops_of(&compiled));
    }
    assert!(changed > 0, "a classifier that keeps everything changed no model's junctions");
}

/// `junctura evaluate` on `models`, with `extra` flags: the loops of every model.
fn evaluate_loops(dir: &Path, models: &[u32], extra: &[&str], name: &str) -> serde_json::Value {
    let scratch = std::env::temp_dir().join(format!("junctura-cut-model-{}", std::process::id()));
    std::fs::create_dir_all(&scratch).unwrap();
    let loops = scratch.join(format!("{name}.loops.json"));
    let ids: Vec<String> = models.iter().map(u32::to_string).collect();
    let out = Command::new(CLI)
        .args(["evaluate", "--psb"])
        .arg(dir)
        .arg("--models")
        .args(&ids)
        .args(extra)
        .arg("--loops-json")
        .arg(&loops)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(stdout.contains(" cut_model="), !extra.is_empty(), "the header names the classifier: {stdout}");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&loops).unwrap()).unwrap();
    let mut per_model = serde_json::Map::new();
    for (id, m) in v["models"].as_object().unwrap() {
        per_model.insert(id.clone(), m["loops"].clone());
    }
    serde_json::Value::Object(per_model)
}

#[test]
fn evaluate_with_the_compiled_model_as_json_gives_the_same_loops() {
    let Some(dir) = psb_dir() else { return };
    let psb = Psb::open(&dir).unwrap();
    let models = some_models(&psb);
    let file = std::env::temp_dir().join(format!("junctura-cut-model-{}.json", std::process::id()));
    std::fs::write(&file, CutModel::compiled().to_json()).unwrap();
    let compiled = evaluate_loops(&dir, &models, &[], "compiled");
    let loaded = evaluate_loops(&dir, &models, &["--cut-model", file.to_str().unwrap()], "loaded");
    assert_eq!(compiled.as_object().unwrap().len(), models.len());
    assert_eq!(loaded, compiled);
    // A file that is not a model is refused, naming the option.
    std::fs::write(&file, "{\"base\": 0.5, \"nodes\": [], \"roots\": [3]}").unwrap();
    let out = Command::new(CLI)
        .args(["evaluate", "--psb"])
        .arg(&dir)
        .args(["--models", "1", "--cut-model"])
        .arg(&file)
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("cut_model"), "{}", String::from_utf8_lossy(&out.stderr));
}
