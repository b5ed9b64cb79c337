//! The surface an analysis runs on, made from the caller's mesh, and the maps between them.
//!
//! Real assets are not clean PSB meshes: they come in any unit, and exporters split them
//! into copies of the same vertex along UV seams and hard edges (a triangle soup at worst).
//! [`Prepared::new`] makes the surface every stage walks:
//! 1. **Welded**: vertices closer than [`WELD_DISTANCE_REL`] of the bounding-box diagonal
//!    are one vertex ([`super::weld`]), the lowest-index copy's position.
//! 2. **At unit scale**: multiplied by the power of two nearest 1 / diagonal
//!    ([`super::unit_scale`]), which is exact. Every tolerance of the later stages is then
//!    relative to the mesh, whatever its unit, and a mesh and its copy scaled by a power of
//!    two give the same bits.
//!
//! Results go back to the caller's vertices with [`Prepared::to_input`] (every copy of a
//! welded vertex gets its value) and to the caller's unit with [`Prepared::scale`]; fields
//! the caller gives per input vertex come in with [`Prepared::from_input`].

use super::TriMesh;
use super::fans::split_pinched_vertices;
use super::weld::coincident_groups;
use std::borrow::Cow;

/// Vertices closer than this share of the bounding-box diagonal are welded: far below any
/// edge of a real asset (a 4M-vertex mesh has edges of about 3e-4 of its diagonal), far
/// above the rounding of an exporter's copies.
pub const WELD_DISTANCE_REL: f32 = 1e-5;

/// A mesh ready for analysis, and how its vertices relate to the input's.
#[derive(Debug, Clone)]
pub struct Prepared<'a> {
    /// The welded mesh at unit scale (the input itself when it is both already).
    pub mesh: Cow<'a, TriMesh>,
    /// The prepared vertex of every input vertex; `None` when they are the same.
    vertex_of_input: Option<Vec<u32>>,
    /// Input units per prepared unit (a power of two).
    pub scale: f32,
    /// Input vertices merged into another (input vertices − prepared vertices).
    pub welded_vertices: usize,
}

impl<'a> Prepared<'a> {
    /// Welds and rescales `input`.
    ///
    /// # Examples
    /// ```
    /// use junctura::{TriMesh, mesh::Prepared};
    /// // A tetrahedron as a triangle soup (12 vertices), in micrometres.
    /// let c = [[0.0, 0.0, 0.0], [1e-6, 0.0, 0.0], [0.0, 1e-6, 0.0], [0.0, 0.0, 1e-6f32]];
    /// let faces = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
    /// let v: Vec<[f32; 3]> = faces.iter().flat_map(|f| f.map(|i| c[i])).collect();
    /// let t: Vec<[u32; 3]> = (0..4).map(|k| [3 * k, 3 * k + 1, 3 * k + 2]).collect();
    /// let soup = TriMesh::new(v, t).unwrap();
    /// let p = Prepared::new(&soup);
    /// assert_eq!((p.mesh.vertex_count(), p.welded_vertices), (4, 8));
    /// assert_eq!(p.mesh.diagnostics().boundary_edges, 0);
    /// assert!((p.mesh.bbox_diagonal() - 1.0).abs() < 0.42);
    /// ```
    pub fn new(input: &'a TriMesh) -> Prepared<'a> {
        let scale_to_unit = super::unit_scale(input.bbox_diagonal());
        let (mesh, vertex_of_input, welded_vertices) = match repaired(input) {
            None => (Cow::Borrowed(input), None, 0),
            Some((mesh, map, welded)) => (Cow::Owned(mesh), Some(map), welded),
        };
        let mesh = match mesh {
            _ if scale_to_unit == 1.0 => mesh,
            Cow::Borrowed(m) => Cow::Owned(m.scaled(scale_to_unit)),
            // A repaired copy is scaled where it is, not copied again.
            Cow::Owned(m) => Cow::Owned(m.into_scaled(scale_to_unit)),
        };
        Prepared { mesh, vertex_of_input, scale: 1.0 / scale_to_unit, welded_vertices }
    }

    /// This surface holding its own mesh (a copy of the input where it was the input).
    pub fn into_owned(self) -> Prepared<'static> {
        Prepared {
            mesh: Cow::Owned(self.mesh.into_owned()),
            vertex_of_input: self.vertex_of_input,
            scale: self.scale,
            welded_vertices: self.welded_vertices,
        }
    }

    /// Number of input vertices.
    pub fn input_vertex_count(&self) -> usize {
        self.vertex_of_input.as_ref().map_or(self.mesh.vertex_count(), Vec::len)
    }

    /// The prepared vertex of input vertex `i`.
    #[inline]
    pub fn vertex_of(&self, i: usize) -> u32 {
        self.vertex_of_input.as_ref().map_or(i as u32, |m| m[i])
    }

    /// A per-prepared-vertex field on the input vertices (each copy gets its vertex's value).
    pub fn to_input<T: Copy>(&self, field: &[T]) -> Vec<T> {
        match &self.vertex_of_input {
            None => field.to_vec(),
            Some(m) => m.iter().map(|&v| field[v as usize]).collect(),
        }
    }

    /// A per-input-vertex field on the prepared vertices: each takes the value of its
    /// lowest-index copy.
    pub fn from_input<T: Copy>(&self, field: &[T]) -> Vec<T> {
        match &self.vertex_of_input {
            None => field.to_vec(),
            Some(m) => {
                let mut out: Vec<Option<T>> = vec![None; self.mesh.vertex_count()];
                for (i, &v) in m.iter().enumerate() {
                    out[v as usize].get_or_insert(field[i]);
                }
                // Every prepared vertex is some input vertex's group.
                out.into_iter().map(|x| x.unwrap_or(field[0])).collect()
            }
        }
    }

