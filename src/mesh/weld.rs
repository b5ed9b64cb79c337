//! Coincident vertices: the copies an exporter writes where it splits a mesh along UV seams
//! and hard edges (a triangle soup at worst), found so that the stages that walk the
//! surface see it whole.
//!
//! Vertices closer than a distance are joined (single linkage: a chain of close vertices is
//! one group); each group is represented by its lowest-index vertex. A grid of cells of
//! that distance, sorted by cell, gives the candidate pairs: a vertex's partners lie in the
//! 3×3×3 cells around its own, which are nine runs of the sorted order (one per x and y
//! offset). The runs move forward with the vertex along the sorted order, so each block of
//! it sweeps them with a cursor per run (a binary search at the block's start only): linear
//! time. Runs in parallel (rayon), block by block.

use glam::DVec3;
use rayon::prelude::*;

/// Bits per axis of a cell key (2^21 cells: far more than a diagonal over
/// [`super::prepare::WELD_DISTANCE_REL`] needs).
const AXIS_BITS: u32 = 21;

/// Vertices of the sorted order per block swept on one thread.
const SWEEP_BLOCK: usize = 16_384;

fn key(c: [u64; 3]) -> u64 {
    (c[0] << (2 * AXIS_BITS)) | (c[1] << AXIS_BITS) | c[2]
}

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let p = parent[x as usize];
        parent[x as usize] = parent[p as usize];
        x = p;
    }
    x
}

/// For every vertex, the group it belongs to (groups numbered densely in the order of
/// their first vertex), and the number of groups, when some vertices lie within
/// `distance` of another; `None` when every vertex stands alone (or `distance` is not
/// positive).
pub(crate) fn coincident_groups(vertices: &[[f32; 3]], distance: f32) -> Option<(Vec<u32>, usize)> {
    if !(distance > 0.0 && distance.is_finite()) || vertices.len() < 2 {
        return None;
    }
    let p = |i: usize| DVec3::from(vertices[i].map(f64::from));
    let lo = vertices.iter().fold(DVec3::splat(f64::INFINITY), |lo, q| lo.min(DVec3::from(q.map(f64::from))));
    let cell = f64::from(distance);
    let limit = (1u64 << AXIS_BITS) - 1;
    let cell_of = |i: usize| {
        let c = ((p(i) - lo) / cell).floor();
        [c.x, c.y, c.z].map(|x| (x.max(0.0) as u64).min(limit))
    };
    let mut keyed: Vec<(u64, u32)> = (0..vertices.len()).into_par_iter().map(|i| (key(cell_of(i)), i as u32)).collect();
    keyed.par_sort_unstable();
    let d2 = cell * cell;
    // Pairs (i, j), j < i, closer than the distance. The nine runs of a vertex's neighbour
    // cells move forward as the vertex does along the sorted order: each block of the order
    // sweeps them with one cursor per run, found by binary search at the block's start only.
    let rows: Vec<(i64, i64)> = (-1i64..=1).flat_map(|dx| (-1i64..=1).map(move |dy| (dx, dy))).collect();
    let run = |c: [u64; 3], (dx, dy): (i64, i64)| {
        let (x, y) = (c[0] as i64 + dx, c[1] as i64 + dy);
        (x >= 0 && y >= 0 && x <= limit as i64 && y <= limit as i64).then(|| {
            let (z0, z1) = (c[2].saturating_sub(1), (c[2] + 1).min(limit));
            (key([x as u64, y as u64, z0]), key([x as u64, y as u64, z1]))
        })
    };
    let unkey = |k: u64| [k >> (2 * AXIS_BITS), (k >> AXIS_BITS) & limit, k & limit];
    let blocks: Vec<usize> = (0..keyed.len()).step_by(SWEEP_BLOCK).collect();
    let pairs: Vec<(u32, u32)> = blocks
        .into_par_iter()
        .flat_map_iter(|start| {
            let end = (start + SWEEP_BLOCK).min(keyed.len());
            let first = unkey(keyed[start].0);
            let mut cursor: Vec<usize> =
                rows.iter().map(|&r| run(first, r).map_or(0, |(k0, _)| keyed.partition_point(|e| e.0 < k0))).collect();
            let mut found = Vec::new();
            for &(k, i) in &keyed[start..end] {
                let c = unkey(k);
                let pi = p(i as usize);
                for (&r, at) in rows.iter().zip(cursor.iter_mut()) {
                    let Some((k0, k1)) = run(c, r) else { continue };
                    while *at < keyed.len() && keyed[*at].0 < k0 {
                        *at += 1;
                    }
                    for &(kj, j) in &keyed[*at..] {
                        if kj > k1 {
                            break;
                        }
                        if j < i && p(j as usize).distance_squared(pi) <= d2 {
                            found.push((i, j));
                        }
                    }
                }
            }
            found
        })
        .collect();
    if pairs.is_empty() {
        return None;
    }
    let mut parent: Vec<u32> = (0..vertices.len() as u32).collect();
    for (i, j) in pairs {
        let (a, b) = (find(&mut parent, i), find(&mut parent, j));
        if a != b {
            parent[a.max(b) as usize] = a.min(b);
        }
    }
    // The root of every group is its lowest index, so groups are numbered in order.
    let mut group = vec![0u32; vertices.len()];
    let mut count = 0u32;
    for i in 0..vertices.len() {
        let r = find(&mut parent, i as u32) as usize;
        group[i] = if r == i {
            count += 1;
            count - 1
        } else {
            group[r]
        };
    }
    Some((group, count as usize))
}

#[cfg(test)]
#[allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]
mod tests {
    use super::*;

