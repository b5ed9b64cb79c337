//! Outward, consistent face orientation: faces turned to agree with their neighbours across
//! every edge two faces share (a mesh exported with some faces reversed, a soup welded
//! back), then every component whose signed volume is negative turned inside out.

use super::topology::EdgeInfo;
use glam::DVec3;
use std::collections::VecDeque;

/// Turns faces so that the two faces on every edge they alone share traverse it in
/// opposite directions, spreading from the lowest face of each patch (breadth first), each
/// patch keeping the orientation most of its faces have; a non-orientable patch keeps the
/// first orientation each face gets. Returns how many faces were turned and the mesh's edge
/// counts ([`topology::edge_info`](super::topology::edge_info)'s, which turning faces does
/// not change), both from one pass over the edges when no face needs turning.
pub(crate) fn orient_consistently(triangles: &mut [[u32; 3]], degenerate: &[bool]) -> (usize, EdgeInfo) {
    let mut info = EdgeInfo::default();
    let mut any_same = false;
    super::topology::edge_runs(
        triangles,
        degenerate,
        |upper, _, forward| (upper, forward),
        |e| e.0,
        |_, run| {
            info.edges += 1;
            match run {
                [_] => info.boundary += 1,
                [x, y] => any_same |= x.1 == y.1,
                _ => info.non_manifold += 1,
            }
        },
    );
    // Every edge two faces share is traversed both ways: the spread would turn no face.
    if !any_same {
        return (0, info);
    }
    // The other face of every face's edges shared by exactly two faces, and whether the two
    // go the same way along it (then one of them must turn): at most one per edge, so three
    // per face, in a flat array (with their count) rather than a list per face.
    let mut neighbours: Vec<([(u32, bool); 3], u8)> = vec![([(0, false); 3], 0); triangles.len()];
    let mut link = |f: u32, g: u32, same: bool| {
        let (slots, count) = &mut neighbours[f as usize];
        slots[*count as usize] = (g, same);
        *count += 1;
    };
    super::topology::edge_runs(
        triangles,
        degenerate,
        |upper, face, forward| (upper, face, forward),
        |e| e.0,
        |_, run| {
            if let [x, y] = run {
                let same = x.2 == y.2;
                link(x.1, y.1, same);
                link(y.1, x.1, same);
            }
        },
    );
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
            let (slots, count) = &neighbours[f as usize];
            for &(g, same) in &slots[..*count as usize] {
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
    (turned, info)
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

    /// [`orient_consistently`] as first written, a list of neighbours per face: the oracle of
    /// the flat three-slot array.
    fn orient_consistently_simple(triangles: &mut [[u32; 3]], degenerate: &[bool]) -> usize {
        let mut edges: Vec<(u32, u32, u32, bool)> = Vec::new();
        for (f, t) in triangles.iter().enumerate() {
            if !degenerate[f] {
                for k in 0..3 {
                    let (a, b) = (t[k], t[(k + 1) % 3]);
                    edges.push((a.min(b), a.max(b), f as u32, a < b));
                }
            }
        }
        edges.sort_unstable();
        let mut neighbours: Vec<Vec<(u32, bool)>> = vec![Vec::new(); triangles.len()];
        let mut i = 0;
        while i < edges.len() {
            let mut j = i + 1;
            while j < edges.len() && edges[j].0 == edges[i].0 && edges[j].1 == edges[i].1 {
                j += 1;
            }
            if j - i == 2 {
                let (x, y) = (edges[i], edges[i + 1]);
                neighbours[x.2 as usize].push((y.2, x.3 == y.3));
                neighbours[y.2 as usize].push((x.2, x.3 == y.3));
            }
            i = j;
        }
        let (mut flip, mut seen) = (vec![false; triangles.len()], vec![false; triangles.len()]);
        for start in 0..triangles.len() {
            if seen[start] || degenerate[start] {
                continue;
            }
            seen[start] = true;
            let mut queue = VecDeque::from([start as u32]);
            let mut patch = Vec::new();
            while let Some(f) = queue.pop_front() {
                patch.push(f);
                for &(g, same) in &neighbours[f as usize] {
                    if !seen[g as usize] {
                        seen[g as usize] = true;
                        flip[g as usize] = flip[f as usize] ^ same;
                        queue.push_back(g);
                    }
                }
            }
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

    /// The same faces turned as the simple version, on a figure with a pseudo-random fifth
    /// of its faces reversed, a non-manifold fin and a degenerate face added.
    #[test]
    fn flat_neighbour_slots_turn_the_faces_the_lists_turn() {
        let (v, mut t) = crate::shapes::Figure::humanoid(0.3, 0.0).mesh(0.08);
        let mut rng = crate::junction::Rng::new(3);
        for f in t.iter_mut() {
            if rng.next_f32() < 0.2 {
                f.swap(0, 1);
            }
        }
        let (a, b) = (t[5][0], t[5][1]);
        t.push([a, b, t[900][2]]);
        t.push([a, a, b]);
        let degenerate: Vec<bool> = t.iter().map(|f| f[0] == f[1] || f[1] == f[2] || f[0] == f[2]).collect();
        let (mut fast, mut simple) = (t.clone(), t);
        let (turned, info) = orient_consistently(&mut fast, &degenerate);
        assert_eq!(info, crate::mesh::topology::edge_info(&fast, &degenerate));
        assert_eq!(turned, orient_consistently_simple(&mut simple, &degenerate));
        assert!(turned > 100, "{turned} faces turned");
        assert_eq!(fast, simple);
        let _ = v;
    }

    #[test]
    fn faces_turned_against_their_neighbours_are_turned_back() {
        let (v, mut t) = crate::shapes::icosphere(1.0, 1, [0.0; 3]);
        let original = t.clone();
        for k in [0, 7, 8, 30] {
            t[k].swap(0, 1);
        }
        let degenerate = vec![false; t.len()];
        assert_eq!(orient_consistently(&mut t, &degenerate).0, 4);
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
