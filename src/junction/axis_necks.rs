//! Necks along a body's principal axes: candidate cuts where the cross-sections around an
//! axis narrow between two wider runs (a teddy's neck between its head and its shoulders, a
//! vase's neck between its belly and its lip).
//!
//! The skeleton's necks ([`super::skeleton`]) follow level sets of the geodesic distance
//! from an extremity; from an ear's tip those sweep across a teddy's neck at a slant and
//! through its shoulders, and no ring of them narrows there. Planes orthogonal to a
//! principal axis of the whole piece cut such a neck square. For every large connected
//! piece and each of its three principal axes (area-weighted, through its centroid), the
//! ring that encircles the axis is traced every [`STEP`] median shape radii; a ring is a
//! neck when no ring within [`WINDOW`] of its radii on either side is narrower and both
//! sides widen to at least [`WIDENING`] times its perimeter.

use crate::loops::{Polyline, SectionTree, symmetric_eigen};
use crate::mesh::TriMesh;
use glam::{DMat3, DVec3, Vec3};
use rayon::prelude::*;

/// Section spacing along an axis, in median shape radii.
const STEP: f32 = 0.25;
/// At most this many sections per axis.
const MAX_SECTIONS: usize = 512;
/// A neck's window on either side, in its ring radii (perimeter / 2π).
const WINDOW: f32 = 2.0;
/// Both sides of a neck widen to at least this many times its perimeter within the window.
const WIDENING: f32 = 1.25;
/// Pieces with less than this share of the mesh's area are not scanned.
const MIN_AREA: f32 = 0.1;

/// A neck found along an axis.
#[derive(Debug, Clone)]
pub(crate) struct AxisNeck {
    /// The ring.
    pub ring: Polyline,
    /// The axis, pointing to the side with less surface beyond the ring.
    pub toward_thin: Vec3,
    /// 1 − the ring's perimeter over the smaller of the widest perimeters on its two sides.
    pub depth: f32,
}

/// The necks of `mesh` along its large pieces' principal axes (see the module docs);
/// `median_radius` is the median shape radius, `areas` the vertex areas.
pub(crate) fn axis_necks(mesh: &TriMesh, tree: &SectionTree, median_radius: f32, areas: &[f32]) -> Vec<AxisNeck> {
    let comp = mesh.component_per_vertex();
    let pieces = comp.iter().copied().max().map_or(0, |c| c as usize + 1);
    let total: f64 = areas.iter().map(|&a| f64::from(a)).sum::<f64>().max(f64::MIN_POSITIVE);
    let step = STEP * median_radius;
    if step.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) || !step.is_finite() {
        return Vec::new();
    }
    let mut piece_area = vec![0.0f64; pieces];
    for (&c, &a) in comp.iter().zip(areas) {
        piece_area[c as usize] += f64::from(a);
    }
    let mut out = Vec::new();
    // At most 1 / MIN_AREA pieces are large enough.
    for (piece, &area) in piece_area.iter().enumerate() {
        if area < f64::from(MIN_AREA) * total || area <= 0.0 {
            continue;
        }
        let members: Vec<usize> = (0..mesh.vertex_count()).filter(|&v| comp[v] as usize == piece).collect();
        let centroid = members.iter().map(|&v| mesh.position(v).as_dvec3() * f64::from(areas[v])).sum::<DVec3>() / area;
        let mut cov = DMat3::ZERO;
        for &v in &members {
            let d = mesh.position(v).as_dvec3() - centroid;
            cov += DMat3::from_cols(d * d.x, d * d.y, d * d.z) * f64::from(areas[v]);
        }
        let eig = symmetric_eigen(cov / area);
        let c = centroid.as_vec3();
        // The three axes' scans in parallel.
        let found: Vec<Vec<AxisNeck>> = eig
            .vectors
            .par_iter()
            .map(|axis| {
                let axis = axis.as_vec3().normalize_or_zero();
                if axis == Vec3::ZERO { Vec::new() } else { along(mesh, tree, &members, c, axis, step) }
            })
            .collect();
        out.extend(found.into_iter().flatten());
    }
    out
}

