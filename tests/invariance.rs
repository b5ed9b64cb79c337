//! The same shape remeshed, rescaled or perturbed gets the same junctions: the built-in
//! figure against its copies, scored as `junctura evaluate-invariance` scores PSB models
//! (the copy's loops against the original's taken as cuts).

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use junctura::analysis::AnalyzeParams;
use junctura::eval::{SegmentationScore, Variant, model_invariance};
use junctura::progress::Silent;
use junctura::shapes::Figure;

fn f1(s: &SegmentationScore) -> f64 {
    let (p, r) = (s.precision, s.recall);
    if p + r > 0.0 { 2.0 * p * r / (p + r) } else { 0.0 }
}

/// Subdivided once and twice, decimated to
/// half, in other units, and moved by 1e-6 of the diagonal: F1 ≥ 90 % against the
/// original, and the perturbed and rescaled copies have the original's junction count.
#[test]
fn the_figure_remeshed_rescaled_and_perturbed_keeps_its_junctions() {
    let (v, t) = Figure::humanoid(0.3, 0.0).mesh(0.05);
    let variants = [
        Variant::Subdivided(1),
        Variant::Subdivided(2),
        Variant::Decimated,
        Variant::Scaled(1e-3),
        Variant::Scaled(1e3),
        Variant::Perturbed,
    ];
    let m = model_invariance(1, "Figure", &v, &t, &variants, &AnalyzeParams::new(), &Silent).unwrap();
    assert!(m.loops >= 4, "{} junctions", m.loops);
    for s in &m.variants {
        println!("{}: {} faces, {:?}", s.variant, s.faces, s.score);
    }
    for s in &m.variants {
        assert!(
            f1(&s.score) >= 0.9,
            "{}: F1 {:.3} ({:?}), {} junctions in the original",
            s.variant,
            f1(&s.score),
            s.score,
            m.loops
        );
        if s.variant.starts_with("scaled") || s.variant == "perturbed" {
            assert_eq!(s.score.loops, m.loops, "{}", s.variant);
        }
    }
}
