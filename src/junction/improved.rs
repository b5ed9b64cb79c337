//! junctura's junction extraction (the default method): propose many candidate cuts, measure
//! each, keep the ones a classifier says people make.
//!
//! Built from what the paper's steps get wrong on real meshes (see `docs/quality-log.md`):
//! 1. **Descriptor** ([`junctura_descriptor`]): [JASD] Eq. (2) applied to log f after
//!    [`SMOOTH_PASSES`] averaging passes on the mesh graph, so the variation is scale-free
//!    and ray noise (2–3 % of f) is averaged away.
//! 2. **Peak candidates**: seeds at the descriptor peaks above the
//!    `max(threshold_quantile, 0.7)` quantile (non-maximum suppression within one shape
//!    radius). Per seed, the *thin side* of its neighbourhood (f below the neighbourhood
//!    median) gives a medial point and the limb axis (least-variance direction of its
//!    normals, which are orthogonal to a tube's axis); cross-sections orthogonal to the axis
//!    are scanned and the cut is the first body-to-limb transition from the thick side
//!    followed by [`STABLE_RUN`] rings (a section that is not a ring within 2 limb radii
//!    counts as body), else where the perimeter drops most. On a flat limb (an ear, a fin:
//!    the thin side's normals mostly one way, [`PLATE`]) with no such ring, the same scan
//!    runs along the plate with a wider scanner ([`PLATE_WIDENING`]); such a cut must stick
//!    out ([`FLAT_PROTRUSION`]) and the shape radius must change across it
//!    ([`FLAT_DESCRIPTOR`]).
//! 3. **Skeleton candidates** ([`super::skeleton`]): branch starts, necks (perimeter minima),
//!    bends and steps of a level-set skeleton of the geodesic distance from an extremity,
//!    cut orthogonally to the skeleton: the joints where the radius barely changes (elbows,
//!    knees) and those where it changes with no narrowing (a wrist on a flat palm).
//!    **Axis necks** ([`super::axis_necks`]): sections square to each principal axis of a
//!    large piece that narrow between two wider runs (a teddy's neck, whose arms leave at
//!    its height, where the skeleton's level sets run slanted); the classifier scores them
//!    as necks and is not fitted on them.
//! 4. **Features** per candidate ([`cut_features`]): its size against the median shape radius
//!    and the bounding box, the perimeters of the sections one and two loop radii to either
//!    side, the curvature and descriptor along it, the area of the part it cuts off and
//!    whether it separates the mesh, and its source.
//! 5. **Selection**: gradient-boosted trees ([`super::CutModel::compiled`], fitted once on
//!    the PSB development split with `make fit-cuts`, one model for every category;
//!    [`ExtractParams::cut_model`] takes another fit) predict the
//!    fraction of people who cut there; candidates above [`CUT_THRESHOLD`] are kept by
//!    decreasing prediction, dropping those whose centre is within [`CUT_DUPLICATE`] loop
//!    radii of a kept one unless the two cut limbs side by side (a neck between shoulders:
//!    axes apart, neither on the other's cut-off side) and those that cut the end of a kept
//!    cut's limb again, less than [`STUB_PROTRUSION`] radii long. Localised skeleton bends on a limb
//!    (their loop cuts the mesh in two; a handle's does not) are kept as joints (a rigger's
//!    elbow) whatever the prediction, and steps that cut off a large part fill the gaps
//!    the kept cuts leave ([`STEP_SCORE`]).
//! 6. **Loops** ([`handle_loop`]): each kept cut's section moves onto the crease near it
//!    ([`crate::loops::crease_loop`]: the cheapest closed path along mesh edges around the
//!    axis within one loop radius of the plane, concave edges cheap), where people cut; the
//!    joint stays on the section's axis ([`joint_of`]).

use super::graph::{dijkstra, quantile};
use super::kept_candidates::{CandidateCache, Candidates};
use super::skeleton::{self, SkeletonParams};
use super::{Cut, ExtractParams, Found};
use crate::descriptor::{KnnGraph, junction_descriptor_with};
use crate::error::Result;
use crate::loops::{SectionTree, symmetric_eigen};
use crate::mesh::TriMesh;
use glam::{DMat3, DVec3, Vec3};
use std::sync::Arc;

/// Averaging passes of log f on the mesh graph before the variation is measured.
pub const SMOOTH_PASSES: usize = 30;
/// Neighbourhood radius of a seed, in shape radii.
const NEIGHBOURHOOD: f32 = 3.0;
/// Non-maximum suppression radius, in shape radii.
const SUPPRESSION: f32 = 1.0;
/// Offsets scanned on each side of the medial point, in limb radii, and their count.
const SCAN_REACH: f32 = 3.0;
const SCAN_STEPS: usize = 31;
/// The scanner's radius in limb radii: wider sections are body.
const SCAN_RADIUS: f32 = 2.0;
/// Peaks above this descriptor quantile are candidate seeds.
#[doc(hidden)]
pub const CANDIDATE_QUANTILE: f32 = 0.7;
/// At most this many seeds, the strongest (a clean PSB model has up to about 500; a mesh
/// ruined by noise has thousands, each costing a scan).
const MAX_SEEDS: usize = 800;
/// Consecutive rings that make a body-to-limb transition stable.
const STABLE_RUN: usize = 3;
/// Skeleton thresholds (ring radii, radians): loose, since the classifier chooses.
pub(super) const SKELETON: SkeletonParams = SkeletonParams {
    branches: true,
    min_branch_length: 1.5,
    branch_offset: 0.5,
    neck_window: 2.0,
    neck_depth: 0.05,
    bend_window: 1.5,
    bend_angle: 0.35,
    step_window: 1.0,
    step_ratio: STEP_RATIO,
};

/// `passes` rounds of averaging every vertex with its one-ring (uniform weights).
pub fn smooth_on_mesh(mesh: &TriMesh, values: &[f32], passes: usize) -> Vec<f32> {
    use rayon::prelude::*;
    let adj = mesh.adjacency();
    let mut a = values.to_vec();
    let mut b = vec![0.0f32; a.len()];
    for _ in 0..passes {
        b.par_iter_mut().enumerate().for_each(|(i, out)| {
            let nb = adj.neighbors(i);
            let s: f32 = nb.iter().map(|&j| a[j as usize]).sum();
            *out = (a[i] + s) / (1 + nb.len()) as f32;
        });
        std::mem::swap(&mut a, &mut b);
    }
    a
}

/// log f smoothed on the mesh graph ([`SMOOTH_PASSES`] passes).
pub fn smoothed_log_radius(mesh: &TriMesh, shape_radius: &[f32]) -> Vec<f32> {
    let logs: Vec<f32> = shape_radius.iter().map(|&f| f.max(f32::MIN_POSITIVE).ln()).collect();
    smooth_on_mesh(mesh, &logs, SMOOTH_PASSES)
}

/// junctura's descriptor: [JASD] Eq. (2) on the smoothed log shape radius (dimensionless).
///
/// # Errors
/// Those of [`KnnGraph::new`].
pub fn junctura_descriptor(mesh: &TriMesh, shape_radius: &[f32], k_neighbors: usize) -> Result<Vec<f32>> {
    let g = smoothed_log_radius(mesh, shape_radius);
    let graph = KnnGraph::new(mesh.vertices(), k_neighbors)?;
    Ok(junctura_descriptor_with(&graph, &g))
}

/// [`junctura_descriptor`] from the vertices' neighbour graph and the
/// [`smoothed_log_radius`], both already computed.
pub fn junctura_descriptor_with(graph: &KnnGraph, smoothed_log: &[f32]) -> Vec<f32> {
    junction_descriptor_with(graph, smoothed_log)
}

