//! A bounding-box tree over a mesh's faces, for cross-sections near an axis without a pass
//! over the faces of the whole cylinder: on a large mesh a limb's scanning cylinder holds a
//! tenth of the surface, a section cuts a few hundred faces.
//!
//! The faces (those with three distinct corners) are sorted along a Morton (Z-order) curve of
//! their centroids and grouped in leaves of [`LEAF`] consecutive faces; each level above
//! boxes pairs of the level below, up to one root. [`SectionTree::scanner`] gives a
//! [`TreeScanner`], which answers as [`AxisScanner::new`](super::AxisScanner::new) on the same cylinder (the same
//! faces cut, traced in the same order, [`super::scan`]) but prepares nothing: each slice
//! descends into the boxes that reach its slab within the cylinder, then tests their faces
//! exactly as the scanner does. The tree is built in parallel (rayon) once per mesh.

use super::polyline::{Polyline, pick_encircling};
use super::scan::{ScanSample, checked_frame, scan_face, trace_in_face_order};
use super::slice::{Scratch, snap_tolerance};
use crate::TriMesh;
use crate::error::Result;
use glam::Vec3;
use rayon::prelude::*;

/// Faces per leaf.
const LEAF: usize = 8;
/// Bits per axis of the Morton code.
const MORTON_BITS: u32 = 21;
/// Relative room for rounding in the box tests (the faces' own tests decide).
const BOX_SLACK: f32 = 1e-4;

/// A bounding-box tree of a mesh's faces; see the module docs.
#[derive(Debug, Clone)]
pub struct SectionTree<'m> {
    mesh: &'m TriMesh,
    /// Faces with three distinct corners, in Morton order of their centroids.
    order: Vec<u32>,
    /// Per node, level by level from the leaves to the root: its box (min, max) and the
    /// largest distance from one of its faces' centroids to the face's corners.
    levels: Vec<Vec<Node>>,
}

/// A box of faces and their largest centroid-to-corner distance.
#[derive(Debug, Clone, Copy)]
struct Node {
    min: Vec3,
    max: Vec3,
    bound: f32,
}

/// `x`'s low [`MORTON_BITS`] bits spread to every third bit.
fn spread(x: u64) -> u64 {
    let mut x = x & ((1 << MORTON_BITS) - 1);
    x = (x | (x << 32)) & 0x1f_0000_0000_ffff;
    x = (x | (x << 16)) & 0x1f_0000_ff00_00ff;
    x = (x | (x << 8)) & 0x100f_00f0_0f00_f00f;
    x = (x | (x << 4)) & 0x10c3_0c30_c30c_30c3;
    (x | (x << 2)) & 0x1249_2492_4924_9249
}

fn union(a: Node, b: Node) -> Node {
    Node { min: a.min.min(b.min), max: a.max.max(b.max), bound: a.bound.max(b.bound) }
}

impl<'m> SectionTree<'m> {
    /// The tree of `mesh`'s faces.
    pub fn new(mesh: &'m TriMesh) -> Self {
        let v = mesh.vertices();
        let tris = mesh.triangles();
        let (lo, hi) = mesh.bbox();
        let size = (hi - lo).max_element().max(f32::MIN_POSITIVE);
        let scale = ((1u64 << MORTON_BITS) - 1) as f32 / size;
        let corners = |f: u32| tris[f as usize].map(|i| Vec3::from(v[i as usize]));
        let mut keyed: Vec<(u64, u32)> = (0..tris.len() as u32)
            .into_par_iter()
            .filter(|&f| {
                let t = tris[f as usize];
                t[0] != t[1] && t[1] != t[2] && t[0] != t[2]
            })
            .map(|f| {
                let p = corners(f);
                let g = ((p[0] + p[1] + p[2]) / 3.0 - lo) * scale;
                let q = g.to_array().map(|c| c.clamp(0.0, ((1u64 << MORTON_BITS) - 1) as f32) as u64);
                ((spread(q[0]) << 2) | (spread(q[1]) << 1) | spread(q[2]), f)
            })
            .collect();
        keyed.par_sort_unstable();
        let order: Vec<u32> = keyed.into_iter().map(|k| k.1).collect();
        let leaf = |f: u32| {
            let p = corners(f);
            let g = (p[0] + p[1] + p[2]) / 3.0;
            let bound = p.iter().map(|q| q.distance(g)).fold(0.0f32, f32::max);
            Node { min: p[0].min(p[1]).min(p[2]), max: p[0].max(p[1]).max(p[2]), bound }
        };
        let mut levels = vec![
            order
                .par_chunks(LEAF)
                .map(|faces| faces.iter().map(|&f| leaf(f)).reduce(union).unwrap_or_else(|| leaf(faces[0])))
                .collect::<Vec<_>>(),
        ];
        while levels.last().is_some_and(|l| l.len() > 1) {
            let below = levels.last().map_or(&[][..], Vec::as_slice);
            let up: Vec<Node> =
                below.par_chunks(2).map(|pair| pair.iter().copied().reduce(union).unwrap_or(pair[0])).collect();
            levels.push(up);
        }
        SectionTree { mesh, order, levels }
    }

