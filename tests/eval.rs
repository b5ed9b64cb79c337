//! The scorer of EVALUATION.md against answers worked out by hand: circles as cuts and
//! loops with known distances, a banded cylinder with known cut lengths, a tiny tetrahedron
//! on either side of the 1% drop rule, a PSB-like folder written on the fly, and (when
//! `../shared/psb` exists) the real benchmark.

#![allow(clippy::unwrap_used, reason = "test code: a failed unwrap is a failed test")]

use junctura::JuncturaError;
use junctura::eval::{
    CategoryRow, Cut, CutExtractor, LoopsFile, MIN_CUT_LENGTH_REL, ModelLoops, ModelTruth, PointSet, Psb, PsbModel,
    SAMPLE_SPACING_REL, Segmentation, Table, greedy_match, human_agreement, human_agreement_model, score_loops_file,
    score_segmentation, symmetric_mean_distance,
};
use std::f64::consts::{PI, TAU};
use std::path::{Path, PathBuf};

macro_rules! assert_close {
    ($got:expr, $want:expr, $tol:expr, $($ctx:tt)*) => {{
        let (g, w, t): (f64, f64, f64) = ($got, $want, $tol);
        assert!((g - w).abs() <= t, "{}: got {g}, want {w} (tolerance {t})", format!($($ctx)*));
    }};
}

/// `n` points on a circle of radius `r` about the z axis through `(cx, 0, z)`, at angles
/// `2π k / n`.
fn circle(n: usize, r: f64, cx: f64, z: f64) -> Vec<[f64; 3]> {
    (0..n)
        .map(|k| {
            let a = TAU * k as f64 / n as f64;
            [cx + r * a.cos(), r * a.sin(), z]
        })
        .collect()
}

/// A hand-made cut: a circle of radius `r` with length exactly `2π r`, so `r_c = r`.
fn circle_cut(n: usize, r: f64, cx: f64, z: f64) -> Cut {
    Cut { labels: [0, 1], edges: vec![], points: circle(n, r, cx, z), length: TAU * r }
}