/// The grid cell of `p` for cells of side `cell`.
fn cell_of(p: Vec3, cell: f32) -> (i32, i32, i32) {
    let k = (p / cell).floor();
    (k.x as i32, k.y as i32, k.z as i32)
}

/// At most `limit` peak vertices above `floor`, by decreasing descriptor, with non-maximum
/// suppression (radius `SUPPRESSION` f).
fn ranked_peaks(mesh: &TriMesh, f: &[f32], descriptor: &[f32], floor: f32, limit: usize) -> Vec<u32> {
    use rayon::slice::ParallelSliceMut;
    let mut order: Vec<u32> = (0..descriptor.len() as u32).filter(|&v| descriptor[v as usize] > floor).collect();
    // A total order (ties by index): the parallel sort gives the sequential one's order.
    order.par_sort_unstable_by(|&a, &b| descriptor[b as usize].total_cmp(&descriptor[a as usize]).then(a.cmp(&b)));
    let mut kept: Vec<u32> = Vec::new();
    let mut grid: std::collections::HashMap<(i32, i32, i32), Vec<u32>> = std::collections::HashMap::new();
    let cell = quantile(f, 0.5).max(f32::MIN_POSITIVE) * SUPPRESSION;
    for v in order {
        let p = mesh.position(v as usize);
        let r = SUPPRESSION * f[v as usize];
        let reach = (r / cell).ceil();
        let (kx, ky, kz) = cell_of(p, cell);
        let mut blocked = false;
        if (2.0 * reach + 1.0).powi(3) > kept.len().max(27) as f32 {
            // More cells to visit than peaks kept (a radius far above the median): the
            // same answer from the kept peaks themselves.
            blocked = kept.iter().any(|&q| mesh.position(q as usize).distance(p) < r);
        } else {
            let reach = reach as i32;
            'search: for dx in -reach..=reach {
                for dy in -reach..=reach {
                    for dz in -reach..=reach {
                        // Past i32's range there is no cell (cell_of saturates).
                        let (Some(x), Some(y), Some(z)) = (kx.checked_add(dx), ky.checked_add(dy), kz.checked_add(dz))
                        else {
                            continue;
                        };
                        if let Some(list) = grid.get(&(x, y, z))
                            && list.iter().any(|&q| mesh.position(q as usize).distance(p) < r)
                        {
                            blocked = true;
                            break 'search;
                        }
                    }
                }
            }
        }
        if !blocked {
            kept.push(v);
            if kept.len() == limit {
                break;
            }
            grid.entry((kx, ky, kz)).or_default().push(v);
        }
    }
    kept
}

/// The limb frame at a seed: where the limb's medial axis is and which way it runs.
#[derive(Debug, Clone, Copy)]
struct LimbFrame {
    /// Medial point of the seed's thin side.
    medial: Vec3,
    /// Unit axis toward the thin side: the least-variance direction of the thin side's
    /// normals (orthogonal to a tube's axis).
    axis: Vec3,
    /// Limb radius: the thin side's median shape radius.
    limb: f32,
    /// On a flat limb (an ear, a fin, a flipper: the thin side's normals mostly along one
    /// direction, [`PLATE`]), the unit direction in its plane from the thick side's
    /// centroid to the thin side's: the axis of the cut looked for when the tube's fails.
    /// `None` on a tube.
    plate: Option<Vec3>,
}

/// The thin side of a seed is a plate when its normals' second moment across their main
/// direction is below this share of the moment along it (a tube's two are equal; the
/// seeds on Suzanne's ears give 0.05-0.85, those on the coarsest one mostly 0.15-0.25).
const PLATE: f32 = 0.3;
/// A flat limb is as wide as several times its thickness: its cut is looked for with the
/// scanner this many times wider, in turn, until one finds a ring.
const PLATE_WIDENING: [f32; 3] = [3.0, 6.0, 12.0];

/// The limb frame at a seed ([`LimbFrame`]).
fn limb_frame(mesh: &TriMesh, f: &[f32], seed: u32, scratch: &mut Vec<f32>) -> Option<LimbFrame> {
    let reach = NEIGHBOURHOOD * f[seed as usize];
    let nb = dijkstra(mesh, &[(seed, 0.0)], None, reach, scratch);
    if nb.len() < 12 {
        return None;
    }
    let fs: Vec<f32> = nb.iter().map(|&(v, _)| f[v as usize]).collect();
    let med = quantile(&fs, 0.5);
    let (thin, thick): (Vec<u32>, Vec<u32>) = nb.iter().map(|&(v, _)| v).partition(|&v| f[v as usize] < med);
    if thin.len() < 6 || thick.is_empty() {
        return None;
    }
    let mut cov = DMat3::ZERO;
    let mut medial = Vec3::ZERO;
    let mut thin_c = Vec3::ZERO;
    for &v in &thin {
        let n = mesh.normal(v as usize).as_dvec3();
        cov += DMat3::from_cols(n * n.x, n * n.y, n * n.z);
        let p = mesh.position(v as usize);
        medial += p - mesh.normal(v as usize) * f[v as usize];
        thin_c += p;
    }
    medial /= thin.len() as f32;
    thin_c /= thin.len() as f32;
    let thick_c = thick.iter().map(|&v| mesh.position(v as usize)).sum::<Vec3>() / thick.len() as f32;
    let eig = symmetric_eigen(cov);
    let mut axis: DVec3 = eig.vectors[2];
    let outward = thin_c - thick_c;
    if axis.dot(outward.as_dvec3()) < 0.0 {
        axis = -axis;
    }
    let limb = quantile(&thin.iter().map(|&v| f[v as usize]).collect::<Vec<_>>(), 0.5);
    let axis = axis.as_vec3().normalize_or_zero();
    let toward = outward.normalize_or_zero();
    let n = eig.vectors[0].as_vec3().normalize_or_zero();
    let in_plane = (toward - n * n.dot(toward)).normalize_or_zero();
    let plate = (eig.values[1] < f64::from(PLATE) * eig.values[0] && in_plane != Vec3::ZERO).then_some(in_plane);
    (axis != Vec3::ZERO && limb > 0.0).then_some(LimbFrame { medial, axis, limb, plate })
}

/// The cut of a seed's limb: [`cut_at`] along its axis, and on a flat limb that finds none,
/// along the direction in its plane with the scanner widened ([`PLATE_WIDENING`]).
/// Returns the ring, the axis it was cut along and whether it is a flat limb's.
fn limb_cut(tree: &SectionTree, frame: &LimbFrame) -> Option<(crate::loops::Polyline, Vec3, bool)> {
    if let Some(ring) = cut_at(tree, frame.medial, frame.axis, frame.limb) {
        return Some((ring, frame.axis, false));
    }
    let along = frame.plate?;
    PLATE_WIDENING.iter().find_map(|&k| Some((cut_at(tree, frame.medial, along, k * frame.limb)?, along, true)))
}

