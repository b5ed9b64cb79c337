//! Scoring junction loops against the human segmentations of the Princeton Segmentation
//! Benchmark \[Chen09\], exactly as `EVALUATION.md` defines it (its definitions are the
//! contract; each file here cites the section it implements).
//!
//! \[Chen09\] X. Chen, A. Golovinskiy, T. Funkhouser, "A benchmark for 3D mesh
//! segmentation", ACM Transactions on Graphics 28(3), SIGGRAPH 2009,
//! doi:10.1145/1531326.1531379.
//!
//! The paper \[JASD\] (Table 2) reports a "matching rate" of handle loops against PSB cuts
//! without saying what a match is; this module is the project's own, disclosed criterion:
//!
//! 1. [`Psb`] reads a PSB-like folder (`models.tsv`, `off/N.off`, `seg/N/N_k.seg`).
//! 2. [`CutExtractor::cuts`] turns a segmentation into ground-truth [`Cut`]s: the edges
//!    between two labels, split into connected components, those shorter than 1% of the
//!    bounding-box diagonal dropped; each cut has a point set, a length `L_c` and a radius
//!    `r_c = L_c / (2π)`.
//! 3. [`resample_loop`] samples a predicted closed polyline every 0.5% of the diagonal.
//! 4. [`symmetric_mean_distance`] is `d(P, c)`; [`greedy_match`] pairs loops and cuts one to
//!    one by increasing `d` among the admissible pairs (`d <= r_c`).
//! 5. [`SegmentationScore`], [`ModelScore`] and [`Table`] hold the counts and rates per
//!    segmentation, per model (means over its segmentations) and per category (sums).
//! 6. [`human_agreement`] scores each human segmentation against the others.
//! 7. [`LoopsFile`] is a run's `loops.json`; [`score_loops_file`] scores one against a folder.
//!
//! Symbols: `P` (a loop) → a [`PointSet`] from [`resample_loop`]; `c` → [`Cut`];
//! `L_c` → [`Cut::length`]; `r_c` → [`Cut::radius`]; `M`, `C`, `n` →
//! [`SegmentationScore::matched`], [`SegmentationScore::cuts`], [`SegmentationScore::loops`].
//!
//! **Readings and additions** (where EVALUATION.md is silent):
//! - Cut points: every edge split into `ceil(ℓ / h)` equal pieces, see [`CutExtractor`].
//! - Loop points: `ceil(L / h)` points equally spaced in arc length, closing segment included.
//! - In the human agreement the predicting cut's point set is used as is, not resampled.
//! - Recall is 1 when a segmentation has no cut; ties in the greedy matching go to the
//!   smaller loop index, then the smaller cut index; an empty loop matches nothing.
//! - Geometry is computed in f64 from the f32 input.
//!
//! # Examples
//! ```
//! use junctura::eval::{CutExtractor, ModelTruth, PsbModel, Segmentation};
//! // A cylinder of radius 1 cut into two bands at mid height; a loop that is the middle
//! // circle matches the one cut.
//! let (vertices, triangles) = junctura::shapes::cylinder(1.0, 4.0, 64, 8);
//! let label_per_face = triangles
//!     .iter()
//!     .map(|f| (f.iter().map(|&i| vertices[i as usize][2]).sum::<f32>() > 6.0) as i32)
//!     .collect();
//! let model = PsbModel {
//!     id: 1, category: "Tube".into(), vertices, triangles,
//!     segmentations: vec![Segmentation { name: "1_0".into(), label_per_face }],
//! };
//! let truth = ModelTruth::new(&model).unwrap();
//! let circle: Vec<[f32; 3]> = (0..32)
//!     .map(|i| { let a = i as f32 * std::f32::consts::TAU / 32.0; [a.cos(), a.sin(), 2.0] })
//!     .collect();
//! let score = truth.score_loops(&[circle], 0.1).unwrap();
//! assert_eq!((score.matched, score.cuts, score.loops), (1.0, 1.0, 1.0));
//! ```

mod agreement;
mod benchmark;
mod cuts;
mod human;
#[cfg(feature = "invariance")]
mod invariance;
mod loops_json;
mod matching;
mod psb;
pub mod rig;
mod sampling;
mod score;
mod table;
mod truth;
#[cfg(feature = "invariance")]
mod variants;

pub use agreement::{loop_agreement, loop_agreement_f1};
pub use benchmark::{human_agreement, human_agreement_models, score_loops_file};
pub use cuts::{Cut, CutExtractor, MIN_CUT_LENGTH_REL};
pub use human::human_agreement_model;
#[cfg(feature = "invariance")]
pub use invariance::{InvarianceTable, Loops, ModelInvariance, VariantScore, junction_loops, model_invariance};
pub use loops_json::{LoopsFile, ModelLoops};
pub use matching::{
    BRUTE_FORCE_MAX, MatchedPair, PointSet, bounded_symmetric_mean_distance, distance_matrix, greedy_match,
    symmetric_mean_distance,
};
pub use psb::{Psb, PsbEntry, PsbModel, Segmentation, read_segmentation};
pub use rig::{FIND_DISTANCE_REL, JunctionRigScore, MERGE_DISTANCE_REL, Rig, SkeletonScore, rigged_characters};
pub use sampling::{SAMPLE_SPACING_REL, bbox_diagonal, resample_loop};
pub use score::{ModelScore, SegmentationScore, score_segmentation};
pub use table::{ALL_KEY, CategoryRow, Table};
pub use truth::{ModelTruth, SegmentationCuts};
#[cfg(feature = "invariance")]
pub use variants::{
    DECIMATION_MAX_ERROR, DECIMATION_RATIO, PERTURBATION_REL, PERTURBATION_SEED, Variant, decimate, perturb, subdivide,
};
