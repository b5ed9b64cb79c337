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
use obvhs::cwbvh::builder::{build_cwbvh, build_cwbvh_from_tris};
use obvhs::cwbvh::node::CwBvhNode;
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

/// Whether this CPU has every feature of x86-64-v3 that the fast copies of the ray loop
/// ([`MeshBvh::closest_exit_avx2`], `SdfContext`'s) are compiled for (the checks are cached
/// by the standard library).
#[cfg(target_arch = "x86_64")]
pub(crate) fn has_x86_64_v3() -> bool {
    is_x86_feature_detected!("avx")
        && is_x86_feature_detected!("avx2")
        && is_x86_feature_detected!("bmi1")
        && is_x86_feature_detected!("bmi2")
        && is_x86_feature_detected!("fma")
        && is_x86_feature_detected!("lzcnt")
        && is_x86_feature_detected!("popcnt")
        && is_x86_feature_detected!("sse3")
        && is_x86_feature_detected!("ssse3")
        && is_x86_feature_detected!("sse4.1")
        && is_x86_feature_detected!("sse4.2")
}

/// obvhs's lower bound on a child box's entry distance (`cwbvh::node::EPSILON`, private
/// there; `child_hits_match_obvhs` checks that the two node tests agree).
#[cfg(target_arch = "x86_64")]
const NODE_EPSILON: f32 = 0.0001;

/// Which of a node's eight children the ray's box test hits, in the bit layout of obvhs's
/// `CwBvhNode::intersect_ray`, with the same operations on every child (a multiply and an
/// add, not fused; the same max and min, in the same order), so the same hits bit for bit.
/// obvhs tests four children at a time and converts each quantised plane from a byte on its
/// own; with AVX2 all eight are converted and tested at once.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx,avx2")]
#[inline]
fn child_hits_avx2(node: &CwBvhNode, ray: &Ray, oct_inv4: u32) -> u32 {
    use std::arch::x86_64::{
        _CMP_LE_OS, _mm_cvtsi64_si128, _mm256_add_ps, _mm256_cmp_ps, _mm256_cvtepi32_ps, _mm256_cvtepu8_epi32,
        _mm256_max_ps, _mm256_min_ps, _mm256_movemask_ps, _mm256_mul_ps, _mm256_set1_ps,
    };
    let inv = node.compute_extent() * ray.inv_direction;
    let orig = (Vec3A::from(node.p) - ray.origin) * ray.inv_direction;
    // The eight children's planes along one axis, near and far for the ray's direction.
    let planes = |lo: &[u8; 8], hi: &[u8; 8], negative: bool, inv: f32, orig: f32| {
        let (near, far) = if negative { (hi, lo) } else { (lo, hi) };
        let q = |b: &[u8; 8]| _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(_mm_cvtsi64_si128(i64::from_le_bytes(*b))));
        let (inv, orig) = (_mm256_set1_ps(inv), _mm256_set1_ps(orig));
        (_mm256_add_ps(_mm256_mul_ps(q(near), inv), orig), _mm256_add_ps(_mm256_mul_ps(q(far), inv), orig))
    };
    let (x0, x1) = planes(&node.child_min_x, &node.child_max_x, ray.direction.x < 0.0, inv.x, orig.x);
    let (y0, y1) = planes(&node.child_min_y, &node.child_max_y, ray.direction.y < 0.0, inv.y, orig.y);
    let (z0, z1) = planes(&node.child_min_z, &node.child_max_z, ray.direction.z < 0.0, inv.z, orig.z);
    let t0 = _mm256_max_ps(_mm256_max_ps(x0, _mm256_max_ps(y0, z0)), _mm256_set1_ps(NODE_EPSILON));
    let t1 = _mm256_min_ps(_mm256_min_ps(x1, _mm256_min_ps(y1, z1)), _mm256_set1_ps(ray.tmax));
    let mut mask = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OS>(t0, t1)) as u32;
    let (child_bits8, bit_index8) = node.get_child_and_index_bits(oct_inv4);
    let mut hits = 0;
    while mask != 0 {
        let shift = 8 * mask.trailing_zeros();
        hits |= (((child_bits8 >> shift) as u32) & 0xff) << (((bit_index8 >> shift) as u32) & 0xff);
        mask &= mask - 1;
    }
    hits
}