/// The cut at a seed: the ring where the perimeter drops most from body to limb.
fn cut_at(tree: &SectionTree, medial: Vec3, axis: Vec3, limb: f32) -> Option<crate::loops::Polyline> {
    let reach = SCAN_REACH * limb;
    let offsets: Vec<f32> =
        (0..SCAN_STEPS).map(|i| -reach + 2.0 * reach * i as f32 / (SCAN_STEPS - 1) as f32).collect();
    let samples = tree.scan(medial, axis, SCAN_RADIUS * limb, reach * 1.01, &offsets).ok()?;
    // A section that is no ring (wider than the scanner) counts as body: a perimeter larger
    // than any ring's.
    let body = std::f32::consts::TAU * SCAN_RADIUS * limb * 1.5;
    let per: Vec<f32> = samples.iter().map(|s| s.perimeter.unwrap_or(body)).collect();
    let mut best: Option<(f32, usize)> = None;
    for i in 1..per.len() {
        if samples[i].ring.is_none() {
            continue;
        }
        let drop = per[i - 1] - per[i];
        if drop > 0.0 && best.is_none_or(|b| drop > b.0) {
            best = Some((drop, i));
        }
    }
    // The body-to-limb transition nearest the thick side that is followed by a stable run of
    // rings; the largest drop when there is none (it walks down tapering limbs otherwise).
    let (_, mut i) = best?;
    if let Some(j) = (1..per.len().saturating_sub(STABLE_RUN - 1))
        .find(|&j| samples[j - 1].ring.is_none() && samples[j..j + STABLE_RUN].iter().all(|s| s.ring.is_some()))
    {
        i = j;
    }
    let ring = samples.into_iter().nth(i)?.ring?;
    (ring.closed && ring.len() >= 3 && !ring.self_intersects()).then_some(ring)
}

/// The plane cut orthogonal to the skeleton at a candidate: the ring around the skeleton
/// point, within `SCAN_RADIUS` ring radii of it.
fn skeleton_cut(tree: &SectionTree, c: &skeleton::Candidate) -> Option<crate::loops::Polyline> {
    let scanner = tree.scanner(c.center, c.axis, SCAN_RADIUS * c.radius, c.radius).ok()?;
    let ring = scanner.ring_at(0.0)?;
    (ring.closed && ring.len() >= 3 && !ring.self_intersects()).then_some(ring)
}

/// Where a candidate cut came from.
#[doc(hidden)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CandidateKind {
    Peak,
    Neck,
    /// A neck along a principal axis of a piece ([`super::axis_necks`]): scored as a
    /// [`CandidateKind::Neck`], and not among the candidates the classifier is fitted on.
    AxisNeck,
    Bend,
    Branch,
    Step,
}

/// A candidate cut and its measured features (development: see `docs/quality-log.md`).
#[doc(hidden)]
#[derive(Debug, Clone)]
pub struct CandidateCut {
    pub kind: CandidateKind,
    pub ring: crate::loops::Polyline,
    /// The loop's centroid and its mean distance from it.
    pub center: Vec3,
    pub radius: f32,
    pub toward_thin: Vec3,
    /// Descriptor at the seed (peaks) or the skeleton strength.
    pub strength: f32,
    /// Loop radius over the median smoothed shape radius.
    pub radius_rel: f32,
    /// Perimeters of the sections at −2, −1, +1, +2 loop radii along the normal (toward the
    /// thin side), over the loop's perimeter; 3 where there is no ring (body).
    pub section_ratio: [f32; 4],
    /// Median of H · r over the loop (0.5 on a plain tube, lower at a concave crease), clamped
    /// to [−3, 3] (slivers give wild values).
    pub curvature: f32,
    /// Mean descriptor over the loop.
    pub descriptor: f32,
    /// Area of the smaller side of the loop over the mesh's area (0.5 when it does not
    /// separate the mesh).
    pub part_area: f32,
    /// Whether the loop separates the mesh.
    pub separates: bool,
    /// The bend angle over twice the window (bends only).
    pub wide_angle: f32,
    /// How far the part the loop cuts off reaches beyond the loop's plane, over the loop's
    /// radius (infinite when the loop does not separate the mesh).
    pub protrusion: f32,
    /// Whether the cut is a flat limb's, found along its plane ([`LimbFrame::plate`]).
    pub flat: bool,
}

/// The values interpolated at a slice's sites: their mean and their median.
fn at_sites(ring: &crate::loops::Polyline, values: &[f32]) -> (f32, f32) {
    use crate::loops::Site;
    let mut v: Vec<f32> = ring
        .sites
        .iter()
        .map(|site| match *site {
            Site::Vertex(v) => values[v as usize],
            Site::Edge { a, b, t } => values[a as usize] * (1.0 - t) + values[b as usize] * t,
        })
        .collect();
    if v.is_empty() {
        return (0.0, 0.0);
    }
    let mean = v.iter().sum::<f32>() / v.len() as f32;
    let mid = v.len() / 2;
    let (_, median, _) = v.select_nth_unstable_by(mid, f32::total_cmp);
    (mean, *median)
}

/// Buffers of [`part_split`], reused across its calls on one thread: a side per vertex (0
/// everywhere between calls), the vertices given a side, the two floods' queues.
#[derive(Debug, Default)]
struct SplitScratch {
    side: Vec<u8>,
    touched: Vec<u32>,
    queues: [std::collections::VecDeque<u32>; 2],
}

/// How a loop splits its mesh: (area of the smaller side over the mesh's area, `true` when
/// the loop separates the mesh, the height of the smaller side above the loop's plane).
/// Floods both sides at once from the vertices next to the loop, never crossing its plane
/// within its reach (the ring's farthest point from its centre, plus one edge), so the cost
/// is that of the smaller side; a loop that does not separate (around a handle) is found
/// when the floods meet. `scratch` holds the per-vertex sides, reset before returning, so a
/// call costs what it floods, not the mesh's size.
fn part_split(
    mesh: &TriMesh,
    ring: &crate::loops::Polyline,
    areas: &[f32],
    total: f32,
    scratch: &mut SplitScratch,
) -> (f32, bool, f32) {
    if scratch.side.len() != mesh.vertex_count() {
        scratch.side = vec![0; mesh.vertex_count()];
    }
    let split = flood_sides(mesh, ring, areas, total, scratch);
    for &v in &scratch.touched {
        scratch.side[v as usize] = 0;
    }
    scratch.touched.clear();
    split
}

/// [`part_split`]'s floods, leaving the sides they set in `scratch`.
fn flood_sides(
    mesh: &TriMesh,
    ring: &crate::loops::Polyline,
    areas: &[f32],
    total: f32,
    scratch: &mut SplitScratch,
) -> (f32, bool, f32) {
    use crate::loops::Site;
    let c = ring.centroid();
    let n = ring.plane_normal();
    let mut reach = ring.segments().map(|(a, b)| a.distance(c).max(b.distance(c))).fold(0.0f32, f32::max);
    let mut longest = 0.0f32;
    for site in &ring.sites {
        if let Site::Edge { a, b, .. } = *site {
            longest = longest.max(mesh.position(a as usize).distance(mesh.position(b as usize)));
        }
    }
    reach += longest;
    let blocked = |u: u32, v: u32| {
        let (pu, pv) = (mesh.position(u as usize), mesh.position(v as usize));
        ((pu - c).dot(n) >= 0.0) != ((pv - c).dot(n) >= 0.0) && pu.distance(c) <= reach && pv.distance(c) <= reach
    };
    let SplitScratch { side, touched, queues } = scratch;
    for q in queues.iter_mut() {
        q.clear();
    }
    let mut area = [0.0f32; 2];
    for site in &ring.sites {
        if let Site::Edge { a, b, .. } = *site {
            for v in [a, b] {
                let k = usize::from((mesh.position(v as usize) - c).dot(n) >= 0.0);
                if side[v as usize] == 0 {
                    side[v as usize] = k as u8 + 1;
                    touched.push(v);
                    area[k] += areas[v as usize];
                    queues[k].push_back(v);
                }
            }
        }
    }
    if queues.iter().any(std::collections::VecDeque::is_empty) {
        return (0.5, false, f32::INFINITY);
    }
    let adj = mesh.adjacency();
    loop {
        for k in 0..2 {
            let Some(v) = queues[k].pop_front() else {
                // The height of the part cut off above the loop's plane.
                let height = touched
                    .iter()
                    .filter(|&&u| side[u as usize] == k as u8 + 1)
                    .map(|&u| (mesh.position(u as usize) - c).dot(n).abs())
                    .fold(0.0f32, f32::max);
                return ((area[k] / total).min(0.5), true, height);
            };
            for &u in adj.neighbors(v as usize) {
                if blocked(v, u) {
                    continue;
                }
                match side[u as usize] {
                    0 => {
                        side[u as usize] = k as u8 + 1;
                        touched.push(u);
                        area[k] += areas[u as usize];
                        queues[k].push_back(u);
                    }
                    s if s == 2 - k as u8 => return (0.5, false, f32::INFINITY),
                    _ => {}
                }
            }
        }
    }
}