#[test]
fn hand_worked_two_cuts_three_loops() {
    // Cuts: c0 = unit circle in the plane z = 0 (r_c0 = 1), c1 = circle of radius 0.5
    // about (5, 0, 0) in z = 0 (r_c1 = 0.5). 16 points each.
    let cuts = [circle_cut(16, 1.0, 0.0, 0.0), circle_cut(16, 0.5, 5.0, 0.0)];
    assert_eq!((cuts[0].radius(), cuts[1].radius()), (1.0, 0.5));
    // Loops:
    // P0 = unit circle lifted to z = 0.1, same 16 angles: every point of either set has its
    //      closest point straight above or below, so d(P0, c0) = (0.1 + 0.1) / 2 = 0.1.
    // P1 = unit circle at z = 0.3 with 32 points (angles π k / 16). From P1 to c0, the even
    //      points are 0.3 above a point of c0; the odd ones sit halfway between two, at
    //      sqrt(0.3² + (2 sin(π/32))²) (vertical 0.3, horizontal the chord to the nearest
    //      point of c0, which lies at angular distance π/16). From c0 to P1 every point is
    //      0.3 below one. d(P1, c0) = ((0.3 + sqrt(0.09 + 4 sin²(π/32))) / 2 + 0.3) / 2.
    // P2 = unit circle about (100, 0, 0): far from both.
    let loops = [
        PointSet::new(circle(16, 1.0, 0.0, 0.1)),
        PointSet::new(circle(32, 1.0, 0.0, 0.3)),
        PointSet::new(circle(16, 1.0, 100.0, 0.0)),
    ];
    let c: Vec<PointSet> = cuts.iter().map(|c| PointSet::new(c.points.clone())).collect();
    let d = |l: usize, k: usize| symmetric_mean_distance(&loops[l], &c[k]);
    assert_close!(d(0, 0), 0.1, 1e-12, "d(P0, c0)");
    let odd = (0.09 + 4.0 * (PI / 32.0).sin().powi(2)).sqrt();
    let want = ((0.3 + odd) / 2.0 + 0.3) / 2.0;
    assert_close!(d(1, 0), want, 1e-12, "d(P1, c0)");
    assert_close!(want, 0.3146, 1e-4, "hand value of d(P1, c0)");
    // The far pairs: every point of P0/P1 is at least 5 - 0.5 - 1 = 3.5 from c1, and P2 is
    // at least 100 - 1 - 1 = 98 from c0 and 100 - 5 - 1.5 = 93.5 from c1.
    assert!(d(0, 1) >= 3.5 && d(1, 1) >= 3.5, "{} {}", d(0, 1), d(1, 1));
    assert!(d(2, 0) >= 98.0 && d(2, 1) >= 93.5, "{} {}", d(2, 0), d(2, 1));
    // d is symmetric in its arguments.
    assert_eq!(symmetric_mean_distance(&c[0], &loops[1]), d(1, 0));

    // Admissible pairs (d <= r_c): (P0, c0) and (P1, c0) only. Greedy by increasing d
    // takes (P0, c0) at 0.1; (P1, c0) is then blocked, and c1 stays unmatched.
    let matrix: Vec<f64> = (0..3).flat_map(|l| (0..2).map(move |k| (l, k))).map(|(l, k)| d(l, k)).collect();
    let m = greedy_match(&matrix, 3, &[1.0, 0.5]);
    assert_eq!(m.len(), 1);
    assert_eq!((m[0].loop_index, m[0].cut_index), (0, 0));
    assert_close!(m[0].distance, 0.1, 1e-12, "matched d");

    // M = 1, C = 2, n = 3: recall 1/2, precision 1/3, F1 = 2 (1/2)(1/3) / (1/2 + 1/3) = 0.4.
    let s = score_segmentation(&loops, &cuts);
    assert_eq!((s.matched, s.cuts, s.loops), (1, 2, 3));
    assert_eq!(s.recall, 0.5);
    assert_eq!(s.precision, 1.0 / 3.0);
    let model = junctura::eval::ModelScore::mean_of(1, "Test", &[s], 0.0);
    let table = Table::from_models(&[model], &["Test"]);
    assert_close!(table.all.f1, 0.4, 1e-15, "F1");
    assert_eq!((table.all.rate, table.all.precision), (0.5, 1.0 / 3.0));
}

#[test]
fn greedy_is_not_the_best_assignment() {
    // Cuts: unit circles at z = 0 (c0) and z = 1 (c1), radius 1 both. Loops: unit circles
    // at z = 0.1 (P0) and z = -0.15 (P1), same angles, so d is the height difference:
    // d(P0,c0) = 0.1, d(P1,c0) = 0.15, d(P0,c1) = 0.9, d(P1,c1) = 1.15 > 1 (inadmissible).
    // Greedy takes (P0,c0), then (P1,c0) and (P0,c1) are blocked: M = 1, although the
    // assignment (P1,c0), (P0,c1) would match both. EVALUATION.md asks for greedy.
    let cuts = [circle_cut(24, 1.0, 0.0, 0.0), circle_cut(24, 1.0, 0.0, 1.0)];
    let loops = [PointSet::new(circle(24, 1.0, 0.0, 0.1)), PointSet::new(circle(24, 1.0, 0.0, -0.15))];
    let c: Vec<PointSet> = cuts.iter().map(|c| PointSet::new(c.points.clone())).collect();
    for (l, k, want) in [(0, 0, 0.1), (1, 0, 0.15), (0, 1, 0.9), (1, 1, 1.15)] {
        assert_close!(symmetric_mean_distance(&loops[l], &c[k]), want, 1e-12, "d(P{l}, c{k})");
    }
    let s = score_segmentation(&loops, &cuts);
    assert_eq!((s.matched, s.cuts, s.loops), (1, 2, 2));
}

// ---------------------------------------------------------------------------------------
// Synthetic meshes.

const RINGS_PER_UNIT: u32 = 2; // ring spacing 0.5

