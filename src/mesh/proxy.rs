//! A dense mesh simplified for the surface walk: the extraction (smoothing passes, nearest
//! neighbours, cross-sections, candidate cuts) runs on about [`PROXY_VERTICES`] vertices,
//! whatever the input's density, and its results are carried back to every vertex.
//!
//! The proxy comes from meshoptimizer's quadric edge collapses (the `meshopt` crate,
//! [Garland97]) within [`PROXY_MAX_ERROR`] of the extent, with its `Regularize` option:
//! triangles of even sizes and shapes, as the one-ring smoothing passes and the nearest
//! neighbours of the descriptor expect (without it a 1M-vertex shape with six limbs got
//! nine junctions on its proxy; with it six, as on the full mesh). An edge collapse keeps one of
//! its two vertices where it is, so every proxy vertex *is* an input vertex
//! ([`Proxy::kept`]): a field known at the input's vertices restricts to the proxy exactly
//! ([`Proxy::restrict`]), and back to every input vertex from the proxy vertex nearest to it
//! ([`Proxy::spread`]), which is the vertex itself where it was kept.
//!
//! \[Garland97\] M. Garland, P. Heckbert, "Surface simplification using quadric error
//! metrics", SIGGRAPH 1997, doi:10.1145/258734.258849.

use super::TriMesh;
use crate::error::Result;
use glam::Vec3;

/// Above this many vertices the extraction runs on a proxy of about this many (the
/// threshold of `sample="auto"`'s sparse rays, [`crate::sdf::Sample::AUTO_VERTICES`]).
pub const PROXY_VERTICES: usize = crate::sdf::Sample::AUTO_VERTICES;

/// Meshes of more than this many vertices are walked on a proxy ([`dense_proxy`]): twice
/// [`PROXY_VERTICES`], so that a proxy is a real simplification. A mesh just over
/// [`PROXY_VERTICES`] would lose a few vertices in seven for little time, and gain the
/// proxy's own artefacts (a 57,800-vertex head with flat ears got a third junction on the
/// crown on its 50,000-vertex proxy).
pub const PROXY_ABOVE: usize = 2 * PROXY_VERTICES;

/// The simplification stops before it moves the surface by more than this share of the
/// extent (meshoptimizer's relative error): 1 %, well inside a limb (the decimated copies
/// of the invariance measure allow 2 %). `Regularize` spends part of it on even triangles:
/// with a tenth of it a dense sphere would not simplify at all.
pub const PROXY_MAX_ERROR: f32 = 0.01;

/// A simplified copy of a mesh and how its vertices relate to the mesh's.
#[derive(Debug)]
pub struct Proxy {
    /// The simplified mesh.
    pub mesh: TriMesh,
    /// The input vertex every proxy vertex is (ascending).
    pub kept: Vec<u32>,
    /// The proxy vertex nearest to every input vertex (itself where it was kept).
    pub nearest: Vec<u32>,
    /// The input vertices nearest to every proxy vertex (those [`Proxy::nearest`] names it
    /// for), ascending.
    pub members: PerVertex,
    /// The input's faces around every input vertex.
    pub faces_of: PerVertex,
    /// The input's vertices, for the nearest one to a point (`None` for a mesh kiddo cannot
    /// hold).
    pub tree: Option<kiddo::ImmutableKdTree<f32, 3>>,
}

/// A list of indices per vertex, packed in one array: vertex v's are
/// `items[start[v]..start[v + 1]]`.
#[derive(Debug, Clone)]
pub struct PerVertex {
    start: Vec<u32>,
    items: Vec<u32>,
}

impl PerVertex {
    /// The lists of `n` vertices from (vertex, item) pairs, each list ascending
    /// ([`super::grouped::grouped`]).
    fn from_pairs(n: usize, pairs: impl Iterator<Item = (u32, u32)> + Clone) -> PerVertex {
        let (start, items) = super::grouped::grouped(n, |push| {
            for (v, x) in pairs.clone() {
                push(v, x);
            }
        });
        PerVertex { start, items }
    }

    /// The list of vertex `v`.
    #[inline]
    pub fn get(&self, v: usize) -> &[u32] {
        &self.items[self.start[v] as usize..self.start[v + 1] as usize]
    }
}