/// Every candidate cut (peaks down to the `floor_quantile` of the descriptor, and the
/// skeleton's necks, bends and branch starts under `skeleton`), without de-duplication.
#[doc(hidden)]
pub fn candidate_cuts(
    mesh: &TriMesh,
    shape_radius: &[f32],
    descriptor: &[f32],
    floor_quantile: f32,
) -> Vec<CandidateCut> {
    candidates_and_sections(mesh, shape_radius, None, descriptor, floor_quantile).0
}

/// [`candidate_cuts`] and the face tree they were cut with.
/// `smoothed_log` is [`smoothed_log_radius`] of `shape_radius` when the caller has it.
fn candidates_and_sections<'m>(
    mesh: &'m TriMesh,
    shape_radius: &[f32],
    smoothed_log: Option<&[f32]>,
    descriptor: &[f32],
    floor_quantile: f32,
) -> (Vec<CandidateCut>, SectionTree<'m>, Vec<f32>) {
    use rayon::prelude::*;
    let f: Vec<f32> = match smoothed_log {
        Some(g) => g.iter().map(|&x| x.exp()).collect(),
        None => smoothed_log_radius(mesh, shape_radius).into_iter().map(f32::exp).collect(),
    };
    let med = quantile(&f, 0.5);
    let floor = quantile(descriptor, floor_quantile);
    // The skeleton's level tree (one sequential sweep) is built while the other threads
    // compute the curvature, the areas, the face tree and the seeds.
    let (tree, ((h, areas), (sections, seeds))) = rayon::join(
        || skeleton::level_tree(mesh, &f),
        || {
            rayon::join(
                || (crate::baselines::mean_curvature(mesh), super::vertex_areas(mesh)),
                || rayon::join(|| SectionTree::new(mesh), || ranked_peaks(mesh, &f, descriptor, floor, MAX_SEEDS)),
            )
        },
    );
    let total_area = areas.iter().sum::<f32>().max(f32::MIN_POSITIVE);
    let (mut raw, skeleton_raw) = rayon::join(
        || {
            seeds
                .par_iter()
                .map_init(Vec::new, |scratch, &seed| {
                    let frame = limb_frame(mesh, &f, seed, scratch)?;
                    let (ring, axis, flat) = limb_cut(&sections, &frame)?;
                    Some((CandidateKind::Peak, ring, axis, descriptor[seed as usize], 0.0, flat))
                })
                .flatten()
                .collect::<Vec<_>>()
        },
        || {
            skeleton::candidates(&tree, &SKELETON)
                .into_par_iter()
                .filter_map(|(kind, c)| {
                    let kind = match kind {
                        skeleton::Kind::Branch => CandidateKind::Branch,
                        skeleton::Kind::Neck => CandidateKind::Neck,
                        skeleton::Kind::Bend => CandidateKind::Bend,
                        skeleton::Kind::Step => CandidateKind::Step,
                    };
                    Some((kind, skeleton_cut(&sections, &c)?, c.axis, c.strength, c.wide_angle, false))
                })
                .collect::<Vec<_>>()
        },
    );
    raw.extend(skeleton_raw);
    // Necks along the pieces' principal axes, where the skeleton's slanted level sets miss
    // them (a teddy's).
    raw.extend(
        super::axis_necks::axis_necks(mesh, &sections, med, &areas)
            .into_iter()
            .map(|n| (CandidateKind::AxisNeck, n.ring, n.toward_thin, n.depth, 0.0, false)),
    );
    let cuts = raw
        .into_par_iter()
        .map_init(SplitScratch::default, |scratch, (kind, ring, hint, strength, wide_angle, flat)| {
            let (part_area, separates, height) = part_split(mesh, &ring, &areas, total_area, scratch);
            // A step is kept only when it cuts off a large part (before its sections are
            // scanned).
            if kind == CandidateKind::Step && !(separates && part_area >= STEP_PART) {
                return None;
            }
            let c = ring.centroid();
            let r = ring.mean_radius(c);
            let mut n = ring.plane_normal();
            if n.dot(hint) < 0.0 {
                n = -n;
            }
            let p = ring.perimeter().max(f32::MIN_POSITIVE);
            let mut section_ratio = [3.0f32; 4];
            if let Ok(sc) = sections.scanner(c, n, SCAN_RADIUS * r, 2.05 * r) {
                for (k, s) in sc.scan(&[-2.0 * r, -r, r, 2.0 * r]).into_iter().enumerate() {
                    if let Some(q) = s.perimeter {
                        section_ratio[k] = (q / p).min(3.0);
                    }
                }
            }
            let curvature = (at_sites(&ring, &h).1 * r).clamp(-3.0, 3.0);
            let descriptor = at_sites(&ring, descriptor).0;
            Some(CandidateCut {
                kind,
                ring,
                center: c,
                radius: r,
                toward_thin: n,
                strength,
                radius_rel: r / med,
                section_ratio,
                curvature,
                descriptor,
                wide_angle,
                part_area,
                separates,
                protrusion: height / r.max(f32::MIN_POSITIVE),
                flat,
            })
        })
        .flatten()
        .collect();
    (cuts, sections, h)
}

/// Skeleton bends at least this sharp (radians) are kept as joints whatever the classifier
/// says: a rigger wants the elbow of a bent arm (its cost on PSB: `docs/quality-log.md`).
const JOINT_BEND: f32 = 0.6;
/// A joint bend is localised: its angle over twice the window is below this multiple of its
/// angle (a uniformly curved tube, such as a tentacle or a vase handle, gives about 2).
const LOCALISED: f32 = 1.25;
/// The same on a uniform tube (every section ratio within [0.8, 1.25]).
const TUBE_BEND: f32 = 0.5;
/// The score given to such bends (above [`CUT_THRESHOLD`]). A fitted prediction above it
/// is kept.
#[doc(hidden)]
pub const JOINT_BEND_SCORE: f32 = 0.6;
/// Candidates scoring below this are dropped.
#[doc(hidden)]
pub const CUT_THRESHOLD: f32 = 0.4;
/// A skeleton step is a candidate where the perimeter changes by at least this factor
/// across one ring radius either side, with no narrowing between (a forearm meeting a flat
/// palm, where there is no peak, neck or branch).
const STEP_RATIO: f32 = 1.5;
/// Steps are kept only when they separate the mesh and cut off at least this share of its
/// area: over the 80 development models, v3.5's looser steps (ratio 1.3)
/// cutting off 13.5-30 % of the area match people at q 0.70 in seven categories, and those
/// under 5 % at 0.02-0.20 (`docs/quality-log.md`).
const STEP_PART: f32 = 0.2;
/// The score of such a step, in place of the classifier's (which was fitted without them):
/// just above [`CUT_THRESHOLD`], so a step is kept only where no kept cut lies within
/// [`CUT_DUPLICATE`] radii of it, and it suppresses hardly any candidate.
#[doc(hidden)]
pub const STEP_SCORE: f32 = CUT_THRESHOLD + 0.01;
/// Kept cuts suppress candidates whose centre is within this many loop radii (1.5 with
/// planar loops, 1.4 with crease loops; re-swept with the skeleton steps, 1.35-1.55 all
/// score 66.9-67.3 and 1.48 is the middle of the best run, 1.47-1.49:
/// `docs/quality-log.md`).
#[doc(hidden)]
pub const CUT_DUPLICATE: f32 = 1.48;
/// Two cuts near each other whose axes' angle has a cosine below this (53°) and that lie
/// on neither one's cut-off side cut two limbs, not one twice ([`CUT_DUPLICATE`]; 0.5-0.85
/// score within 0.2 points of each other in sample, `docs/quality-log.md`).
#[doc(hidden)]
pub const BESIDE_AXES: f32 = 0.6;

