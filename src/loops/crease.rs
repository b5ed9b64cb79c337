//! Handle loops that follow a crease: the cheapest closed path along mesh edges that winds
//! once around a cut's axis, through a band of vertices about the cut's plane.
//!
//! People cut a limb off where the surface folds inward (the valley under a teddy's head, the
//! crease of a hip), and such a valley is rarely planar. Starting from a planar loop (centre
//! c, unit normal n, loop radius r), [`crease_loop`] keeps the vertices within
//! [`CreaseParams::half_width`]·r of the plane and within [`CreaseParams::reach`] times the
//! loop's farthest point from the axis (the band, flooded from the loop's own vertices), and
//! finds the cheapest cycle around the axis in it, an edge costing
//! `length · exp(gain · H·r)` with H the mean curvature at its ends (clamped to ±3 in units
//! of 1/r): concave edges (H < 0) are cheap, a plain tube (H·r ≈ ½) costs a little more
//! than its length, convex ridges much more. So the loop stays short and slides into the
//! nearest valley.
//!
//! The cycle is a shortest path in the band's two-sheeted cover: an edge that crosses the
//! half-plane θ = ±π (θ the angle about the axis) moves to the other sheet, and a path from
//! a vertex on sheet 0 to its copy on sheet 1 winds once around the axis. It is searched
//! from [`CreaseParams::sources`] vertices spread along the seam; the cheapest one is kept.

use super::{Polyline, Site};
use crate::mesh::{NearestFirst, TriMesh};
use glam::Vec3;
use std::collections::BinaryHeap;
use std::f32::consts::{PI, TAU};

/// The band and the edge cost of [`crease_loop`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CreaseParams {
    /// Half the band's width along the normal, in loop radii.
    pub half_width: f32,
    /// The band's radial extent, as a multiple of the loop's farthest point from its centre.
    pub reach: f32,
    /// How much the mean curvature changes an edge's cost (`exp(gain · H·r)`).
    pub gain: f32,
    /// Seam vertices to search from (spread over the seam).
    pub sources: usize,
}

impl Default for CreaseParams {
    fn default() -> Self {
        CreaseParams { half_width: 1.0, reach: 1.6, gain: 3.0, sources: 12 }
    }
}

/// The band keeps out of this fraction of the loop's nearest distance from the axis.
const AXIS_CLEARANCE: f32 = 0.3;

/// An angle difference wrapped into (−π, π].
fn wrap(x: f32) -> f32 {
    let x = x.rem_euclid(TAU);
    if x > PI { x - TAU } else { x }
}

/// The crease-following loop near the planar loop `ring` (a slice of `mesh`, with its
/// sites) whose unit normal is `normal` and mean radius `radius`; `mean_curvature` per
/// vertex (1 / length). `None` when the band holds no cycle around the axis or the cycle
/// repeats a vertex or does not encircle the axis once (seen along it). The result's sites are its vertices.
pub fn crease_loop(
    mesh: &TriMesh,
    mean_curvature: &[f32],
    ring: &Polyline,
    normal: Vec3,
    radius: f32,
    params: &CreaseParams,
) -> Option<Polyline> {
    let center = ring.centroid();
    let (half, n) = (params.half_width * radius, normal);
    let radial = |p: Vec3| {
        let d = p - center;
        (d - n * d.dot(n)).length()
    };
    let (near, far) = ring.points.iter().fold((f32::INFINITY, 0.0f32), |(lo, hi), &p| {
        let r = radial(Vec3::from(p));
        (lo.min(r), hi.max(r))
    });
    // Vertices close to the axis (a cap, a tip) would let the path cut across it.
    let (core, reach) = (AXIS_CLEARANCE * near, params.reach * far);
    let inside = |v: u32| {
        let p = mesh.position(v as usize);
        let r = radial(p);
        (p - center).dot(n).abs() <= half && r <= reach && r >= core
    };
    // The band: flooded from the loop's vertices.
    let adj = mesh.adjacency();
    // Band index of every mesh vertex (NONE outside).
    const NONE: u32 = u32::MAX;
    let mut local = vec![NONE; mesh.vertex_count()];
    let mut verts: Vec<u32> = Vec::new();
    for site in &ring.sites {
        let ends = match *site {
            Site::Vertex(v) => [v, v],
            Site::Edge { a, b, .. } => [a, b],
        };
        for v in ends {
            if local[v as usize] == NONE && inside(v) {
                local[v as usize] = verts.len() as u32;
                verts.push(v);
            }
        }
    }
    let mut k = 0;
    while k < verts.len() {
        let v = verts[k];
        k += 1;
        for &j in adj.neighbors(v as usize) {
            if local[j as usize] == NONE && inside(j) {
                local[j as usize] = verts.len() as u32;
                verts.push(j);
            }
        }
    }
    let m = verts.len();
    if m < 3 {
        return None;
    }
    let (u, w) = crate::sdf::orthonormal_basis(n);
    let theta: Vec<f32> = verts
        .iter()
        .map(|&v| {
            let d = mesh.position(v as usize) - center;
            d.dot(w).atan2(d.dot(u))
        })
        .collect();
    // Neighbours in the band with the sheet change of the edge (+1 crossing θ = π upward), in
    // one flat list (band vertex i's at link_start[i]..link_start[i + 1]).
    let mut link_start: Vec<u32> = Vec::with_capacity(m + 1);
    let mut link: Vec<(u32, i8, f32)> = Vec::new();
    for i in 0..m {
        link_start.push(link.len() as u32);
        let pi_ = mesh.position(verts[i] as usize);
        let hi = mean_curvature[verts[i] as usize];
        link.extend(adj.neighbors(verts[i] as usize).iter().filter_map(|j| {
            let lj = local[*j as usize];
            if lj == NONE {
                return None;
            }
            let lj = lj as usize;
            let turn = theta[i] + wrap(theta[lj] - theta[i]);
            let sheet = if turn > PI {
                1
            } else if turn <= -PI {
                -1
            } else {
                0
            };
            let hr = (0.5 * (hi + mean_curvature[*j as usize]) * radius).clamp(-3.0, 3.0);
            let cost = pi_.distance(mesh.position(*j as usize)) * (params.gain * hr).exp();
            Some((lj as u32, sheet, cost))
        }));
    }
    link_start.push(link.len() as u32);
    let links = |i: usize| &link[link_start[i] as usize..link_start[i + 1] as usize];
    let sources: Vec<u32> = (0..m as u32).filter(|&i| links(i as usize).iter().any(|l| l.1 == 1)).collect();
    if sources.is_empty() {
        return None;
    }
    let step = sources.len().div_ceil(params.sources.max(1));
    let mut best: Option<(f32, Vec<u32>)> = None;
    let mut dist = vec![f32::INFINITY; 2 * m];
    let mut prev = vec![u32::MAX; 2 * m];
    for &s in sources.iter().step_by(step) {
        dist.fill(f32::INFINITY);
        prev.fill(u32::MAX);
        let target = s as usize + m;
        let mut heap = BinaryHeap::new();
        dist[s as usize] = 0.0;
        heap.push(NearestFirst(0.0, s));
        while let Some(NearestFirst(d, x)) = heap.pop() {
            let x = x as usize;
            if d > dist[x] {
                continue;
            }
            if x == target || best.as_ref().is_some_and(|b| d >= b.0) {
                break;
            }
            let (i, sheet) = (x % m, (x / m) as i8);
            for &(j, change, cost) in links(i) {
                let to = sheet + change;
                if !(0..=1).contains(&to) {
                    continue;
                }
                let y = j as usize + to as usize * m;
                let nd = d + cost;
                if nd < dist[y] {
                    dist[y] = nd;
                    prev[y] = x as u32;
                    heap.push(NearestFirst(nd, y as u32));
                }
            }
        }
        if dist[target].is_finite() && best.as_ref().is_none_or(|b| dist[target] < b.0) {
            let mut path = Vec::new();
            let mut x = target;
            while x != s as usize {
                path.push(verts[x % m]);
                x = prev[x] as usize;
            }
            path.reverse();
            best = Some((dist[target], path));
        }
    }
    let (_, path) = best?;
    let mut seen = path.clone();
    seen.sort_unstable();
    if path.len() < 3 || seen.windows(2).any(|p| p[0] == p[1]) {
        return None;
    }
    let found = Polyline {
        points: path.iter().map(|&v| mesh.position(v as usize).to_array()).collect(),
        closed: true,
        sites: path.into_iter().map(Site::Vertex).collect(),
    };
    found.encircles(center, n).then_some(found)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]