    /// A scanner of the cylinder about the axis through `center` along `axis`, of `radius`,
    /// over offsets in `[-half_length, half_length]`: the sections of
    /// [`AxisScanner::new`](super::AxisScanner::new) with the same arguments.
    ///
    /// # Errors
    /// Those of [`AxisScanner::new`](super::AxisScanner::new).
    ///
    /// # Examples
    /// ```
    /// use glam::Vec3;
    /// use junctura::{loops::{AxisScanner, SectionTree}, shapes, TriMesh};
    /// let (v, t) = shapes::cylinder(1.0, 10.0, 48, 20);
    /// let mesh = TriMesh::new(v, t).unwrap();
    /// let tree = SectionTree::new(&mesh);
    /// let (c, a) = (Vec3::new(0.0, 0.0, 5.0), Vec3::new(0.1, 0.0, 1.0));
    /// let lazy = tree.scanner(c, a, 3.0, 4.0).unwrap();
    /// let built = AxisScanner::new(&mesh, c, a, 3.0, 4.0).unwrap();
    /// assert_eq!(lazy.scan(&[-3.3, 0.0, 2.9]), built.scan(&[-3.3, 0.0, 2.9]));
    /// ```
    pub fn scanner(&self, center: Vec3, axis: Vec3, radius: f32, half_length: f32) -> Result<TreeScanner<'_, 'm>> {
        let axis = checked_frame(center, axis, radius, half_length)?;
        let tol = snap_tolerance(self.mesh, center);
        Ok(TreeScanner { tree: self, center, axis, radius, half_length, tol })
    }
}

/// A scan of many offsets is made from the faces the tree finds in the whole cylinder when
/// they are at most this many per offset (a short cylinder on a coarse mesh: sorting them
/// once costs less than finding each section's in the tree), else section by section.
pub const GATHERED_FACES_PER_OFFSET: usize = 100;

impl<'m> SectionTree<'m> {
    /// The faces of the leaves whose boxes reach the cylinder, or `None` when they are more
    /// than `limit`.
    fn leaf_faces_within(
        &self,
        center: Vec3,
        a: Vec3,
        radius: f32,
        half_length: f32,
        limit: usize,
    ) -> Option<Vec<u32>> {
        let tol = snap_tolerance(self.mesh, center);
        let margin = 2.0 * (tol + 8.0 * f32::EPSILON * half_length);
        let mut faces = Vec::new();
        let slab = (-half_length - margin, half_length + margin);
        let whole = self.visit_leaves(center, a, radius, slab, margin, &mut Vec::new(), |leaf| {
            faces.extend_from_slice(leaf);
            faces.len() <= limit
        });
        whole.then_some(faces)
    }

    /// Calls `visit` with the faces of every leaf whose box may reach the slab `slab` of
    /// offsets along the unit axis `a` through `center` within `radius` of the axis (plus
    /// `pad` and the boxes' rounding room), until it returns `false`, with `stack` as the
    /// traversal's (reused across calls). Returns whether every such leaf was visited.
    #[allow(clippy::too_many_arguments, reason = "the cylinder's parameters, one by one")]
    fn visit_leaves(
        &self,
        center: Vec3,
        a: Vec3,
        radius: f32,
        slab: (f32, f32),
        pad: f32,
        stack: &mut Vec<(usize, usize)>,
        mut visit: impl FnMut(&[u32]) -> bool,
    ) -> bool {
        let (lo, hi) = slab;
        let abs_axis = a.abs();
        stack.clear();
        let top = self.levels.len() - 1;
        if !self.levels[top].is_empty() {
            stack.push((top, 0));
        }
        while let Some((level, i)) = stack.pop() {
            let node = self.levels[level][i];
            let q = (node.min + node.max) * 0.5 - center;
            let half = (node.max - node.min) * 0.5;
            let slack = BOX_SLACK * (q.abs().max_element() + half.max_element()) + pad;
            let (along, spread) = (q.dot(a), half.dot(abs_axis));
            if along - spread > hi + slack || along + spread < lo - slack {
                continue;
            }
            if (q - a * along).length() - half.length() > radius + node.bound + slack {
                continue;
            }
            if level > 0 {
                for child in [2 * i, 2 * i + 1] {
                    if child < self.levels[level - 1].len() {
                        stack.push((level - 1, child));
                    }
                }
                continue;
            }
            if !visit(&self.order[i * LEAF..((i + 1) * LEAF).min(self.order.len())]) {
                return false;
            }
        }
        true
    }