/// A cut inside the part a kept cut cuts off that cuts off less than this many of its own
/// radii is that limb's end cut again ([`Kept::stub_of`]; 1.6-2.5 score the same in
/// sample but for Vase at 1.6 and the artist rigs beyond 2.0, `docs/quality-log.md`).
#[doc(hidden)]
pub const STUB_PROTRUSION: f32 = 2.0;
/// ... and whose axis has a cosine above this (66°) with the kept cut's (0.3-0.6 give the
/// same artist-rig figures; 0.2 drops a cut square to a neck's that is near an artist's joint).
#[doc(hidden)]
pub const STUB_AXES: f32 = 0.4;

/// Length of [`cut_features`].
pub const FEATURES: usize = 22;

/// The classifier's inputs for one candidate (in this order; `scripts/fit_cut_model.py`
/// reads them from `examples/cut_candidates.rs`).
#[doc(hidden)]
pub fn cut_features(c: &CandidateCut, diagonal: f32) -> [f32; FEATURES] {
    let s = c.section_ratio;
    let body = s[0].max(s[1]);
    let limb = s[2].min(s[3]);
    // An axis neck is a neck to the classifier.
    let kind = if c.kind == CandidateKind::AxisNeck { CandidateKind::Neck } else { c.kind };
    let k = |k| if kind == k { 1.0 } else { 0.0 };
    [
        1.0,
        k(CandidateKind::Neck),
        k(CandidateKind::Bend),
        k(CandidateKind::Branch),
        c.radius_rel.max(f32::MIN_POSITIVE).ln(),
        (c.radius / diagonal).max(f32::MIN_POSITIVE).ln(),
        s[0] / 3.0,
        s[1] / 3.0,
        s[2] / 3.0,
        s[3] / 3.0,
        body / 3.0,
        limb / 3.0,
        s[1].min(s[2]) / 3.0,
        c.curvature,
        (c.descriptor + 0.02).ln(),
        k(CandidateKind::Peak) * (c.strength + 1e-4).ln(),
        k(CandidateKind::Bend) * c.strength,
        k(CandidateKind::Neck) * c.strength,
        c.part_area.max(1e-5).ln(),
        if c.separates { 1.0 } else { 0.0 },
        c.part_area.max(1e-5).ln().powi(2),
        k(CandidateKind::Bend) * c.wide_angle,
    ]
}

/// On a smoothed noisy mesh, a cut's score is lowered by this much per unit of the noise
/// amplitude removed over the cut's radius (at most [`NOISE_PENALTY_MAX`]): the classifier
/// was fitted on clean meshes, and on a smoothed one the bumps left along a limb thinner
/// than the noise look like junctions to it (`docs/quality-log.md`).
#[doc(hidden)]
pub const NOISE_PENALTY: f32 = 0.04;
/// The most [`NOISE_PENALTY`] takes off a score.
#[doc(hidden)]
pub const NOISE_PENALTY_MAX: f32 = 0.5;

/// The predicted fraction of people who cut at a candidate (by `model`,
/// [`ExtractParams::cut_model`]), or [`STEP_SCORE`] for a skeleton step.
///
/// On a clean mesh (`removed_noise` 0) joint bends are raised to [`JOINT_BEND_SCORE`]. On a
/// mesh smoothed of noise of RMS amplitude `removed_noise` × `diagonal`
/// ([`crate::mesh::denoise::Denoised::removed`]) they are not (the skeleton of such a mesh
/// bends wherever the noise left a bump), and the prediction is lowered by
/// [`NOISE_PENALTY`] × the amplitude over the cut's radius.
#[doc(hidden)]
pub fn cut_score(c: &CandidateCut, diagonal: f32, removed_noise: f32, model: &super::CutModel) -> f32 {
    let p = if c.kind == CandidateKind::Step { STEP_SCORE } else { model.predict(&cut_features(c, diagonal)) };
    if removed_noise > 0.0 {
        p - (NOISE_PENALTY * removed_noise * diagonal / c.radius).min(NOISE_PENALTY_MAX)
    } else if is_joint_bend(c) {
        p.max(JOINT_BEND_SCORE)
    } else {
        p
    }
}

/// A skeleton bend kept as a joint whatever the classifier says: localised, at least
/// [`JOINT_BEND`] sharp ([`TUBE_BEND`] on a uniform tube), and on a limb: its loop cuts the
/// mesh in two. A loop around a handle (a vase's, a cup's) separates nothing, and a bend
/// along a handle is not an elbow.
#[doc(hidden)]
pub fn is_joint_bend(c: &CandidateCut) -> bool {
    let tube = c.section_ratio.iter().all(|r| (0.8..1.25).contains(r));
    let localised = c.wide_angle < LOCALISED * c.strength;
    c.kind == CandidateKind::Bend
        && c.separates
        && localised
        && (c.strength >= JOINT_BEND || (tube && c.strength >= TUBE_BEND))
}

/// A cut's section may grow by this factor over the loop's before it counts as the body.
const JOINT_WIDEN: f32 = 1.1;
/// How far toward the body a joint may slide from its loop (loop radii).
const JOINT_SLIDE: f32 = 1.0;

/// Where a rigger puts the joint of a cut: from the loop's centroid, slid toward the thick
/// side along the loop's normal for as long as the cross-sections keep the loop's
/// perimeter (within [`JOINT_WIDEN`]), that is to the base of the limb where it meets the
/// body. A cut whose sections never widen within [`JOINT_SLIDE`] radii (a bend along a
/// uniform tube: an elbow, a knee) keeps the centroid.
fn joint_of(tree: &SectionTree, c: &CandidateCut) -> Vec3 {
    const STEPS: usize = 20;
    let r = c.radius;
    let Ok(scanner) = tree.scanner(c.center, c.toward_thin, SCAN_RADIUS * r, 1.01 * JOINT_SLIDE * r) else {
        return c.center;
    };
    let p0 = c.ring.perimeter();
    let mut slide = 0.0;
    for k in 1..=STEPS {
        let t = -JOINT_SLIDE * r * k as f32 / STEPS as f32;
        // Stop at the first section that is no ring or longer than the loop: the body.
        match scanner.ring_at(t) {
            Some(ring) if ring.perimeter() <= JOINT_WIDEN * p0 => slide = t,
            _ => return c.center + c.toward_thin * slide,
        }
    }
    c.center
}

/// A crease loop whose perimeter is below this share of its planar section's has slipped off
/// the limb (on a flat limb, around the centre of the section through a few faces of one
/// side) and is replaced by the section.
const CREASE_MIN_PERIMETER: f32 = 0.5;

