//! Meshes from files that only Blender reads (glTF/GLB, FBX, `.blend`), for batch runs.
//!
//! [`Blender::convert`] runs a Blender in a process of its own on one file, either a
//! `blender` executable (`blender -b --factory-startup --python ...`) or a Python that has
//! the `bpy` module (`pip install bpy`), with the script `scripts/blender_convert.py`
//! (built into this crate): the file is imported into an empty scene, the meshes of every
//! mesh object are evaluated (modifiers applied), moved to world space, triangulated and
//! joined, and written as a binary PLY, which [`crate::mesh::read_mesh`] then reads. Nothing
//! of bpy runs in this process.

use crate::error::{JuncturaError, Result};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The file extensions read through Blender (lowercase, without the dot).
pub const BLENDER_EXTENSIONS: [&str; 4] = ["gltf", "glb", "fbx", "blend"];

/// The conversion script run inside Blender.
const SCRIPT: &str = include_str!("../scripts/blender_convert.py");

/// `true` for a glTF, GLB, FBX or `.blend` file (by extension).
pub fn is_blender_file(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| BLENDER_EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()))
}

/// How the conversion script is started.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Kind {
    /// A `blender` executable, run in background mode.
    Executable,
    /// A Python interpreter that can import `bpy`.
    Python,
}

/// A Blender that converts files: a `blender` executable or a Python with `bpy`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Blender {
    program: PathBuf,
    kind: Kind,
}

fn on_path(name: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path).map(|d| d.join(name)).find(|p| p.is_file())
}

fn has_bpy(python: &Path) -> bool {
    Command::new(python)
        .args(["-c", "import importlib.util, sys; sys.exit(importlib.util.find_spec('bpy') is None)"])
        .output()
        .is_ok_and(|o| o.status.success())
}

impl Blender {
    /// `program` as given: a `blender` executable when its file name starts with
    /// "blender" (any case), otherwise a Python interpreter that must have `bpy`.
    ///
    /// # Errors
    /// [`JuncturaError::InvalidParameter`] when a Python without `bpy` is given.
    pub fn new(program: impl Into<PathBuf>) -> Result<Self> {
        let program = program.into();
        let name = program.file_name().map(|n| n.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
        if name.starts_with("blender") {
            return Ok(Blender { program, kind: Kind::Executable });
        }
        if !has_bpy(&program) {
            return Err(JuncturaError::invalid(
                "blender",
                program.display(),
                "a `blender` executable or a Python that can import bpy (pip install bpy)",
            ));
        }
        Ok(Blender { program, kind: Kind::Python })
    }

    /// `program` when given ([`Blender::new`]), else the first found of: `blender` on
    /// `PATH`, a `python3` or `python` on `PATH` that can import `bpy`.
    ///
    /// # Errors
    /// [`JuncturaError::InvalidParameter`] when none is found, saying where it looked.
    pub fn find(program: Option<&Path>) -> Result<Self> {
        if let Some(p) = program {
            return Self::new(p);
        }
        for name in ["blender", "blender.exe"] {
            if let Some(p) = on_path(name) {
                return Ok(Blender { program: p, kind: Kind::Executable });
            }
        }
        for name in ["python3", "python", "python.exe"] {
            if let Some(p) = on_path(name).filter(|p| has_bpy(p)) {
                return Ok(Blender { program: p, kind: Kind::Python });
            }
        }
        Err(JuncturaError::invalid(
            "blender",
            "none found",
            "a `blender` executable on PATH, a python3 on PATH that can import bpy (pip install bpy), \
             or the program given (--blender-program, or blender= in Python)",
        ))
    }

    /// The program that runs the conversion.
    pub fn program(&self) -> &Path {
        &self.program
    }

    /// Converts `input` (glTF, GLB, FBX or `.blend`) into the binary PLY `ply`: the meshes of
    /// all its mesh objects, evaluated, in world space, triangulated and joined.
    ///
    /// # Errors
    /// [`JuncturaError::Io`] naming `input` when Blender cannot be started, cannot import
    /// the file, finds no mesh in it, or stops without writing the PLY (with the last lines
    /// it printed).
    pub fn convert(&self, input: &Path, ply: &Path) -> Result<()> {
        let err = |reason: String| JuncturaError::Io { path: input.display().to_string(), reason };
        let dir = ply.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        std::fs::create_dir_all(dir).map_err(|e| err(e.to_string()))?;
        // Beside the PLY and named after it: conversions running side by side each have their own.
        let stem = ply.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let script = dir.join(format!(".{stem}.blender_convert.py"));
        std::fs::write(&script, SCRIPT).map_err(|e| err(e.to_string()))?;
        let mut cmd = Command::new(&self.program);
        match self.kind {
            Kind::Executable => {
                cmd.args(["-b", "--factory-startup", "--python-exit-code", "1", "--python"]).arg(&script).arg("--");
            }
            Kind::Python => {
                cmd.arg(&script);
            }
        }
        let out = cmd.arg(input).arg(ply).output();
        let _ = std::fs::remove_file(&script);
        let out = out.map_err(|e| err(format!("cannot run {}: {e}", self.program.display())))?;
        if out.status.success() && ply.is_file() {
            return Ok(());
        }
        // The script prints one `junctura-convert: error: ...` line on a failure it knows.
        let stdout = String::from_utf8_lossy(&out.stdout);
        let stderr = String::from_utf8_lossy(&out.stderr);
        let known = stdout.lines().chain(stderr.lines()).find_map(|l| l.strip_prefix("junctura-convert: error: "));
        let reason = match known {
            Some(m) => m.to_owned(),
            None => {
                let tail: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
                let tail = tail[tail.len().saturating_sub(3)..].join(" | ");
                format!("blender ({}) stopped with {}: {tail}", self.program.display(), out.status)
            }
        };
        Err(err(reason))
    }
}