    #[test]
    fn copies_within_the_distance_join_across_cell_borders() {
        // 0 and 2 coincide, 1 and 3 are 0.4 apart across a cell border, 4 is alone, 5 chains to 3.
        let v =
            [[0.0, 0.0, 0.0], [0.99, 0.0, 0.0], [0.0, 0.0, 0.0], [1.03, 0.0, 0.0], [5.0, 5.0, 5.0], [1.07, 0.0, 0.0]];
        let (g, n) = coincident_groups(&v, 0.05).unwrap();
        assert_eq!(g, vec![0, 1, 0, 1, 2, 1]);
        assert_eq!(n, 3);
        assert!(coincident_groups(&v[..2], 0.05).is_none());
        assert!(coincident_groups(&v, 0.0).is_none());
    }

    /// Over many blocks of the sweep: the same groups as joining every pair found by looking
    /// each vertex's nine runs up by binary search (the sweep's oracle).
    #[test]
    fn the_sweep_finds_what_binary_searches_find() {
        let n = 5 * SWEEP_BLOCK + 123;
        let mut h = 0x2545_F491_4F6C_DD1Du64;
        let mut next = || {
            h ^= h << 13;
            h ^= h >> 7;
            h ^= h << 17;
            (h % 40) as f32 * 0.03 + ((h >> 20) % 1000) as f32 * 1e-5
        };
        let v: Vec<[f32; 3]> = (0..n).map(|_| [next(), next(), next()]).collect();
        let d = 0.025f32;
        let (g, count) = coincident_groups(&v, d).unwrap();
        // The oracle: every vertex's candidates by binary search over the sorted cells.
        let lo = v.iter().fold(DVec3::splat(f64::INFINITY), |lo, q| lo.min(DVec3::from(q.map(f64::from))));
        let cell = f64::from(d);
        let limit = (1u64 << AXIS_BITS) - 1;
        let p = |i: usize| DVec3::from(v[i].map(f64::from));
        let cell_of = |i: usize| {
            let c = ((p(i) - lo) / cell).floor();
            [c.x, c.y, c.z].map(|x| (x.max(0.0) as u64).min(limit))
        };
        let mut keyed: Vec<(u64, u32)> = (0..n).map(|i| (key(cell_of(i)), i as u32)).collect();
        keyed.sort_unstable();
        let mut parent: Vec<u32> = (0..n as u32).collect();
        for i in 0..n {
            let c = cell_of(i);
            for dx in -1i64..=1 {
                for dy in -1i64..=1 {
                    let (x, y) = (c[0] as i64 + dx, c[1] as i64 + dy);
                    if x < 0 || y < 0 {
                        continue;
                    }
                    let k0 = key([x as u64, y as u64, c[2].saturating_sub(1)]);
                    let k1 = key([x as u64, y as u64, c[2] + 1]);
                    let (a, b) = (keyed.partition_point(|e| e.0 < k0), keyed.partition_point(|e| e.0 <= k1));
                    for &(_, j) in &keyed[a..b] {
                        if (j as usize) < i && p(j as usize).distance_squared(p(i)) <= cell * cell {
                            let (ri, rj) = (find(&mut parent, i as u32), find(&mut parent, j));
                            if ri != rj {
                                parent[ri.max(rj) as usize] = ri.min(rj);
                            }
                        }
                    }
                }
            }
        }
        let roots: Vec<u32> = (0..n as u32).map(|i| find(&mut parent, i)).collect();
        let mut distinct = roots.clone();
        distinct.sort_unstable();
        distinct.dedup();
        assert_eq!(count, distinct.len());
        assert!(count < n && count > n / 10, "{count} groups of {n}: too few pairs to test");
        // One group per oracle component, and back.
        let (mut group_of_root, mut root_of_group) = (vec![u32::MAX; n], vec![u32::MAX; count]);
        for i in 0..n {
            let (r, k) = (roots[i] as usize, g[i] as usize);
            assert!(group_of_root[r] == u32::MAX || group_of_root[r] == g[i], "vertex {i}");
            assert!(root_of_group[k] == u32::MAX || root_of_group[k] == roots[i], "vertex {i}");
            group_of_root[r] = g[i];
            root_of_group[k] = roots[i];
        }
    }

    proptest::proptest! {
        /// The grid finds exactly the pairs a comparison of every pair finds.
        #[test]
        fn grid_pairs_are_all_pairs(points in proptest::collection::vec((0u8..12, 0u8..12, 0u8..12), 2..60)) {
            let v: Vec<[f32; 3]> = points.iter().map(|&(x, y, z)| [f32::from(x) * 0.07, f32::from(y) * 0.07, f32::from(z) * 0.07]).collect();
            let d = 0.1f32;
            let mut parent: Vec<u32> = (0..v.len() as u32).collect();
            for i in 0..v.len() {
                for j in 0..i {
                    let (a, b) = (DVec3::from(v[i].map(f64::from)), DVec3::from(v[j].map(f64::from)));
                    if a.distance_squared(b) <= f64::from(d) * f64::from(d) {
                        let (ri, rj) = (find(&mut parent, i as u32), find(&mut parent, j as u32));
                        if ri != rj { parent[ri.max(rj) as usize] = ri.min(rj); }
                    }
                }
            }
            let roots: Vec<u32> = (0..v.len() as u32).map(|i| find(&mut parent, i)).collect();
            match coincident_groups(&v, d) {
                None => proptest::prop_assert!(roots.iter().enumerate().all(|(i, &r)| r as usize == i)),
                Some((g, _)) => for i in 0..v.len() { for j in 0..v.len() {
                    proptest::prop_assert_eq!(g[i] == g[j], roots[i] == roots[j]);
                }},
            }
        }
    }
}
