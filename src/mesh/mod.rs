//! Triangle meshes: validation at the boundary, orientation repair, normals and topology.
//!
//! [`TriMesh::new`] takes `(n, 3)` f32 vertices and `(m, 3)` u32 triangles, checks them once
//! (finite coordinates, indices in range, at least one non-degenerate triangle) and records
//! what it found in [`MeshDiagnostics`] instead of failing on it: boundary edges, non-manifold
//! edges, degenerate faces, connected components, and components that were inside out
//! (negative signed volume) and were flipped. After construction every index is valid, so
//! the algorithm modules index freely.
//!
//! Vertex normals are area-weighted: the sum of the unnormalised cross products of the
//! incident faces, normalised.

pub mod convexity;
pub mod denoise;
mod fans;
mod grouped;
mod io;
mod nearest_queue;
mod orientation;
pub mod parts;
mod prepare;
pub mod proxy;
pub mod refine;
mod topology;
mod weld;

pub use io::read_mesh;
pub(crate) use nearest_queue::NearestQueue;
pub use prepare::{Prepared, WELD_DISTANCE_REL};
pub(crate) use topology::NearestFirst;
pub use topology::{EdgeInfo, VertexAdjacency};

use crate::error::{JuncturaError, Result};
use glam::Vec3;
use rayon::prelude::*;
use serde::Serialize;

/// The largest coordinate magnitude [`TriMesh::new`] accepts. Past it the f32 arithmetic
/// of the analysis overflows: squared distances, face areas, and the BVH's boxes (obvhs
/// panics on a vertex near `f32::MAX`). Far beyond any modelled object in any unit.
pub const MAX_COORDINATE: f32 = 1e15;

/// What [`TriMesh::new`] found in the input, reported rather than rejected.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct MeshDiagnostics {
    /// Number of vertices.
    pub vertex_count: usize,
    /// Number of triangles (degenerate ones included).
    pub face_count: usize,
    /// Edges with exactly one incident face (holes, open meshes).
    pub boundary_edges: usize,
    /// Edges with three or more incident faces.
    pub non_manifold_edges: usize,
    /// Faces with zero area or a repeated vertex; they are left out of ray casting.
    pub degenerate_faces: usize,
    /// Vertices used by no non-degenerate face.
    pub isolated_vertices: usize,
    /// Connected components (faces connected through shared vertices).
    pub components: usize,
    /// Components whose signed volume was negative and whose faces were flipped.
    pub flipped_components: usize,
    /// Faces turned to agree with their neighbours (some faces of the input were reversed).
    pub reoriented_faces: usize,
}

/// A validated triangle mesh with consistent outward orientation per component.
#[derive(Debug, Clone)]
pub struct TriMesh {
    vertices: Vec<[f32; 3]>,
    triangles: Vec<[u32; 3]>,
    degenerate: Vec<bool>,
    vertex_normals: Vec<[f32; 3]>,
    component_per_vertex: Vec<u32>,
    adjacency: VertexAdjacency,
    bbox_min: Vec3,
    bbox_max: Vec3,
    diagnostics: MeshDiagnostics,
    /// The input vertex each vertex stands for, when it is not its own index (a welded
    /// mesh: the lowest-index copy), so that sampling keyed by vertex does not shift.
    source_ids: Option<std::sync::Arc<Vec<u32>>>,
    /// [`TriMesh::edge_lengths`], computed on first use.
    edge_lengths: std::sync::OnceLock<Vec<f32>>,
}

/// Twice the area vector of a triangle (unnormalised outward normal for CCW winding).
#[inline]
pub(crate) fn face_cross(v: &[[f32; 3]], t: [u32; 3]) -> Vec3 {
    let a = Vec3::from(v[t[0] as usize]);
    let b = Vec3::from(v[t[1] as usize]);
    let c = Vec3::from(v[t[2] as usize]);
    (b - a).cross(c - a)
}

