//! Polylines on a mesh and their measures: length, length-weighted centroid, mean radius,
//! winding number about an axis, planar self-intersection, resampling, and the choice of
//! the loop around a point.

use super::eigen::symmetric_eigen;
use glam::{DMat3, DVec2, DVec3, Vec3};
use serde::Serialize;

/// Where a slice point lies on the mesh.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Site {
    /// Exactly at the vertex with this index.
    Vertex(u32),
    /// Strictly inside the edge `a`–`b`, at `(1 − t)·p_a + t·p_b` with `0 < t < 1`.
    Edge {
        /// The edge's vertex on the negative side of the cutting plane.
        a: u32,
        /// The edge's vertex on the non-negative side.
        b: u32,
        /// Interpolation parameter from `a` to `b`.
        t: f32,
    },
}

/// A polyline, open or closed. A closed polyline does not repeat its first point; its
/// closing segment runs from the last point back to the first.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Polyline {
    /// The points, `(k, 3)`.
    pub points: Vec<[f32; 3]>,
    /// `true` for a loop.
    pub closed: bool,
    /// For slices, where every point lies on the mesh (same length as `points`); empty for
    /// polylines built otherwise (for example by [`Polyline::resample`]).
    pub sites: Vec<Site>,
}

impl Polyline {
    /// A polyline with the given points and no mesh sites.
    pub fn new(points: Vec<[f32; 3]>, closed: bool) -> Self {
        Polyline { points, closed, sites: Vec::new() }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// `true` when there is no point.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Point `i` as a [`Vec3`].
    #[inline]
    pub fn point(&self, i: usize) -> Vec3 {
        Vec3::from(self.points[i])
    }

    /// The segments as point pairs, the closing one included for a closed polyline.
    pub fn segments(&self) -> impl Iterator<Item = (Vec3, Vec3)> + '_ {
        let n = self.points.len();
        let count = if self.closed && n > 1 { n } else { n.saturating_sub(1) };
        (0..count).map(move |i| (self.point(i), self.point((i + 1) % n)))
    }

    /// Total length (the closing segment included for a closed polyline).
    pub fn perimeter(&self) -> f32 {
        self.segments().map(|(a, b)| f64::from(a.distance(b))).sum::<f64>() as f32
    }

    /// Length-weighted centroid: the centre of mass of the curve as a uniform wire. For a
    /// polyline of zero length, the mean of its points; for an empty one, the origin.
    pub fn centroid(&self) -> Vec3 {
        let (mut sum, mut len) = (DVec3::ZERO, 0.0f64);
        for (a, b) in self.segments() {
            let l = f64::from(a.distance(b));
            sum += (a + b).as_dvec3() * (0.5 * l);
            len += l;
        }
        if len > 0.0 {
            return (sum / len).as_vec3();
        }
        if self.points.is_empty() {
            return Vec3::ZERO;
        }
        let mean: DVec3 = self.points.iter().map(|p| Vec3::from(*p).as_dvec3()).sum();
        (mean / self.points.len() as f64).as_vec3()
    }

    /// Length-weighted mean distance of the curve from `center` (trapezoidal rule per
    /// segment); for a polyline of zero length, the mean distance of its points.
    pub fn mean_radius(&self, center: Vec3) -> f32 {
        let (mut sum, mut len) = (0.0f64, 0.0f64);
        for (a, b) in self.segments() {
            let l = f64::from(a.distance(b));
            sum += 0.5 * l * f64::from(a.distance(center) + b.distance(center));
            len += l;
        }
        if len > 0.0 {
            return (sum / len) as f32;
        }
        let n = self.points.len().max(1) as f64;
        (self.points.iter().map(|p| f64::from(Vec3::from(*p).distance(center))).sum::<f64>() / n) as f32
    }

    /// Vector area `½ Σ pᵢ × pᵢ₊₁` of a closed polyline (zero for an open one): for a planar
    /// loop, its normal times its enclosed area, by the right-hand rule.
    pub fn vector_area(&self) -> Vec3 {
        if !self.closed {
            return Vec3::ZERO;
        }
        let o = self.centroid().as_dvec3();
        let s: DVec3 = self.segments().map(|(a, b)| (a.as_dvec3() - o).cross(b.as_dvec3() - o)).sum();
        (s * 0.5).as_vec3()
    }

