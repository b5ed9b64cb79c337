//! The mesh cut along its junctions into parts, and the part graph: parts are nodes,
//! junctions are edges, each joining the part on its body side to the part on its limb side.
//!
//! A junction cuts the surface where its loop's best-fitting plane crosses it near the loop:
//! an edge whose ends lie on the two sides of the plane, both within the loop's reach (its
//! farthest point from its centroid plus the longest edge there), is not crossed when the
//! surface is flooded into parts, as in the junctura method's own measure of a cut
//! (`junction::improved`). Then:
//! - a fragment (a region no junction names, on a surface other regions share: a sliver
//!   between two loops that overlap, a patch of body cut off where a loop's plane grazes
//!   it) joins the region it shares the most cut edges with;
//! - a loose piece no junction names (an eye, a button, a tooth) joins the part nearest to
//!   it (`joined_pieces`);
//! - a junction whose loop does not separate the surface (around a handle) joins a part
//!   to itself.
//!
//! Everything here is on a welded surface ([`crate::mesh::Prepared`]): a mesh split along
//! its seams is one surface.

use crate::junction::{Junction, vertex_areas};
use crate::mesh::TriMesh;
use glam::Vec3;

/// A cut's reach is the loop's farthest point from its centroid times this, plus the longest
/// edge there.
const REACH_MARGIN: f32 = 1.1;

/// One junction's cut: the loop's centroid, its plane's normal (toward the limb) and reach.
#[derive(Debug, Clone, Copy)]
struct Cut {
    center: Vec3,
    normal: Vec3,
    reach: f32,
}

impl Cut {
    fn new(mesh: &TriMesh, j: &Junction) -> Cut {
        let pts: Vec<Vec3> = j.loop_points.iter().map(|p| Vec3::from(*p)).collect();
        let center = if pts.is_empty() { j.center } else { pts.iter().copied().sum::<Vec3>() / pts.len() as f32 };
        let far = pts.iter().map(|p| p.distance(center)).fold(j.radius, f32::max) * REACH_MARGIN;
        // The longest edge that touches the loop's ball.
        let adj = mesh.adjacency();
        let mut longest = 0.0f32;
        for v in 0..mesh.vertex_count() {
            let p = mesh.position(v);
            if p.distance(center) <= far {
                for &u in adj.neighbors(v) {
                    longest = longest.max(p.distance(mesh.position(u as usize)));
                }
            }
        }
        let normal = if j.normal.is_finite() && j.normal.length_squared() > 0.0 { j.normal } else { Vec3::Z };
        Cut { center, normal, reach: far + longest }
    }

    /// Which side of the plane `p` is on (`true`: the limb's), if within reach.
    fn side(&self, p: Vec3) -> Option<bool> {
        (p.distance(self.center) <= self.reach).then(|| (p - self.center).dot(self.normal) >= 0.0)
    }
}

/// The parts of a surface.
#[derive(Debug, Clone, PartialEq)]
pub struct PartGraph {
    /// Part per vertex of the surface.
    pub part_per_vertex: Vec<u32>,
    /// Number of parts; parts are numbered by area, the largest first.
    pub count: usize,
    /// Per junction: the part on its body side and the part on its limb side (the same
    /// part twice when its loop does not separate the surface).
    pub junction_parts: Vec<[u32; 2]>,
    /// The vertices of every loose piece that joined a part.
    pub joined: Vec<Vec<u32>>,
    /// Fragments merged into a neighbour.
    pub merged_fragments: usize,
    /// Per junction: the vertices next to its cut on its limb side (where a walk along the
    /// limb starts).
    pub cut_vertices: Vec<Vec<u32>>,
}

/// Union-find with path halving.
struct Sets(Vec<u32>);

impl Sets {
    fn find(&mut self, mut x: u32) -> u32 {
        while self.0[x as usize] != x {
            let up = self.0[self.0[x as usize] as usize];
            self.0[x as usize] = up;
            x = up;
        }
        x
    }
    fn join(&mut self, a: u32, into: u32) {
        let (a, b) = (self.find(a), self.find(into));
        if a != b {
            self.0[a as usize] = b;
        }
    }
}

/// Per vertex, the cuts within whose reach it lies and its side of each (`true` on the
/// limb's), in ascending cut order: one list for the whole mesh with an offset per vertex.
struct NearCuts {
    start: Vec<u32>,
    near: Vec<(u32, bool)>,
}

impl NearCuts {
    fn new(mesh: &TriMesh, cuts: &[Cut]) -> Self {
        use rayon::prelude::*;
        let n = mesh.vertex_count();
        let per_cut: Vec<Vec<(u32, bool)>> = cuts
            .par_iter()
            .map(|c| (0..n as u32).filter_map(|v| c.side(mesh.position(v as usize)).map(|s| (v, s))).collect())
            .collect();
        let mut start = vec![0u32; n + 1];
        for &(v, _) in per_cut.iter().flatten() {
            start[v as usize + 1] += 1;
        }
        for v in 0..n {
            start[v + 1] += start[v];
        }
        let mut fill = start.clone();
        let mut near = vec![(0u32, false); start[n] as usize];
        for (k, list) in per_cut.iter().enumerate() {
            for &(v, s) in list {
                near[fill[v as usize] as usize] = (k as u32, s);
                fill[v as usize] += 1;
            }
        }
        NearCuts { start, near }
    }

