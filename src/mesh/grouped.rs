//! Items grouped by vertex: a counting sort by the vertex, then a sort within each group.
//!
//! The mesh's edge passes (`topology`, `orientation`) used to sort every (vertex, item)
//! pair of the mesh at once (6-12 million on a 1M-vertex mesh, most of the time of
//! [`super::TriMesh::new`] there). Grouping by the vertex first and sorting the few items of
//! each vertex gives the same order (ascending vertex, then ascending item) in linear time.

use rayon::prelude::*;

/// Vertices per block of groups sorted on one thread.
const BLOCK: usize = 4096;

/// The items `emit` pushes for `n` vertices, as (vertex, item) pairs, grouped by vertex:
/// vertex v's items, ascending, are `items[start[v]..start[v + 1]]`. `emit` is called
/// twice (to count, then to place) and must push the same pairs both times. Returns
/// `(start, items)`; the order is that of sorting the pairs themselves.
pub(crate) fn grouped<T, E>(n: usize, emit: E) -> (Vec<u32>, Vec<T>)
where
    T: Ord + Copy + Default + Send,
    E: Fn(&mut dyn FnMut(u32, T)),
{
    let mut start = vec![0u32; n + 1];
    emit(&mut |v, _| start[v as usize + 1] += 1);
    for v in 0..n {
        start[v + 1] += start[v];
    }
    let mut at: Vec<u32> = start[..n].to_vec();
    let mut items = vec![T::default(); start[n] as usize];
    emit(&mut |v, x| {
        let slot = &mut at[v as usize];
        items[*slot as usize] = x;
        *slot += 1;
    });
    // Blocks of BLOCK vertices' groups, each sorted on one thread.
    let mut blocks: Vec<(&[u32], &mut [T])> = Vec::with_capacity(n / BLOCK + 1);
    let mut rest: &mut [T] = &mut items;
    for b in (0..n).step_by(BLOCK) {
        let e = (b + BLOCK).min(n);
        let (head, tail) = rest.split_at_mut((start[e] - start[b]) as usize);
        blocks.push((&start[b..=e], head));
        rest = tail;
    }
    blocks.into_par_iter().for_each(|(bounds, block)| {
        let base = bounds[0];
        for w in bounds.windows(2) {
            block[(w[0] - base) as usize..(w[1] - base) as usize].sort_unstable();
        }
    });
    (start, items)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]
mod tests {
    use super::*;

    /// The same order as sorting the pairs, on pairs with repeats, empty groups and more
    /// than one block.
    #[test]
    fn groups_are_the_sorted_pairs() {
        let n = 3 * BLOCK + 17;
        let pairs: Vec<(u32, (u32, bool))> = (0..40_000u64)
            .map(|i| {
                let h = i.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 20;
                ((h % (n as u64 / 2)) as u32 * 2, ((h >> 12) as u32 % 50, h % 3 == 0))
            })
            .collect();
        let (start, items) = grouped(n, |push| {
            for &(v, x) in &pairs {
                push(v, x);
            }
        });
        let mut sorted = pairs.clone();
        sorted.sort_unstable();
        assert_eq!(items, sorted.iter().map(|p| p.1).collect::<Vec<_>>());
        for v in 0..n {
            let count = sorted.iter().filter(|p| p.0 as usize == v).count();
            assert_eq!((start[v + 1] - start[v]) as usize, count, "vertex {v}");
        }
        assert_eq!(start[n] as usize, pairs.len());
    }
}