    /// Unit normal of the best-fitting plane of the points (least principal axis of their
    /// covariance), oriented along [`Polyline::vector_area`] when that is non-zero; zero for
    /// fewer than three points.
    pub fn plane_normal(&self) -> Vec3 {
        if self.points.len() < 3 {
            return Vec3::ZERO;
        }
        let mean: DVec3 =
            self.points.iter().map(|p| Vec3::from(*p).as_dvec3()).sum::<DVec3>() / self.points.len() as f64;
        let mut cov = DMat3::ZERO;
        for p in &self.points {
            let d = Vec3::from(*p).as_dvec3() - mean;
            cov += DMat3::from_cols(d * d.x, d * d.y, d * d.z);
        }
        let n = symmetric_eigen(cov).vectors[2];
        let n = if n.dot(self.vector_area().as_dvec3()) < 0.0 { -n } else { n };
        n.as_vec3()
    }

    /// Smallest distance from `p` to the polyline (to its only point if it has one;
    /// infinite if it is empty).
    pub fn distance_to(&self, p: Vec3) -> f32 {
        if self.points.len() == 1 {
            return self.point(0).distance(p);
        }
        self.segments().map(|(a, b)| point_segment_distance(p, a, b)).fold(f32::INFINITY, f32::min)
    }

    /// Winding number of the closed polyline projected onto the plane orthogonal to
    /// `axis_dir`, about the projection of `axis_point`: +1 for one counter-clockwise turn
    /// seen from the tip of `axis_dir`, −1 clockwise, 0 if the point is outside. An open
    /// polyline, or a zero `axis_dir`, gives 0. A point exactly on the projected curve gets
    /// either of the neighbouring values.
    pub fn winding_number(&self, axis_point: Vec3, axis_dir: Vec3) -> i32 {
        let n = self.points.len();
        if !self.closed || n < 3 {
            return 0;
        }
        let Some(plane) = Plane2::new(axis_point, axis_dir) else {
            return 0;
        };
        let mut w = 0;
        let mut a = plane.project(self.point(n - 1));
        for i in 0..n {
            let b = plane.project(self.point(i));
            // Sunday's crossing rule about the origin.
            let left = (b.x - a.x) * (-a.y) - (-a.x) * (b.y - a.y);
            if a.y <= 0.0 {
                if b.y > 0.0 && left > 0.0 {
                    w += 1;
                }
            } else if b.y <= 0.0 && left < 0.0 {
                w -= 1;
            }
            a = b;
        }
        w
    }

    /// `true` when the polyline is closed and winds exactly once (either way) around the
    /// axis through `axis_point` along `axis_dir` (see [`Polyline::winding_number`]).
    ///
    /// # Examples
    /// ```
    /// use glam::Vec3;
    /// use junctura::loops::Polyline;
    /// let square = Polyline::new(vec![[1., 1., 0.], [-1., 1., 0.], [-1., -1., 0.], [1., -1., 0.]], true);
    /// assert!(square.encircles(Vec3::ZERO, Vec3::Z));
    /// assert!(!square.encircles(Vec3::new(3.0, 0.0, 0.0), Vec3::Z));
    /// assert!(!square.encircles(Vec3::ZERO, Vec3::X)); // seen edge-on
    /// ```
    pub fn encircles(&self, axis_point: Vec3, axis_dir: Vec3) -> bool {
        self.winding_number(axis_point, axis_dir).abs() == 1
    }

    /// `true` when the polyline, projected onto its best-fitting plane
    /// ([`Polyline::plane_normal`]), crosses or touches itself; see
    /// [`Polyline::self_intersects_in_plane`].
    pub fn self_intersects(&self) -> bool {
        let n = self.plane_normal();
        if n == Vec3::ZERO {
            return false;
        }
        self.self_intersects_in_plane(n)
    }