/// The handle loop output for a candidate: its planar section moved onto the crease near it
/// ([`crate::loops::crease_loop`], with the mesh's mean curvature `h`), or the section
/// itself where the band around it holds no loop around the axis, or only one much shorter
/// than the section ([`CREASE_MIN_PERIMETER`]).
#[doc(hidden)]
pub fn handle_loop(mesh: &TriMesh, h: &[f32], c: &CandidateCut) -> crate::loops::Polyline {
    let min_perimeter = CREASE_MIN_PERIMETER * c.ring.perimeter();
    let simple = |l: &crate::loops::Polyline| {
        l.perimeter() >= min_perimeter && !l.self_intersects_in_plane(c.toward_thin) && !l.self_intersects()
    };
    crate::loops::crease_loop(mesh, h, &c.ring, c.toward_thin, c.radius, &crate::loops::CreaseParams::default())
        // Seen along the limb's axis a loop must not cross itself: a path along the edges of
        // a coarse or pinched surface that folds back has its small loops cut out
        // ([`UNTANGLED_KEEP`]); one that would lose more is replaced by the planar section,
        // which cannot cross itself.
        .and_then(|l| {
            if simple(&l) {
                Some(l)
            } else {
                // Along the limb's axis, then along the normal of the loop's own plane (the
                // junction's normal).
                l.untangled(c.toward_thin, UNTANGLED_KEEP)
                    .and_then(|u| if simple(&u) { Some(u) } else { u.untangled(u.plane_normal(), UNTANGLED_KEEP) })
                    .filter(simple)
            }
        })
        .unwrap_or_else(|| c.ring.clone())
}

/// A crease loop that crosses itself keeps at least this share of its perimeter when its
/// small loops are cut out, or it is replaced by the planar section.
const UNTANGLED_KEEP: f32 = 0.65;

/// A cut whose loop's mean descriptor is below this is no junction unless it is a skeleton
/// bend: the shape radius hardly changes across it (ray noise on a sphere or a torus gives
/// 0.0001-0.0008; the junctions of the PSB models and of the test figures 0.013 and more,
/// their elbows about 0.001).
const DESCRIPTOR_FLOOR: f32 = 0.002;
/// The part a cut takes off must reach at least this many loop radii beyond its plane: a
/// cap flatter than that (a sphere's cap, a cube's corner) is not a part.
const MIN_PROTRUSION: f32 = 0.3;
/// A flat limb's cut ([`CandidateCut::flat`]) must cut off a part reaching at least this
/// many loop radii beyond it: an ear or a fin sticks out, while the flat cuts found on the
/// PSB's vases (a foot, a lip: 0.5-1.0) and hands do not.
const FLAT_PROTRUSION: f32 = 1.2;
/// ... and its mean descriptor must be at least this: a wider scanner finds a ring anywhere
/// along a plate, also far from the seed, where the shape radius no longer changes (0.005-0.036
/// there, 0.09-0.2 where ears meet a head).
const FLAT_DESCRIPTOR: f32 = 0.04;

/// Whether a candidate's loop lies on the parts junctions are looked for on
/// ([`crate::mesh::parts`]: not on a small piece, a shell or a convex piece).
fn on_parts(mesh: &TriMesh, searched: &[bool], c: &CandidateCut) -> bool {
    use crate::loops::Site;
    c.ring.sites.iter().all(|site| {
        let v = match *site {
            Site::Vertex(v) | Site::Edge { a: v, .. } => v,
        };
        searched.get(mesh.component_per_vertex()[v as usize] as usize).copied().unwrap_or(true)
    })
}

/// Whether a candidate shows articulation at all, whatever the classifier says: the part it
/// cuts off protrudes ([`MIN_PROTRUSION`]), and either the shape radius changes across it
/// ([`DESCRIPTOR_FLOOR`]) or it is a skeleton bend that cuts the mesh in two (an elbow; a
/// bend around a loop, such as a torus, is none). With [`on_parts`] (convex pieces are
/// skipped), featureless shapes get no junction.
fn has_evidence(c: &CandidateCut) -> bool {
    let bend = c.kind == CandidateKind::Bend && c.separates;
    let (protrusion, floor) =
        if c.flat { (FLAT_PROTRUSION, FLAT_DESCRIPTOR) } else { (MIN_PROTRUSION, DESCRIPTOR_FLOOR) };
    c.protrusion >= protrusion && (c.descriptor >= floor || bend)
}

/// A kept cut, as the cuts after it are checked against it.
struct Kept {
    center: Vec3,
    /// How far its section reaches from its centre (its mean radius; its farthest point for a
    /// flat limb's).
    reach: f32,
    toward_thin: Vec3,
    /// How far the part it cuts off reaches beyond its plane (0 when it cuts off none).
    height: f32,
}

impl Kept {
    /// Whether a cut at `center` with axis `axis` and reach `reach` cuts another limb beside
    /// this one rather than this limb again: their axes differ by more than [`BESIDE_AXES`],
    /// neither centre lies on the side the other cuts off, and the centres are at least the
    /// smaller reach apart. A neck is then kept beside the shoulders within
    /// [`CUT_DUPLICATE`] of its radius, where the arms' cuts were kept first.
    fn beside(&self, center: Vec3, axis: Vec3, reach: f32) -> bool {
        let d = center - self.center;
        axis.dot(self.toward_thin).abs() < BESIDE_AXES
            && d.dot(self.toward_thin) <= 0.0
            && d.dot(axis) >= 0.0
            && d.length() >= reach.min(self.reach)
    }

    /// Whether `c` cuts the end of the limb this cut cuts off again: its centre lies in that
    /// part ([`Kept::holds`]), it points the same way (axes' cosine above [`STUB_AXES`]), and
    /// what it cuts off reaches less than [`STUB_PROTRUSION`] of its radii beyond its plane
    /// (a teddy's paw beyond its shoulder, a second peak 1.5-2 loop radii out). A forearm
    /// beyond an elbow or a finger beyond a knuckle reaches farther and is kept.
    fn stub_of(&self, c: &CandidateCut) -> bool {
        c.separates
            && c.protrusion < STUB_PROTRUSION
            && self.toward_thin.dot(c.toward_thin) > STUB_AXES
            && self.holds(c.center)
    }

    /// Whether `p` lies in the part this cut cuts off, within its section's reach of its
    /// axis: a flat limb's cut there cuts the same limb again, farther out (an ear's middle).
    fn holds(&self, p: Vec3) -> bool {
        let d = p - self.center;
        let along = d.dot(self.toward_thin);
        along > 0.0 && along < self.height && (d - self.toward_thin * along).length() < self.reach
    }
}

