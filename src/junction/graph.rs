//! Mesh-graph helpers shared by the extraction methods: vertex areas, bounded Dijkstra,
//! connected parts of vertex subsets, k-means++, quantiles, a seeded generator.

use crate::mesh::{NearestFirst, TriMesh};
use glam::Vec3;
use std::collections::BinaryHeap;

/// Barycentric vertex areas (a third of every incident face's area).
pub fn vertex_areas(mesh: &TriMesh) -> Vec<f32> {
    let mut a = vec![0.0f32; mesh.vertex_count()];
    for (f, t) in mesh.triangles().iter().enumerate() {
        if mesh.is_degenerate(f) {
            continue;
        }
        let area = crate::mesh::face_cross(mesh.vertices(), *t).length() / 6.0;
        for &i in t {
            a[i as usize] += area;
        }
    }
    a
}

/// Edge-path distances from `sources` (each with a start distance) over the mesh graph,
/// restricted to vertices where `allowed` is true (all when `None`), up to `max_dist`.
/// Returns `(vertex, distance)` for every vertex reached, in order of distance.
pub fn dijkstra(
    mesh: &TriMesh,
    sources: &[(u32, f32)],
    allowed: Option<&[bool]>,
    max_dist: f32,
    dist: &mut Vec<f32>,
) -> Vec<(u32, f32)> {
    let n = mesh.vertex_count();
    if dist.len() != n {
        *dist = vec![f32::INFINITY; n];
    }
    let mut heap = BinaryHeap::new();
    for &(s, d) in sources {
        if allowed.is_none_or(|a| a[s as usize]) && d < dist[s as usize] {
            dist[s as usize] = d;
            heap.push(NearestFirst(d, s));
        }
    }
    let mut out = Vec::new();
    let (adj, lengths) = (mesh.adjacency(), mesh.edge_lengths());
    while let Some(NearestFirst(d, v)) = heap.pop() {
        if d > dist[v as usize] {
            continue;
        }
        out.push((v, d));
        let range = adj.edge_range(v as usize);
        for (&w, &len) in adj.neighbors(v as usize).iter().zip(&lengths[range]) {
            if allowed.is_some_and(|a| !a[w as usize]) {
                continue;
            }
            let nd = d + len;
            if nd <= max_dist && nd < dist[w as usize] {
                dist[w as usize] = nd;
                heap.push(NearestFirst(nd, w));
            }
        }
    }
    // Reset the scratch distances for the next call.
    for &(v, _) in &out {
        dist[v as usize] = f32::INFINITY;
    }
    out
}

/// Connected parts (over mesh edges) of the vertices where `member` is true.
pub fn connected_parts(mesh: &TriMesh, member: &[bool]) -> Vec<Vec<u32>> {
    let mut seen = vec![false; member.len()];
    let mut parts = Vec::new();
    let mut stack = Vec::new();
    for s in 0..member.len() {
        if !member[s] || seen[s] {
            continue;
        }
        let mut part = Vec::new();
        seen[s] = true;
        stack.push(s as u32);
        while let Some(v) = stack.pop() {
            part.push(v);
            for &w in mesh.adjacency().neighbors(v as usize) {
                if member[w as usize] && !seen[w as usize] {
                    seen[w as usize] = true;
                    stack.push(w);
                }
            }
        }
        part.sort_unstable();
        parts.push(part);
    }
    parts
}

/// The `q`-quantile (0..=1) of `x` (nearest rank on the sorted values).
pub fn quantile(x: &[f32], q: f32) -> f32 {
    if x.is_empty() {
        return f32::NAN;
    }
    let mut s = x.to_vec();
    let k = (((s.len() - 1) as f32) * q.clamp(0.0, 1.0)).round() as usize;
    let (_, v, _) = s.select_nth_unstable_by(k, f32::total_cmp);
    *v
}

/// A small deterministic generator (SplitMix64), so results never depend on a global seed.
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }
    /// A standard normal deviate (Box–Muller).
    pub fn normal(&mut self) -> f32 {
        let u1 = (self.next_f32()).max(1e-7);
        let u2 = self.next_f32();
        (-2.0 * u1.ln()).sqrt() * (std::f32::consts::TAU * u2).cos()
    }
}