    /// `true` when the polyline projected onto the plane orthogonal to `normal` crosses or
    /// touches itself: two non-adjacent segments meet, two adjacent ones overlap (the curve
    /// folds back), or a point repeats. Consecutive equal points are ignored. A closed
    /// polyline with fewer than three distinct points counts as self-intersecting.
    /// Sort-and-sweep on the segments' x-extent: about O(n log n) for a loop.
    pub fn self_intersects_in_plane(&self, normal: Vec3) -> bool {
        let Some(plane) = Plane2::new(Vec3::ZERO, normal) else {
            return false;
        };
        let mut p: Vec<DVec2> = Vec::with_capacity(self.points.len());
        for q in &self.points {
            let q = plane.project(Vec3::from(*q));
            if p.last() != Some(&q) {
                p.push(q);
            }
        }
        if self.closed {
            while p.len() > 1 && p.first() == p.last() {
                p.pop();
            }
            if p.len() < 3 {
                return !p.is_empty();
            }
        }
        segments_intersect(&p, self.closed)
    }

    /// The closed polyline with the small loops it makes when projected onto the plane
    /// orthogonal to `normal` cut out: at each crossing, the points between the two crossing
    /// segments go on the side with fewer of them, and the polyline goes straight across
    /// (through faces, for a loop on a mesh). `None` when it is not closed, or the result
    /// keeps less than `keep` of the perimeter or fewer than three points.
    pub fn untangled(&self, normal: Vec3, keep: f32) -> Option<Polyline> {
        let plane = Plane2::new(Vec3::ZERO, normal)?;
        if !self.closed {
            return None;
        }
        let mut idx: Vec<usize> = (0..self.points.len()).collect();
        for _ in 0..self.points.len() {
            // The projected points, consecutive equal ones once.
            let mut kept: Vec<usize> = Vec::with_capacity(idx.len());
            let mut p: Vec<DVec2> = Vec::with_capacity(idx.len());
            for &i in &idx {
                let q = plane.project(Vec3::from(self.points[i]));
                if p.last() != Some(&q) {
                    p.push(q);
                    kept.push(i);
                }
            }
            while p.len() > 1 && p.first() == p.last() {
                p.pop();
                kept.pop();
            }
            if p.len() < 3 {
                return None;
            }
            let Some((a, b)) = first_crossing(&p, true) else {
                idx = kept;
                break;
            };
            // Points a+1..=b lie between the crossing segments, the others around.
            let inside = b - a;
            kept = if inside <= p.len() - inside {
                kept[..=a].iter().chain(&kept[b + 1..]).copied().collect()
            } else {
                kept[a + 1..=b].to_vec()
            };
            idx = kept;
        }
        let out = Polyline {
            points: idx.iter().map(|&i| self.points[i]).collect(),
            closed: true,
            sites: if self.sites.len() == self.points.len() {
                idx.iter().map(|&i| self.sites[i]).collect()
            } else {
                Vec::new()
            },
        };
        (out.len() >= 3 && out.perimeter() >= keep * self.perimeter() && !out.self_intersects_in_plane(normal))
            .then_some(out)
    }

    /// `count` points evenly spaced by arc length along the polyline, starting at its first
    /// point (and, for an open polyline, ending at its last). The result has no sites.
    /// `count = 0`, or an empty polyline, gives an empty polyline; zero length gives the
    /// first point only.
    pub fn resample(&self, count: usize) -> Polyline {
        let n = self.points.len();
        if count == 0 || n == 0 {
            return Polyline::new(Vec::new(), self.closed);
        }
        let cumulative: Vec<f64> = std::iter::once(0.0)
            .chain(self.segments().scan(0.0f64, |acc, (a, b)| {
                *acc += f64::from(a.distance(b));
                Some(*acc)
            }))
            .collect();
        let total = cumulative.last().copied().unwrap_or(0.0);
        if total.is_nan() || total <= 0.0 {
            return Polyline::new(vec![self.points[0]], self.closed);
        }
        let step = if self.closed || count == 1 { total / count as f64 } else { total / (count - 1) as f64 };
        let mut out = Vec::with_capacity(count);
        let mut seg = 0;
        for k in 0..count {
            let s = (k as f64 * step).min(total);
            while seg + 2 < cumulative.len() && cumulative[seg + 1] < s {
                seg += 1;
            }
            let (a, b) = (self.point(seg % n), self.point((seg + 1) % n));
            let len = cumulative[seg + 1] - cumulative[seg];
            let t = if len > 0.0 { ((s - cumulative[seg]) / len).clamp(0.0, 1.0) } else { 0.0 };
            out.push(a.lerp(b, t as f32).to_array());
        }
        if !self.closed && count > 1 {
            out[count - 1] = self.points[n - 1];
        }
        Polyline::new(out, self.closed)
    }