/// See the module docs. With `cache`, the candidates come from it when it holds those of
/// these fields ([`CandidateCache`]), and are kept in it otherwise.
pub(crate) fn extract(
    mesh: &TriMesh,
    shape_radius: &[f32],
    smoothed_log: Option<&[f32]>,
    descriptor: &[f32],
    params: &ExtractParams,
    cache: Option<&CandidateCache>,
) -> Found {
    let floor_quantile = params.threshold_quantile.max(CANDIDATE_QUANTILE);
    let size = (mesh.vertex_count(), mesh.face_count());
    let (made, sections) = match cache.and_then(|c| c.get(size, shape_radius, descriptor, floor_quantile)) {
        // The joints' sections need the face tree, which borrows the mesh: made again (the
        // teddy's in 1.5 ms).
        Some(kept) => (kept, SectionTree::new(mesh)),
        None => {
            let ((cuts, sections, h), parts) = rayon::join(
                || candidates_and_sections(mesh, shape_radius, smoothed_log, descriptor, floor_quantile),
                || crate::mesh::parts::Parts::new(mesh),
            );
            let made = Arc::new(Candidates::new(size, shape_radius, descriptor, floor_quantile, cuts, h, parts));
            if let Some(c) = cache {
                c.put(Arc::clone(&made));
            }
            (made, sections)
        }
    };
    let floor = quantile(descriptor, floor_quantile);
    let diagonal = mesh.bbox_diagonal();
    let mut scored: Vec<(f32, &CandidateCut)> =
        made.above(floor).map(|c| (cut_score(c, diagonal, params.removed_noise, params.cut_model), c)).collect();
    scored.sort_by(|a, b| b.0.total_cmp(&a.0));
    let total = scored.len();
    let mut cuts: Vec<(f32, &CandidateCut)> = Vec::new();
    // Centre and radius of each kept cut.
    let mut kept: Vec<Kept> = Vec::new();
    let mut duplicates = 0usize;
    let (parts, h) = (&made.parts, &made.curvature);
    let searched: Vec<bool> = parts.kind.iter().map(|k| k.has_junctions()).collect();
    let (mut no_evidence, mut skipped_parts) = (0usize, 0usize);
    for (score, c) in scored {
        // A forced count takes the best candidates wherever they are.
        if params.junction_count.is_none() {
            if !on_parts(mesh, &searched, c) {
                skipped_parts += 1;
                continue;
            }
            if !has_evidence(c) {
                no_evidence += 1;
                continue;
            }
        }
        match params.junction_count {
            Some(k) if cuts.len() >= k => break,
            None if score < CUT_THRESHOLD => break,
            _ => {}
        }
        // A flat limb's section is long and thin: its reach is its farthest point, not its
        // mean radius (two cuts of one ear are otherwise kept one above the other).
        let reach = if c.flat {
            c.ring.points.iter().map(|&p| c.center.distance(Vec3::from(p))).fold(c.radius, f32::max)
        } else {
            c.radius
        };
        if kept.iter().any(|k| {
            let near = k.center.distance(c.center) < CUT_DUPLICATE * reach.max(k.reach);
            (near && !k.beside(c.center, c.toward_thin, reach)) || (c.flat && k.holds(c.center)) || k.stub_of(c)
        }) {
            duplicates += 1;
            continue;
        }
        let height = if c.separates { c.protrusion * c.radius } else { 0.0 };
        kept.push(Kept { center: c.center, reach, toward_thin: c.toward_thin, height });
        cuts.push((score, c));
    }
    // The joints stay on the planar cut's axis.
    use rayon::prelude::*;
    let cuts: Vec<Cut> = cuts
        .into_par_iter()
        .map(|(score, c)| {
            let joint = Some(joint_of(&sections, c));
            let ring = handle_loop(mesh, h, c);
            Cut { ring, region: Vec::new(), toward_thin: c.toward_thin, score, joint }
        })
        .collect();
    Found {
        cuts,
        counters: vec![
            ("candidates", total as f64),
            ("duplicate_cuts", duplicates as f64),
            ("cuts_without_evidence", no_evidence as f64),
            ("cuts_on_skipped_pieces", skipped_parts as f64),
        ]
        .into_iter()
        .chain(parts.entries())
        .collect(),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]
mod tests {
    use super::*;
    use crate::junction::extract_junctions;
    use crate::sdf::{SdfParams, compute_shape_radius};
    use crate::shapes::Figure;

    /// Distance from `p` to the nearest junction centre.
    fn nearest(centres: &[Vec3], p: Vec3) -> f32 {
        centres.iter().map(|c| c.distance(p)).fold(f32::INFINITY, f32::min)
    }

    fn centres(figure: &Figure) -> Vec<Vec3> {
        let (v, t) = figure.mesh(0.04);
        let mesh = TriMesh::new(v, t).unwrap();
        let f = compute_shape_radius(&mesh, &SdfParams::default()).unwrap().radius_per_vertex;
        let d = junctura_descriptor(&mesh, &f, 20).unwrap();
        let e = extract_junctions(&mesh, &f, &d, &ExtractParams::default()).unwrap();
        e.junctions.iter().map(|j| j.center).collect()
    }

    /// [`part_split`] as first written, a side per vertex allocated per call: the oracle.
    /// How a loop splits its mesh: (area of the smaller side over the mesh's area, `true` when
    /// the loop separates the mesh). Floods both sides at once from the vertices next to the
    /// loop, never crossing its plane within its reach (the ring's farthest point from its
    /// centre, plus one edge), so the cost is that of the smaller side; a loop that does not
    /// separate (around a handle) is found when the floods meet.
    fn part_split_simple(mesh: &TriMesh, ring: &crate::loops::Polyline, areas: &[f32], total: f32) -> (f32, bool, f32) {
        use crate::loops::Site;
        use std::collections::VecDeque;
        let c = ring.centroid();
        let n = ring.plane_normal();
        let mut reach = ring.segments().map(|(a, b)| a.distance(c).max(b.distance(c))).fold(0.0f32, f32::max);
        let mut longest = 0.0f32;
        for site in &ring.sites {
            if let Site::Edge { a, b, .. } = *site {
                longest = longest.max(mesh.position(a as usize).distance(mesh.position(b as usize)));
            }
        }
        reach += longest;
        let blocked = |u: u32, v: u32| {
            let (pu, pv) = (mesh.position(u as usize), mesh.position(v as usize));
            ((pu - c).dot(n) >= 0.0) != ((pv - c).dot(n) >= 0.0) && pu.distance(c) <= reach && pv.distance(c) <= reach
        };
        let mut side = vec![0u8; mesh.vertex_count()];
        let mut queues = [VecDeque::new(), VecDeque::new()];
        let mut area = [0.0f32; 2];
        for site in &ring.sites {
            if let Site::Edge { a, b, .. } = *site {
                for v in [a, b] {
                    let k = usize::from((mesh.position(v as usize) - c).dot(n) >= 0.0);
                    if side[v as usize] == 0 {
                        side[v as usize] = k as u8 + 1;
                        area[k] += areas[v as usize];
                        queues[k].push_back(v);
                    }
                }
            }
        }
        if queues.iter().any(VecDeque::is_empty) {
            return (0.5, false, f32::INFINITY);
        }
        let adj = mesh.adjacency();
        loop {
            for k in 0..2 {
                let Some(v) = queues[k].pop_front() else {
                    // The height of the part cut off above the loop's plane.
                    let height = side
                        .iter()
                        .enumerate()
                        .filter(|&(_, &sd)| sd == k as u8 + 1)
                        .map(|(u, _)| (mesh.position(u) - c).dot(n).abs())
                        .fold(0.0f32, f32::max);
                    return ((area[k] / total).min(0.5), true, height);
                };
                for &u in adj.neighbors(v as usize) {
                    if blocked(v, u) {
                        continue;
                    }
                    match side[u as usize] {
                        0 => {
                            side[u as usize] = k as u8 + 1;
                            area[k] += areas[u as usize];
                            queues[k].push_back(u);
                        }
                        s if s == 2 - k as u8 => return (0.5, false, f32::INFINITY),
                        _ => {}
                    }
                }
            }
        }
    }

    /// [`part_split`] with its buffers reused gives what a fresh pass over every vertex
    /// gives, for every candidate ring of a figure (separating or not).
    #[test]
    fn part_split_with_reused_buffers_matches_the_simple_pass() {
        let (v, t) = Figure::humanoid(0.3, 0.9).mesh(0.05);
        let mesh = TriMesh::new(v, t).unwrap();
        let f = compute_shape_radius(&mesh, &SdfParams::default()).unwrap().radius_per_vertex;
        let d = junctura_descriptor(&mesh, &f, 20).unwrap();
        let areas = crate::junction::vertex_areas(&mesh);
        let total = areas.iter().sum::<f32>();
        let cuts = candidate_cuts(&mesh, &f, &d, 0.5);
        assert!(cuts.len() > 20, "{} candidates", cuts.len());
        let mut scratch = SplitScratch::default();
        let mut separating = 0;
        for c in &cuts {
            let fast = part_split(&mesh, &c.ring, &areas, total, &mut scratch);
            let simple = part_split_simple(&mesh, &c.ring, &areas, total);
            assert_eq!(fast.0.to_bits(), simple.0.to_bits());
            assert_eq!(fast.1, simple.1);
            assert_eq!(fast.2.to_bits(), simple.2.to_bits());
            separating += usize::from(fast.1);
            assert!(scratch.side.iter().all(|&s| s == 0) && scratch.touched.is_empty());
        }
        assert!(separating > 10, "{separating} separating rings");
    }

    /// Two extractions from the same fields give the same loops, point for point (hash-map
    /// orders vary between runs and must not reach the output).
    #[test]
    fn extraction_is_deterministic() {
        let (v, t) = crate::shapes::body_with_limb(1.0, 0.3, 2.5, 180, 40);
        let mesh = TriMesh::new(v, t).unwrap();
        let f = compute_shape_radius(&mesh, &SdfParams::default()).unwrap().radius_per_vertex;
        let d = junctura_descriptor(&mesh, &f, 20).unwrap();
        let runs: Vec<Vec<Vec<[f32; 3]>>> = (0..3)
            .map(|_| {
                let e = extract_junctions(&mesh, &f, &d, &ExtractParams::default()).unwrap();
                e.junctions.into_iter().map(|j| j.loop_points).collect()
            })
            .collect();
        assert!(!runs[0].is_empty());
        assert_eq!(runs[0], runs[1]);
        assert_eq!(runs[0], runs[2]);
    }

    /// A teddy's build: a big head on a thick neck with the arms set high beside it, so the
    /// arms' cuts (kept first) lie within [`CUT_DUPLICATE`] neck radii of the neck's centre.
    /// The neck is still cut where it meets the body ([`Kept::beside`]); counting the arms'
    /// cuts as its duplicates left the head with a cut through its middle, 1.05 head radii
    /// from the neck.
    #[test]
    fn a_neck_between_high_shoulders_is_cut() {
        use crate::shapes::Limb;
        let arm =
            |s: f32| Limb { joints: vec![Vec3::new(s * 0.38, 0.0, 0.6), Vec3::new(s * 1.18, 0.0, 0.7)], radius: 0.14 };
        let leg =
            |s: f32| Limb { joints: vec![Vec3::new(s * 0.25, 0.0, -0.6), Vec3::new(s * 0.3, 0.0, -1.4)], radius: 0.17 };
        let head = Limb { joints: vec![Vec3::new(0.0, 0.0, 0.7), Vec3::new(0.0, 0.0, 1.8)], radius: 0.45 };
        let figure = Figure {
            body: (Vec3::new(0.0, 0.0, -0.4), Vec3::new(0.0, 0.0, 0.4), 0.55),
            limbs: vec![head, arm(1.0), arm(-1.0), leg(1.0), leg(-1.0)],
            blend: 0.06,
        };
        let c = centres(&figure);
        let attach: Vec<f32> = figure.attachments().iter().map(|a| nearest(&c, a.point) / a.radius).collect();
        println!("{} junctions; attachments (head, arms, legs) at {attach:.2?} limb radii", c.len());
        assert_eq!(c.len(), 5, "one junction per limb: {c:?}");
        for (i, d) in attach.iter().enumerate() {
            assert!(*d <= 0.5, "limb {i}'s attachment at {d} radii from a junction: {c:?}");
        }
    }

    /// A body with a square handle (a capsule chain leaving the body and coming back) and one
    /// straight arm. The handle's corners are sharp, localised skeleton bends, but a loop
    /// around a handle separates nothing: they are not elbows, and no junction is kept at
    /// them ([`is_joint_bend`]; raised to a joint, the upper corner's bend was kept, 0.45
    /// handle radii from it). The arm is still cut where it meets the body.
    #[test]
    fn a_handles_corners_are_not_joints() {
        use crate::shapes::Limb;
        let handle = Limb {
            joints: vec![
                Vec3::new(0.35, 0.0, 0.45),
                Vec3::new(1.05, 0.0, 0.45),
                Vec3::new(1.05, 0.0, -0.45),
                Vec3::new(0.35, 0.0, -0.45),
            ],
            radius: 0.12,
        };
        let arm = Limb { joints: vec![Vec3::new(-0.35, 0.0, 0.0), Vec3::new(-1.4, 0.0, 0.0)], radius: 0.15 };
        let figure = Figure {
            body: (Vec3::new(0.0, 0.0, -0.5), Vec3::new(0.0, 0.0, 0.5), 0.5),
            limbs: vec![handle, arm],
            blend: 0.06,
        };
        let c = centres(&figure);
        let corners = [Vec3::new(1.05, 0.0, 0.45), Vec3::new(1.05, 0.0, -0.45)];
        let at_corners: Vec<f32> = corners.iter().map(|&p| nearest(&c, p) / 0.12).collect();
        let arm_at = nearest(&c, figure.attachments()[1].point) / 0.15;
        println!(
            "{} junctions {c:?}; corners at {at_corners:.2?} handle radii, arm attachment at {arm_at:.2}",
            c.len()
        );
        assert!(arm_at <= 0.5, "the arm's attachment {arm_at} radii from a junction: {c:?}");
        for d in at_corners {
            assert!(d > 1.0, "a junction {d} handle radii from a corner: {c:?}");
        }
    }

    /// Every limb attachment, the head's included, within half a limb radius of a junction
    /// centre (the joint, [`joint_of`]) in five poses (the target), and on bent limbs every
    /// elbow and knee within one radius (the skeleton's localised bends). The measured
    /// distances are printed (`cargo test --release --lib figure_attachments -- --nocapture`).
    #[test]
    fn figure_attachments_and_bent_joints_are_found() {
        for (pose, elbow) in [(0.3, 0.0), (0.3, 0.9), (0.0, 0.0), (0.5, 0.0), (-0.3, 0.0)] {
            let figure = Figure::humanoid(pose, elbow);
            let c = centres(&figure);
            let attach: Vec<f32> = figure.attachments().iter().map(|a| nearest(&c, a.point) / a.radius).collect();
            println!("pose {pose} bend {elbow}: attachments at {attach:.2?} limb radii");
            for (i, (d, a)) in attach.iter().zip(figure.attachments()).enumerate() {
                assert!(*d <= 0.5, "pose {pose} elbow {elbow}: limb {i} attachment {:?} at {d} radii", a.point);
            }
            if elbow > 0.0 {
                let joints: Vec<f32> =
                    figure.limbs.iter().skip(1).map(|l| nearest(&c, l.joints[1]) / l.radius).collect();
                println!("pose {pose} bend {elbow}: elbows and knees at {joints:.2?} limb radii");
                for (i, d) in joints.iter().enumerate() {
                    assert!(*d <= 1.0, "elbow {elbow}: limb {} joint at {d} radii", i + 1);
                }
            }
        }
    }
}
