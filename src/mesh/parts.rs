//! The loose parts of a mesh and what each is: real assets come in pieces (a body, eyes,
//! teeth, buttons, hair cards, a dress), and only some of them can have junctions.
//!
//! Every connected component is one of:
//! - **small**: less than [`SMALL_PART_AREA`] of the mesh's area (an eye, a tooth, a
//!   button, a claw); no junction is looked for on it;
//! - **shell**: open and enclosing next to no volume (a plane, a hair card, a cloth panel
//!   modelled single-sided): it has no inside for a ray to cross, so no shape radius and
//!   no junction;
//! - **convex**: closed and filling its convex hull ([`super::convexity`]): nothing is
//!   attached to anything on it;
//! - otherwise a **part**, closed or open, on which junctions are looked for.

use super::TriMesh;
use super::convexity::convex_components;
use glam::DVec3;
use rayon::slice::ParallelSliceMut;
use serde::Serialize;

/// Components under this share of the mesh's area are small pieces.
pub const SMALL_PART_AREA: f64 = 0.01;
/// An open component whose volume (closed by its own centroid) is under this share of
/// its convex hull's is a shell.
pub const SHELL_VOLUME_SHARE: f64 = 0.05;

/// What a component is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum PartKind {
    /// A closed part junctions are looked for on.
    Closed,
    /// An open part (holes, a cut-off limb) junctions are looked for on.
    Open,
    /// Under [`SMALL_PART_AREA`] of the area.
    Small,
    /// Open with next to no volume.
    Shell,
    /// Closed and convex.
    Convex,
}

impl PartKind {
    /// Whether junctions are looked for on a component of this kind.
    pub fn has_junctions(self) -> bool {
        matches!(self, PartKind::Closed | PartKind::Open)
    }
}

/// The components of a mesh, classified, and the counts the diagnostics report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Parts {
    /// The kind of every component (by [`TriMesh::component_per_vertex`]).
    pub kind: Vec<PartKind>,
    /// Area share of every component.
    pub area_share: Vec<f64>,
    /// Closed cycles of boundary edges (holes and open ends) over the whole mesh.
    pub boundary_loops: usize,
}

impl Parts {
    /// Classifies the components of `mesh`.
    pub fn new(mesh: &TriMesh) -> Parts {
        let n = mesh.diagnostics().components;
        let comp = mesh.component_per_vertex();
        let mut area = vec![0.0f64; n];
        for (f, t) in mesh.triangles().iter().enumerate() {
            if mesh.is_degenerate(f) {
                continue;
            }
            area[comp[t[0] as usize] as usize] += f64::from(super::face_cross(mesh.vertices(), *t).length()) * 0.5;
        }
        let total: f64 = area.iter().sum::<f64>().max(f64::MIN_POSITIVE);
        let area_share: Vec<f64> = area.iter().map(|a| a / total).collect();
        let closed = mesh.closed_components();
        let convex = convex_components(mesh, &closed);
        let open_shares = open_volume_shares(mesh, &closed);
        let kind = (0..n)
            .map(|c| {
                if area_share[c] < SMALL_PART_AREA {
                    PartKind::Small
                } else if !closed[c] {
                    // No hull at all: flat.
                    if open_shares[c].is_none_or(|s| s < SHELL_VOLUME_SHARE) { PartKind::Shell } else { PartKind::Open }
                } else if convex[c] {
                    PartKind::Convex
                } else {
                    PartKind::Closed
                }
            })
            .collect();
        Parts { kind, area_share, boundary_loops: boundary_loops(mesh) }
    }

    /// Count of components of `kind`.
    pub fn count(&self, kind: PartKind) -> usize {
        self.kind.iter().filter(|&&k| k == kind).count()
    }