/// A closed cylinder of radius 1 and length 6 along z (64 segments, rings every 0.5),
/// plus a regular tetrahedron of edge `tetra_edge` centred at (0, 0, 3), inside it (so the
/// bounding box stays [-1,1]² × [0,6], diagonal √44). Returns the mesh and the index of
/// the tetrahedron's first face.
fn cylinder_with_tetra(tetra_edge: f32) -> (Vec<[f32; 3]>, Vec<[u32; 3]>, usize) {
    let (mut v, mut t) = junctura::shapes::cylinder(1.0, 6.0, 64, 6 * RINGS_PER_UNIT);
    let s = tetra_edge / (2.0 * 2f32.sqrt());
    let base = v.len() as u32;
    for p in [[1.0, 1.0, 1.0], [1.0, -1.0, -1.0], [-1.0, 1.0, -1.0], [-1.0, -1.0, 1.0]] {
        v.push([s * p[0], s * p[1], 3.0 + s * p[2]]);
    }
    let first = t.len();
    for f in [[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]] {
        t.push([base + f[0], base + f[1], base + f[2]]);
    }
    (v, t, first)
}

/// Labels: the cylinder's faces by band of mean height (`band(z)`), the first two
/// tetrahedron faces 7 and the other two 8.
fn labels(v: &[[f32; 3]], t: &[[u32; 3]], tetra_first: usize, band: impl Fn(f32) -> i32) -> Vec<i32> {
    t.iter()
        .enumerate()
        .map(|(f, tri)| {
            if f >= tetra_first {
                if f < tetra_first + 2 { 7 } else { 8 }
            } else {
                band(tri.iter().map(|&i| v[i as usize][2]).sum::<f32>() / 3.0)
            }
        })
        .collect()
}

fn three_bands(z: f32) -> i32 {
    ((z / 2.0) as i32).min(2) // [0,2) -> 0, [2,4) -> 1, [4,6] -> 2
}

#[test]
fn banded_cylinder_cuts_lengths_and_drop_rule() {
    let diag = 44f64.sqrt();
    let threshold = MIN_CUT_LENGTH_REL * diag; // 0.06633
    // The tetrahedron's cut is the 4 edges between its two face pairs: length 4e.
    // e = 0.0165: 0.066 < 0.06633, dropped; e = 0.0167: 0.0668, kept.
    for (edge, kept) in [(0.0165f32, false), (0.0167f32, true)] {
        let (v, t, first) = cylinder_with_tetra(edge);
        let x = CutExtractor::new(&v, &t).unwrap();
        assert_close!(x.diagonal(), diag, 1e-6, "diagonal");
        let cuts = x.cuts(&labels(&v, &t, first, three_bands)).unwrap();
        let tetra: Vec<&Cut> = cuts.iter().filter(|c| c.labels == [7, 8]).collect();
        assert_eq!(tetra.len(), usize::from(kept), "edge {edge}, threshold {threshold}");
        if let Some(c) = tetra.first() {
            assert_eq!(c.edges.len(), 4);
            assert_close!(c.length, 4.0 * f64::from(edge), 1e-6, "tetra cut length");
        }
        // The two band boundaries, rings at z = 2 and z = 4: 64-gons of perimeter
        // 128 sin(π/64) ≈ 2π, radius ≈ 1.
        let rings: Vec<&Cut> = cuts.iter().filter(|c| c.labels != [7, 8]).collect();
        assert_eq!(rings.len(), 2);
        assert_eq!((rings[0].labels, rings[1].labels), ([0, 1], [1, 2]));
        let perimeter = 128.0 * (PI / 64.0).sin();
        for (c, z) in rings.iter().zip([2.0, 4.0]) {
            assert_eq!(c.edges.len(), 64);
            assert_close!(c.length, perimeter, 1e-5, "ring length at z = {z}");
            assert_close!(c.length, TAU, 0.003, "ring length ≈ 2π");
            assert_close!(c.radius(), 1.0, 5e-4, "ring radius");
            assert!(c.points.iter().all(|p| (p[2] - z).abs() < 1e-6));
            // Points: 64 vertices, plus on each edge of length 2 sin(π/64) = 0.0981 the
            // k - 1 interior points, k = ceil(0.0981 / (0.005 √44 = 0.03317)) = 3.
            let h = SAMPLE_SPACING_REL * diag;
            let k = (2.0 * (PI / 64.0).sin() / h).ceil() as usize;
            assert_eq!(k, 3);
            assert_eq!(c.points.len(), 64 + 64 * (k - 1));
        }
    }
}