    /// Reverses the direction of travel (points and sites).
    pub fn reverse(&mut self) {
        self.points.reverse();
        self.sites.reverse();
    }
}

/// Among the closed polylines of `loops` that encircle the axis (`axis_point`, `axis_dir`),
/// the index of the one closest to `axis_point` (smallest [`Polyline::distance_to`]); `None`
/// if none encircles it.
///
/// # Examples
/// ```
/// use glam::Vec3;
/// use junctura::loops::{pick_encircling, Polyline};
/// let square = |c: f32, r: f32| Polyline::new(
///     vec![[c + r, r, 0.], [c - r, r, 0.], [c - r, -r, 0.], [c + r, -r, 0.]], true);
/// let loops = [square(0.0, 3.0), square(5.0, 1.0), square(0.0, 1.0)];
/// assert_eq!(pick_encircling(&loops, Vec3::ZERO, Vec3::Z), Some(2));
/// assert_eq!(pick_encircling(&loops, Vec3::new(5.0, 0.0, 0.0), Vec3::Z), Some(1));
/// assert_eq!(pick_encircling(&loops, Vec3::new(9.0, 0.0, 0.0), Vec3::Z), None);
/// ```
pub fn pick_encircling(loops: &[Polyline], axis_point: Vec3, axis_dir: Vec3) -> Option<usize> {
    loops
        .iter()
        .enumerate()
        .filter(|(_, l)| l.encircles(axis_point, axis_dir))
        .map(|(i, l)| (i, l.distance_to(axis_point)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i)
}

/// Distance from `p` to the segment `a`–`b`.
pub(crate) fn point_segment_distance(p: Vec3, a: Vec3, b: Vec3) -> f32 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 { ((p - a).dot(ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
    p.distance(a + ab * t)
}

/// Orthonormal 2D coordinates in the plane through `origin` orthogonal to a direction, f64.
struct Plane2 {
    origin: DVec3,
    u: DVec3,
    v: DVec3,
}

impl Plane2 {
    fn new(origin: Vec3, normal: Vec3) -> Option<Self> {
        let n = normal.as_dvec3().normalize_or_zero();
        if n == DVec3::ZERO || !origin.is_finite() {
            return None;
        }
        let (u, v) = n.any_orthonormal_pair();
        Some(Plane2 { origin: origin.as_dvec3(), u, v })
    }
    fn project(&self, p: Vec3) -> DVec2 {
        let d = p.as_dvec3() - self.origin;
        DVec2::new(d.dot(self.u), d.dot(self.v))
    }
}

fn orient(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    (b - a).perp_dot(c - a)
}

/// `c`, known collinear with `a`–`b`, lies within the segment's bounding box.
fn within(a: DVec2, b: DVec2, c: DVec2) -> bool {
    c.x >= a.x.min(b.x) && c.x <= a.x.max(b.x) && c.y >= a.y.min(b.y) && c.y <= a.y.max(b.y)
}

/// Closed segments `a`–`b` and `c`–`d` meet (touching included).
fn segments_meet(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> bool {
    let (o1, o2) = (orient(a, b, c), orient(a, b, d));
    let (o3, o4) = (orient(c, d, a), orient(c, d, b));
    if ((o1 > 0.0 && o2 < 0.0) || (o1 < 0.0 && o2 > 0.0)) && ((o3 > 0.0 && o4 < 0.0) || (o3 < 0.0 && o4 > 0.0)) {
        return true;
    }
    (o1 == 0.0 && within(a, b, c))
        || (o2 == 0.0 && within(a, b, d))
        || (o3 == 0.0 && within(c, d, a))
        || (o4 == 0.0 && within(c, d, b))
}

/// Self-intersection of the 2D polyline `p` (no consecutive duplicates).
fn segments_intersect(p: &[DVec2], closed: bool) -> bool {
    first_crossing(p, closed).is_some()
}

/// The first two segments (by the sweep's order) that cross or touch, `(i, j)` with `i < j`
/// (segment k joins points k and k + 1); a fold back at point k + 1 is `(k, k + 1)`.
fn first_crossing(p: &[DVec2], closed: bool) -> Option<(usize, usize)> {
    let n = p.len();
    let m = if closed { n } else { n.saturating_sub(1) };
    if m < 2 {
        return None;
    }
    let seg = |i: usize| (p[i], p[(i + 1) % n]);
    // Adjacent segments share one endpoint; they intersect further only if they fold back.
    for i in 0..m {
        if !closed && i + 1 == m {
            break;
        }
        let (a, b) = seg(i);
        let c = seg((i + 1) % m).1;
        if orient(a, b, c) == 0.0 && (b - a).dot(c - b) < 0.0 {
            return Some((i, (i + 1) % m).min_max());
        }
    }
    let adjacent = |i: usize, j: usize| j == i + 1 || (closed && i == 0 && j == m - 1);
    let mut order: Vec<(f64, f64, u32)> = (0..m)
        .map(|i| {
            let (a, b) = seg(i);
            (a.x.min(b.x), a.x.max(b.x), i as u32)
        })
        .collect();
    order.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
    for (k, &(_, xmax, i)) in order.iter().enumerate() {
        let (a, b) = seg(i as usize);
        let (ylo, yhi) = (a.y.min(b.y), a.y.max(b.y));
        for &(xmin_j, _, j) in &order[k + 1..] {
            if xmin_j > xmax {
                break;
            }
            let (lo, hi) = (i.min(j) as usize, i.max(j) as usize);
            if adjacent(lo, hi) {
                continue;
            }
            let (c, d) = seg(j as usize);
            if c.y.max(d.y) < ylo || c.y.min(d.y) > yhi {
                continue;
            }
            if segments_meet(a, b, c, d) {
                return Some((lo, hi));
            }
        }
    }
    None
}

/// `(min, max)` of a pair.
trait MinMax {
    fn min_max(self) -> Self;
}

impl MinMax for (usize, usize) {
    fn min_max(self) -> Self {
        (self.0.min(self.1), self.0.max(self.1))
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]
mod tests {
    use super::*;

    fn circle(n: usize, r: f32, center: Vec3) -> Polyline {
        let pts = (0..n)
            .map(|i| {
                let a = std::f32::consts::TAU * i as f32 / n as f32;
                (center + Vec3::new(r * a.cos(), r * a.sin(), 0.0)).to_array()
            })
            .collect();
        Polyline::new(pts, true)
    }

    #[test]
    fn measures_of_a_square() {
        let sq = Polyline::new(vec![[0., 0., 0.], [2., 0., 0.], [2., 2., 0.], [0., 2., 0.]], true);
        assert_eq!(sq.perimeter(), 8.0);
        assert!((sq.centroid() - Vec3::new(1.0, 1.0, 0.0)).length() < 1e-6);
        assert!((sq.vector_area() - Vec3::new(0.0, 0.0, 4.0)).length() < 1e-6);
        assert!((sq.plane_normal() - Vec3::Z).length() < 1e-6);
        let open = Polyline::new(sq.points.clone(), false);
        assert_eq!(open.perimeter(), 6.0);
        assert_eq!(open.vector_area(), Vec3::ZERO);
        assert!((sq.distance_to(Vec3::new(1.0, 1.0, 0.0)) - 1.0).abs() < 1e-6);
        // Length-weighted, not point-weighted: extra points on one side do not move it.
        let dense = Polyline::new(
            vec![[0., 0., 0.], [0.5, 0., 0.], [1., 0., 0.], [1.5, 0., 0.], [2., 0., 0.], [2., 2., 0.], [0., 2., 0.]],
            true,
        );
        assert!((dense.centroid() - Vec3::new(1.0, 1.0, 0.0)).length() < 1e-6);
    }

    #[test]
    fn circle_radius_and_winding() {
        let c = Vec3::new(1.0, -2.0, 0.5);
        let l = circle(200, 3.0, c);
        assert!((l.mean_radius(c) - 3.0).abs() < 1e-3, "{}", l.mean_radius(c));
        assert_eq!(l.winding_number(c, Vec3::Z), 1);
        assert_eq!(l.winding_number(c, -Vec3::Z), -1);
        assert_eq!(l.winding_number(c + Vec3::new(3.5, 0.0, 0.0), Vec3::Z), 0);
        // A tilted axis still sees the loop around it.
        assert!(l.encircles(c + Vec3::Z * 10.0, Vec3::new(0.2, 0.1, 1.0)));
        // A loop travelled twice winds twice and does not "encircle".
        let mut twice = l.clone();
        twice.points.extend(l.points.clone());
        assert_eq!(twice.winding_number(c, Vec3::Z), 2);
        assert!(!twice.encircles(c, Vec3::Z));
        assert!(!Polyline::new(l.points.clone(), false).encircles(c, Vec3::Z));
    }

    #[test]
    fn self_intersection_cases() {
        // Figure eight (lemniscate of Gerono): crosses itself at the origin.
        let eight = Polyline::new(
            (0..100)
                .map(|i| {
                    let t = std::f32::consts::TAU * (i as f32 + 0.5) / 100.0;
                    [t.sin(), t.sin() * t.cos(), 0.0]
                })
                .collect(),
            true,
        );
        assert!(eight.self_intersects());
        assert!(!circle(100, 1.0, Vec3::ZERO).self_intersects());
        assert!(!circle(2000, 1.0, Vec3::ZERO).self_intersects_in_plane(Vec3::Z));
        // A non-convex but simple star.
        let star = Polyline::new(
            (0..10)
                .map(|i| {
                    let a = std::f32::consts::TAU * i as f32 / 10.0;
                    let r = if i % 2 == 0 { 2.0 } else { 0.7 };
                    [r * a.cos(), r * a.sin(), 0.0]
                })
                .collect(),
            true,
        );
        assert!(!star.self_intersects());
        // Touching: a point visited twice.
        let touch = Polyline::new(
            vec![[0., 0., 0.], [1., 1., 0.], [2., 0., 0.], [1., -1., 0.], [0., 0., 0.], [-1., 1., 0.], [-1., -1., 0.]],
            true,
        );
        assert!(touch.self_intersects());
        // Folding back along itself.
        let spike = Polyline::new(vec![[0., 0., 0.], [2., 0., 0.], [1., 0., 0.], [1., 1., 0.]], false);
        assert!(spike.self_intersects_in_plane(Vec3::Z));
        // Consecutive duplicates are not a self-intersection.
        let dup = Polyline::new(vec![[0., 0., 0.], [1., 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.]], true);
        assert!(!dup.self_intersects());
        // An open zig-zag that does not cross, and one that does.
        let zig = Polyline::new(vec![[0., 0., 0.], [1., 1., 0.], [2., 0., 0.], [3., 1., 0.]], false);
        assert!(!zig.self_intersects_in_plane(Vec3::Z));
        let cross = Polyline::new(vec![[0., 0., 0.], [2., 2., 0.], [2., 0., 0.], [0., 2., 0.]], false);
        assert!(cross.self_intersects_in_plane(Vec3::Z));
    }

    #[test]
    fn resampling_keeps_the_shape() {
        let sq = Polyline::new(vec![[0., 0., 0.], [2., 0., 0.], [2., 2., 0.], [0., 2., 0.]], true);
        let r = sq.resample(16);
        assert_eq!(r.len(), 16);
        assert!((r.perimeter() - 8.0).abs() < 1e-5, "{}", r.perimeter());
        for w in 0..16 {
            let d = r.point(w).distance(r.point((w + 1) % 16));
            assert!((d - 0.5).abs() < 1e-5, "spacing {d}");
        }
        let open = Polyline::new(vec![[0., 0., 0.], [3., 0., 0.], [3., 1., 0.]], false);
        let r = open.resample(5);
        assert_eq!(r.points, vec![[0., 0., 0.], [1., 0., 0.], [2., 0., 0.], [3., 0., 0.], [3., 1., 0.]]);
        assert!(open.resample(0).is_empty());
    }
}