    /// A list of prepared vertices with a value each, on the input vertices: every copy of
    /// every listed vertex, ascending, with its vertex's value.
    pub fn list_to_input<T: Copy>(&self, vertices: &[u32], values: &[T]) -> (Vec<u32>, Vec<T>) {
        match &self.vertex_of_input {
            None => (vertices.to_vec(), values.to_vec()),
            Some(m) => {
                let mut at: Vec<Option<usize>> = vec![None; self.mesh.vertex_count()];
                for (k, &v) in vertices.iter().enumerate() {
                    at[v as usize] = Some(k);
                }
                m.iter().enumerate().filter_map(|(i, &v)| at[v as usize].map(|k| (i as u32, values[k]))).unzip()
            }
        }
    }
}

/// The input welded ([`coincident_groups`]) with its pinched vertices split
/// ([`split_pinched_vertices`]): the mesh, the vertex of every input vertex and the count of
/// input vertices welded away; `None` when neither changes anything.
fn repaired(input: &TriMesh) -> Option<(TriMesh, Vec<u32>, usize)> {
    let n = input.vertex_count();
    let weld = coincident_groups(input.vertices(), WELD_DISTANCE_REL * input.bbox_diagonal());
    let (group, count) = match &weld {
        Some((g, c)) => (Some(g.as_slice()), *c),
        None => (None, n),
    };
    let group_of = |i: u32| group.map_or(i, |g| g[i as usize]);
    // A face two of whose corners were welded has no area and no place in the surface (its
    // edges would be a third face on its neighbours' edges): it goes.
    let faces: Vec<[u32; 3]> = input
        .triangles()
        .iter()
        .map(|f| f.map(group_of))
        .filter(|f| f[0] != f[1] && f[1] != f[2] && f[0] != f[2])
        .collect();
    let split = split_pinched_vertices(count, &faces);
    if weld.is_none() && split.is_none() {
        return None;
    }
    // The first input vertex of every group, whose position and index the group keeps.
    let mut first = vec![u32::MAX; count];
    for i in 0..n as u32 {
        let g = group_of(i) as usize;
        if first[g] == u32::MAX {
            first[g] = i;
        }
    }
    let (faces, source) = match split {
        Some((t, source)) => (t, source),
        None => (faces, (0..count as u32).collect()),
    };
    let v: Vec<[f32; 3]> = source.iter().map(|&g| input.vertices()[first[g as usize] as usize]).collect();
    let ids: Vec<u32> = source.iter().map(|&g| first[g as usize]).collect();
    // Every input vertex goes to the vertex its first face has there (a split vertex's fans
    // each have their own), or to its group's.
    let mut vertex_of_input: Vec<u32> = (0..n as u32).map(group_of).collect();
    let mut placed = vec![false; n];
    let kept = input.triangles().iter().filter(|f| {
        let g = f.map(group_of);
        g[0] != g[1] && g[1] != g[2] && g[0] != g[2]
    });
    for (orig, new) in kept.zip(&faces) {
        for k in 0..3 {
            let i = orig[k] as usize;
            if !placed[i] {
                placed[i] = true;
                vertex_of_input[i] = new[k];
            }
        }
    }
    let mesh = TriMesh::new(v, faces).ok()?.with_source_ids(ids);
    Some((mesh, vertex_of_input, n - count))
}

#[cfg(test)]
#[allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]
mod tests {
    use super::*;

    #[test]
    fn fields_go_to_every_copy_and_come_back_from_the_first() {
        // Two triangles sharing an edge, written with the edge's vertices twice.
        let v =
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]];
        let t = vec![[0, 1, 2], [3, 5, 4]];
        let input = TriMesh::new(v, t).unwrap();
        assert_eq!(input.diagnostics().boundary_edges, 6);
        let p = Prepared::new(&input);
        assert_eq!(p.welded_vertices, 2);
        assert_eq!(p.mesh.diagnostics().boundary_edges, 4);
        assert_eq!(p.input_vertex_count(), 6);
        assert_eq!((0..6).map(|i| p.vertex_of(i)).collect::<Vec<_>>(), vec![0, 1, 2, 1, 2, 3]);
        assert_eq!(p.to_input(&[10, 11, 12, 13]), vec![10, 11, 12, 11, 12, 13]);
        assert_eq!(p.from_input(&[0, 1, 2, 3, 4, 5]), vec![0, 1, 2, 5]);
        assert_eq!(p.list_to_input(&[3, 1], &[0.5, 1.0]), (vec![1, 3, 5], vec![1.0, 1.0, 0.5]));
        // Diagonal sqrt(2): already at unit scale, so the mesh keeps its coordinates.
        assert_eq!(p.scale, 1.0);
    }

    #[test]
    fn a_clean_mesh_at_unit_scale_is_borrowed_and_others_are_scaled_exactly() {
        let (v, t) = crate::shapes::icosphere(0.35, 2, [0.0; 3]);
        let m = TriMesh::new(v.clone(), t.clone()).unwrap();
        let p = Prepared::new(&m);
        assert!(matches!(p.mesh, Cow::Borrowed(_)));
        let big: Vec<[f32; 3]> = v.iter().map(|q| q.map(|c| c * 4096.0)).collect();
        let mb = TriMesh::new(big, t).unwrap();
        let pb = Prepared::new(&mb);
        assert_eq!(pb.scale, 4096.0);
        assert_eq!(pb.mesh.vertices(), m.vertices());
        assert_eq!(pb.mesh.vertex_normals(), m.vertex_normals());
    }
}