    /// An [`AxisScanner`](super::AxisScanner) of the cylinder built from the faces the tree
    /// finds within it: the scanner [`AxisScanner::new`](super::AxisScanner::new) builds with
    /// the same arguments, at the cost of the cylinder's faces rather than the mesh's.
    ///
    /// # Errors
    /// Those of [`AxisScanner::new`](super::AxisScanner::new).
    pub fn axis_scanner(
        &self,
        center: Vec3,
        axis: Vec3,
        radius: f32,
        half_length: f32,
    ) -> Result<super::AxisScanner<'m>> {
        let a = checked_frame(center, axis, radius, half_length)?;
        let faces = self.leaf_faces_within(center, a, radius, half_length, usize::MAX).unwrap_or_default();
        super::AxisScanner::from_faces(self.mesh, &faces, center, axis, radius, half_length)
    }

    /// The sections of [`SectionTree::scanner`]`(center, axis, radius, half_length).scan(offsets)`,
    /// found the cheaper way: from the cylinder's faces sorted once ([`SectionTree::axis_scanner`])
    /// when they are few ([`GATHERED_FACES_PER_OFFSET`]), else section by section.
    ///
    /// # Errors
    /// Those of [`SectionTree::scanner`].
    pub fn scan(
        &self,
        center: Vec3,
        axis: Vec3,
        radius: f32,
        half_length: f32,
        offsets: &[f32],
    ) -> Result<Vec<ScanSample>> {
        let a = checked_frame(center, axis, radius, half_length)?;
        let limit = GATHERED_FACES_PER_OFFSET.saturating_mul(offsets.len());
        match self.leaf_faces_within(center, a, radius, half_length, limit) {
            Some(faces) => {
                Ok(super::AxisScanner::from_faces(self.mesh, &faces, center, axis, radius, half_length)?.scan(offsets))
            }
            None => Ok(self.scanner(center, axis, radius, half_length)?.scan(offsets)),
        }
    }
}

/// The sections of one cylinder, each found in a [`SectionTree`]; see the module docs.
#[derive(Debug, Clone)]
pub struct TreeScanner<'t, 'm> {
    tree: &'t SectionTree<'m>,
    center: Vec3,
    axis: Vec3,
    radius: f32,
    half_length: f32,
    /// Sign-snapping tolerance at `center`, as [`AxisScanner`](super::AxisScanner)'s.
    tol: f32,
}

impl TreeScanner<'_, '_> {
    /// The unit axis direction.
    pub fn axis(&self) -> Vec3 {
        self.axis
    }

    /// The plane point at `offset`: `center + offset·axis`.
    pub fn plane_point(&self, offset: f32) -> Vec3 {
        self.center + self.axis * offset
    }

    /// [`AxisScanner::slice_at`](super::AxisScanner::slice_at).
    pub fn slice_at(&self, offset: f32) -> Vec<Polyline> {
        let mut out = Vec::new();
        self.slice_into(offset, &mut Scratch::default(), &mut Vec::new(), &mut out);
        out
    }

    /// [`AxisScanner::ring_at`](super::AxisScanner::ring_at).
    pub fn ring_at(&self, offset: f32) -> Option<Polyline> {
        self.ring_with(offset, &mut Scratch::default(), &mut Vec::new(), &mut Vec::new())
    }

    /// [`AxisScanner::scan`](super::AxisScanner::scan).
    pub fn scan(&self, offsets: &[f32]) -> Vec<ScanSample> {
        let (mut scratch, mut stack, mut loops) = (Scratch::default(), Vec::new(), Vec::new());
        offsets
            .iter()
            .map(|&offset| {
                let ring = self.ring_with(offset, &mut scratch, &mut stack, &mut loops);
                let perimeter = ring.as_ref().map(Polyline::perimeter);
                ScanSample { offset, ring, perimeter }
            })
            .collect()
    }

    fn ring_with(
        &self,
        offset: f32,
        scratch: &mut Scratch,
        stack: &mut Vec<(usize, usize)>,
        loops: &mut Vec<Polyline>,
    ) -> Option<Polyline> {
        loops.clear();
        self.slice_into(offset, scratch, stack, loops);
        let i = pick_encircling(loops, self.plane_point(offset), self.axis)?;
        Some(loops.swap_remove(i))
    }

