//! Ray casting against a mesh: a thin wrapper over the obvhs CWBVH.
//!
//! The BVH is built once from the non-degenerate faces ([`MeshBvh::new`]) and shared by
//! reference across threads. Queries find the closest face the ray *leaves* the solid
//! through (outward face normal · direction > 0); faces the ray enters are skipped inside
//! the traversal closure, so traversal goes on past them instead of stopping there.

use crate::mesh::TriMesh;
use glam::{UVec2, Vec3, Vec3A};
use obvhs::BvhBuildParams;
use obvhs::cwbvh::CwBvh;
use obvhs::cwbvh::builder::build_cwbvh_from_tris;
use obvhs::ray::{Ray, RayHit};
use obvhs::rt_triangle::RtTriangle;
use obvhs::triangle::Triangle;
use std::time::Duration;

/// Replaces exactly-zero direction components by a tiny value: the slab test divides by
/// them, and 0 · ∞ = NaN made rays that start on a node's bounding plane miss.
#[inline]
fn nudge_axis_aligned(d: Vec3) -> Vec3 {
    let fix = |c: f32| if c == 0.0 { 1e-20 } else { c };
    Vec3::new(fix(d.x), fix(d.y), fix(d.z))
}

/// A BVH over a mesh's non-degenerate faces, with triangles stored in BVH order.
pub struct MeshBvh {
    bvh: CwBvh,
    /// Triangles in the order of `bvh.primitive_indices` (direct layout).
    tris: Vec<RtTriangle>,
    /// Mesh face index of every slot.
    face_of: Vec<u32>,
}

/// A ray hit: distance along the (unit) direction and the mesh face.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Distance from the ray origin.
    pub t: f32,
    /// Index of the face in the mesh.
    pub face: u32,
}

impl MeshBvh {
    /// Builds the BVH (obvhs "medium" preset, on the current rayon pool).
    pub fn new(mesh: &TriMesh) -> Self {
        let v = mesh.vertices();
        let faces: Vec<u32> = (0..mesh.face_count() as u32).filter(|&f| !mesh.is_degenerate(f as usize)).collect();
        let tri_of = |f: u32| {
            let t = mesh.triangles()[f as usize];
            let p = |i: u32| Vec3A::from(v[i as usize]);
            Triangle { v0: p(t[0]), v1: p(t[1]), v2: p(t[2]) }
        };
        let input: Vec<Triangle> = faces.iter().map(|&f| tri_of(f)).collect();
        let mut build_time = Duration::ZERO;
        let bvh = build_cwbvh_from_tris(&input, BvhBuildParams::medium_build(), &mut build_time);
        let face_of: Vec<u32> = bvh.primitive_indices.iter().map(|&slot| faces[slot as usize]).collect();
        let tris = bvh.primitive_indices.iter().map(|&slot| RtTriangle::from(&input[slot as usize])).collect();
        MeshBvh { bvh, tris, face_of }
    }

    /// Closest face that a ray from `origin` along the unit `dir` leaves the solid through,
    /// at distance at least `tmin`. Always inlined, with the traversal loop expanded in it,
    /// so that a caller compiled for more CPU features (`SdfContext`'s x86-64-v3 copy) gets
    /// the whole traversal compiled with them.
    #[inline(always)]
    pub fn closest_exit(&self, origin: Vec3, dir: Vec3, tmin: f32) -> Option<Hit> {
        let d = Vec3A::from(nudge_axis_aligned(dir));
        let mut ray = Ray::new(origin.into(), d, tmin, f32::INFINITY);
        let mut hit = RayHit::none();
        let tris = &self.tris;
        // `CwBvh::ray_traverse`'s loop, expanded here (obvhs's `traverse!`) so that it is
        // compiled with the caller's CPU features. RtTriangle::ng is minus the outward (CCW)
        // normal: the ray leaves through the face when ng · d < 0; faces it enters are
        // culled here, inside the traversal.
        let mut state = self.bvh.new_traversal(d);
        let mut node;
        obvhs::traverse!(self.bvh, node, state, node.intersect_ray(&ray, state.oct_inv4), {
            let slot = state.primitive_id as usize;
            let t = &tris[slot];
            let t = if t.ng.dot(d) >= 0.0 { f32::INFINITY } else { t.intersect(&ray) };
            if t < ray.tmax {
                hit.primitive_id = state.primitive_id;
                hit.t = t;
                ray.tmax = t;
            }
        });
        (hit.t < f32::INFINITY).then(|| Hit { t: hit.t, face: self.face_of[hit.primitive_id as usize] })
    }

    /// The same query as [`MeshBvh::closest_exit`] by testing every triangle (an oracle).
    pub fn closest_exit_brute_force(&self, origin: Vec3, dir: Vec3, tmin: f32) -> Option<Hit> {
        let d = Vec3A::from(nudge_axis_aligned(dir));
        let ray = Ray::new(origin.into(), d, tmin, f32::INFINITY);
        let mut best: Option<Hit> = None;
        for (slot, t) in self.tris.iter().enumerate() {
            if t.ng.dot(d) >= 0.0 {
                continue;
            }
            let h = t.intersect(&ray);
            if h.is_finite() && best.is_none_or(|b| h < b.t) {
                best = Some(Hit { t: h, face: self.face_of[slot] });
            }
        }
        best
    }

    /// Number of triangles in the BVH.
    pub fn triangle_count(&self) -> usize {
        self.tris.len()
    }
}