mod tests {
    use super::*;
    use crate::loops::AxisScanner;

    /// A tube with a waist: a planar ring cut 0.4 off the waist slides into it; a ring
    /// whose band does not reach the waist stays in its band, off the convex cap.
    #[test]
    fn loop_slides_into_the_nearest_valley() {
        // A surface of revolution about z, radius 1 - 0.3 exp(-(z/0.3)^2): a waist at z = 0.
        let (rings, per) = (120u32, 48u32);
        let mut v = Vec::new();
        for i in 0..=rings {
            let z = -2.0 + 4.0 * i as f32 / rings as f32;
            let r = 1.0 - 0.3 * (-(z / 0.3).powi(2)).exp();
            for k in 0..per {
                let a = TAU * (k as f32 + 0.5 * (i % 2) as f32) / per as f32;
                v.push([r * a.cos(), r * a.sin(), z]);
            }
        }
        let mut t = Vec::new();
        for i in 0..rings {
            for k in 0..per {
                let (a, b) = (i * per + k, i * per + (k + 1) % per);
                t.push([a, b, b + per]);
                t.push([a, b + per, a + per]);
            }
        }
        let (bottom, top, last) = (v.len() as u32, v.len() as u32 + 1, rings * per);
        v.push([0.0, 0.0, -2.0]);
        v.push([0.0, 0.0, 2.0]);
        for k in 0..per {
            t.push([bottom, (k + 1) % per, k]);
            t.push([top, last + k, last + (k + 1) % per]);
        }
        let mesh = TriMesh::new(v, t).unwrap();
        let h = crate::baselines::mean_curvature(&mesh);
        for at in [0.4f32, 1.5] {
            let scanner = AxisScanner::new(&mesh, Vec3::new(0.0, 0.0, at), Vec3::Z, 1.5, 0.1).unwrap();
            let ring = scanner.ring_at(0.0).unwrap();
            let r = ring.mean_radius(ring.centroid());
            let snapped = crease_loop(&mesh, &h, &ring, Vec3::Z, r, &CreaseParams::default()).unwrap();
            assert_eq!(snapped.winding_number(Vec3::ZERO, Vec3::Z).abs(), 1);
            let z: Vec<f32> = snapped.points.iter().map(|p| p[2]).collect();
            let mean = z.iter().sum::<f32>() / z.len() as f32;
            if at < 1.0 {
                assert!(mean.abs() < 0.1, "the loop from z = {at} should sit in the waist: mean z {mean}");
            } else {
                assert!(z.iter().all(|&z| (z - at).abs() <= r + 1e-4), "the loop left its band: {z:?}");
                assert!(mean <= at + 0.05, "the loop from z = {at} should not climb toward the convex cap: {mean}");
            }
        }
    }
}