impl TriMesh {
    /// Validates a mesh and builds its normals and topology.
    ///
    /// `vertices` are positions, `triangles` index into them (counter-clockwise seen from
    /// outside is preferred, but inside-out components are detected and flipped).
    ///
    /// # Errors
    /// [`JuncturaError::EmptyMesh`] with no vertices or no triangles,
    /// [`JuncturaError::NonFinite`] for a NaN or infinite coordinate,
    /// [`JuncturaError::HugeCoordinate`] for one beyond ±[`MAX_COORDINATE`],
    /// [`JuncturaError::IndexOutOfRange`] for a face index past the vertex count,
    /// [`JuncturaError::AllFacesDegenerate`] when no triangle has a non-zero area.
    ///
    /// # Examples
    /// ```
    /// use junctura::TriMesh;
    /// let v = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    /// let t = vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
    /// let mesh = TriMesh::new(v, t).unwrap();
    /// assert_eq!(mesh.diagnostics().boundary_edges, 0);
    /// assert_eq!(mesh.diagnostics().components, 1);
    /// assert_eq!(mesh.diagnostics().flipped_components, 0);
    /// ```
    pub fn new(vertices: Vec<[f32; 3]>, mut triangles: Vec<[u32; 3]>) -> Result<Self> {
        if vertices.is_empty() {
            return Err(JuncturaError::EmptyMesh { what: "vertices" });
        }
        if triangles.is_empty() {
            return Err(JuncturaError::EmptyMesh { what: "triangles" });
        }
        // The first bad vertex and the first bad face, as a sequential scan finds them.
        let bad_vertex = |p: &[f32; 3]| !p.iter().all(|c| c.is_finite()) || p.iter().any(|c| c.abs() > MAX_COORDINATE);
        if let Some(i) = vertices.par_iter().position_first(bad_vertex) {
            let p = vertices[i];
            let (x, y, z) = (p[0], p[1], p[2]);
            if !p.iter().all(|c| c.is_finite()) {
                return Err(JuncturaError::NonFinite { vertex: i, x, y, z });
            }
            return Err(JuncturaError::HugeCoordinate { vertex: i, x, y, z, limit: MAX_COORDINATE });
        }
        let n = vertices.len();
        if let Some(f) = triangles.par_iter().position_first(|t| t.iter().any(|&i| i as usize >= n)) {
            let i = triangles[f].into_iter().find(|&i| i as usize >= n).unwrap_or_default();
            return Err(JuncturaError::IndexOutOfRange { face: f, vertex: i64::from(i), vertex_count: n });
        }
        // Minima and maxima: the same in any order.
        let (bbox_min, bbox_max) = vertices.par_iter().map(|p| (Vec3::from(*p), Vec3::from(*p))).reduce(
            || (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |a, b| (a.0.min(b.0), a.1.max(b.1)),
        );
        // Areas and normals are computed at unit scale (times a power of two, which is exact),
        // so that a mesh in kilometres or in micrometres has the same faces and normals as
        // at scale 1: its cross products neither underflow nor overflow.
        let unit = unit_scale((bbox_max - bbox_min).length());
        let degenerate: Vec<bool> = triangles
            .par_iter()
            .map(|&t| {
                t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || {
                    let c = scaled_face_cross(&vertices, t, unit);
                    c.length_squared().partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) || !c.is_finite()
                }
            })
            .collect();
        let degenerate_faces = degenerate.iter().filter(|&&d| d).count();
        if degenerate_faces == triangles.len() {
            return Err(JuncturaError::AllFacesDegenerate { face_count: triangles.len() });
        }

        // Components over non-degenerate faces, then orientation by signed volume.
        let (component_per_vertex, components) = topology::components(n, &triangles, &degenerate);
        let (reoriented_faces, edges) = orientation::orient_consistently(&mut triangles, &degenerate);
        let flipped_components =
            orientation::orient_outward(&vertices, &mut triangles, &degenerate, &component_per_vertex, components);

        // Two independent passes over the oriented faces, on the threads there are.
        let (adjacency, vertex_normals) = rayon::join(
            || VertexAdjacency::from_triangles(n, &triangles, &degenerate),
            || area_weighted_normals(&vertices, &triangles, &degenerate, unit),
        );
        let isolated_vertices = (0..n).filter(|&i| adjacency.neighbors(i).is_empty()).count();

        let diagnostics = MeshDiagnostics {
            vertex_count: n,
            face_count: triangles.len(),
            boundary_edges: edges.boundary,
            non_manifold_edges: edges.non_manifold,
            degenerate_faces,
            isolated_vertices,
            components,
            flipped_components,
            reoriented_faces,
        };
        Ok(TriMesh {
            vertices,
            triangles,
            degenerate,
            vertex_normals,
            component_per_vertex,
            adjacency,
            bbox_min,
            bbox_max,
            diagnostics,
            source_ids: None,
            edge_lengths: std::sync::OnceLock::new(),
        })
    }