    fn of(&self, v: usize) -> &[(u32, bool)] {
        &self.near[self.start[v] as usize..self.start[v + 1] as usize]
    }
}

/// Cuts `mesh` along `junctions` (in its frame) into parts.
pub fn cut_into_parts(mesh: &TriMesh, junctions: &[Junction]) -> PartGraph {
    let n = mesh.vertex_count();
    let cuts: Vec<Cut> = junctions.iter().map(|j| Cut::new(mesh, j)).collect();
    // The cuts each vertex is within reach of, with its side, in ascending cut order.
    let near = NearCuts::new(mesh, &cuts);
    let blocked_by = |u: usize, v: usize| -> Option<u32> {
        near.of(u).iter().find_map(|&(k, su)| near.of(v).iter().find(|&&(kv, sv)| kv == k && sv != su).map(|_| k))
    };
    // Flood.
    let adj = mesh.adjacency();
    let mut label = vec![u32::MAX; n];
    let mut regions = 0u32;
    let mut stack = Vec::new();
    for s in 0..n {
        if label[s] != u32::MAX {
            continue;
        }
        label[s] = regions;
        stack.push(s as u32);
        while let Some(v) = stack.pop() {
            for &u in adj.neighbors(v as usize) {
                if label[u as usize] == u32::MAX && blocked_by(v as usize, u as usize).is_none() {
                    label[u as usize] = regions;
                    stack.push(u);
                }
            }
        }
        regions += 1;
    }
    // Per junction, the most frequent (body, limb) pair of regions across its cut edges;
    // per pair of regions, how many cut edges they share.
    let mut pairs: Vec<std::collections::HashMap<(u32, u32), usize>> = vec![Default::default(); cuts.len()];
    let mut shared: std::collections::HashMap<(u32, u32), usize> = Default::default();
    for v in 0..n {
        for &u in adj.neighbors(v) {
            let u = u as usize;
            if u <= v {
                continue;
            }
            let (a, b) = (label[v], label[u]);
            if a == b {
                continue;
            }
            if let Some(k) = blocked_by(v, u) {
                let limb_v = near.of(v).iter().any(|&(kk, s)| kk == k && s);
                let pair = if limb_v { (b, a) } else { (a, b) };
                *pairs[k as usize].entry(pair).or_default() += 1;
                *shared.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
    }
    let most = |m: &std::collections::HashMap<(u32, u32), usize>| {
        m.iter().max_by(|a, b| a.1.cmp(b.1).then(b.0.cmp(a.0))).map(|(&p, _)| p)
    };
    let chosen: Vec<Option<(u32, u32)>> = pairs.iter().map(most).collect();
    let mut named = vec![false; regions as usize];
    for &(a, b) in chosen.iter().flatten() {
        named[a as usize] = true;
        named[b as usize] = true;
    }
    let areas = vertex_areas(mesh);
    let mut region_area = vec![0.0f64; regions as usize];
    for v in 0..n {
        region_area[label[v] as usize] += f64::from(areas[v]);
    }
    // Regions per mesh component: a region alone on its component is a loose piece.
    let comp = mesh.component_per_vertex();
    let mut comp_of_region = vec![u32::MAX; regions as usize];
    let mut alone = vec![true; regions as usize];
    {
        let mut first_region_of_comp = vec![u32::MAX; mesh.diagnostics().components];
        for v in 0..n {
            comp_of_region[label[v] as usize] = comp[v];
            let first = &mut first_region_of_comp[comp[v] as usize];
            if *first == u32::MAX {
                *first = label[v];
            }
            let r = *first;
            if r != label[v] {
                alone[r as usize] = false;
                alone[label[v] as usize] = false;
            }
        }
    }
    let mut sets = Sets((0..regions).collect());
    // Fragments join the neighbour they share the most cut edges with (the largest first
    // when tied), until none is left; a fragment with no neighbour stays.
    let mut merged_fragments = 0;
    let mut order: Vec<u32> = (0..regions).filter(|&r| !named[r as usize] && !alone[r as usize]).collect();
    order.sort_by(|&a, &b| region_area[a as usize].total_cmp(&region_area[b as usize]));
    for r in order {
        let best = shared
            .iter()
            .filter_map(|(&(a, b), &c)| {
                if a == r {
                    Some((b, c))
                } else if b == r {
                    Some((a, c))
                } else {
                    None
                }
            })
            .max_by(|x, y| x.1.cmp(&y.1).then(region_area[x.0 as usize].total_cmp(&region_area[y.0 as usize])));
        if let Some((to, _)) = best {
            sets.join(r, to);
            merged_fragments += 1;
        }
    }
    // Loose pieces no junction names join the nearest region that is not one.
    let anchored: Vec<bool> = (0..regions)
        .map(|r| {
            let root = sets.find(r);
            named[root as usize] || !alone[root as usize] || named[r as usize]
        })
        .collect();
    let mut any_anchor = anchored.iter().any(|&a| a);
    let largest = (0..regions).max_by(|&a, &b| region_area[a as usize].total_cmp(&region_area[b as usize]));
    let mut anchor_region = anchored.clone();
    if !any_anchor && let Some(l) = largest {
        anchor_region[l as usize] = true;
        any_anchor = true;
    }
    let mut joined = Vec::new();
    if any_anchor && anchor_region.iter().any(|a| !a) {
        use kiddo::{ImmutableKdTree, SquaredEuclidean};
        let anchor_vertices: Vec<u32> = (0..n as u32).filter(|&v| anchor_region[label[v as usize] as usize]).collect();
        let pts: Vec<[f32; 3]> = anchor_vertices.iter().map(|&v| mesh.vertices()[v as usize]).collect();
        let tree: Option<ImmutableKdTree<f32, 3>> = ImmutableKdTree::new_from_slice(&pts).ok();
        let mut members: Vec<Vec<u32>> = vec![Vec::new(); regions as usize];
        for v in 0..n as u32 {
            if !anchor_region[label[v as usize] as usize] {
                members[label[v as usize] as usize].push(v);
            }
        }
        for (r, verts) in members.into_iter().enumerate() {
            if verts.is_empty() {
                continue;
            }
            // Up to 256 samples vote for the region they are nearest to.
            let step = verts.len().div_ceil(256).max(1);
            let mut votes: std::collections::HashMap<u32, (usize, f32)> = Default::default();
            for &v in verts.iter().step_by(step) {
                let Some(tree) = &tree else { break };
                let nn = tree.query(&mesh.vertices()[v as usize]).nearest_one::<SquaredEuclidean<f32>>().execute();
                let target = label[anchor_vertices[nn.item as usize] as usize];
                let e = votes.entry(sets.find(target)).or_insert((0, f32::INFINITY));
                e.0 += 1;
                e.1 = e.1.min(nn.distance);
            }
            if let Some((&to, _)) = votes.iter().max_by(|a, b| a.1.0.cmp(&b.1.0).then(b.1.1.total_cmp(&a.1.1))) {
                sets.join(r as u32, to);
                joined.push(verts);
            }
        }
    }
    let _ = comp_of_region;
    // Number the merged regions by area, the largest first.
    let mut merged_area: std::collections::HashMap<u32, f64> = Default::default();
    for r in 0..regions {
        *merged_area.entry(sets.find(r)).or_default() += region_area[r as usize];
    }
    let mut roots: Vec<(u32, f64)> = merged_area.into_iter().collect();
    roots.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    let mut number = vec![u32::MAX; regions as usize];
    for (i, &(r, _)) in roots.iter().enumerate() {
        number[r as usize] = i as u32;
    }
    let part_of_region: Vec<u32> = (0..regions).map(|r| number[sets.find(r) as usize]).collect();
    let part_per_vertex: Vec<u32> = label.iter().map(|&l| part_of_region[l as usize]).collect();
    // Each junction between the parts its sides fell into; the limb side's vertices at the
    // cut, or the vertices nearest the loop when nothing was cut.
    let mut cut_vertices: Vec<Vec<u32>> = vec![Vec::new(); cuts.len()];
    let junction_parts: Vec<[u32; 2]> = chosen
        .iter()
        .enumerate()
        .map(|(k, c)| match c {
            Some((a, b)) => [part_of_region[*a as usize], part_of_region[*b as usize]],
            None => {
                let v = nearest_vertex(mesh, cuts[k].center);
                let p = part_per_vertex[v as usize];
                [p, p]
            }
        })
        .collect();
    for (v, &part) in part_per_vertex.iter().enumerate() {
        for &(k, s) in near.of(v) {
            if !s {
                continue;
            }
            let limb = junction_parts[k as usize][1];
            if part == limb && adj.neighbors(v).iter().any(|&u| blocked_by(v, u as usize) == Some(k)) {
                cut_vertices[k as usize].push(v as u32);
            }
        }
    }
    for (k, cv) in cut_vertices.iter_mut().enumerate() {
        if cv.is_empty() {
            cv.push(nearest_vertex(mesh, cuts[k].center));
        }
    }
    PartGraph { part_per_vertex, count: roots.len(), junction_parts, joined, merged_fragments, cut_vertices }
}

/// The vertex nearest `p`.
pub(crate) fn nearest_vertex(mesh: &TriMesh, p: Vec3) -> u32 {
    (0..mesh.vertex_count())
        .min_by(|&a, &b| mesh.position(a).distance_squared(p).total_cmp(&mesh.position(b).distance_squared(p)))
        .unwrap_or(0) as u32
}
