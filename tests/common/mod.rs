//! Helpers shared by the integration tests.

use std::path::{Path, PathBuf};

/// `../shared/psb` beside the project, if present; otherwise says the test is skipped.
pub fn psb_dir() -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/psb");
    if dir.join("models.tsv").is_file() {
        Some(dir)
    } else {
        eprintln!("skipped: no PSB folder at {} (a fresh clone has no ../shared; see EVALUATION.md)", dir.display());
        None
    }
}
