//! How well two sets of loops of the same shape agree: the loops of one run scored against
//! those of another as if they were a segmentation's cuts (EVALUATION.md's matching: a
//! loop matches a reference loop when their symmetric mean closest-point distance is
//! within the reference loop's radius, perimeter / 2π, one to one, greedily). The measure
//! of invariance: the same shape remeshed, rescaled, re-posed or written as a soup should
//! give loops that match each other (F1 near 1).

use super::matching::PointSet;
use super::sampling::{SAMPLE_SPACING_REL, resample_loop};
use super::score::{SegmentationScore, score_prepared};

/// `loops` scored against `reference` (closed polylines, first point not repeated) on a
/// shape of bounding-box diagonal `diagonal`: both resampled every
/// [`SAMPLE_SPACING_REL`] of it, each reference loop a cut of radius perimeter / 2π.
///
/// # Examples
/// ```
/// let circle = |z: f32| -> Vec<[f32; 3]> {
///     (0..24).map(|i| { let a = i as f32 * std::f32::consts::TAU / 24.0; [a.cos(), a.sin(), z] }).collect()
/// };
/// let s = junctura::eval::loop_agreement(&[circle(0.1), circle(3.0)], &[circle(0.0)], 4.0);
/// assert_eq!((s.matched, s.loops, s.cuts), (1, 2, 1));
/// ```
pub fn loop_agreement(loops: &[Vec<[f32; 3]>], reference: &[Vec<[f32; 3]>], diagonal: f64) -> SegmentationScore {
    let h = SAMPLE_SPACING_REL * diagonal;
    let sets =
        |ls: &[Vec<[f32; 3]>]| -> Vec<PointSet> { ls.iter().map(|l| PointSet::new(resample_loop(l, h))).collect() };
    let radius: Vec<f64> = reference.iter().map(|l| perimeter(l) / std::f64::consts::TAU).collect();
    score_prepared(&sets(loops), &sets(reference), &radius)
}

/// F1 of [`loop_agreement`]: 1 when both sets are empty.
pub fn loop_agreement_f1(loops: &[Vec<[f32; 3]>], reference: &[Vec<[f32; 3]>], diagonal: f64) -> f64 {
    let s = loop_agreement(loops, reference, diagonal);
    if s.loops == 0 && s.cuts == 0 {
        return 1.0;
    }
    let (p, r) = (s.precision, s.recall);
    if p + r > 0.0 { 2.0 * p * r / (p + r) } else { 0.0 }
}

fn perimeter(l: &[[f32; 3]]) -> f64 {
    let p = |i: usize| glam::DVec3::from(l[i % l.len()].map(f64::from));
    (0..l.len()).map(|i| p(i).distance(p(i + 1))).sum()
}
