//! Outward, consistent face orientation: faces turned to agree with their neighbours across
//! every edge two faces share (a mesh exported with some faces reversed, a soup welded
//! back), then every component whose signed volume is negative turned inside out.

use glam::DVec3;
use std::collections::VecDeque;

/// Turns faces so that the two faces on every edge they alone share traverse it in
/// opposite directions, spreading from the lowest face of each patch (breadth first), each
/// patch keeping the orientation most of its faces have; a non-orientable patch keeps the
/// first orientation each face gets. Returns how many faces were turned.
pub(crate) fn orient_consistently(triangles: &mut [[u32; 3]], degenerate: &[bool]) -> usize {
    // Directed edges (min, max, face, forward) of the non-degenerate faces, sorted.
    let mut edges: Vec<(u32, u32, u32, bool)> = Vec::with_capacity(3 * triangles.len());
    for (f, t) in triangles.iter().enumerate() {
        if degenerate[f] {
            continue;
        }
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edges.push((a.min(b), a.max(b), f as u32, a < b));
        }
    }
    edges.sort_unstable();
    // The other face of every face's edges shared by exactly two faces, and whether the two
    // go the same way along it (then one of them must turn).
    let mut neighbours: Vec<Vec<(u32, bool)>> = vec![Vec::new(); triangles.len()];
    let mut i = 0;
    while i < edges.len() {
        let mut j = i + 1;
        while j < edges.len() && edges[j].0 == edges[i].0 && edges[j].1 == edges[i].1 {
            j += 1;
        }
        if j - i == 2 {
            let (x, y) = (edges[i], edges[i + 1]);
            let same = x.3 == y.3;
            neighbours[x.2 as usize].push((y.2, same));
            neighbours[y.2 as usize].push((x.2, same));
        }
        i = j;
    }
    let mut flip = vec![false; triangles.len()];
    let mut seen = vec![false; triangles.len()];
    let mut queue = VecDeque::new();
    for start in 0..triangles.len() {
        if seen[start] || degenerate[start] {
            continue;
        }
        seen[start] = true;
        queue.push_back(start as u32);
        let mut patch = Vec::new();
        while let Some(f) = queue.pop_front() {
            patch.push(f);
            for &(g, same) in &neighbours[f as usize] {
                if !seen[g as usize] {
                    seen[g as usize] = true;
                    // Agree with f: turn g when they go the same way (after f's own turn).
                    flip[g as usize] = flip[f as usize] ^ same;
                    queue.push_back(g);
                }
            }
        }
        // The patch keeps the orientation most of its faces have.
        if 2 * patch.iter().filter(|&&f| flip[f as usize]).count() > patch.len() {
            for f in patch {
                flip[f as usize] = !flip[f as usize];
            }
        }
    }
    let mut turned = 0;
    for (t, &fl) in triangles.iter_mut().zip(&flip) {
        if fl {
            t.swap(1, 2);
            turned += 1;
        }
    }
    turned
}

/// Turns inside out every component whose signed volume (about its own centroid, so an
/// open component does not depend on where the origin is) is negative by more than rounding
/// (a flat or open piece whose volume is about zero keeps its orientation). Returns how many.
pub(crate) fn orient_outward(
    v: &[[f32; 3]],
    t: &mut [[u32; 3]],
    degenerate: &[bool],
    component_per_vertex: &[u32],
    components: usize,
) -> usize {
    let mut centroid = vec![DVec3::ZERO; components];
    let mut count = vec![0usize; components];
    let mut lo = vec![DVec3::splat(f64::INFINITY); components];
    let mut hi = vec![DVec3::splat(f64::NEG_INFINITY); components];
    for (i, p) in v.iter().enumerate() {
        let c = component_per_vertex[i] as usize;
        let q = DVec3::from(p.map(f64::from));
        centroid[c] += q;
        count[c] += 1;
        lo[c] = lo[c].min(q);
        hi[c] = hi[c].max(q);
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
        let p = |i: u32| DVec3::from(v[i as usize].map(f64::from)) - o;
        volume[c] += p(tri[0]).dot(p(tri[1]).cross(p(tri[2]))) / 6.0;
    }
    // Rounding of f32 coordinates over a box of diagonal d moves a volume by far less than
    // 1e-9 d³; a solid has far more.
    let flip: Vec<bool> = (0..components).map(|c| volume[c] < -1e-9 * (hi[c] - lo[c]).length().powi(3)).collect();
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

    #[test]
    fn faces_turned_against_their_neighbours_are_turned_back() {
        let (v, mut t) = crate::shapes::icosphere(1.0, 1, [0.0; 3]);
        let original = t.clone();
        for k in [0, 7, 8, 30] {
            t[k].swap(0, 1);
        }
        let degenerate = vec![false; t.len()];
        assert_eq!(orient_consistently(&mut t, &degenerate), 4);
        // The same faces as the original, each the same way round (up to rotation).
        let key = |f: &[u32; 3]| {
            let k = (0..3).min_by_key(|&i| f[i]).unwrap_or(0);
            [f[k], f[(k + 1) % 3], f[(k + 2) % 3]]
        };
        assert_eq!(t.iter().map(key).collect::<Vec<_>>(), original.iter().map(key).collect::<Vec<_>>());
        let comp = vec![0u32; v.len()];
        assert_eq!(orient_outward(&v, &mut t, &degenerate, &comp, 1), 0);
    }

    #[test]
    fn a_lone_triangle_is_never_turned() {
        for shift in [0.0f32, 1e3, -7.5] {
            let v = [[0.1 + shift, 0.2, 0.3], [1.7, -0.4 + shift, 0.9], [0.3, 2.2, -1.1 + shift]];
            for t0 in [[0u32, 1, 2], [0, 2, 1]] {
                let mut t = [t0];
                assert_eq!(orient_outward(&v, &mut t, &[false], &[0, 0, 0], 1), 0);
                assert_eq!(t, [t0]);
            }
        }
    }
}
