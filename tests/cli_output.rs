//! The command line's output: printing into a closed pipe ends the command quietly (no
//! panic), and the progress bars draw on a terminal only (a pipe gets none).

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "test code: a panic is a failure")]

use junctura::shapes::Figure;
use std::fmt::Write;
use std::path::PathBuf;
use std::process::{Command, Stdio};

const CLI: &str = env!("CARGO_BIN_EXE_junctura");

/// A figure as an OFF file in a scratch folder of this test.
fn figure_off(name: &str, spacing: f32) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("junctura-cli-output-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (v, t) = Figure::humanoid(0.3, 0.0).mesh(spacing);
    let mut s = format!("OFF\n{} {} 0\n", v.len(), t.len());
    for p in &v {
        let _ = writeln!(s, "{} {} {}", p[0], p[1], p[2]);
    }
    for f in &t {
        let _ = writeln!(s, "3 {} {} {}", f[0], f[1], f[2]);
    }
    let path = dir.join("figure.off");
    std::fs::write(&path, s).unwrap();
    path
}

#[test]
fn output_into_a_closed_pipe_ends_quietly() {
    use std::io::Read;
    let mut child = Command::new(CLI)
        .args(["demo", "--out"])
        .arg(std::env::temp_dir().join(format!("junctura-cli-output-pipe-{}", std::process::id())))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Read nothing: the pipe is closed before the command prints.
    drop(child.stdout.take());
    let mut stderr = String::new();
    child.stderr.take().unwrap().read_to_string(&mut stderr).unwrap();
    let status = child.wait().unwrap();
    assert!(status.success(), "{status} {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn analyze_draws_no_progress_bar_into_a_pipe() {
    let mesh = figure_off("pipe", 0.05);
    let run = Command::new(CLI).arg("analyze").arg(&mesh).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert!(String::from_utf8_lossy(&run.stdout).contains("shape_radius: min"));
    assert!(run.stderr.is_empty(), "{:?}", String::from_utf8_lossy(&run.stderr));
}

#[test]
fn analyze_draws_a_progress_bar_on_a_terminal() {
    // `script` (util-linux) runs the command on a pseudo-terminal.
    if Command::new("script").arg("--version").output().is_err() {
        eprintln!("skipped: no `script` command to give the CLI a terminal");
        return;
    }
    let mesh = figure_off("tty", 0.03);
    let command = format!("{CLI} analyze {}", mesh.display());
    let run = Command::new("script").args(["-qec", &command, "/dev/null"]).output().unwrap();
    let screen = String::from_utf8_lossy(&run.stdout);
    assert!(run.status.success(), "{screen}");
    assert!(screen.contains("elapsed") && screen.contains("shape radius"), "{screen}");
    assert!(screen.contains("shape_radius: min"), "{screen}");
}

#[test]
fn analyze_prints_and_writes_the_junctions_the_library_finds() {
    use junctura::analysis::{AnalyzeParams, analyze};
    use junctura::{TriMesh, mesh::read_mesh, progress::Silent};
    let mesh = figure_off("junctions", 0.05);
    let json = mesh.with_extension("json");
    let run = Command::new(CLI).arg("analyze").arg(&mesh).arg("--json").arg(&json).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let stdout = String::from_utf8_lossy(&run.stdout);

    let (v, t) = read_mesh(&mesh).unwrap();
    let expected = analyze(&TriMesh::new(v, t).unwrap(), &AnalyzeParams::new(), &Silent).unwrap().extraction;
    assert!(!expected.junctions.is_empty(), "the figure has limbs");
    assert!(stdout.contains(&format!("junctions: {}\n", expected.junctions.len())), "{stdout}");
    // One line per junction, with its vertex count.
    for (k, j) in expected.junctions.iter().enumerate() {
        let line = stdout.lines().find(|l| l.trim_start().starts_with(&format!("{k}: joint"))).expect("a line");
        assert!(line.contains(&format!(" {} vertices", j.vertices.len())), "{line}");
    }

    let written: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let junctions = written["junctions"].as_array().unwrap();
    assert_eq!(junctions.len(), expected.junctions.len());
    for (w, j) in junctions.iter().zip(&expected.junctions) {
        let centre: Vec<f32> = w["center"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap() as f32).collect();
        assert_eq!(centre, j.center.to_array());
        assert_eq!(w["vertices"].as_array().unwrap().len(), j.vertices.len());
        assert_eq!(w["loop"].as_array().unwrap().len(), j.loop_points.len());
    }
    let labels = written["per_vertex"]["junction_per_vertex"].as_array().unwrap();
    assert_eq!(labels.len(), expected.junction_per_vertex.len());
    assert!(written["summary"]["seconds"]["junctions"].as_f64().unwrap() >= 0.0);
}
