//! Mesh connectivity: connected components, edge classification, one-ring adjacency (CSR).

use super::grouped::grouped;

/// One more than the largest vertex index of `triangles` (0 for none).
pub(crate) fn vertex_bound(triangles: &[[u32; 3]]) -> usize {
    triangles.iter().flatten().max().map_or(0, |&m| m as usize + 1)
}

/// Counts of edge kinds over the non-degenerate faces.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct EdgeInfo {
    /// Distinct undirected edges.
    pub edges: usize,
    /// Edges with one incident face.
    pub boundary: usize,
    /// Edges with three or more incident faces.
    pub non_manifold: usize,
}

/// One-ring vertex neighbours in compressed-sparse-row form.
#[derive(Debug, Clone, Default)]
pub struct VertexAdjacency {
    offsets: Vec<u32>,
    neighbors: Vec<u32>,
}

impl VertexAdjacency {
    /// Builds the adjacency of `n` vertices from the non-degenerate `triangles`.
    pub fn from_triangles(n: usize, triangles: &[[u32; 3]], degenerate: &[bool]) -> Self {
        let (start, mut neighbors) = grouped(n, |push| {
            for (f, t) in triangles.iter().enumerate() {
                if degenerate[f] {
                    continue;
                }
                for k in 0..3 {
                    let (a, b) = (t[k], t[(k + 1) % 3]);
                    push(a, b);
                    push(b, a);
                }
            }
        });
        // Every neighbour once (both faces of an edge name it), in place.
        let mut offsets = vec![0u32; n + 1];
        let mut kept = 0usize;
        for v in 0..n {
            let mut last = None;
            for i in start[v] as usize..start[v + 1] as usize {
                let b = neighbors[i];
                if last != Some(b) {
                    neighbors[kept] = b;
                    kept += 1;
                    last = Some(b);
                }
            }
            offsets[v + 1] = kept as u32;
        }
        neighbors.truncate(kept);
        neighbors.shrink_to_fit();
        VertexAdjacency { offsets, neighbors }
    }

    /// Neighbours of vertex `i`, sorted ascending.
    #[inline]
    pub fn neighbors(&self, i: usize) -> &[u32] {
        &self.neighbors[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }

    /// Where the neighbours of vertex `i` sit in the flat list of every vertex's neighbours
    /// (vertex by vertex): per-edge values stored in that order (such as
    /// [`super::TriMesh::edge_lengths`]) are read at this range.
    #[inline]
    pub fn edge_range(&self, i: usize) -> std::ops::Range<usize> {
        self.offsets[i] as usize..self.offsets[i + 1] as usize
    }

    /// Number of vertices.
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// `true` when there are no vertices.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let p = parent[x as usize];
        parent[x as usize] = parent[p as usize];
        x = p;
    }
    x
}

/// Connected components of the vertices through non-degenerate faces. Returns the
/// component id of every vertex (dense, in order of first vertex) and their count.
pub(crate) fn components(n: usize, triangles: &[[u32; 3]], degenerate: &[bool]) -> (Vec<u32>, usize) {
    let mut parent: Vec<u32> = (0..n as u32).collect();
    for (f, t) in triangles.iter().enumerate() {
        if degenerate[f] {
            continue;
        }
        for k in 1..3 {
            let a = find(&mut parent, t[0]);
            let b = find(&mut parent, t[k]);
            if a != b {
                parent[a.max(b) as usize] = a.min(b);
            }
        }
    }
    let mut id = vec![u32::MAX; n];
    let mut out = vec![0u32; n];
    let mut count = 0u32;
    for (i, slot) in out.iter_mut().enumerate() {
        let r = find(&mut parent, i as u32) as usize;
        if id[r] == u32::MAX {
            id[r] = count;
            count += 1;
        }
        *slot = id[r];
    }
    (out, count as usize)
}

/// Classifies the undirected edges of the non-degenerate faces (the oracle of the counts
/// [`super::orientation::orient_consistently`] makes on its pass over the edges).
#[cfg(test)]
pub(crate) fn edge_info(triangles: &[[u32; 3]], degenerate: &[bool]) -> EdgeInfo {
    let mut info = EdgeInfo::default();
    for_each_edge(triangles, degenerate, |_, faces| {
        info.edges += 1;
        match faces {
            1 => info.boundary += 1,
            2 => {}
            _ => info.non_manifold += 1,
        }
    });
    info
}

/// A `BinaryHeap` entry (distance, vertex) popped nearest first, ties to the lower index:
/// the queue of the edge-path searches (`junction::dijkstra`, `loops::crease_loop`).
#[derive(Debug, PartialEq)]
pub(crate) struct NearestFirst(pub(crate) f32, pub(crate) u32);

impl Eq for NearestFirst {}

impl Ord for NearestFirst {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        o.0.total_cmp(&self.0).then_with(|| o.1.cmp(&self.1))
    }
}

impl PartialOrd for NearestFirst {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}

/// Every undirected edge of the non-degenerate faces once, by ascending (lower, upper)
/// vertex: `visit(lower, faces)` with the number of faces on it.
fn for_each_edge(triangles: &[[u32; 3]], degenerate: &[bool], mut visit: impl FnMut(u32, usize)) {
    edge_runs(triangles, degenerate, |upper, _, _| upper, |&upper| upper, |lower, run| visit(lower, run.len()));
}

/// Every undirected edge of the non-degenerate faces once, by ascending (lower, upper)
/// vertex: `visit(lower, run)` with one item per face on it, `item(upper, face, forward)`
/// (`forward`: the face runs from the lower vertex to the upper), ascending. `upper_of`
/// gives an item's upper vertex back. The directed edges are grouped by their lower vertex
/// ([`grouped`]): the order of sorting (lower, item) pairs, in linear time.
pub(crate) fn edge_runs<T: Ord + Copy + Default + Send>(
    triangles: &[[u32; 3]],
    degenerate: &[bool],
    item: impl Fn(u32, u32, bool) -> T,
    upper_of: impl Fn(&T) -> u32,
    mut visit: impl FnMut(u32, &[T]),
) {
    let n = vertex_bound(triangles);
    let (start, items) = grouped(n, |push| {
        for (f, t) in triangles.iter().enumerate() {
            if degenerate[f] {
                continue;
            }
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                push(a.min(b), item(a.max(b), f as u32, a < b));
            }
        }
    });
    for v in 0..n {
        let e = &items[start[v] as usize..start[v + 1] as usize];
        let mut i = 0;
        while i < e.len() {
            let mut j = i + 1;
            while j < e.len() && upper_of(&e[j]) == upper_of(&e[i]) {
                j += 1;
            }
            visit(v as u32, &e[i..j]);
            i = j;
        }
    }
}

/// Per component (`component_per_vertex`, `components` of them), whether it is closed:
/// every edge of its non-degenerate faces has exactly two faces.
pub(crate) fn closed_components(
    triangles: &[[u32; 3]],
    degenerate: &[bool],
    component_per_vertex: &[u32],
    components: usize,
) -> Vec<bool> {
    let mut closed = vec![true; components];
    for_each_edge(triangles, degenerate, |lower, faces| {
        if faces != 2 {
            closed[component_per_vertex[lower as usize] as usize] = false;
        }
    });
    closed
}
