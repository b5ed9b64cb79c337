//! A curve skeleton from level sets of the geodesic distance to an extremity, and the
//! junction candidates it shows: branch points, narrowings, bends and steps.
//!
//! The radius-variation peaks of [`super::improved`] miss joints where the radius barely
//! changes (elbows, knees, wrists, necks). This module gives a second source that
//! does not rely on radius change, in the spirit of Reeb-graph skeletons [Hilaga01]:
//! 1. g = edge-path distance from an extremity of each connected part (the vertex farthest
//!    from the part's first vertex, the classic double sweep), so that the front starts as
//!    a cap on a limb tip and sweeps every limb as a sequence of cross-section rings; the
//!    result does not depend on the pose.
//! 2. At levels g = k·h (h a fraction of the median shape radius), the faces crossed by the
//!    level form components; each component's crossing segments give a centroid (a
//!    skeleton point) and a perimeter.
//! 3. Each component is linked to the nearest component of the level below: a tree whose
//!    nodes with two or more children are branch points.
//! 4. Candidates: the start of every branch that leaves a branch point (limb attachments),
//!    local minima of the perimeter along a chain (necks: wrists, knees, ankles), bends
//!    of the chain of centroids (elbows, knees), and steps, where the perimeter changes by
//!    a large factor within about a ring radius with no narrowing between (a forearm
//!    meeting a flat palm).
//!
//! Reference: \[Hilaga01\] M. Hilaga, Y. Shinagawa, T. Kohmura, T. L. Kunii, "Topology
//! matching for fully automatic similarity estimation of 3D shapes", SIGGRAPH 2001,
//! doi:10.1145/383259.383282.

use super::graph::{dijkstra, quantile};
use crate::mesh::TriMesh;
use glam::Vec3;
use rayon::slice::ParallelSliceMut;

/// Level spacing in median shape radii.
const LEVEL_STEP: f32 = 0.25;
/// At most this many levels: a shape radius tiny against the geodesic extent (given
/// fields, say) would otherwise ask for millions of them. An articulated mesh needs a few
/// hundred; this binds only past an aspect ratio of about a thousand.
const MAX_LEVELS: f32 = 4096.0;
/// Step ratios (logarithms) within this of a run's highest count as tied.
const STEP_TIE: f32 = 0.02;
/// A step's narrow side goes on as a limb when the perimeter one more window along is at
/// least this share of the perimeter at the step's window.
const STEP_LIMB: f32 = 0.75;

/// One component of one level set.
#[derive(Debug, Clone)]
pub(crate) struct Node {
    /// Length-weighted centroid of the crossing segments.
    pub center: Vec3,
    /// Total length of the crossing segments.
    pub perimeter: f32,
    /// Parent node (at the level below), if any.
    pub parent: Option<usize>,
    /// Children (at the level above), ascending.
    pub children: Vec<usize>,
}

/// A place to cut: a skeleton point, the local skeleton direction, the ring radius there.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Candidate {
    pub center: Vec3,
    pub axis: Vec3,
    pub radius: f32,
    /// Strength for ranking (larger first): relative depth, angle, or branch length.
    pub strength: f32,
    /// The bend angle over twice the window (bends only, 0 otherwise): about the same as
    /// `strength` for a localised bend (an elbow), about twice it along a uniformly curved
    /// tube.
    pub wide_angle: f32,
}

/// What a candidate is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    /// The start of a branch leaving a branch point (a limb attachment).
    Branch,
    /// A perimeter minimum along a chain.
    Neck,
    /// A bend of the chain of centroids.
    Bend,
    /// A step of the perimeter along a chain (a wide part meeting a narrower one, with no
    /// narrowing between them: a wrist on a flat palm).
    Step,
}

/// The level-set tree of a mesh: nodes by level then by position, and the level step.
pub(crate) struct LevelTree {
    pub nodes: Vec<Node>,
    pub step: f32,
}

