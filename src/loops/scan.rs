//! Scanning cross-sections along an axis: the loop around the axis at each of many offsets,
//! cheaply, for choosing where to cut a limb (the perimeter drops from body to limb).
//!
//! [`AxisScanner::new`] keeps, once, the faces within a cylinder about the axis and each
//! corner's axial coordinate `s(v) = (p_v − c)·a`. A plane at offset `t` then has signed
//! distances `s(v) − t`. Faces are sorted by their lowest corner; those no longer along the
//! axis than a bound (4 times the median extent) are found by two binary searches, the few
//! longer ones by a linear pass, so a slice costs about the trace of the faces it cuts. Signs, on-plane vertices and
//! tracing follow [`super::slice_mesh`] (the snapping tolerance is that of the plane point).
//! The faces a slice cuts are traced in ascending face index, as [`super::slice_mesh`] traces
//! a whole mesh: a section depends on the set of faces cut, not on how they were found
//! ([`super::SectionTree`] finds the same set without building a scanner).

use super::polyline::{Polyline, pick_encircling};
use super::slice::{Scratch, snap, snap_tolerance, trace};

/// Traces the cut faces `(face, corners, axial coordinates)` at offset `t` in ascending face
/// index, with the coordinates relative to `t` snapped at `tol` (the order and the signs of
/// [`AxisScanner`]'s slices, shared by [`super::SectionTree`]'s).
pub(super) fn trace_in_face_order(
    vertices: &[[f32; 3]],
    cut: &mut [(u32, [u32; 3], [f32; 3])],
    t: f32,
    tol: f32,
    axis: Vec3,
    scratch: &mut Scratch,
    out: &mut Vec<Polyline>,
) {
    cut.sort_unstable_by_key(|c| c.0);
    trace(vertices, cut.iter().map(|&(_, tri, s)| (tri, s.map(|s| snap(s - t, tol)))), axis, scratch, out);
}
use crate::TriMesh;
use crate::error::{JuncturaError, Result};
use glam::Vec3;

/// A face kept by the scanner: its corners, their axial coordinates and their range.
#[derive(Debug, Clone, Copy)]
pub(super) struct ScanFace {
    pub(super) face: u32,
    pub(super) tri: [u32; 3],
    pub(super) s: [f32; 3],
    pub(super) lo: f32,
    pub(super) hi: f32,
}

/// Cross-sections of a mesh by the planes orthogonal to an axis; see the module docs.
#[derive(Debug, Clone)]
pub struct AxisScanner<'m> {
    vertices: &'m [[f32; 3]],
    center: Vec3,
    axis: Vec3,
    half_length: f32,
    /// Sign-snapping tolerance at `center` (see `slice_mesh`); grows with `|t|`.
    tol: f32,
    /// Faces with `hi - lo <= extent`, sorted by `lo`.
    faces: Vec<ScanFace>,
    /// The longest axial extent among `faces`.
    extent: f32,
    /// Faces longer along the axis, in any order.
    long_faces: Vec<ScanFace>,
}

/// One offset of [`AxisScanner::scan`].
#[derive(Debug, Clone, PartialEq)]
pub struct ScanSample {
    /// The offset `t` along the axis (the plane passes through `center + t·axis`).
    pub offset: f32,
    /// The closed loop at that offset that encircles the axis and is closest to the plane
    /// point, if any.
    pub ring: Option<Polyline>,
    /// Its perimeter, if there is a loop.
    pub perimeter: Option<f32>,
}

/// The unit axis of a scanner's cylinder, after checking its parameters (see
/// [`AxisScanner::new`]'s errors).
pub(super) fn checked_frame(center: Vec3, axis: Vec3, radius: f32, half_length: f32) -> Result<Vec3> {
    if !center.is_finite() {
        return Err(JuncturaError::invalid("center", format!("{center:?}"), "finite coordinates"));
    }
    let a = axis.normalize_or_zero();
    if a == Vec3::ZERO || !a.is_finite() {
        return Err(JuncturaError::invalid("axis", format!("{axis:?}"), "a finite non-zero vector"));
    }
    if !(radius.is_finite() && radius > 0.0) {
        return Err(JuncturaError::invalid("radius", radius, "a finite length > 0"));
    }
    if !(half_length.is_finite() && half_length > 0.0) {
        return Err(JuncturaError::invalid("half_length", half_length, "a finite length > 0"));
    }
    Ok(a)
}