    /// The faces [`AxisScanner`](super::AxisScanner) would cut at `t` (the same test, face by face), traced in
    /// the same order.
    fn slice_into(&self, t: f32, scratch: &mut Scratch, stack: &mut Vec<(usize, usize)>, out: &mut Vec<Polyline>) {
        if t.is_nan() || t.abs() > self.half_length {
            return;
        }
        let tree = self.tree;
        let (c, a) = (self.center, self.axis);
        let margin = 2.0 * (self.tol + 8.0 * f32::EPSILON * self.half_length);
        let tol = self.tol + 8.0 * f32::EPSILON * t.abs();
        let (lo, hi) = (t - 2.0 * tol, t + 2.0 * tol);
        let mut cut = std::mem::take(&mut scratch.faces);
        cut.clear();
        let (vertices, triangles) = (tree.mesh.vertices(), tree.mesh.triangles());
        tree.visit_leaves(c, a, self.radius, (lo, hi), 2.0 * tol, stack, |faces| {
            for &face in faces {
                if let Some(f) = scan_face(vertices, triangles, face, c, a, self.radius, self.half_length, margin)
                    && f.lo < hi
                    && f.hi >= lo
                {
                    cut.push((f.face, f.tri, f.s));
                }
            }
            true
        });
        trace_in_face_order(vertices, &mut cut, t, tol, a, scratch, out);
        scratch.faces = cut;
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]
mod tests {
    use super::*;
    use crate::loops::AxisScanner;

    /// A tree scanner's sections are those of a scanner built over the whole mesh, for
    /// random cylinders, also on a copy of the mesh far from the origin (rounding).
    #[test]
    fn tree_scanners_slice_as_whole_mesh_scanners() {
        let (v, t) = crate::shapes::body_with_limb(1.0, 0.3, 2.5, 120, 32);
        let far: Vec<[f32; 3]> = v.iter().map(|p| [p[0] + 1000.0, p[1] - 700.0, p[2] + 300.0]).collect();
        let mut rng = crate::junction::Rng::new(7);
        let mut rings = 0;
        for vertices in [v, far] {
            let mesh = TriMesh::new(vertices, t.clone()).unwrap();
            let (lo, hi) = mesh.bbox();
            let tree = SectionTree::new(&mesh);
            for _ in 0..200 {
                let center = lo + (hi - lo) * Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32());
                let axis = Vec3::new(rng.normal(), rng.normal(), rng.normal());
                let (radius, half) = (0.05 + 1.5 * rng.next_f32(), 0.05 + 2.0 * rng.next_f32());
                let built = AxisScanner::new(&mesh, center, axis, radius, half).unwrap();
                let lazy = tree.scanner(center, axis, radius, half).unwrap();
                let offsets: Vec<f32> = [-1.0, -0.5, 0.0, 0.3, 0.5, 1.0].iter().map(|s| s * half).collect();
                for &s in &offsets {
                    assert_eq!(built.slice_at(s), lazy.slice_at(s), "{center:?} {axis:?} {radius} {half} at {s}");
                }
                let samples = lazy.scan(&offsets);
                assert_eq!(built.scan(&offsets), samples);
                let gathered = tree.axis_scanner(center, axis, radius, half).unwrap();
                assert_eq!(gathered.face_count(), built.face_count());
                assert_eq!(gathered.scan(&offsets), samples);
                assert_eq!(tree.scan(center, axis, radius, half, &offsets).unwrap(), samples);
                rings += samples.iter().filter(|s| s.ring.is_some()).count();
            }
        }
        assert!(rings > 50, "the cylinders should cut rings: {rings}");
    }

    /// Cylinders far thinner than a face, and far wider than the mesh, give the built
    /// scanner's sections (a shape radius of 1e-30 came from the pipeline fuzzer).
    #[test]
    fn extreme_cylinders_match_the_built_scanner() {
        let (v, t) = crate::shapes::icosphere(1.0, 2, [0.0; 3]);
        let mesh = TriMesh::new(v, t).unwrap();
        let tree = SectionTree::new(&mesh);
        for (radius, half) in [(1e-30, 1e-30), (1e-30, 2.0), (2.0, 1e-30), (1e30, 1e30)] {
            let built = AxisScanner::new(&mesh, Vec3::ZERO, Vec3::Z, radius, half).unwrap();
            let lazy = tree.scanner(Vec3::ZERO, Vec3::Z, radius, half).unwrap();
            let gathered = tree.axis_scanner(Vec3::ZERO, Vec3::Z, radius, half).unwrap();
            for s in [0.0, 0.5 * half, -half] {
                assert_eq!(built.slice_at(s), lazy.slice_at(s), "{radius} {half} {s}");
                assert_eq!(built.slice_at(s), gathered.slice_at(s), "{radius} {half} {s}");
            }
        }
        assert!(tree.scanner(Vec3::ZERO, Vec3::ZERO, 1.0, 1.0).is_err());
        assert!(tree.axis_scanner(Vec3::ZERO, Vec3::ZERO, 1.0, 1.0).is_err());
        assert!(tree.scan(Vec3::ZERO, Vec3::ZERO, 1.0, 1.0, &[0.0]).is_err());
    }
}