/// Extremity per connected part, and the geodesic distance from it.
fn distance_from_extremities(mesh: &TriMesh) -> Vec<f32> {
    let n = mesh.vertex_count();
    let comp = mesh.component_per_vertex();
    let parts = comp.iter().map(|&c| c as usize + 1).max().unwrap_or(0);
    // First vertex per part, then the farthest from it (ties to the lower index).
    let mut first = vec![u32::MAX; parts];
    for (v, &c) in comp.iter().enumerate() {
        if first[c as usize] == u32::MAX {
            first[c as usize] = v as u32;
        }
    }
    let mut scratch = Vec::new();
    let sources: Vec<(u32, f32)> = first.iter().filter(|&&v| v != u32::MAX).map(|&v| (v, 0.0)).collect();
    let sweep = dijkstra(mesh, &sources, None, f32::INFINITY, &mut scratch);
    let mut far: Vec<(u32, f32)> = first.iter().map(|&v| (v, 0.0)).collect();
    for &(v, d) in &sweep {
        let e = &mut far[comp[v as usize] as usize];
        if d > e.1 || (d == e.1 && v < e.0) {
            *e = (v, d);
        }
    }
    let sources: Vec<(u32, f32)> = far.iter().filter(|e| e.0 != u32::MAX).map(|e| (e.0, 0.0)).collect();
    let mut g = vec![f32::INFINITY; n];
    for (v, d) in dijkstra(mesh, &sources, None, f32::INFINITY, &mut scratch) {
        g[v as usize] = d;
    }
    g
}

/// Neighbour face across each edge of each face (`u32::MAX` on a boundary); edge k of a face
/// joins corners k and k+1.
fn face_neighbors(mesh: &TriMesh) -> Vec<[u32; 3]> {
    let tris = mesh.triangles();
    let mut edges: Vec<(u32, u32, u32, u8)> = Vec::with_capacity(tris.len() * 3);
    for (f, t) in tris.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edges.push((a.min(b), a.max(b), f as u32, k as u8));
        }
    }
    edges.par_sort_unstable();
    let mut nb = vec![[u32::MAX; 3]; tris.len()];
    let mut i = 0;
    while i < edges.len() {
        let mut j = i + 1;
        while j < edges.len() && edges[j].0 == edges[i].0 && edges[j].1 == edges[i].1 {
            j += 1;
        }
        // Link consecutive faces of the edge (a manifold edge has exactly two).
        for w in i..j.saturating_sub(1) {
            let (x, y) = (edges[w], edges[w + 1]);
            nb[x.2 as usize][x.3 as usize] = y.2;
            nb[y.2 as usize][y.3 as usize] = x.2;
        }
        i = j;
    }
    nb
}

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let p = parent[parent[x as usize] as usize];
        parent[x as usize] = p;
        x = p;
    }
    x
}