    /// Vertex positions, `(n, 3)`.
    pub fn vertices(&self) -> &[[f32; 3]] {
        &self.vertices
    }
    /// Triangles, `(m, 3)`, after orientation repair (same order as the input).
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }
    /// `true` for faces with zero area or a repeated vertex.
    pub fn is_degenerate(&self, face: usize) -> bool {
        self.degenerate[face]
    }
    /// Unit area-weighted outward vertex normals (zero for isolated vertices).
    pub fn vertex_normals(&self) -> &[[f32; 3]] {
        &self.vertex_normals
    }
    /// Connected-component id of every vertex (isolated vertices get their own).
    pub fn component_per_vertex(&self) -> &[u32] {
        &self.component_per_vertex
    }
    /// One-ring neighbours of every vertex (through non-degenerate faces).
    pub fn adjacency(&self) -> &VertexAdjacency {
        &self.adjacency
    }
    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.vertices.len()
    }
    /// Number of triangles.
    pub fn face_count(&self) -> usize {
        self.triangles.len()
    }
    /// Axis-aligned bounding box `(min, max)`.
    pub fn bbox(&self) -> (Vec3, Vec3) {
        (self.bbox_min, self.bbox_max)
    }
    /// Length of the bounding-box diagonal, the mesh's unit of scale.
    pub fn bbox_diagonal(&self) -> f32 {
        (self.bbox_max - self.bbox_min).length()
    }
    /// Per connected component, whether it is closed (every edge between two faces).
    pub fn closed_components(&self) -> Vec<bool> {
        topology::closed_components(
            &self.triangles,
            &self.degenerate,
            &self.component_per_vertex,
            self.diagnostics.components,
        )
    }

    /// What validation found.
    pub fn diagnostics(&self) -> &MeshDiagnostics {
        &self.diagnostics
    }
    /// The same mesh with every coordinate multiplied by `factor`, a power of two (as
    /// [`unit_scale`] gives): exact, so the copy has the same faces, normals, topology and
    /// diagnostics, without building them again.
    pub fn scaled(&self, factor: f32) -> TriMesh {
        self.clone().into_scaled(factor)
    }

    /// [`TriMesh::scaled`] in place, for a mesh no longer needed at its own scale.
    pub fn into_scaled(mut self, factor: f32) -> TriMesh {
        for p in &mut self.vertices {
            *p = (Vec3::from(*p) * factor).to_array();
        }
        self.bbox_min *= factor;
        self.bbox_max *= factor;
        self.edge_lengths = std::sync::OnceLock::new();
        self
    }

    /// The input vertex that vertex `i` stands for: `i` itself, or for a welded mesh
    /// ([`Prepared`]) the lowest index of its copies. Per-vertex sampling (the ray spiral's
    /// turn) is keyed by it, so welding a few copies does not give every later vertex
    /// other rays.
    #[inline]
    pub fn source_id(&self, i: usize) -> u32 {
        self.source_ids.as_ref().map_or(i as u32, |ids| ids[i])
    }

    /// This mesh standing for the input vertices `ids` (one per vertex).
    pub(crate) fn with_source_ids(mut self, ids: Vec<u32>) -> TriMesh {
        debug_assert_eq!(ids.len(), self.vertices.len());
        self.source_ids = Some(std::sync::Arc::new(ids));
        self
    }

    /// This mesh standing for the same input vertices as `other` (same vertex count).
    pub(crate) fn with_source_ids_of(mut self, other: &TriMesh) -> TriMesh {
        self.source_ids.clone_from(&other.source_ids);
        self
    }

    /// The length of every one-ring edge, `|p_j − p_i|` for each neighbour `j` of each vertex
    /// `i` in the order of [`VertexAdjacency::neighbors`] (vertex `i`'s at
    /// [`VertexAdjacency::edge_range`]`(i)`), every edge once per direction; computed on
    /// first use (in parallel) and kept, so that the edge-path searches
    /// ([`crate::junction::dijkstra`]) do not compute them again per search.
    pub fn edge_lengths(&self) -> &[f32] {
        use rayon::prelude::*;
        self.edge_lengths.get_or_init(|| {
            (0..self.vertex_count())
                .into_par_iter()
                .flat_map_iter(|i| {
                    let p = self.position(i);
                    self.adjacency.neighbors(i).iter().map(move |&j| (self.position(j as usize) - p).length())
                })
                .collect()
        })
    }

    /// Position of vertex `i` as a [`Vec3`].
    #[inline]
    pub fn position(&self, i: usize) -> Vec3 {
        Vec3::from(self.vertices[i])
    }
    /// Unit normal of vertex `i` as a [`Vec3`].
    #[inline]
    pub fn normal(&self, i: usize) -> Vec3 {
        Vec3::from(self.vertex_normals[i])
    }
}