/// A BVH over a mesh's non-degenerate faces, with triangles stored in BVH order.
pub struct MeshBvh {
    bvh: CwBvh,
    /// Triangles in the order of `bvh.primitive_indices` (direct layout).
    tris: Vec<RtTriangle>,
    /// Mesh face index of every slot.
    face_of: Vec<u32>,
    /// The ray group of every slot's face ([`MeshBvh::group_of_vertex`]), empty when the
    /// mesh is one group (every ray sees every face).
    groups: Vec<u32>,
    /// The ray group of every vertex (empty as `groups`).
    vertex_groups: Vec<u32>,
}

/// The ray group every closed component's rays see besides their own: the open ones.
pub const OPEN_GROUP: u32 = u32::MAX;

/// A ray hit: distance along the (unit) direction and the mesh face.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Distance from the ray origin.
    pub t: f32,
    /// Index of the face in the mesh.
    pub face: u32,
}

/// Above this many triangles the BVH is built with obvhs's `very_fast_build` preset rather
/// than `medium_build`: on a 2M-triangle mesh it takes about half the build time, and there
/// the build costs more than the rays it serves (most are skipped by
/// [`crate::sdf::Sample::Auto`]); the closest exits are the same whatever the tree.
pub const FAST_BUILD_TRIANGLES: usize = 100_000;

/// A face's bounding box, what obvhs's builder reads of it without spatial splits.
struct FaceBox(obvhs::aabb::Aabb);

impl obvhs::Boundable for FaceBox {
    fn aabb(&self) -> obvhs::aabb::Aabb {
        self.0
    }
}

impl MeshBvh {
    /// Builds the BVH on the current rayon pool: obvhs's "medium" preset, or its "very
    /// fast" one above [`FAST_BUILD_TRIANGLES`] triangles.
    pub fn new(mesh: &TriMesh) -> Self {
        let params = if mesh.face_count() > FAST_BUILD_TRIANGLES {
            BvhBuildParams::very_fast_build()
        } else {
            BvhBuildParams::medium_build()
        };
        Self::with_params(mesh, params)
    }

    /// [`MeshBvh::new`] with a chosen obvhs build preset.
    pub(crate) fn with_params(mesh: &TriMesh, params: BvhBuildParams) -> Self {
        let v = mesh.vertices();
        let faces: Vec<u32> = (0..mesh.face_count() as u32).filter(|&f| !mesh.is_degenerate(f as usize)).collect();
        let tri_of = |f: u32| {
            let t = mesh.triangles()[f as usize];
            let p = |i: u32| Vec3A::from(v[i as usize]);
            Triangle { v0: p(t[0]), v1: p(t[1]), v2: p(t[2]) }
        };
        let mut build_time = Duration::ZERO;
        let bvh = if params.pre_split {
            let input: Vec<Triangle> = faces.iter().map(|&f| tri_of(f)).collect();
            build_cwbvh_from_tris(&input, params, &mut build_time)
        } else {
            // Without spatial splits obvhs reads only the triangles' boxes: the same tree
            // from 32 bytes per face instead of 48, dropped before the tree's own triangles
            // are made (on the 1M shape the build was most of the analysis's peak memory).
            let boxes: Vec<FaceBox> = faces.iter().map(|&f| FaceBox(tri_of(f).aabb())).collect();
            build_cwbvh(&boxes, params, &mut build_time)
        };
        let face_of: Vec<u32> = bvh.primitive_indices.iter().map(|&slot| faces[slot as usize]).collect();
        let tris = face_of.iter().map(|&f| RtTriangle::from(&tri_of(f))).collect();
        // Each closed component is a group of its own, the open ones one group together: a
        // closed piece inside another (an eye in a head, a tooth, a limb modelled apart and
        // sunk into the body) is not the surface the other's rays leave through, while open
        // patches may be parts of one surface.
        let (groups, vertex_groups) = if mesh.diagnostics().components > 1 {
            let closed = mesh.closed_components();
            let comp = mesh.component_per_vertex();
            let group = |v: u32| {
                let c = comp[v as usize];
                if closed[c as usize] { c } else { OPEN_GROUP }
            };
            let tris = mesh.triangles();
            (
                face_of.iter().map(|&f| group(tris[f as usize][0])).collect(),
                (0..mesh.vertex_count() as u32).map(group).collect(),
            )
        } else {
            (Vec::new(), Vec::new())
        };
        MeshBvh { bvh, tris, face_of, groups, vertex_groups }
    }

    /// The ray group of vertex `v`: its component when that is closed, else
    /// [`OPEN_GROUP`]. A ray from `v` leaves only through faces of its group or of
    /// [`OPEN_GROUP`].
    #[inline]
    pub fn group_of_vertex(&self, v: usize) -> u32 {
        self.vertex_groups.get(v).copied().unwrap_or(0)
    }