/// Builds the level-set tree of `mesh` with level spacing `LEVEL_STEP` × median `f` (at
/// least the extent over `MAX_LEVELS`).
pub(crate) fn level_tree(mesh: &TriMesh, f: &[f32]) -> LevelTree {
    let g = distance_from_extremities(mesh);
    let gmax = g.iter().copied().filter(|x| x.is_finite()).fold(0.0f32, f32::max);
    let step = (LEVEL_STEP * quantile(f, 0.5)).max(gmax / MAX_LEVELS).max(f32::MIN_POSITIVE);
    let tris = mesh.triangles();
    let nb = face_neighbors(mesh);
    let levels = (gmax / step).floor() as usize + 1;
    // Faces per level: those with a corner below the level and one at or above it.
    let mut buckets: Vec<Vec<u32>> = vec![Vec::new(); levels + 1];
    for (fi, t) in tris.iter().enumerate() {
        let gs = t.map(|v| g[v as usize]);
        if gs.iter().any(|x| !x.is_finite()) || t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            continue;
        }
        let lo = gs[0].min(gs[1]).min(gs[2]);
        let hi = gs[0].max(gs[1]).max(gs[2]);
        let k0 = (lo / step).floor() as usize + 1;
        let k1 = ((hi / step).floor() as usize).min(levels);
        for bucket in buckets.iter_mut().take(k1 + 1).skip(k0) {
            bucket.push(fi as u32);
        }
    }
    let mut nodes: Vec<Node> = Vec::new();
    let mut prev: Vec<usize> = Vec::new();
    let mut local: Vec<u32> = vec![u32::MAX; tris.len()];
    let mut parent: Vec<u32> = Vec::new();
    for (k, faces) in buckets.iter().enumerate() {
        let level = k as f32 * step;
        let crosses = |a: u32, b: u32| (g[a as usize] < level) != (g[b as usize] < level);
        parent.clear();
        for (i, &fi) in faces.iter().enumerate() {
            local[fi as usize] = i as u32;
            parent.push(i as u32);
        }
        for (i, &fi) in faces.iter().enumerate() {
            let t = tris[fi as usize];
            for e in 0..3 {
                let o = nb[fi as usize][e];
                if o == u32::MAX || local[o as usize] == u32::MAX || !crosses(t[e], t[(e + 1) % 3]) {
                    continue;
                }
                let (a, b) = (find(&mut parent, i as u32), find(&mut parent, local[o as usize]));
                if a != b {
                    parent[a.max(b) as usize] = a.min(b);
                }
            }
        }
        // Per component: the crossing segment of each face.
        let mut comp_of_root: Vec<(u32, usize)> = Vec::new();
        let mut acc: Vec<(Vec3, f32)> = Vec::new();
        for (i, &fi) in faces.iter().enumerate() {
            let t = tris[fi as usize];
            let mut pts = [Vec3::ZERO; 2];
            let mut m = 0;
            for e in 0..3 {
                let (a, b) = (t[e], t[(e + 1) % 3]);
                if crosses(a, b) && m < 2 {
                    let (ga, gb) = (g[a as usize], g[b as usize]);
                    let s = ((level - ga) / (gb - ga)).clamp(0.0, 1.0);
                    pts[m] = mesh.position(a as usize).lerp(mesh.position(b as usize), s);
                    m += 1;
                }
            }
            if m < 2 {
                continue;
            }
            let root = find(&mut parent, i as u32);
            let c = match comp_of_root.iter().find(|x| x.0 == root) {
                Some(&(_, c)) => c,
                None => {
                    comp_of_root.push((root, acc.len()));
                    acc.push((Vec3::ZERO, 0.0));
                    acc.len() - 1
                }
            };
            let len = pts[0].distance(pts[1]);
            acc[c].0 += (pts[0] + pts[1]) * 0.5 * len;
            acc[c].1 += len;
        }
        for &fi in faces {
            local[fi as usize] = u32::MAX;
        }
        let mut here = Vec::with_capacity(acc.len());
        for (sum, len) in acc {
            if len <= 0.0 {
                continue;
            }
            let center = sum / len;
            let parent_node = prev
                .iter()
                .map(|&p| (p, nodes[p].center.distance_squared(center)))
                .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
                .map(|x| x.0);
            let id = nodes.len();
            nodes.push(Node { center, perimeter: len, parent: parent_node, children: Vec::new() });
            if let Some(p) = parent_node {
                nodes[p].children.push(id);
            }
            here.push(id);
        }
        prev = here;
    }
    LevelTree { nodes, step }
}

/// The chain of nodes starting at `start` and following single children.
fn chain_from(nodes: &[Node], start: usize) -> Vec<usize> {
    let mut out = vec![start];
    let mut v = start;
    while nodes[v].children.len() == 1 {
        v = nodes[v].children[0];
        out.push(v);
    }
    out
}