impl Proxy {
    /// Values at the input's vertices, at the proxy's.
    pub fn restrict(&self, x: &[f32]) -> Vec<f32> {
        self.kept.iter().map(|&v| x[v as usize]).collect()
    }

    /// Values at the proxy's vertices, at every input vertex (from its nearest proxy vertex).
    pub fn spread(&self, x: &[f32]) -> Vec<f32> {
        self.nearest.iter().map(|&p| x[p as usize]).collect()
    }
}

/// `mesh` simplified to about `max_vertices` vertices, or `None` when it has no more than
/// that (or the simplification removes nothing).
///
/// # Errors
/// Those of [`TriMesh::new`] on the simplified mesh (none for a valid input).
pub fn proxy(mesh: &TriMesh, max_vertices: usize) -> Result<Option<Proxy>> {
    let n = mesh.vertex_count();
    if n <= max_vertices || mesh.face_count() == 0 {
        return Ok(None);
    }
    // The mesh's own arrays, not copies (the proxy is made beside the BVH build, whose
    // memory peaks at the same time).
    let indices: &[u32] = mesh.triangles().as_flattened();
    // Three f32 per vertex: the adapter cannot refuse them.
    let Ok(positions) = meshopt::VertexDataAdapter::new(meshopt::typed_to_bytes(mesh.vertices()), 12, 0) else {
        return Ok(None);
    };
    // A closed surface has about twice as many faces as vertices.
    let target = 3 * 2 * max_vertices;
    let simplified =
        meshopt::simplify(indices, &positions, target, PROXY_MAX_ERROR, meshopt::SimplifyOptions::Regularize, None);
    let mut index = vec![u32::MAX; n];
    for &i in &simplified {
        index[i as usize] = 0;
    }
    let kept: Vec<u32> = (0..n as u32).filter(|&v| index[v as usize] == 0).collect();
    if kept.len() >= n || kept.len() < 4 {
        return Ok(None);
    }
    for (k, &v) in kept.iter().enumerate() {
        index[v as usize] = k as u32;
    }
    let vertices: Vec<[f32; 3]> = kept.iter().map(|&v| mesh.vertices()[v as usize]).collect();
    let triangles: Vec<[u32; 3]> =
        simplified.chunks_exact(3).map(|f| [f[0], f[1], f[2]].map(|i| index[i as usize])).collect();
    let simple = TriMesh::new(vertices, triangles)?;
    let nearest = nearest_kept(mesh, &simple, &kept);
    let members = PerVertex::from_pairs(simple.vertex_count(), nearest.iter().enumerate().map(|(v, &k)| (k, v as u32)));
    let faces_of = faces_of_vertices(mesh);
    let tree = kiddo::ImmutableKdTree::new_from_slice(mesh.vertices()).ok();
    Ok(Some(Proxy { mesh: simple, kept, nearest, members, faces_of, tree }))
}

/// The proxy the extraction walks: `mesh` simplified to about [`PROXY_VERTICES`] vertices
/// when it has more than [`PROXY_ABOVE`], else `None`.
///
/// # Errors
/// Those of [`proxy`].
pub fn dense_proxy(mesh: &TriMesh) -> Result<Option<Proxy>> {
    if mesh.vertex_count() <= PROXY_ABOVE { Ok(None) } else { proxy(mesh, PROXY_VERTICES) }
}

/// For every vertex of `mesh`, the nearest vertex of `simple` (whose vertex k is `mesh`'s
/// `kept[k]`): a kept vertex itself, else the nearest in space.
fn nearest_kept(mesh: &TriMesh, simple: &TriMesh, kept: &[u32]) -> Vec<u32> {
    use kiddo::{ImmutableKdTree, SquaredEuclidean};
    use rayon::prelude::*;
    let tree: Option<ImmutableKdTree<f32, 3>> = ImmutableKdTree::new_from_slice(simple.vertices()).ok();
    let mut own = vec![u32::MAX; mesh.vertex_count()];
    for (k, &v) in kept.iter().enumerate() {
        own[v as usize] = k as u32;
    }
    own.par_iter()
        .enumerate()
        .map(|(v, &k)| match (&tree, k) {
            (_, k) if k != u32::MAX => k,
            (Some(tree), _) => tree.query(&mesh.vertices()[v]).nearest_one::<SquaredEuclidean<f32>>().execute().item,
            (None, _) => 0,
        })
        .collect()
}