/// The power of two nearest `1 / diagonal` (1 for a zero or non-finite diagonal): scaling a
/// mesh by it is exact and brings its diagonal into [0.7, 1.42].
pub fn unit_scale(diagonal: f32) -> f32 {
    if !(diagonal.is_finite() && diagonal > 0.0) {
        return 1.0;
    }
    let k = diagonal.log2().round().clamp(-120.0, 120.0) as i32;
    2.0f32.powi(-k)
}

/// [`face_cross`] of the triangle's corners multiplied by `scale`.
#[inline]
fn scaled_face_cross(v: &[[f32; 3]], t: [u32; 3], scale: f32) -> Vec3 {
    let p = |i: u32| Vec3::from(v[i as usize]) * scale;
    let (a, b, c) = (p(t[0]), p(t[1]), p(t[2]));
    (b - a).cross(c - a)
}

fn area_weighted_normals(v: &[[f32; 3]], t: &[[u32; 3]], degenerate: &[bool], scale: f32) -> Vec<[f32; 3]> {
    let mut acc = vec![Vec3::ZERO; v.len()];
    for (f, &tri) in t.iter().enumerate() {
        if degenerate[f] {
            continue;
        }
        let c = scaled_face_cross(v, tri, scale);
        for &i in &tri {
            acc[i as usize] += c;
        }
    }
    acc.into_iter().map(|a| a.normalize_or_zero().to_array()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetra() -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
        let v = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let t = vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
        (v, t)
    }

    #[test]
    fn inside_out_tetra_is_flipped_and_normals_point_out() {
        let (v, mut t) = tetra();
        for tri in &mut t {
            tri.swap(1, 2);
        }
        let m = TriMesh::new(v, t).unwrap();
        assert_eq!(m.diagnostics().flipped_components, 1);
        // Vertex 0 is the corner at the origin: its outward normal points to -(1,1,1).
        let n = m.normal(0);
        assert!(n.dot(Vec3::ONE) < 0.0, "normal {n:?}");
    }

    #[test]
    fn open_and_nonmanifold_edges_are_reported() {
        let (v, mut t) = tetra();
        t.pop();
        let m = TriMesh::new(v.clone(), t).unwrap();
        assert_eq!(m.diagnostics().boundary_edges, 3);
        let (v2, mut t2) = tetra();
        let mut v2 = v2;
        v2.push([1.0, 1.0, 0.0]);
        t2.push([0, 1, 4]); // third face on edge 0-1
        let m2 = TriMesh::new(v2, t2).unwrap();
        assert_eq!(m2.diagnostics().non_manifold_edges, 1);
        let _ = v;
    }

    #[test]
    fn errors_name_what_is_wrong() {
        let (mut v, t) = tetra();
        v[2][1] = f32::NAN;
        let e = TriMesh::new(v, t.clone()).unwrap_err();
        assert!(matches!(e, JuncturaError::NonFinite { vertex: 2, .. }), "{e}");
        let (v, mut t) = tetra();
        t[3][2] = 9;
        let e = TriMesh::new(v, t).unwrap_err();
        assert_eq!(e.to_string(), "face 3 references vertex 9 but the mesh has 4 vertices");
        let e = TriMesh::new(vec![[0.0; 3]; 3], vec![[0, 1, 2]]).unwrap_err();
        assert!(matches!(e, JuncturaError::AllFacesDegenerate { face_count: 1 }));
        let e = TriMesh::new(vec![], vec![]).unwrap_err();
        assert!(matches!(e, JuncturaError::EmptyMesh { .. }));
    }
}