#[test]
fn one_key_with_two_components_gives_two_cuts() {
    // Bands 0 | 1 | 0: the key {0, 1} has two separate rings.
    let (v, t, first) = cylinder_with_tetra(0.1);
    let l = labels(&v, &t, first, |z| i32::from((2.0..4.0).contains(&z)));
    let cuts = CutExtractor::new(&v, &t).unwrap().cuts(&l).unwrap();
    let rings: Vec<&Cut> = cuts.iter().filter(|c| c.labels == [0, 1]).collect();
    assert_eq!(rings.len(), 2);
    let heights: Vec<f64> = rings.iter().map(|c| c.points[0][2]).collect();
    assert_close!(heights[0], 2.0, 1e-6, "first ring");
    assert_close!(heights[1], 4.0, 1e-6, "second ring");
}

fn f32_circle(n: usize, r: f32, z: f32) -> Vec<[f32; 3]> {
    (0..n)
        .map(|k| {
            let a = std::f32::consts::TAU * k as f32 / n as f32;
            [r * a.cos(), r * a.sin(), z]
        })
        .collect()
}

fn cylinder_model() -> PsbModel {
    let (vertices, triangles, first) = cylinder_with_tetra(0.01);
    let a = labels(&vertices, &triangles, first, three_bands);
    let b = labels(&vertices, &triangles, first, |z| i32::from(z >= 2.0));
    PsbModel {
        id: 7,
        category: "Tube".into(),
        vertices,
        triangles,
        segmentations: vec![
            Segmentation { name: "7_0".into(), label_per_face: a },
            Segmentation { name: "7_1".into(), label_per_face: b },
        ],
    }
}

#[test]
fn loops_are_resampled_and_scored_per_segmentation() {
    // Segmentation 0 has rings at z = 2 and 4, segmentation 1 the ring at z = 2 only (the
    // tetrahedron, edge 0.01, is dropped in both). Loops: circles of radius 1 at z = 2.1
    // (d = 0.1 to the z = 2 ring), at z = 3.6 (d = 0.4 to the z = 4 ring, 1.6 to the other)
    // and one of radius 0.5 at z = 30 (far). Each loop is 8 points only, resampled every
    // 0.5% of the diagonal before scoring.
    let truth = ModelTruth::new(&cylinder_model()).unwrap();
    let counts: Vec<usize> = truth.segmentations.iter().map(|s| s.cuts.len()).collect();
    assert_eq!(counts, vec![2, 1]);
    let loops = vec![f32_circle(8, 1.0, 2.1), f32_circle(8, 1.0, 3.6), f32_circle(8, 0.5, 30.0)];
    let (sets, per_seg) = truth.score_loops_detailed(&loops).unwrap();
    // An octagon inscribed in the unit circle has perimeter 16 sin(π/8) = 6.1229; at
    // spacing 0.005 √44 that is ceil(184.6) = 185 points.
    let h = truth.spacing();
    assert_eq!(sets[0].len(), (16.0 * (PI / 8.0).sin() / h).ceil() as usize);
    assert_eq!(sets[0].len(), 185);
    // Segmentation 0: both rings matched, n = 3. Segmentation 1: one cut, matched.
    assert_eq!((per_seg[0].matched, per_seg[0].cuts, per_seg[0].loops), (2, 2, 3));
    assert_eq!((per_seg[1].matched, per_seg[1].cuts, per_seg[1].loops), (1, 1, 3));
    let m = truth.score_loops(&loops, 0.75).unwrap();
    assert_eq!((m.matched, m.cuts, m.loops, m.seconds), (1.5, 1.5, 3.0, 0.75));
    assert_eq!(m.recall, 1.0);
    assert_close!(m.precision, 0.5, 1e-15, "precision (2/3 + 1/3) / 2");
    // No loops: precision 0 where there are cuts.
    let none = truth.score_loops(&[], 0.0).unwrap();
    assert_eq!((none.matched, none.recall, none.precision), (0.0, 0.0, 0.0));
    // A NaN coordinate is refused, naming the loop.
    let e = truth.score_loops(&[vec![[f32::NAN, 0.0, 0.0]]], 0.0).unwrap_err();
    assert!(e.to_string().contains("model 7 loop 0 point 0"), "{e}");
}