/// Face `face` as a scanner of the cylinder (`center`, unit `a`, `radius`, `half_length`,
/// axial `margin`) keeps it: its corners' axial coordinates, or `None` for a face with a
/// repeated corner, out of the axial range, or farther from the axis than `radius` (a
/// bounding-sphere test).
#[allow(clippy::too_many_arguments, reason = "the cylinder's parameters, one by one")]
#[inline]
pub(super) fn scan_face(
    vertices: &[[f32; 3]],
    triangles: &[[u32; 3]],
    face: u32,
    center: Vec3,
    a: Vec3,
    radius: f32,
    half_length: f32,
    margin: f32,
) -> Option<ScanFace> {
    let tri = triangles[face as usize];
    if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
        return None;
    }
    let p = tri.map(|i| Vec3::from(vertices[i as usize]) - center);
    let s = p.map(|q| q.dot(a));
    let (lo, hi) = (s[0].min(s[1]).min(s[2]), s[0].max(s[1]).max(s[2]));
    // Cut at some t in [-H, H] only if lo < t <= hi (up to the snapping margin).
    if !(lo < half_length + margin && hi >= -half_length - margin) {
        return None;
    }
    let g = (p[0] + p[1] + p[2]) / 3.0;
    let bound = p.iter().map(|q| q.distance(g)).fold(0.0f32, f32::max);
    let radial = (g - a * g.dot(a)).length();
    (radial - bound <= radius).then_some(ScanFace { face, tri, s, lo, hi })
}

impl<'m> AxisScanner<'m> {
    /// Prepares scanning `mesh` along the axis through `center` with direction `axis`
    /// (normalised here), over offsets in `[-half_length, half_length]`, cutting only faces
    /// that may come within `radius` of the axis (a conservative bounding-sphere test, in
    /// mesh units). A cross-section wider than `radius` is cut open and so yields no ring:
    /// take `radius` a few times the limb radius.
    ///
    /// # Errors
    /// [`JuncturaError::InvalidParameter`] for a non-finite `center`, a zero or non-finite
    /// `axis`, or a `radius` or `half_length` that is not finite and positive.
    ///
    /// # Examples
    /// ```
    /// use glam::Vec3;
    /// use junctura::{loops::AxisScanner, shapes, TriMesh};
    /// let (v, t) = shapes::cylinder(1.0, 10.0, 48, 20);
    /// let mesh = TriMesh::new(v, t).unwrap();
    /// let scanner = AxisScanner::new(&mesh, Vec3::new(0.0, 0.0, 5.0), Vec3::Z, 3.0, 4.0).unwrap();
    /// let samples = scanner.scan(&[-3.3, 0.0, 2.9]);
    /// for s in &samples {
    ///     let p = s.perimeter.unwrap();
    ///     assert!((p - std::f32::consts::TAU).abs() < 0.02, "perimeter {p}");
    /// }
    /// assert!(scanner.ring_at(4.5).is_none()); // beyond half_length
    /// ```
    pub fn new(mesh: &'m TriMesh, center: Vec3, axis: Vec3, radius: f32, half_length: f32) -> Result<Self> {
        Self::build(mesh, None, center, axis, radius, half_length)
    }

    /// [`AxisScanner::new`] over the faces listed in `faces` only (for example the faces near
    /// the junction, found with a spatial query), which saves a pass over the whole mesh;
    /// repeated indices count once.
    ///
    /// # Errors
    /// As [`AxisScanner::new`], plus [`JuncturaError::InvalidParameter`] for a face index not
    /// below [`TriMesh::face_count`].
    pub fn from_faces(
        mesh: &'m TriMesh,
        faces: &[u32],
        center: Vec3,
        axis: Vec3,
        radius: f32,
        half_length: f32,
    ) -> Result<Self> {
        Self::build(mesh, Some(faces), center, axis, radius, half_length)
    }