/// Skeleton cut candidates; see the module docs.
pub(crate) fn candidates(tree: &LevelTree, params: &SkeletonParams) -> Vec<(Kind, Candidate)> {
    let nodes = &tree.nodes;
    let step = tree.step;
    let ring_r = |i: usize| nodes[i].perimeter / std::f32::consts::TAU;
    // Subtree depth (in levels) per node, bottom-up (children have larger ids).
    let mut depth = vec![0usize; nodes.len()];
    for i in (0..nodes.len()).rev() {
        depth[i] = nodes[i].children.iter().map(|&c| depth[c] + 1).max().unwrap_or(0);
    }
    // Chains start at roots and at children of branch points.
    let mut starts: Vec<usize> = (0..nodes.len()).filter(|&i| nodes[i].parent.is_none()).collect();
    for n in nodes {
        if n.children.len() >= 2 {
            starts.extend(n.children.iter().copied());
        }
    }
    starts.sort_unstable();
    let mut out = Vec::new();
    for &s in &starts {
        let chain = chain_from(nodes, s);
        let branch = nodes[s].parent.is_some();
        let dir_at = |a: usize, b: usize| (nodes[chain[b]].center - nodes[chain[a]].center).normalize_or_zero();
        // Window in nodes covering about `w` ring radii.
        let window = |i: usize, w: f32| ((w * ring_r(chain[i]) / step).ceil() as usize).max(1);
        // Angle at node i between the chain directions from `lo` and to `hi`.
        let angle = |lo: usize, i: usize, hi: usize| {
            let (d1, d2) = (dir_at(lo, i), dir_at(i, hi));
            (d1 != Vec3::ZERO && d2 != Vec3::ZERO).then(|| d1.dot(d2).clamp(-1.0, 1.0).acos())
        };
        let at = |i: usize, axis: Vec3, strength: f32, wide_angle: f32| Candidate {
            center: nodes[chain[i]].center,
            axis,
            radius: ring_r(chain[i]),
            strength,
            wide_angle,
        };
        if branch && params.branches {
            let r = ring_r(s);
            let extent = depth[s] as f32 * step;
            if extent >= params.min_branch_length * r {
                let i = ((params.branch_offset * r / step).round() as usize).min(chain.len() - 1);
                let w = window(i, 1.0);
                let a = i.saturating_sub(w);
                let b = (i + w).min(chain.len() - 1);
                let axis = if b > a { dir_at(a, b) } else { Vec3::ZERO };
                if axis != Vec3::ZERO {
                    out.push((Kind::Branch, at(i, axis, extent / r, 0.0)));
                }
            }
        }
        // Necks: perimeter minima with prominence on both sides within a window.
        for i in 1..chain.len().saturating_sub(1) {
            let p = nodes[chain[i]].perimeter;
            let w = window(i, params.neck_window);
            if i < w || i + w >= chain.len() {
                continue;
            }
            let lo = chain[i - w..=i + w].iter().map(|&c| nodes[c].perimeter).fold(f32::INFINITY, f32::min);
            if p > lo {
                continue;
            }
            let before = chain[i - w..i].iter().map(|&c| nodes[c].perimeter).fold(0.0f32, f32::max);
            let after = chain[i + 1..=i + w].iter().map(|&c| nodes[c].perimeter).fold(0.0f32, f32::max);
            let depth_rel = 1.0 - p / before.min(after);
            if depth_rel >= params.neck_depth {
                let axis = dir_at(i - w, i + w);
                if axis != Vec3::ZERO {
                    out.push((Kind::Neck, at(i, axis, depth_rel, 0.0)));
                }
            }
        }
        // Bends: angle between the directions over a window before and after.
        let angles: Vec<f32> = (0..chain.len())
            .map(|i| {
                let w = window(i, params.bend_window);
                if i < w || i + w >= chain.len() { 0.0 } else { angle(i - w, i, i + w).unwrap_or(0.0) }
            })
            .collect();
        for i in 1..chain.len().saturating_sub(1) {
            let a = angles[i];
            if a >= params.bend_angle && a >= angles[i - 1] && a > angles[i + 1] {
                let w = window(i, params.bend_window);
                let axis = (dir_at(i - w, i) + dir_at(i, i + w)).normalize_or_zero();
                if axis != Vec3::ZERO {
                    let wide = angle(i.saturating_sub(2 * w), i, (i + 2 * w).min(chain.len() - 1)).unwrap_or(a);
                    out.push((Kind::Bend, at(i, axis, a, wide)));
                }
            }
        }
        // Steps: the perimeter ratio across a window; one per run of nodes above the ratio,
        // in the middle of the run's highest values (a sharp step gives the same ratio at
        // every node whose window straddles it), and only where the narrow side goes on as
        // a limb for another window (at a tip the perimeter falls to nothing).
        if params.step_ratio > 1.0 {
            let perimeter = |i: usize| nodes[chain[i]].perimeter;
            let steps: Vec<f32> = (0..chain.len())
                .map(|i| {
                    let w = window(i, params.step_window);
                    if i < w || i + w >= chain.len() {
                        return 0.0;
                    }
                    let (a, b) = (perimeter(i - w), perimeter(i + w));
                    // No step where a perimeter overflowed (∞ / ∞): NaN would start a run
                    // with no step near its top.
                    let ratio = (a.max(b) / a.min(b).max(f32::MIN_POSITIVE)).ln();
                    if ratio.is_nan() { 0.0 } else { ratio }
                })
                .collect();
            let low = params.step_ratio.ln();
            let mut i = 0;
            while i < chain.len() {
                if steps[i] < low {
                    i += 1;
                    continue;
                }
                let run_end = (i..chain.len()).find(|&j| steps[j] < low).unwrap_or(chain.len());
                let top = steps[i..run_end].iter().copied().fold(0.0f32, f32::max);
                let near_top: Vec<usize> = (i..run_end).filter(|&j| steps[j] >= top - STEP_TIE).collect();
                let m = near_top[near_top.len() / 2];
                i = run_end;
                let w = window(m, params.step_window);
                let narrow_goes_on = if perimeter(m - w) > perimeter(m + w) {
                    m + 2 * w < chain.len() && perimeter(m + 2 * w) >= STEP_LIMB * perimeter(m + w)
                } else {
                    m >= 2 * w && perimeter(m - 2 * w) >= STEP_LIMB * perimeter(m - w)
                };
                let axis = dir_at(m - w, m + w);
                if narrow_goes_on && axis != Vec3::ZERO {
                    out.push((Kind::Step, at(m, axis, steps[m], 0.0)));
                }
            }
        }
    }
    out
}