    /// The diagnostics entries: parts searched for junctions (closed, open) and the
    /// components skipped (small pieces, shells, convex pieces), and boundary loops.
    pub fn entries(&self) -> [(&'static str, f64); 6] {
        [
            ("parts", (self.count(PartKind::Closed) + self.count(PartKind::Open)) as f64),
            ("open_parts", self.count(PartKind::Open) as f64),
            ("small_pieces", self.count(PartKind::Small) as f64),
            ("shells", self.count(PartKind::Shell) as f64),
            ("convex_pieces", self.count(PartKind::Convex) as f64),
            ("boundary_loops", self.boundary_loops as f64),
        ]
    }
}

/// Per open component, its volume closed by cones to its centroid over its hull's volume
/// (`None` for closed ones, and for flat ones, where no hull can be built).
fn open_volume_shares(mesh: &TriMesh, closed: &[bool]) -> Vec<Option<f64>> {
    let n = closed.len();
    let comp = mesh.component_per_vertex();
    let mut centroid = vec![(DVec3::ZERO, 0usize); n];
    for (v, &c) in comp.iter().enumerate() {
        let e = &mut centroid[c as usize];
        e.0 += DVec3::from(mesh.vertices()[v].map(f64::from));
        e.1 += 1;
    }
    let mut volume = vec![0.0f64; n];
    for (f, t) in mesh.triangles().iter().enumerate() {
        let c = comp[t[0] as usize] as usize;
        if mesh.is_degenerate(f) || closed[c] {
            continue;
        }
        let o = centroid[c].0 / centroid[c].1.max(1) as f64;
        let p = |i: u32| DVec3::from(mesh.vertices()[i as usize].map(f64::from)) - o;
        volume[c] += p(t[0]).dot(p(t[1]).cross(p(t[2]))) / 6.0;
    }
    let hulls = super::convexity::hull_volumes(mesh, &closed.iter().map(|c| !c).collect::<Vec<_>>());
    (0..n).map(|c| if closed[c] { None } else { hulls[c].filter(|&h| h > 0.0).map(|h| volume[c].abs() / h) }).collect()
}

/// Closed cycles of boundary edges: the connected sets of edges with one face.
fn boundary_loops(mesh: &TriMesh) -> usize {
    let mut e: Vec<(u32, u32)> = Vec::new();
    for (f, t) in mesh.triangles().iter().enumerate() {
        if mesh.is_degenerate(f) {
            continue;
        }
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            e.push((a.min(b), a.max(b)));
        }
    }
    e.par_sort_unstable();
    let mut boundary = Vec::new();
    let mut i = 0;
    while i < e.len() {
        let mut j = i + 1;
        while j < e.len() && e[j] == e[i] {
            j += 1;
        }
        if j - i == 1 {
            boundary.push(e[i]);
        }
        i = j;
    }
    let mut parent: std::collections::HashMap<u32, u32> = std::collections::HashMap::new();
    fn find(p: &mut std::collections::HashMap<u32, u32>, x: u32) -> u32 {
        let mut r = x;
        while let Some(&q) = p.get(&r) {
            if q == r {
                break;
            }
            r = q;
        }
        p.insert(x, r);
        r
    }
    for &(a, b) in &boundary {
        parent.entry(a).or_insert(a);
        parent.entry(b).or_insert(b);
        let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
        if ra != rb {
            parent.insert(ra.max(rb), ra.min(rb));
        }
    }
    let keys: Vec<u32> = parent.keys().copied().collect();
    let mut roots: Vec<u32> = keys.into_iter().map(|k| find(&mut parent, k)).collect();
    roots.sort_unstable();
    roots.dedup();
    roots.len()
}

#[cfg(test)]
#[allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]
mod tests {
    use super::*;

    #[test]
    fn a_head_with_eyes_a_card_and_a_cut_open_tube_are_told_apart() {
        // A figure (a part), two small spheres (eyes), a hair card (a shell) and an open
        // cylinder without its caps (an open part).
        let (mut v, mut t) = crate::shapes::Figure::humanoid(0.3, 0.0).mesh(0.08);
        let add = |(sv, st): crate::shapes::Shape, v: &mut Vec<[f32; 3]>, t: &mut Vec<[u32; 3]>| {
            let o = v.len() as u32;
            v.extend(sv);
            t.extend(st.into_iter().map(|f| f.map(|i| i + o)));
        };
        add(crate::shapes::icosphere(0.03, 2, [0.1, 0.25, 1.2]), &mut v, &mut t);
        add(crate::shapes::icosphere(0.03, 2, [-0.1, 0.25, 1.2]), &mut v, &mut t);
        add(
            (vec![[3.0, 0.0, 0.0], [4.0, 0.0, 0.0], [4.0, 0.0, 1.5], [3.0, 0.0, 1.5]], vec![[0, 1, 2], [0, 2, 3]]),
            &mut v,
            &mut t,
        );
        let (cv, ct) = crate::shapes::cylinder(0.3, 2.0, 24, 8);
        let caps = 2 * 24;
        let ct = ct[..ct.len() - caps].to_vec();
        // Without its caps, and so without the caps' centre vertices (the last two).
        add((cv[..cv.len() - 2].iter().map(|p| [p[0] - 3.0, p[1], p[2]]).collect(), ct), &mut v, &mut t);
        let mesh = TriMesh::new(v, t).unwrap();
        let parts = Parts::new(&mesh);
        let kinds: Vec<PartKind> = parts.kind.clone();
        assert_eq!(kinds.iter().filter(|&&k| k == PartKind::Closed).count(), 1, "{kinds:?}");
        assert_eq!(parts.count(PartKind::Small), 2, "{kinds:?} {:?}", parts.area_share);
        assert_eq!(parts.count(PartKind::Shell), 1, "{kinds:?}");
        assert_eq!(parts.count(PartKind::Open), 1, "{kinds:?}");
        // The card's rim and the tube's two ends (the cylinder's cap centres are isolated).
        assert_eq!(parts.boundary_loops, 3);
    }
}