/// The necks along one axis through `c`.
fn along(mesh: &TriMesh, tree: &SectionTree, members: &[usize], c: Vec3, axis: Vec3, step: f32) -> Vec<AxisNeck> {
    let (mut lo, mut hi, mut width) = (f32::INFINITY, f32::NEG_INFINITY, 0.0f32);
    for &v in members {
        let d = mesh.position(v) - c;
        let t = d.dot(axis);
        lo = lo.min(t);
        hi = hi.max(t);
        width = width.max((d - axis * t).length());
    }
    if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
        return Vec::new();
    }
    let count = (((hi - lo) / step).ceil() as usize).clamp(3, MAX_SECTIONS);
    let dt = (hi - lo) / count as f32;
    let offsets: Vec<f32> = (1..count).map(|i| lo + dt * i as f32).collect();
    let half = lo.abs().max(hi.abs()) * 1.01;
    let Ok(samples) = tree.scan(c, axis, width * 1.01, half, &offsets) else {
        return Vec::new();
    };
    let per: Vec<Option<f32>> = samples.iter().map(|s| s.perimeter).collect();
    let mut out = Vec::new();
    for (i, s) in samples.iter().enumerate() {
        let (Some(p), Some(ring)) = (per[i], s.ring.as_ref()) else {
            continue;
        };
        let w = ((WINDOW * p / std::f32::consts::TAU / dt).ceil() as usize).max(1);
        if i < w || i + w >= per.len() {
            continue;
        }
        let window = &per[i - w..=i + w];
        if window.iter().any(|q| q.is_none_or(|q| q < p)) {
            continue;
        }
        let widest = |side: &[Option<f32>]| side.iter().flatten().copied().fold(0.0f32, f32::max);
        let (before, after) = (widest(&per[i - w..i]), widest(&per[i + 1..=i + w]));
        if before.min(after) < WIDENING * p {
            continue;
        }
        if !(ring.closed && ring.len() >= 3 && !ring.self_intersects()) {
            continue;
        }
        // The side with less surface beyond the ring (the perimeters summed) is the thin one.
        let mass = |side: &[Option<f32>]| side.iter().flatten().sum::<f32>();
        let toward_thin = if mass(&per[i + 1..]) <= mass(&per[..i]) { axis } else { -axis };
        out.push(AxisNeck { ring: ring.clone(), toward_thin, depth: 1.0 - p / before.min(after) });
    }
    out
}

#[cfg(test)]
#[allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]
mod tests {
    use super::*;
    use crate::shapes::{capsule_distance, mesh_implicit, smooth_min};

    fn necks_of(field: &(dyn Fn(Vec3) -> f32 + Sync), lo: Vec3, hi: Vec3, median_radius: f32) -> Vec<AxisNeck> {
        let (v, t) = mesh_implicit(field, lo, hi, 0.04);
        let mesh = TriMesh::new(v, t).unwrap();
        let areas = super::super::vertex_areas(&mesh);
        axis_necks(&mesh, &SectionTree::new(&mesh), median_radius, &areas)
    }

    /// A snowman: a head of radius 0.45 on a body of radius 0.7, blended into a neck near
    /// z = 0.72. Along the vertical axis the sections narrow there between the two balls:
    /// one neck, square to the axis, pointing to the head. Along the horizontal axes the
    /// rings around them never narrow between two wider runs.
    #[test]
    fn a_snowman_has_one_neck_between_its_balls() {
        let field = |p: Vec3| {
            let body = p.length() - 0.7;
            let head = (p - Vec3::new(0.0, 0.0, 1.1)).length() - 0.45;
            smooth_min(body, head, 0.1)
        };
        let necks = necks_of(&field, Vec3::splat(-0.9), Vec3::new(0.9, 0.9, 1.7), 0.4);
        assert!(!necks.is_empty(), "no neck found");
        for n in &necks {
            let c = n.ring.centroid();
            assert!((c.z - 0.72).abs() < 0.12 && c.truncate().length() < 0.05, "a neck at {c:?}");
            assert!(n.toward_thin.dot(Vec3::Z) > 0.99, "toward the head: {:?}", n.toward_thin);
            assert!(n.depth > 0.2, "depth {}", n.depth);
        }
    }

    /// A capsule and a ball have no neck along any axis.
    #[test]
    fn a_capsule_and_a_ball_have_none() {
        let capsule = |p: Vec3| capsule_distance(p, Vec3::new(0.0, 0.0, -0.6), Vec3::new(0.0, 0.0, 0.6), 0.3);
        assert!(necks_of(&capsule, Vec3::splat(-1.0), Vec3::splat(1.0), 0.2).is_empty());
        let ball = |p: Vec3| p.length() - 0.6;
        assert!(necks_of(&ball, Vec3::splat(-0.8), Vec3::splat(0.8), 0.4).is_empty());
    }
}
