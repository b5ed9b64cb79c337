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

pub mod denoise;
mod io;
mod topology;

pub use io::read_mesh;
pub(crate) use topology::NearestFirst;
pub use topology::{EdgeInfo, VertexAdjacency};

use crate::error::{JuncturaError, Result};
use glam::Vec3;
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
        for (i, p) in vertices.iter().enumerate() {
            if !p.iter().all(|c| c.is_finite()) {
                return Err(JuncturaError::NonFinite { vertex: i, x: p[0], y: p[1], z: p[2] });
            }
            if p.iter().any(|c| c.abs() > MAX_COORDINATE) {
                let (x, y, z) = (p[0], p[1], p[2]);
                return Err(JuncturaError::HugeCoordinate { vertex: i, x, y, z, limit: MAX_COORDINATE });
            }
        }
        let n = vertices.len();
        for (f, t) in triangles.iter().enumerate() {
            for &i in t {
                if i as usize >= n {
                    return Err(JuncturaError::IndexOutOfRange { face: f, vertex: i64::from(i), vertex_count: n });
                }
            }
        }
        let degenerate: Vec<bool> = triangles
            .iter()
            .map(|&t| {
                t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || {
                    let c = face_cross(&vertices, t);
                    c.length_squared().partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) || !c.is_finite()
                }
            })
            .collect();
        let degenerate_faces = degenerate.iter().filter(|&&d| d).count();
        if degenerate_faces == triangles.len() {
            return Err(JuncturaError::AllFacesDegenerate { face_count: triangles.len() });
        }

        let (bbox_min, bbox_max) =
            vertices.iter().fold((Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)), |(lo, hi), p| {
                (lo.min(Vec3::from(*p)), hi.max(Vec3::from(*p)))
            });

        // Components over non-degenerate faces, then orientation by signed volume.
        let (component_per_vertex, components) = topology::components(n, &triangles, &degenerate);
        let flipped_components =
            fix_orientation(&vertices, &mut triangles, &degenerate, &component_per_vertex, components);

        // Three independent passes over the oriented faces, on the threads there are.
        let (edges, (adjacency, vertex_normals)) = rayon::join(
            || topology::edge_info(&triangles, &degenerate),
            || {
                rayon::join(
                    || VertexAdjacency::from_triangles(n, &triangles, &degenerate),
                    || area_weighted_normals(&vertices, &triangles, &degenerate),
                )
            },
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
    /// What validation found.
    pub fn diagnostics(&self) -> &MeshDiagnostics {
        &self.diagnostics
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

fn area_weighted_normals(v: &[[f32; 3]], t: &[[u32; 3]], degenerate: &[bool]) -> Vec<[f32; 3]> {
    let mut acc = vec![Vec3::ZERO; v.len()];
    for (f, &tri) in t.iter().enumerate() {
        if degenerate[f] {
            continue;
        }
        let c = face_cross(v, tri);
        for &i in &tri {
            acc[i as usize] += c;
        }
    }
    acc.into_iter().map(|a| a.normalize_or_zero().to_array()).collect()
}

/// Flips the faces of every component whose signed volume (about its own centroid, so an
/// open component does not depend on where the origin is) is negative. Returns how many.
fn fix_orientation(
    v: &[[f32; 3]],
    t: &mut [[u32; 3]],
    degenerate: &[bool],
    component_per_vertex: &[u32],
    components: usize,
) -> usize {
    let mut centroid = vec![glam::DVec3::ZERO; components];
    let mut count = vec![0usize; components];
    for (i, p) in v.iter().enumerate() {
        let c = component_per_vertex[i] as usize;
        centroid[c] += Vec3::from(*p).as_dvec3();
        count[c] += 1;
    }
    for (c, k) in centroid.iter_mut().zip(&count) {
        *c /= (*k).max(1) as f64;
    }
    let mut volume = vec![0.0f64; components];
    for (f, tri) in t.iter().enumerate() {
        if degenerate[f] {
            continue;
        }
        let c = component_per_vertex[tri[0] as usize] as usize;
        let o = centroid[c];
        let a = Vec3::from(v[tri[0] as usize]).as_dvec3() - o;
        let b = Vec3::from(v[tri[1] as usize]).as_dvec3() - o;
        let d = Vec3::from(v[tri[2] as usize]).as_dvec3() - o;
        volume[c] += a.dot(b.cross(d)) / 6.0;
    }
    let flip: Vec<bool> = volume.iter().map(|&vol| vol < 0.0).collect();
    for tri in t.iter_mut() {
        if flip[component_per_vertex[tri[0] as usize] as usize] {
            tri.swap(1, 2);
        }
    }
    flip.iter().filter(|&&f| f).count()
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