    /// Closest face that a ray from `origin` along the unit `dir` leaves the solid through,
    /// at distance at least `tmin`. Always inlined, with the traversal loop expanded in it,
    /// so that a caller compiled for more CPU features (`SdfContext`'s x86-64-v3 copy) gets
    /// the whole traversal compiled with them.
    #[inline(always)]
    pub fn closest_exit(&self, origin: Vec3, dir: Vec3, tmin: f32) -> Option<Hit> {
        self.closest_exit_in(origin, dir, tmin, OPEN_GROUP)
    }

    /// [`MeshBvh::closest_exit`] for a ray of ray group `group` ([`MeshBvh::group_of_vertex`]):
    /// faces of other closed components are passed through.
    #[inline(always)]
    pub fn closest_exit_in(&self, origin: Vec3, dir: Vec3, tmin: f32, group: u32) -> Option<Hit> {
        self.closest_exit_by(origin, dir, tmin, group, |node, ray, oct_inv4| node.intersect_ray(ray, oct_inv4))
    }

    /// [`MeshBvh::closest_exit`] with the node test of [`child_hits_avx2`] (the same hits, bit
    /// for bit): for callers compiled for x86-64-v3.
    ///
    /// # Safety
    /// The CPU must have every x86-64-v3 feature ([`has_x86_64_v3`]).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx,avx2,bmi1,bmi2,fma,lzcnt,popcnt,sse3,ssse3,sse4.1,sse4.2")]
    #[inline]
    pub(crate) fn closest_exit_avx2(&self, origin: Vec3, dir: Vec3, tmin: f32, group: u32) -> Option<Hit> {
        self.closest_exit_by(origin, dir, tmin, group, |node, ray, oct_inv4| child_hits_avx2(node, ray, oct_inv4))
    }

    /// The traversal of [`MeshBvh::closest_exit`] with a given node test (which children of a
    /// node the ray hits, as obvhs's `CwBvhNode::intersect_ray` reports them).
    #[inline(always)]
    fn closest_exit_by(
        &self,
        origin: Vec3,
        dir: Vec3,
        tmin: f32,
        group: u32,
        node_hits: impl Fn(&CwBvhNode, &Ray, u32) -> u32,
    ) -> Option<Hit> {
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
        obvhs::traverse!(self.bvh, node, state, node_hits(node, &ray, state.oct_inv4), {
            let slot = state.primitive_id as usize;
            let t = &tris[slot];
            let other = !self.groups.is_empty() && {
                let g = self.groups[slot];
                g != group && g != OPEN_GROUP
            };
            let t = if other || t.ng.dot(d) >= 0.0 { f32::INFINITY } else { t.intersect(&ray) };
            if t < ray.tmax {
                hit.primitive_id = state.primitive_id;
                hit.t = t;
                ray.tmax = t;
            }
        });
        (hit.t < f32::INFINITY).then(|| Hit { t: hit.t, face: self.face_of[hit.primitive_id as usize] })
    }

