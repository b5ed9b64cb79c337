//! Vertices where two or more fans of faces touch (a pinch: two sheets sharing only a
//! point, as marching cubes and welding can leave them) are split into one vertex per fan,
//! so that every vertex has one ring of faces around it and a walk over the surface (a
//! slice, a loop) never jumps from one sheet to the other there.

/// Splits the pinched vertices of `triangles` (faces with three distinct corners, over `n`
/// vertices): returns the new triangles and, per vertex of the result, the vertex it copies
/// (the first `n` are the old ones, in order), or `None` when no vertex is pinched. Faces are
/// in one fan when they share an edge at the vertex.
pub(crate) fn split_pinched_vertices(n: usize, triangles: &[[u32; 3]]) -> Option<(Vec<[u32; 3]>, Vec<u32>)> {
    // Incident (face, corner) per vertex, in CSR form.
    let mut offsets = vec![0u32; n + 1];
    for t in triangles {
        for &v in t {
            offsets[v as usize + 1] += 1;
        }
    }
    for i in 0..n {
        offsets[i + 1] += offsets[i];
    }
    let mut fill = offsets.clone();
    let mut corners = vec![(0u32, 0u8); offsets[n] as usize];
    for (f, t) in triangles.iter().enumerate() {
        for (k, &v) in t.iter().enumerate() {
            corners[fill[v as usize] as usize] = (f as u32, k as u8);
            fill[v as usize] += 1;
        }
    }
    let mut out: Option<Vec<[u32; 3]>> = None;
    let mut copies: Vec<u32> = Vec::new();
    let mut parent: Vec<usize> = Vec::new();
    let mut by_other: Vec<(u32, usize)> = Vec::new();
    for v in 0..n {
        let inc = &corners[offsets[v] as usize..offsets[v + 1] as usize];
        if inc.len() < 2 {
            continue;
        }
        // Union the faces around v that share one of its edges.
        parent.clear();
        parent.extend(0..inc.len());
        by_other.clear();
        for (i, &(f, k)) in inc.iter().enumerate() {
            let t = triangles[f as usize];
            by_other.push((t[(k as usize + 1) % 3], i));
            by_other.push((t[(k as usize + 2) % 3], i));
        }
        by_other.sort_unstable();
        fn find(p: &mut [usize], mut x: usize) -> usize {
            while p[x] != x {
                p[x] = p[p[x]];
                x = p[x];
            }
            x
        }
        for w in by_other.windows(2) {
            if w[0].0 == w[1].0 {
                let (a, b) = (find(&mut parent, w[0].1), find(&mut parent, w[1].1));
                if a != b {
                    parent[a.max(b)] = a.min(b);
                }
            }
        }
        // The fan of the first face keeps v; every other fan gets a copy.
        let root0 = find(&mut parent, 0);
        let mut fan_vertex: Vec<(usize, u32)> = Vec::new();
        for (i, &(f, k)) in inc.iter().enumerate() {
            let r = find(&mut parent, i);
            if r == root0 {
                continue;
            }
            let id = match fan_vertex.iter().find(|e| e.0 == r) {
                Some(e) => e.1,
                None => {
                    let id = (n + copies.len()) as u32;
                    copies.push(v as u32);
                    fan_vertex.push((r, id));
                    id
                }
            };
            out.get_or_insert_with(|| triangles.to_vec())[f as usize][k as usize] = id;
        }
    }
    let tris = out?;
    let source = (0..n as u32).chain(copies).collect();
    Some((tris, source))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_fans_touching_at_a_vertex_are_split_and_one_fan_is_left_alone() {
        // Two triangles sharing only vertex 0 (a bow tie), and a fan of two around 5.
        let t = [[0, 1, 2], [0, 3, 4], [5, 6, 7], [5, 7, 8]];
        let (tris, source) = split_pinched_vertices(9, &t).unwrap_or_default();
        assert_eq!(tris, vec![[0, 1, 2], [9, 3, 4], [5, 6, 7], [5, 7, 8]]);
        assert_eq!(source, vec![0, 1, 2, 3, 4, 5, 6, 7, 8, 0]);
        assert!(split_pinched_vertices(9, &t[2..]).is_none());
    }
}