/// K-means++ [Arthur07] on points: seeding by D² sampling, then Lloyd iterations until no
/// label changes (at most 100). Returns a label per point. `k` is clamped to the count.
pub fn kmeans_pp(points: &[Vec3], k: usize, rng: &mut Rng) -> Vec<u32> {
    let n = points.len();
    let k = k.clamp(1, n.max(1));
    if n == 0 {
        return Vec::new();
    }
    let mut centers = vec![points[(rng.next_u64() % n as u64) as usize]];
    let mut d2: Vec<f32> = points.iter().map(|p| p.distance_squared(centers[0])).collect();
    while centers.len() < k {
        let total: f64 = d2.iter().map(|&x| f64::from(x)).sum();
        if total <= 0.0 {
            break;
        }
        let mut target = f64::from(rng.next_f32()) * total;
        let mut pick = n - 1;
        for (i, &x) in d2.iter().enumerate() {
            target -= f64::from(x);
            if target <= 0.0 {
                pick = i;
                break;
            }
        }
        centers.push(points[pick]);
        for (i, p) in points.iter().enumerate() {
            d2[i] = d2[i].min(p.distance_squared(points[pick]));
        }
    }
    let mut labels = vec![u32::MAX; n];
    for _ in 0..100 {
        let mut changed = false;
        for (i, p) in points.iter().enumerate() {
            let best = (0..centers.len())
                .min_by(|&a, &b| p.distance_squared(centers[a]).total_cmp(&p.distance_squared(centers[b])))
                .unwrap_or(0) as u32;
            if labels[i] != best {
                labels[i] = best;
                changed = true;
            }
        }
        if !changed {
            break;
        }
        let mut sum = vec![Vec3::ZERO; centers.len()];
        let mut cnt = vec![0u32; centers.len()];
        for (i, p) in points.iter().enumerate() {
            sum[labels[i] as usize] += *p;
            cnt[labels[i] as usize] += 1;
        }
        for c in 0..centers.len() {
            if cnt[c] > 0 {
                centers[c] = sum[c] / cnt[c] as f32;
            }
        }
    }
    labels
}

#[cfg(test)]
#[allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]
mod tests {
    use super::*;

    /// [`dijkstra`] as first written, each edge's length computed from the positions where
    /// it is relaxed: the oracle of the one reading [`TriMesh::edge_lengths`].
    fn dijkstra_simple(
        mesh: &TriMesh,
        sources: &[(u32, f32)],
        allowed: Option<&[bool]>,
        max_dist: f32,
    ) -> Vec<(u32, f32)> {
        let mut dist = vec![f32::INFINITY; mesh.vertex_count()];
        let mut heap = BinaryHeap::new();
        for &(s, d) in sources {
            if allowed.is_none_or(|a| a[s as usize]) && d < dist[s as usize] {
                dist[s as usize] = d;
                heap.push(NearestFirst(d, s));
            }
        }
        let mut out = Vec::new();
        while let Some(NearestFirst(d, v)) = heap.pop() {
            if d > dist[v as usize] {
                continue;
            }
            out.push((v, d));
            let p = mesh.position(v as usize);
            for &w in mesh.adjacency().neighbors(v as usize) {
                if allowed.is_some_and(|a| !a[w as usize]) {
                    continue;
                }
                let nd = d + (mesh.position(w as usize) - p).length();
                if nd <= max_dist && nd < dist[w as usize] {
                    dist[w as usize] = nd;
                    heap.push(NearestFirst(nd, w));
                }
            }
        }
        out
    }

    /// Same vertices, same order, same distance bits as the simple search, with and without
    /// a mask, bounded and not, with a scratch reused across calls; also on a scaled copy
    /// (its edge lengths are its own).
    #[test]
    fn dijkstra_on_stored_edge_lengths_matches_the_simple_search() {
        let (v, t) = crate::shapes::Figure::humanoid(0.3, 0.9).mesh(0.06);
        let mesh = TriMesh::new(v, t).unwrap();
        let n = mesh.vertex_count() as u32;
        let mask: Vec<bool> = (0..n).map(|i| i % 7 != 3).collect();
        let mut scratch = Vec::new();
        for m in [mesh.clone(), mesh.scaled(0.25)] {
            for (k, &reach) in [0.05f32, 0.3, f32::INFINITY].iter().enumerate() {
                let sources = [(k as u32 * 97 % n, 0.0), (n / 2, 0.01)];
                for allowed in [None, Some(&mask[..])] {
                    let fast = dijkstra(&m, &sources, allowed, reach, &mut scratch);
                    let simple = dijkstra_simple(&m, &sources, allowed, reach);
                    assert!(fast.len() > 3);
                    assert_eq!(fast.len(), simple.len());
                    for (a, b) in fast.iter().zip(&simple) {
                        assert_eq!((a.0, a.1.to_bits()), (b.0, b.1.to_bits()));
                    }
                }
            }
        }
    }

    #[test]
    fn kmeans_separates_two_blobs_and_quantile_is_nearest_rank() {
        let mut rng = Rng::new(7);
        let pts: Vec<Vec3> =
            (0..200).map(|i| Vec3::new(if i < 100 { 0.0 } else { 10.0 }, rng.normal(), rng.normal())).collect();
        let l = kmeans_pp(&pts, 2, &mut Rng::new(1));
        assert!(l[..100].iter().all(|&x| x == l[0]) && l[100..].iter().all(|&x| x == l[100]) && l[0] != l[100]);
        assert_eq!(quantile(&[5.0, 1.0, 3.0], 0.5), 3.0);
        assert_eq!(quantile(&[5.0, 1.0, 3.0, 4.0, 2.0], 1.0), 5.0);
    }
}