    /// The same query as [`MeshBvh::closest_exit`] by testing every triangle (an oracle).
    pub fn closest_exit_brute_force(&self, origin: Vec3, dir: Vec3, tmin: f32, group: u32) -> Option<Hit> {
        let d = Vec3A::from(nudge_axis_aligned(dir));
        let ray = Ray::new(origin.into(), d, tmin, f32::INFINITY);
        let mut best: Option<Hit> = None;
        for (slot, t) in self.tris.iter().enumerate() {
            let other = self.groups.get(slot).is_some_and(|&g| g != group && g != OPEN_GROUP);
            if other || t.ng.dot(d) >= 0.0 {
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

#[cfg(test)]
#[allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]
mod tests {
    use super::*;
    use crate::junction::Rng;

    fn random_unit(rng: &mut Rng) -> Vec3 {
        Vec3::new(rng.normal(), rng.normal(), rng.normal()).normalize_or(Vec3::X)
    }

    /// The AVX2 node test reports the same children as obvhs's, bit for bit, for every node
    /// and rays from inside and outside the mesh, with finite and infinite `tmax`, axis-aligned
    /// directions included; and the two traversals find the same hits.
    #[test]
    #[cfg(target_arch = "x86_64")]
    fn child_hits_match_obvhs() {
        if !has_x86_64_v3() {
            println!("this CPU has no x86-64-v3: nothing to compare");
            return;
        }
        let (v, t) = crate::shapes::body_with_limb(1.0, 0.3, 2.5, 60, 24);
        let mesh = TriMesh::new(v, t).unwrap();
        let bvh = MeshBvh::new(&mesh);
        let (lo, hi) = mesh.bbox();
        let mut rng = Rng::new(3);
        let (mut nonzero, mut hits) = (0usize, 0usize);
        for k in 0..3000 {
            let o = lo - 0.2 * (hi - lo) + 1.4 * (hi - lo) * Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32());
            let d = match k % 10 {
                0 => Vec3::X,
                1 => -Vec3::Z,
                _ => random_unit(&mut rng),
            };
            let tmax = if k % 3 == 0 { f32::INFINITY } else { 3.0 * rng.next_f32() };
            let dn = Vec3A::from(nudge_axis_aligned(d));
            let ray = Ray::new(o.into(), dn, 1e-4, tmax);
            let oct_inv4 = bvh.bvh.new_traversal(dn).oct_inv4;
            for node in &bvh.bvh.nodes {
                let want = node.intersect_ray(&ray, oct_inv4);
                // SAFETY: every x86-64-v3 feature, AVX and AVX2 among them, was detected above.
                #[allow(unsafe_code, reason = "calling a function compiled for CPU features checked at run time")]
                let got = unsafe { child_hits_avx2(node, &ray, oct_inv4) };
                assert_eq!(want, got, "ray {k}: {node:?}");
                nonzero += usize::from(want != 0);
            }
            let portable = bvh.closest_exit(o, d, 1e-4);
            // SAFETY: as above.
            #[allow(unsafe_code, reason = "calling a function compiled for CPU features checked at run time")]
            let fast = unsafe { bvh.closest_exit_avx2(o, d, 1e-4, OPEN_GROUP) };
            assert_eq!(portable, fast, "ray {k}");
            hits += usize::from(portable.is_some());
        }
        assert!(nonzero > 3000 && hits > 500, "the rays should meet the mesh: {nonzero} node hits, {hits} exits");
    }

    /// Without spatial splits the tree built from the faces' boxes is the tree obvhs builds
    /// from the triangles, node for node (the `very_fast` preset; a mesh with a degenerate
    /// face, which neither holds).
    #[test]
    fn boxes_build_the_triangles_tree() {
        let (v, mut t) = crate::shapes::body_with_limb(1.0, 0.3, 2.5, 60, 24);
        t.push([t[0][0], t[0][0], t[0][1]]);
        let mesh = TriMesh::new(v, t).unwrap();
        let params = BvhBuildParams::very_fast_build();
        assert!(!params.pre_split);
        let ours = MeshBvh::with_params(&mesh, params);
        let faces: Vec<u32> = (0..mesh.face_count() as u32).filter(|&f| !mesh.is_degenerate(f as usize)).collect();
        assert!(faces.len() < mesh.face_count());
        let tris: Vec<Triangle> = faces
            .iter()
            .map(|&f| {
                let p = |i: u32| Vec3A::from(mesh.vertices()[i as usize]);
                let c = mesh.triangles()[f as usize];
                Triangle { v0: p(c[0]), v1: p(c[1]), v2: p(c[2]) }
            })
            .collect();
        let mut took = Duration::ZERO;
        let theirs = build_cwbvh_from_tris(&tris, params, &mut took);
        assert!(ours.bvh.nodes.len() > 10);
        assert_eq!(ours.bvh, theirs);
        let expected: Vec<RtTriangle> =
            theirs.primitive_indices.iter().map(|&k| RtTriangle::from(&tris[k as usize])).collect();
        assert!(ours.tris == expected);
    }

    /// The two build presets give different trees and the same closest exits: every ray of
    /// the shape radius hits the same face at the same distance.
    #[test]
    fn build_presets_give_the_same_exits() {
        let (v, t) = crate::shapes::body_with_limb(1.0, 0.3, 2.5, 60, 24);
        let mesh = TriMesh::new(v, t).unwrap();
        let medium = MeshBvh::with_params(&mesh, BvhBuildParams::medium_build());
        let fast = MeshBvh::with_params(&mesh, BvhBuildParams::very_fast_build());
        let mut rng = Rng::new(5);
        let mut hits = 0;
        for k in 0..mesh.vertex_count() {
            let o = mesh.position(k);
            let d = (-mesh.normal(k) + 0.6 * random_unit(&mut rng)).normalize_or(Vec3::X);
            let (a, b) = (medium.closest_exit(o, d, 1e-4), fast.closest_exit(o, d, 1e-4));
            assert_eq!(a.map(|h| (h.t.to_bits(), h.face)), b.map(|h| (h.t.to_bits(), h.face)), "vertex {k}");
            hits += usize::from(a.is_some());
        }
        assert!(hits * 2 > mesh.vertex_count(), "{hits}");
    }
}