/// The point of `mesh`'s surface nearest to `p` among the faces around its nearest vertex
/// (`faces_of` lists them per vertex): a loop point of the proxy put on the mesh's faces.
pub fn onto_surface(mesh: &TriMesh, faces_of: &PerVertex, nearest_vertex: u32, p: Vec3) -> Vec3 {
    let mut best = (f32::INFINITY, mesh.position(nearest_vertex as usize));
    for &f in faces_of.get(nearest_vertex as usize) {
        let [a, b, c] = mesh.triangles()[f as usize].map(|v| mesh.position(v as usize));
        let q = closest_on_triangle(p, a, b, c);
        let d = q.distance_squared(p);
        if d < best.0 {
            best = (d, q);
        }
    }
    best.1
}

/// The faces around every vertex of `mesh`.
pub fn faces_of_vertices(mesh: &TriMesh) -> PerVertex {
    let t = mesh.triangles();
    PerVertex::from_pairs(
        mesh.vertex_count(),
        t.iter().enumerate().flat_map(|(f, t)| t.iter().map(move |&v| (v, f as u32))),
    )
}

/// The point of triangle abc nearest to p (parry3d's point projection; `a` for a triangle
/// whose projection is not finite).
fn closest_on_triangle(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Vec3 {
    use parry3d::query::PointQuery;
    let v = |q: Vec3| parry3d::math::Vector::new(q.x, q.y, q.z);
    let q = parry3d::shape::Triangle::new(v(a), v(b), v(c)).project_local_point(v(p), true).point;
    let q = Vec3::new(q.x, q.y, q.z);
    if q.is_finite() { q } else { a }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]
mod tests {
    use super::*;

    #[test]
    fn a_dense_sphere_simplifies_to_kept_vertices_and_maps_back() {
        let (v, t) = crate::shapes::icosphere(1.0, 6, [0.0; 3]);
        let mesh = TriMesh::new(v, t).unwrap();
        assert!(mesh.vertex_count() > 40_000);
        let p = proxy(&mesh, 5_000).unwrap().expect("a proxy");
        assert!(p.mesh.vertex_count() < 8_000 && p.mesh.vertex_count() > 1_000, "{}", p.mesh.vertex_count());
        for (k, &v) in p.kept.iter().enumerate() {
            assert_eq!(p.mesh.position(k), mesh.position(v as usize));
            assert_eq!(p.nearest[v as usize], k as u32);
        }
        // Every vertex maps to a proxy vertex near it (the proxy's edges are a few times
        // longer than the sphere's).
        let far = (0..mesh.vertex_count())
            .map(|v| mesh.position(v).distance(p.mesh.position(p.nearest[v] as usize)))
            .fold(0.0f32, f32::max);
        assert!(far < 0.1, "{far}");
        let x: Vec<f32> = (0..mesh.vertex_count()).map(|v| v as f32).collect();
        assert_eq!(p.restrict(&x), p.kept.iter().map(|&v| v as f32).collect::<Vec<_>>());
        let back = p.spread(&p.restrict(&x));
        for &v in &p.kept {
            assert_eq!(back[v as usize], v as f32);
        }
        // A small mesh needs none.
        assert!(proxy(&mesh, mesh.vertex_count()).unwrap().is_none());
    }

    #[test]
    fn points_land_on_the_nearest_faces() {
        let (v, t) = crate::shapes::icosphere(1.0, 3, [0.0; 3]);
        let mesh = TriMesh::new(v, t).unwrap();
        let faces = faces_of_vertices(&mesh);
        for p in [Vec3::new(0.0, 0.0, 1.2), Vec3::new(0.3, -0.5, 0.7), Vec3::new(0.6, 0.6, 0.1)] {
            let nearest = (0..mesh.vertex_count())
                .min_by(|&a, &b| mesh.position(a).distance(p).total_cmp(&mesh.position(b).distance(p)))
                .unwrap();
            let q = onto_surface(&mesh, &faces, nearest as u32, p);
            // On the sphere's faces: within the faceting of the unit sphere, and no farther
            // from p than the nearest vertex.
            assert!((q.length() - 1.0).abs() < 0.02, "{q}");
            assert!(q.distance(p) <= mesh.position(nearest).distance(p) + 1e-6);
        }
    }
}