    fn build(
        mesh: &'m TriMesh,
        subset: Option<&[u32]>,
        center: Vec3,
        axis: Vec3,
        radius: f32,
        half_length: f32,
    ) -> Result<Self> {
        let a = checked_frame(center, axis, radius, half_length)?;
        let vertices = mesh.vertices();
        let tol = snap_tolerance(mesh, center);
        let margin = 2.0 * (tol + 8.0 * f32::EPSILON * half_length);
        let triangles = mesh.triangles();
        let keep = |face: u32| scan_face(vertices, triangles, face, center, a, radius, half_length, margin);
        let mut faces: Vec<ScanFace> = match subset {
            None => (0..triangles.len() as u32).filter_map(keep).collect(),
            Some(list) => {
                if let Some(&f) = list.iter().find(|&&f| f as usize >= triangles.len()) {
                    return Err(JuncturaError::invalid(
                        "faces",
                        f,
                        &format!("face indices below the face count {}", triangles.len()),
                    ));
                }
                // Ascending and without repeats either way; a list that is not short next to
                // the mesh (a few per 64-face word or more) is marked in a bit set instead
                // of sorted.
                let ascending: Vec<u32> = if list.len() > triangles.len() / 256 {
                    let mut words = vec![0u64; triangles.len().div_ceil(64)];
                    for &f in list {
                        words[f as usize / 64] |= 1 << (f % 64);
                    }
                    let mut out = Vec::with_capacity(list.len());
                    for (w, &word) in words.iter().enumerate() {
                        let mut bits = word;
                        while bits != 0 {
                            out.push((w * 64) as u32 + bits.trailing_zeros());
                            bits &= bits - 1;
                        }
                    }
                    out
                } else {
                    let mut sorted = list.to_vec();
                    sorted.sort_unstable();
                    sorted.dedup();
                    sorted
                };
                ascending.into_iter().filter_map(keep).collect()
            }
        };
        let mut extents: Vec<f32> = faces.iter().map(|f| f.hi - f.lo).collect();
        let extent = if extents.is_empty() {
            0.0
        } else {
            let mid = extents.len() / 2;
            4.0 * *extents.select_nth_unstable_by(mid, f32::total_cmp).1
        };
        let long_faces: Vec<ScanFace> = faces.iter().filter(|f| f.hi - f.lo > extent).copied().collect();
        faces.retain(|f| f.hi - f.lo <= extent);
        faces.sort_unstable_by(|x, y| x.lo.total_cmp(&y.lo));
        Ok(AxisScanner { vertices, center, axis: a, half_length, tol, faces, extent, long_faces })
    }

    /// Number of faces the scanner may cut.
    pub fn face_count(&self) -> usize {
        self.faces.len() + self.long_faces.len()
    }

    /// The unit axis direction.
    pub fn axis(&self) -> Vec3 {
        self.axis
    }

    /// The plane point at `offset`: `center + offset·axis`.
    pub fn plane_point(&self, offset: f32) -> Vec3 {
        self.center + self.axis * offset
    }

    /// Every polyline of the cut at `offset` (restricted to the scanner's faces); empty for
    /// an offset outside `[-half_length, half_length]` or not finite.
    pub fn slice_at(&self, offset: f32) -> Vec<Polyline> {
        let mut out = Vec::new();
        self.slice_into(offset, &mut Scratch::default(), &mut out);
        out
    }

    /// The closed loop at `offset` that encircles the axis and is closest to the plane
    /// point ([`super::pick_encircling`]), if any.
    pub fn ring_at(&self, offset: f32) -> Option<Polyline> {
        self.ring_with(offset, &mut Scratch::default(), &mut Vec::new())
    }

    /// [`AxisScanner::ring_at`] and its perimeter for every offset, in order; the buffers are
    /// shared across offsets.
    pub fn scan(&self, offsets: &[f32]) -> Vec<ScanSample> {
        let mut scratch = Scratch::default();
        let mut loops = Vec::new();
        offsets
            .iter()
            .map(|&offset| {
                let ring = self.ring_with(offset, &mut scratch, &mut loops);
                let perimeter = ring.as_ref().map(Polyline::perimeter);
                ScanSample { offset, ring, perimeter }
            })
            .collect()
    }

    fn ring_with(&self, offset: f32, scratch: &mut Scratch, loops: &mut Vec<Polyline>) -> Option<Polyline> {
        loops.clear();
        self.slice_into(offset, scratch, loops);
        let i = pick_encircling(loops, self.plane_point(offset), self.axis)?;
        Some(loops.swap_remove(i))
    }

    fn slice_into(&self, t: f32, scratch: &mut Scratch, out: &mut Vec<Polyline>) {
        if t.is_nan() || t.abs() > self.half_length {
            return;
        }
        let tol = self.tol + 8.0 * f32::EPSILON * t.abs();
        // Faces with a corner below t - tol and one at or above it, once snapped (a wider
        // prefilter: `trace` decides on the snapped signs).
        let (lo, hi) = (t - 2.0 * tol, t + 2.0 * tol);
        let start = self.faces.partition_point(|f| f.lo < lo - self.extent);
        let end = self.faces.partition_point(|f| f.lo < hi);
        let mut cut = std::mem::take(&mut scratch.faces);
        cut.clear();
        cut.extend(
            self.faces[start..end.max(start)]
                .iter()
                .chain(&self.long_faces)
                .filter(|f| f.lo < hi && f.hi >= lo)
                .map(|f| (f.face, f.tri, f.s)),
        );
        trace_in_face_order(self.vertices, &mut cut, t, tol, self.axis, scratch, out);
        scratch.faces = cut;
    }
}