/// Thresholds of [`candidates`], in ring radii or radians.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SkeletonParams {
    /// Emit branch starts at all.
    pub branches: bool,
    /// A branch counts when its subtree is at least this long (ring radii).
    pub min_branch_length: f32,
    /// Where along a branch its attachment cut sits (ring radii from the branch point).
    pub branch_offset: f32,
    /// Half-window of the neck test (ring radii).
    pub neck_window: f32,
    /// Minimal relative perimeter drop of a neck.
    pub neck_depth: f32,
    /// Half-window of the bend test (ring radii).
    pub bend_window: f32,
    /// Minimal bend angle (radians).
    pub bend_angle: f32,
    /// Half-window of the step test (ring radii).
    pub step_window: f32,
    /// Minimal perimeter ratio across a step (larger over smaller; steps off at 1 or less).
    pub step_ratio: f32,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sdf::{SdfParams, compute_shape_radius};

    /// A shaft of radius 1 up to z = 4 stepping down to radius `top` within 0.2 (no
    /// narrowing between the two), round caps at both ends.
    fn stepped_shaft(top: f32) -> TriMesh {
        let cap = |r: f32, z0: f32, up: bool| -> Vec<(f32, f32)> {
            (1..12)
                .map(|k| {
                    let a = std::f32::consts::FRAC_PI_2 * k as f32 / 12.0;
                    if up { (z0 + r * a.sin(), r * a.cos()) } else { (z0 - r * a.cos(), r * a.sin()) }
                })
                .collect()
        };
        let mut profile = vec![(-1.0, 0.0)];
        profile.extend(cap(1.0, 0.0, false));
        profile.extend((0..=80).map(|k| (0.05 * k as f32, 1.0)));
        profile.extend((1..=4).map(|k| (4.0 + 0.05 * k as f32, 1.0 + (top - 1.0) * k as f32 / 4.0)));
        profile.extend((1..=66).map(|k| (4.2 + 0.05 * k as f32, top)));
        profile.extend(cap(top, 7.5, true));
        profile.push((7.5 + top, 0.0));
        let (v, t) = crate::shapes::revolution(&profile, 48);
        TriMesh::new(v, t).unwrap()
    }

    fn steps(mesh: &TriMesh, ratio: f32) -> Vec<Candidate> {
        let f = compute_shape_radius(mesh, &SdfParams::default()).unwrap().radius_per_vertex;
        // junctura's thresholds, with the step ratio asked for.
        let params = SkeletonParams { step_ratio: ratio, ..super::super::improved::SKELETON };
        let all = candidates(&level_tree(mesh, &f), &params);
        all.into_iter().filter(|(k, _)| *k == Kind::Step).map(|(_, c)| c).collect()
    }

    /// Where the radius halves with no narrowing, one step is found, at the step, along the
    /// shaft, with the perimeter ratio as its strength; none at the tips, none along the
    /// uniform parts, none when the ratio asked for is larger than the step's, and none when
    /// steps are off.
    #[test]
    fn a_step_in_radius_is_found_where_it_is() {
        let mesh = stepped_shaft(0.5);
        let found = steps(&mesh, 1.5);
        assert_eq!(found.len(), 1, "{found:?}");
        let s = &found[0];
        assert!((s.center.z - 4.1).abs() < 0.6, "step at z = {}", s.center.z);
        assert!(s.center.truncate().length() < 0.05, "off the axis: {:?}", s.center);
        assert!(s.axis.z.abs() > 0.99, "axis {:?}", s.axis);
        assert!(s.strength >= 1.5f32.ln() && s.strength <= 2.2f32.ln(), "ratio {}", s.strength.exp());
        assert!(steps(&mesh, 2.5).is_empty());
        assert!(steps(&mesh, 1.0).is_empty());
        // A gentler step (radius 1 to 0.8) is below 1.5.
        assert!(steps(&stepped_shaft(0.8), 1.5).is_empty());
    }

    /// A perimeter that overflowed to ∞ on both sides of a node made its step ratio
    /// ln(∞ / ∞) = NaN, which started a run of steps with none near its top; taking the
    /// middle of that empty list panicked (found by the pipeline fuzzer, on a mesh 1.6e35 long).
    #[test]
    fn a_step_between_infinite_perimeters_is_no_step() {
        let node = |z: f32, perimeter: f32, parent: Option<usize>, children: Vec<usize>| Node {
            center: Vec3::new(0.0, 0.0, z),
            perimeter,
            parent,
            children,
        };
        let nodes = vec![
            node(0.0, f32::INFINITY, None, vec![1]),
            node(1.0, 1.0, Some(0), vec![2]),
            node(2.0, f32::INFINITY, Some(1), vec![]),
        ];
        let tree = LevelTree { nodes, step: 100.0 };
        let params = SkeletonParams { step_ratio: 1.5, ..super::super::improved::SKELETON };
        let steps = candidates(&tree, &params).into_iter().filter(|(k, _)| *k == Kind::Step).count();
        assert_eq!(steps, 0);
    }
}
