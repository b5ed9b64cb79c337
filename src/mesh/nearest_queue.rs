//! The queue of the shape radius's interpolation (`sdf::subset::interpolate`, a Dijkstra
//! from every sample over the whole mesh): (distance, vertex) entries popped nearest first,
//! ties to the lower vertex, the order of a `BinaryHeap` of
//! [`NearestFirst`](super::NearestFirst), on a radix heap (the `radix-heap` crate). On the
//! 4M-vertex shape it takes that search from 2.85 to 2.12 s; the bounded searches of the
//! extraction (a few thousand vertices each) keep the binary heap, which allocates less per
//! search (the teddy's re-extraction was 5-14 % slower on this queue).
//!
//! A radix heap is a monotone queue: nothing nearer than the last entry popped may be
//! pushed. A search over non-negative edge lengths pushes nothing nearer, but it may push
//! an entry at the same distance and a lower vertex (a length that rounding lost); those
//! wait in a small binary heap that is emptied first, as the binary heap would pop them
//! next. Pushing is constant time; popping moves an entry through at most as many buckets
//! as the bits in which its key differs from the last popped one, and the buckets are
//! contiguous, where a binary heap misses the cache over the whole wavefront. Each entry's
//! key is its distance mapped to an order-preserving integer, then its vertex, so equal
//! distances pop by vertex as in the binary heap.

use radix_heap::RadixHeapMap;
use std::cmp::Reverse;

/// See the module docs.
#[derive(Default)]
pub(crate) struct NearestQueue {
    heap: RadixHeapMap<Reverse<u64>, ()>,
    /// Keys below the radix heap's top, popped before it.
    below: std::collections::BinaryHeap<Reverse<u64>>,
}

/// The order of `f32::total_cmp` as unsigned integers.
fn ordered(d: f32) -> u32 {
    let b = d.to_bits();
    if b >> 31 == 1 { !b } else { b | 0x8000_0000 }
}

fn unordered(k: u32) -> f32 {
    f32::from_bits(if k >> 31 == 1 { k & 0x7fff_ffff } else { !k })
}

impl NearestQueue {
    pub(crate) fn new() -> Self {
        NearestQueue::default()
    }

    /// Adds `v` at distance `d`.
    pub(crate) fn push(&mut self, d: f32, v: u32) {
        let key = (u64::from(ordered(d)) << 32) | u64::from(v);
        match self.heap.top() {
            Some(Reverse(top)) if key < top => self.below.push(Reverse(key)),
            _ => self.heap.push(Reverse(key), ()),
        }
    }

    /// The nearest entry, removed: (distance, vertex).
    pub(crate) fn pop(&mut self) -> Option<(f32, u32)> {
        let key = match self.below.pop() {
            Some(Reverse(key)) => key,
            None => self.heap.pop()?.0.0,
        };
        Some((unordered((key >> 32) as u32), key as u32))
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]
mod tests {
    use super::*;
    use crate::mesh::NearestFirst;
    use std::collections::BinaryHeap;

    /// The order of the binary heap, entry for entry, over a Dijkstra-like sequence of
    /// pushes (each at least the last popped distance, many ties), also with negative and
    /// zero distances pushed before the first pop.
    #[test]
    fn pops_in_the_binary_heaps_order() {
        let mut rng = crate::junction::Rng::new(3);
        let (mut radix, mut binary) = (NearestQueue::new(), BinaryHeap::new());
        for (d, v) in [(-1.5f32, 7u32), (0.0, 3), (-0.0, 2), (0.0, 1), (2.5, 9)] {
            radix.push(d, v);
            binary.push(NearestFirst(d, v));
        }
        let mut popped = 0;
        while let Some(NearestFirst(d, v)) = binary.pop() {
            assert_eq!(radix.pop().map(|(a, b)| (a.to_bits(), b)), Some((d.to_bits(), v)));
            popped += 1;
            if popped < 3000 {
                for _ in 0..1 + (rng.next_f32() * 2.0) as usize {
                    // Quantised lengths: many equal distances.
                    let nd = d.max(0.0) + (rng.next_f32() * 8.0).floor() * 0.125;
                    let w = (rng.next_f32() * 1000.0) as u32;
                    radix.push(nd, w);
                    binary.push(NearestFirst(nd, w));
                }
            }
        }
        assert!(popped > 1000, "{popped}");
        assert_eq!(radix.pop(), None);
    }

    /// Distances map to integers in `total_cmp`'s order and back.
    #[test]
    fn distance_keys_keep_their_order_and_bits() {
        let xs = [f32::NEG_INFINITY, -3.0, -1e-30, -0.0, 0.0, 1e-38, 1.0, 7.5e30, f32::INFINITY];
        for w in xs.windows(2) {
            assert!(ordered(w[0]) < ordered(w[1]), "{w:?}");
        }
        for x in xs {
            assert_eq!(unordered(ordered(x)).to_bits(), x.to_bits());
        }
    }
}
