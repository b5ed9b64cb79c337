//! A coarse mesh refined for analysis: every face split into four at its edges' midpoints
//! until the mesh has enough vertices, the surface unchanged (the new vertices lie on the
//! old edges). The stages that walk the surface (smoothing passes, nearest neighbours, level
//! sets, edge paths) count in vertices and rings; on a game character of a few hundred
//! vertices a ring is a tenth of a limb, on a PSB model a fiftieth. Refined, a low-poly mesh
//! is walked at about the density those counts were chosen for, and a mesh and a copy of it
//! subdivided once refine to the same surface at the same density.
//!
//! The original vertices keep their indices (the first ones); a value known at them is
//! carried to the new vertices by linear interpolation along the edges ([`Refined::lift`]).

use super::TriMesh;
use crate::error::Result;
use std::collections::HashMap;

/// A mesh with fewer vertices than this is refined ([`refine`]) until it has at least as
/// many: every PSB model but two has more (1,343 and 2,489 vertices, refined to about
/// 21,000 and 10,000), a game character of 178-1,369 vertices gets two or three levels.
pub const MIN_VERTICES: usize = 2_500;

/// A refined mesh and how its new vertices come from the old.
#[derive(Debug, Clone)]
pub struct Refined {
    /// The refined mesh: the original vertices first, then the new ones level by level.
    pub mesh: TriMesh,
    /// The two vertices every new vertex is the midpoint of (in order: a new vertex's
    /// parents come before it).
    parents: Vec<[u32; 2]>,
    /// Vertices of the original mesh.
    pub base_vertices: usize,
}

impl Refined {
    /// Values at the original vertices carried to every vertex of the refined mesh.
    pub fn lift(&self, base: &[f32]) -> Vec<f32> {
        let mut out = base.to_vec();
        out.reserve(self.parents.len());
        for &[a, b] in &self.parents {
            let x = 0.5 * (out[a as usize] + out[b as usize]);
            out.push(x);
        }
        out
    }
}

/// `mesh` refined until it has at least `min_vertices` vertices, or `None` when it has
/// already (or has no faces to split). Only the faces of connected components with at
/// least [`super::parts::SMALL_PART_AREA`] of the area are split: small pieces (eyes,
/// teeth, the debris of a broken export), where no junction is looked for, stay as they
/// are (components share no edge, so no crack opens).
///
/// # Errors
/// Those of [`TriMesh::new`] on the refined mesh (none for a valid input).
pub fn refine(mesh: &TriMesh, min_vertices: usize) -> Result<Option<Refined>> {
    if mesh.vertex_count() >= min_vertices || mesh.face_count() == 0 {
        return Ok(None);
    }
    let comp = mesh.component_per_vertex();
    let ncomp = comp.iter().copied().max().map_or(0, |c| c as usize + 1);
    let mut comp_area = vec![0.0f64; ncomp];
    for &[a, b, c] in mesh.triangles() {
        let [p, q, r] = [a, b, c].map(|i| mesh.position(i as usize));
        comp_area[comp[a as usize] as usize] += f64::from(0.5 * (q - p).cross(r - p).length());
    }
    let total: f64 = comp_area.iter().sum();
    let big = |c: u32| total.is_nan() || total <= 0.0 || comp_area[c as usize] >= super::parts::SMALL_PART_AREA * total;
    let mut split: Vec<bool> = mesh.triangles().iter().map(|f| big(comp[f[0] as usize])).collect();
    if !split.iter().any(|&s| s) {
        return Ok(None);
    }
    let mut v = mesh.vertices().to_vec();
    let mut t = mesh.triangles().to_vec();
    let mut parents: Vec<[u32; 2]> = Vec::new();
    while v.len() < min_vertices {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::with_capacity(t.len() * 3 / 2);
        let mut nt = Vec::with_capacity(t.len() * 4);
        let mut nsplit = Vec::with_capacity(t.len() * 4);
        for (&[a, b, c], &s) in t.iter().zip(&split) {
            if !s {
                nt.push([a, b, c]);
                nsplit.push(false);
                continue;
            }
            nsplit.extend_from_slice(&[true; 4]);
            let mut m = |x: u32, y: u32| {
                *mid.entry((x.min(y), x.max(y))).or_insert_with(|| {
                    let (p, q) = (v[x as usize], v[y as usize]);
                    v.push([0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1]), 0.5 * (p[2] + q[2])]);
                    parents.push([x.min(y), x.max(y)]);
                    (v.len() - 1) as u32
                })
            };
            let (ab, bc, ca) = (m(a, b), m(b, c), m(c, a));
            nt.extend_from_slice(&[[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
        }
        t = nt;
        split = nsplit;
    }
    let ids: Vec<u32> = (0..mesh.vertex_count())
        .map(|i| mesh.source_id(i))
        .chain((0..parents.len()).map(|k| u32::MAX - k as u32))
        .collect();
    let refined = TriMesh::new(v, t)?.with_source_ids(ids);
    Ok(Some(Refined { mesh: refined, parents, base_vertices: mesh.vertex_count() }))
}

#[cfg(test)]
#[allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]
mod tests {
    use super::*;

    #[test]
    fn refining_keeps_the_surface_and_the_original_vertices() {
        let (v, t) = crate::shapes::icosphere(1.0, 1, [0.0; 3]);
        let mesh = TriMesh::new(v.clone(), t).unwrap();
        let r = refine(&mesh, 500).unwrap().unwrap();
        // 42 -> 162 -> 642 vertices.
        assert_eq!(r.mesh.vertex_count(), 642);
        assert_eq!(&r.mesh.vertices()[..42], &v[..]);
        assert_eq!(r.mesh.diagnostics().boundary_edges, 0);
        // A linear function of position is lifted exactly.
        let f = |p: [f32; 3]| 1.0 + p[0] - 2.0 * p[2];
        let lifted = r.lift(&v.iter().map(|&p| f(p)).collect::<Vec<_>>());
        for (p, x) in r.mesh.vertices().iter().zip(&lifted) {
            assert!((f(*p) - x).abs() < 1e-5);
        }
        assert!(refine(&mesh, 42).unwrap().is_none());
    }

    #[test]
    fn small_pieces_are_not_split() {
        let (mut v, mut t) = crate::shapes::icosphere(1.0, 1, [0.0; 3]);
        let (ev, et) = crate::shapes::icosphere(0.05, 1, [3.0, 0.0, 0.0]);
        let base = v.len() as u32;
        v.extend(ev);
        t.extend(et.iter().map(|f| f.map(|i| i + base)));
        let mesh = TriMesh::new(v, t).unwrap();
        let r = refine(&mesh, 500).unwrap().unwrap();
        // The sphere is split twice (80 -> 1280 faces), the pebble's 80 faces stay.
        assert_eq!(r.mesh.face_count(), 1280 + 80);
        assert_eq!(r.mesh.vertex_count(), 642 + 42);
        assert_eq!(r.mesh.diagnostics().boundary_edges, 0);
    }
}
