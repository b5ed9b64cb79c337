//! Batch runs: a folder of meshes with a bad one in it, resumed, forced, as JSON and npz.

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use junctura::analysis::AnalyzeParams;
use junctura::batch::{Format, Outcome, plan, plan_with, run_item, run_item_with, write_summary};
use junctura::blender::Blender;
use junctura::shapes::Figure;
use std::fmt::Write;
use std::path::PathBuf;

fn off(v: &[[f32; 3]], t: &[[u32; 3]]) -> String {
    let mut s = format!("OFF\n{} {} 0\n", v.len(), t.len());
    for p in v {
        let _ = writeln!(s, "{} {} {}", p[0], p[1], p[2]);
    }
    for f in t {
        let _ = writeln!(s, "3 {} {} {}", f[0], f[1], f[2]);
    }
    s
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("junctura-batch-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("in/more")).unwrap();
    dir
}

#[test]
fn a_folder_is_analysed_resumed_and_forced_and_a_bad_mesh_is_recorded() {
    let dir = scratch("json");
    let (v, t) = Figure::humanoid(0.3, 0.0).mesh(0.08);
    std::fs::write(dir.join("in/figure.off"), off(&v, &t)).unwrap();
    std::fs::write(dir.join("in/more/figure.off"), off(&v, &t)).unwrap();
    std::fs::write(dir.join("in/bad.off"), "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n").unwrap();
    std::fs::write(dir.join("in/notes.txt"), "not a mesh").unwrap();
    let out = dir.join("out");
    let items = plan(&[dir.join("in")], &out, Format::Json).unwrap();
    let names: Vec<String> =
        items.iter().map(|i| i.output.file_name().unwrap().to_string_lossy().into_owned()).collect();
    assert_eq!(names, ["bad.junctura.json", "figure.junctura.json", "more__figure.junctura.json"]);
    let params = AnalyzeParams::new();
    let first: Vec<Outcome> = items.iter().map(|i| run_item(i, &params, Format::Json, false)).collect();
    assert!(matches!(&first[0], Outcome::Failed(e) if e.contains("out of range")), "{:?}", first[0]);
    assert!(!items[0].output.exists(), "no result for a failed mesh");
    for (item, o) in items.iter().zip(&first).skip(1) {
        let Outcome::Done { vertices, junctions, joints, .. } = o else { panic!("{o:?}") };
        assert_eq!(*vertices, v.len());
        assert!(*junctions >= 4 && *joints > *junctions);
        let r: serde_json::Value = serde_json::from_slice(&std::fs::read(&item.output).unwrap()).unwrap();
        assert_eq!(r["junctions"].as_array().unwrap().len(), *junctions);
        assert_eq!(r["skeleton"]["names"][0], "root");
        assert!(r["junctions"][0]["loop"].as_array().unwrap().len() >= 3);
    }
    // No temporary file is left beside the results.
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("partial"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    // Resumed: the finished ones are skipped, the failed one tried again.
    let again: Vec<Outcome> = items.iter().map(|i| run_item(i, &params, Format::Json, false)).collect();
    assert!(matches!(again[0], Outcome::Failed(_)));
    assert_eq!(&again[1..], &[Outcome::Skipped, Outcome::Skipped]);
    let forced = run_item(&items[1], &params, Format::Json, true);
    assert!(matches!(forced, Outcome::Done { .. }));
    let rows: Vec<_> = items.into_iter().zip(first).collect();
    write_summary(&out, &rows).unwrap();
    let csv = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    assert_eq!(csv.lines().count(), 4);
    assert!(csv.lines().nth(1).unwrap().contains(",failed,"));
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["meshes"].as_array().unwrap().len(), 3);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn npz_results_hold_numpy_arrays_of_the_right_sizes() {
    let dir = scratch("npz");
    let (v, t) = Figure::humanoid(0.3, 0.0).mesh(0.08);
    std::fs::write(dir.join("in/figure.off"), off(&v, &t)).unwrap();
    let items = plan(&[dir.join("in/figure.off")], &dir.join("out"), Format::Npz).unwrap();
    assert!(matches!(run_item(&items[0], &AnalyzeParams::new(), Format::Npz, false), Outcome::Done { .. }));
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&items[0].output).unwrap()).unwrap();
    let mut names: Vec<String> = zip.file_names().map(str::to_string).collect();
    names.sort();
    assert_eq!(
        names,
        [
            "descriptor.npy",
            "joints.npy",
            "junction_per_vertex.npy",
            "part_per_face.npy",
            "result.json",
            "shape_radius.npy",
            "skin_bones.npy",
            "skin_weights.npy"
        ]
    );
    use std::io::Read;
    let mut bytes = Vec::new();
    zip.by_name("skin_weights.npy").unwrap().read_to_end(&mut bytes).unwrap();
    assert_eq!(&bytes[..6], b"\x93NUMPY");
    let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    assert_eq!((10 + header_len) % 64, 0);
    let header = std::str::from_utf8(&bytes[10..10 + header_len]).unwrap();
    assert!(header.contains(&format!("'shape': ({}, 4)", v.len())), "{header}");
    assert_eq!(bytes.len() - 10 - header_len, v.len() * 4 * 4);
    // Each vertex's weights sum to 1.
    let w: Vec<f32> =
        bytes[10 + header_len..].chunks(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
    for row in w.chunks(4) {
        assert!((row.iter().sum::<f32>() - 1.0).abs() < 1e-5);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_missing_input_and_clashing_names_are_refused() {
    let dir = scratch("refused");
    assert!(plan(&[dir.join("nothing.off")], &dir, Format::Json).is_err());
    std::fs::write(dir.join("in/a.off"), "OFF\n0 0 0\n").unwrap();
    std::fs::write(dir.join("in/more/a.off"), "OFF\n0 0 0\n").unwrap();
    let clash = plan(&[dir.join("in/a.off"), dir.join("in/more/a.off")], &dir, Format::Json);
    assert!(clash.is_err(), "{clash:?}");
    assert!("xml".parse::<Format>().is_err());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn blender_files_are_listed_in_blender_mode_only_and_fail_without_a_blender() {
    let dir = scratch("blender");
    let (v, t) = Figure::humanoid(0.3, 0.0).mesh(0.08);
    std::fs::write(dir.join("in/figure.off"), off(&v, &t)).unwrap();
    for name in ["scene.glb", "more/scene.gltf", "rig.fbx", "shot.blend"] {
        std::fs::write(dir.join("in").join(name), "not read here").unwrap();
    }
    let out = dir.join("out");
    let names = |items: &[junctura::batch::Item]| -> Vec<String> {
        items.iter().map(|i| i.input.strip_prefix(dir.join("in")).unwrap().display().to_string()).collect()
    };
    assert_eq!(names(&plan(&[dir.join("in")], &out, Format::Json).unwrap()), ["figure.off"]);
    let all = plan_with(&[dir.join("in")], &out, Format::Json, true).unwrap();
    assert_eq!(names(&all), ["figure.off", "more/scene.gltf", "rig.fbx", "scene.glb", "shot.blend"]);
    let glb = &all[3];
    let Outcome::Failed(e) = run_item_with(glb, &AnalyzeParams::new(), Format::Json, false, None) else {
        panic!("a .glb without a Blender")
    };
    assert!(e.contains("through Blender") && e.contains("scene.glb"), "{e}");
    let missing = Blender::new("/nonexistent/python3").unwrap_err().to_string();
    assert!(missing.contains("bpy"), "{missing}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_command_line_says_when_no_blender_is_found() {
    let dir = scratch("no-blender");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_junctura"))
        .args(["batch", "--blender", "--out"])
        .arg(dir.join("out"))
        .arg(dir.join("in"))
        .env("PATH", "")
        .output()
        .unwrap();
    assert!(!run.status.success());
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("blender") && stderr.contains("bpy"), "{stderr}");
    assert!(!dir.join("out").exists());
    let _ = std::fs::remove_dir_all(&dir);
}