#[test]
fn human_agreement_of_the_cylinder_by_hand() {
    // Segmentation 0 (rings at 2 and 4) as loops against 1 (ring at 2): M = 1, C = 1,
    // n = 2. Segmentation 1 as loops against 0: M = 1, C = 2, n = 1. Means over the two
    // predictions: M = 1, C = 1.5, n = 1.5, recall (1 + 1/2)/2 = 0.75, precision
    // (1/2 + 1)/2 = 0.75.
    let truth = ModelTruth::new(&cylinder_model()).unwrap();
    let h = human_agreement_model(&truth).unwrap();
    assert_eq!((h.matched, h.cuts, h.loops), (1.0, 1.5, 1.5));
    assert_eq!((h.recall, h.precision, h.seconds), (0.75, 0.75, 0.0));
    // A model with one segmentation has no human agreement.
    let mut one = cylinder_model();
    one.segmentations.truncate(1);
    assert!(human_agreement_model(&ModelTruth::new(&one).unwrap()).is_none());
}

// ---------------------------------------------------------------------------------------
// A PSB-like folder on disk.

fn write_off(path: &Path, v: &[[f32; 3]], t: &[[u32; 3]]) {
    let mut s = format!("OFF\n{} {} 0\n", v.len(), t.len());
    for p in v {
        s += &format!("{} {} {}\n", p[0], p[1], p[2]);
    }
    for f in t {
        s += &format!("3 {} {} {}\n", f[0], f[1], f[2]);
    }
    std::fs::write(path, s).unwrap();
}

fn write_seg(path: &Path, labels: &[i32]) {
    let s: String = labels.iter().map(|l| format!("{l}\n")).collect();
    std::fs::write(path, s).unwrap();
}

