//! Junctions of PSB teddies against their human cuts, where a rule of the selection is
//! known to matter. Skips when `../shared/psb` is absent.

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "test code: a panic is a failure")]

use junctura::TriMesh;
use junctura::analysis::{AnalyzeParams, analyze};
use junctura::eval::{ModelTruth, Psb};
use junctura::progress::Silent;

mod common;
use common::psb_dir;

/// Teddies 169 and 179 have short arms and legs whose paws and feet give the descriptor a
/// second peak beyond the cut at the body, inside the part that cut cuts off (on 169 1.5-2
/// loop radii out). Kept, they were loops no person drew (169: 10 loops for 7.6 cuts, precision 0.67;
/// 179: 8 loops, 0.85). Cut again only where what they cut off is long
/// (`junction::improved::STUB_PROTRUSION`), each limb gets one loop: precision at least 0.9,
/// with every cut the method matched before still matched (recall 0.90 and 0.95).
#[test]
fn a_teddys_paws_are_not_cut_again() {
    let Some(dir) = psb_dir() else { return };
    let psb = Psb::open(&dir).unwrap();
    for id in [169, 179] {
        let model = psb.load(id).unwrap();
        let truth = ModelTruth::new(&model).unwrap();
        let mesh = TriMesh::new(model.vertices.clone(), model.triangles.clone()).unwrap();
        let a = analyze(&mesh, &AnalyzeParams::new(), &Silent).unwrap();
        let loops: Vec<Vec<[f32; 3]>> = a.extraction.junctions.iter().map(|j| j.loop_points.clone()).collect();
        let s = truth.score_loops(&loops, 0.0).unwrap();
        println!(
            "teddy {id}: {} loops, {:.1} of {:.1} cuts matched, precision {:.2}, recall {:.2}",
            loops.len(),
            s.matched,
            s.cuts,
            s.precision,
            s.recall
        );
        assert!(s.precision >= 0.9, "teddy {id}: precision {:.2} with {} loops", s.precision, loops.len());
        assert!(s.recall >= 0.85, "teddy {id}: recall {:.2}", s.recall);
    }
}