fn temp_psb(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("junctura_eval_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("off")).unwrap();
    let m = cylinder_model();
    std::fs::write(dir.join("models.tsv"), "id\tcategory\n7\tTube\n").unwrap();
    write_off(&dir.join("off/7.off"), &m.vertices, &m.triangles);
    std::fs::create_dir_all(dir.join("seg/7")).unwrap();
    // Written as 7_0 and 7_10 to check the numeric order (7_10 after 7_0, not before 7_2).
    write_seg(&dir.join("seg/7/7_10.seg"), &m.segmentations[1].label_per_face);
    write_seg(&dir.join("seg/7/7_0.seg"), &m.segmentations[0].label_per_face);
    dir
}

#[test]
fn folder_round_trip_and_loops_file_scoring() {
    let dir = temp_psb("folder");
    let psb = Psb::open(&dir).unwrap();
    let model = psb.load(7).unwrap();
    let names: Vec<&str> = model.segmentations.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, vec!["7_0", "7_10"]);
    assert_eq!(model.segmentations[0].label_per_face, cylinder_model().segmentations[0].label_per_face);

    let mut file = LoopsFile { method: "circles".into(), ..Default::default() };
    file.params.insert("note".into(), "hand-made".into());
    file.models.insert(
        7,
        ModelLoops {
            loops: vec![f32_circle(8, 1.0, 2.1), f32_circle(8, 1.0, 3.6), f32_circle(8, 0.5, 30.0)],
            seconds: 2.0,
        },
    );
    let path = dir.join("loops.json");
    file.write(&path).unwrap();
    let back = LoopsFile::read(&path).unwrap();
    assert_eq!(back, file);
    let table = score_loops_file(&psb, &back, &[] as &[&str]).unwrap();
    // As in `loops_are_resampled_and_scored_per_segmentation`: M = 1.5, C = 1.5, n = 3.
    let row = table.row("Tube").unwrap();
    assert_eq!((row.models, row.matched, row.cuts, row.loops), (1, 1.5, 1.5, 3.0));
    assert_eq!((row.rate, row.precision, row.seconds), (1.0, 0.5, 2.0));
    assert_close!(row.f1, 2.0 / 3.0, 1e-15, "F1");
    let json: serde_json::Value = serde_json::to_value(&table).unwrap();
    assert_eq!(json["categories"]["Tube"]["loops"], 3.0);
    assert_eq!(json["categories"]["all"]["rate"], 1.0);
    println!("{table}");

    let human = human_agreement(&psb, &["Tube"]).unwrap();
    assert_eq!(human.all.matched, 1.0);

    // A model the folder does not list, an unknown category, a short segmentation.
    let mut stray = back.clone();
    stray.models.insert(8, ModelLoops::default());
    let e = score_loops_file(&psb, &stray, &[] as &[&str]).unwrap_err();
    assert!(matches!(&e, JuncturaError::InvalidParameter { name, .. } if name == "models"), "{e}");
    let e = score_loops_file(&psb, &back, &["Teddy"]).unwrap_err();
    assert!(e.to_string().contains("one of Tube"), "{e}");
    write_seg(&dir.join("seg/7/7_3.seg"), &[0, 1, 2]);
    let e = psb.load(7).unwrap_err();
    let faces = cylinder_model().triangles.len();
    assert!(
        matches!(&e, JuncturaError::Io { path, reason } if path.ends_with("7_3.seg") && *reason == format!("3 labels but the mesh has {faces} faces")),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

// ---------------------------------------------------------------------------------------
// The real benchmark, when it is there.

mod common;

fn shared_psb() -> Option<Psb> {
    Some(Psb::open(&common::psb_dir()?).unwrap())
}

#[test]
fn psb_own_cuts_score_one_hundred_percent() {
    let Some(psb) = shared_psb() else { return };
    for id in [1, 81, 121, 161, 183, 281, 361, 381] {
        let truth = ModelTruth::new(&psb.load(id).unwrap()).unwrap();
        assert!(truth.segmentations.len() >= 5);
        for s in &truth.segmentations {
            let loops: Vec<PointSet> = s.cuts.iter().map(|c| PointSet::new(c.points.clone())).collect();
            let score = score_segmentation(&loops, &s.cuts);
            assert!(score.cuts > 0, "model {id} {} has no cut", s.name);
            assert_eq!(score.matched, score.cuts, "model {id} {}", s.name);
            assert_eq!((score.recall, score.precision), (1.0, 1.0), "model {id} {}", s.name);
        }
    }
}

#[test]
fn psb_human_agreement_is_plausible() {
    let Some(psb) = shared_psb() else { return };
    let table = human_agreement(&psb, &["Teddy", "Human"]).unwrap();
    println!("{table}");
    for (c, r) in &table.categories {
        assert_eq!(r.models, 10, "{c}");
        // Each model's mean n equals its mean C (every segmentation serves as prediction
        // once and as ground truth k - 1 times), so loops = cuts and precision = rate.
        assert_close!(r.loops, r.cuts, 1e-9, "{c} loops vs cuts");
        assert_close!(r.precision, r.rate, 1e-12, "{c} precision vs rate");
    }
    // People agree on teddy bears far more than on human bodies.
    let (teddy, human) = (table.row("Teddy").unwrap(), table.row("Human").unwrap());
    assert!(teddy.f1 > 0.8 && teddy.f1 < 1.0, "Teddy F1 {}", teddy.f1);
    assert!(human.f1 > 0.2 && human.f1 < 0.7, "Human F1 {}", human.f1);
    assert!(teddy.f1 > human.f1 + 0.2);
}

/// On real models the crease loops sit closer to people's cuts than the planar sections
/// they start from: over every candidate near a human cut (within 1.5 cut radii either
/// way), the mean distance to the nearest cut, in cut radii, drops; every crease loop is a
/// closed path of distinct mesh vertices that encircles its cut's axis.
#[test]
fn psb_crease_loops_move_toward_human_cuts() {
    use junctura::eval::resample_loop;
    use junctura::junction::improved::{CANDIDATE_QUANTILE, candidate_cuts, handle_loop, junctura_descriptor};
    let Some(psb) = shared_psb() else { return };
    let (mut planar_sum, mut crease_sum, mut pairs, mut moved) = (0.0, 0.0, 0usize, 0usize);
    for id in [1, 161, 183, 281] {
        let model = psb.load(id).unwrap();
        let truth = ModelTruth::new(&model).unwrap();
        let mesh = junctura::TriMesh::new(model.vertices.clone(), model.triangles.clone()).unwrap();
        let f =
            junctura::sdf::compute_shape_radius(&mesh, &junctura::sdf::SdfParams::default()).unwrap().radius_per_vertex;
        let d = junctura_descriptor(&mesh, &f, 20).unwrap();
        let h = junctura::baselines::mean_curvature(&mesh);
        let cuts: Vec<(PointSet, f64)> = truth
            .segmentations
            .iter()
            .flat_map(|s| s.cuts.iter().map(|c| (PointSet::new(c.points.clone()), c.radius())))
            .collect();
        let nearest = |points: &[[f32; 3]]| {
            let set = PointSet::new(resample_loop(points, truth.spacing()));
            cuts.iter().map(|(c, r)| symmetric_mean_distance(&set, c) / r).fold(f64::INFINITY, f64::min)
        };
        let positions: std::collections::HashSet<[u32; 3]> =
            mesh.vertices().iter().map(|p| p.map(f32::to_bits)).collect();
        for c in candidate_cuts(&mesh, &f, &d, CANDIDATE_QUANTILE) {
            let l = handle_loop(&mesh, &h, &c);
            if l.points == c.ring.points {
                continue;
            }
            moved += 1;
            assert!(l.closed && l.len() >= 3, "model {id}: a crease loop of {} points", l.len());
            assert!(l.points.iter().all(|p| positions.contains(&p.map(f32::to_bits))), "model {id}: off the vertices");
            let distinct: std::collections::HashSet<[u32; 3]> = l.points.iter().map(|p| p.map(f32::to_bits)).collect();
            assert_eq!(distinct.len(), l.len(), "model {id}: a crease loop repeats a vertex");
            assert!(
                l.encircles(c.ring.centroid(), c.toward_thin),
                "model {id}: a crease loop does not encircle its axis"
            );
            let (dp, dc) = (nearest(&c.ring.points), nearest(&l.points));
            if dp.min(dc) <= 1.5 {
                planar_sum += dp;
                crease_sum += dc;
                pairs += 1;
            }
        }
    }
    let (planar, crease) = (planar_sum / pairs as f64, crease_sum / pairs as f64);
    println!("{moved} loops moved; near a human cut ({pairs}): planar {planar:.3}, crease {crease:.3} cut radii");
    assert!(pairs > 100, "{pairs} candidates near a human cut");
    assert!(crease < 0.95 * planar, "crease loops {crease:.3} against planar sections {planar:.3} cut radii");
}

/// Under noise, the extraction is told how much was smoothed off (`removed_noise`): on
/// octopus and ant models with noise of σ = 5 % of the diagonal along the normals (the
/// evaluation's `--noise 0.05`, another seed), `analyze` keeps fewer loops and a higher F1
/// than the same extraction, on the same smoothed surface and fields, scoring every cut as
/// on a clean mesh (the bumps the noise leaves along thin limbs pass for junctions there).
#[test]
fn psb_noise_aware_scores_drop_false_loops() {
    use junctura::analysis::{AnalyzeParams, Denoise, analysed_mesh, analyze};
    use junctura::junction::{ExtractParams, Method, extract_junctions};
    let Some(psb) = shared_psb() else { return };
    let (mut aware, mut blind) = (Vec::new(), Vec::new());
    for id in [85, 121, 127] {
        let model = psb.load(id).unwrap();
        let truth = ModelTruth::new(&model).unwrap();
        let clean = junctura::TriMesh::new(model.vertices.clone(), model.triangles.clone()).unwrap();
        let noisy = junctura::mesh::denoise::with_normal_noise(&clean, 0.05, 11).unwrap();
        let a = analyze(&noisy, &AnalyzeParams::new(), &junctura::progress::Silent).unwrap();
        assert!(a.denoise.passes > 0 && (0.03..0.07).contains(&a.denoise.removed), "model {id}: {:?}", a.denoise);
        let (smoothed, _) =
            analysed_mesh(&noisy, Method::Junctura, Denoise::Auto, &junctura::progress::Silent).unwrap();
        let b =
            extract_junctions(smoothed.as_ref().unwrap(), &a.shape_radius, &a.descriptor, &ExtractParams::default())
                .unwrap();
        for (scores, e) in [(&mut aware, &a.extraction), (&mut blind, &b)] {
            let loops: Vec<Vec<[f32; 3]>> = e.junctions.iter().map(|j| j.loop_points.clone()).collect();
            scores.push(truth.score_loops(&loops, 0.0).unwrap());
        }
    }
    let (aware, blind) = (CategoryRow::from_models(&aware), CategoryRow::from_models(&blind));
    println!("noise-aware: {aware:?}; scored as clean: {blind:?}");
    // 28 loops against 35 since the smoothing amplifies no shape (v3.8).
    assert!(aware.loops < 0.9 * blind.loops, "loops {} against {}", aware.loops, blind.loops);
    assert!(aware.f1 > blind.f1 + 0.05, "F1 {:.3} against {:.3}", aware.f1, blind.f1);
}

/// Noise of σ = 5 % of the diagonal along the normals (another seed than the evaluation's)
/// costs less than the 5 points on models with limbs of every thickness: the
/// smoothing amplifies nothing, so it can run long enough to remove the noise (F1 0.762
/// clean, 0.804 noisy; with Taubin's μ = −0.53 and 5 times the passes to a clean roughness,
/// 0.637).
#[test]
fn psb_five_percent_noise_costs_little() {
    use junctura::analysis::{AnalyzeParams, analyze};
    let Some(psb) = shared_psb() else { return };
    let (mut clean_scores, mut noisy_scores) = (Vec::new(), Vec::new());
    for id in [85, 121, 161, 185, 297] {
        let model = psb.load(id).unwrap();
        let truth = ModelTruth::new(&model).unwrap();
        let clean = junctura::TriMesh::new(model.vertices.clone(), model.triangles.clone()).unwrap();
        let noisy = junctura::mesh::denoise::with_normal_noise(&clean, 0.05, 11).unwrap();
        for (scores, mesh) in [(&mut clean_scores, &clean), (&mut noisy_scores, &noisy)] {
            let a = analyze(mesh, &AnalyzeParams::new(), &junctura::progress::Silent).unwrap();
            let loops: Vec<Vec<[f32; 3]>> = a.extraction.junctions.iter().map(|j| j.loop_points.clone()).collect();
            let score = truth.score_loops(&loops, 0.0).unwrap();
            println!("model {id}: {} loops, F1 {:.3}", score.loops, CategoryRow::from_models([&score]).f1);
            scores.push(score);
        }
    }
    let (clean, noisy) = (CategoryRow::from_models(&clean_scores).f1, CategoryRow::from_models(&noisy_scores).f1);
    println!("clean F1 {clean:.3}, noisy F1 {noisy:.3}");
    assert!(noisy > clean - 0.05, "noisy {noisy:.3} against clean {clean:.3}");
}
