//! Rays from a well-spread subset of the vertices; the shape radius of the others
//! interpolated along the surface ([`Sample::Sparse`]).
//!
//! The shape radius is smooth along the surface: on a dense mesh, neighbouring vertices
//! cast nearly the same rays. The subset is chosen by an octree over the vertices (one per
//! connected component): a cell of edge h gets one sample, the vertex nearest its centre;
//! a cell is split into eight while h is more than [`SPACING`] times the smallest shape
//! radius sampled in it and the cells around it, so a thin limb gets samples closer
//! together than a thick body, or while those radii differ by more than [`VARIATION`] of
//! the smallest (a crease, a junction's fillet: where the field changes fast), down to
//! [`FINEST_SHARE`] of the diagonal, so that a denser copy of a shape casts from about as
//! many vertices. Below [`FINEST_EDGES`] mean edge lengths a cell casts from every vertex.
//! The rest get their value along the surface: each vertex starts from the sample nearest
//! to it along the edges (multi-source Dijkstra), then the values of the
//! vertices between samples are relaxed towards their neighbours' mean with the samples
//! held ([`RELAX_PASSES`] Jacobi passes), which removes the steps between neighbouring
//! samples' regions without crossing a gap between two parts of the surface.
//!
//! Cells are keyed by position, so the subset does not depend on the vertex order.

use crate::mesh::TriMesh;
use glam::Vec3;
use rayon::prelude::*;
use std::collections::HashMap;

/// A cell is split while its edge exceeds this share of the shape radius around it.
pub const SPACING: f32 = 0.5;

/// Cells narrower than this many mean edge lengths are not split: all their vertices cast.
pub const FINEST_EDGES: f32 = 2.0;

/// The narrowest cells: this share of the bounding-box diagonal (1/512, five levels under
/// [`COARSEST`]), or [`FINEST_EDGES`] mean edges where those are wider. Without it the
/// cells at a crease shrink with the edges, and a mesh four times as dense casts from four
/// times as many vertices there.
pub const FINEST_SHARE: f32 = COARSEST / 32.0;

/// The coarsest cells: this share of the bounding-box diagonal.
pub const COARSEST: f32 = 1.0 / 16.0;

/// A cell is split where the radii sampled in it and around it differ by more than this
/// share of the smallest (a crease, a junction's fillet), down to the finest cells.
pub const VARIATION: f32 = 0.3;

/// The deepest level: its cells cast from every vertex whatever their edge (a mesh whose
/// edges are all near zero long never gets cells under two of them).
pub const MAX_LEVELS: u32 = 24;

/// Jacobi passes relaxing the interpolated values between the samples.
pub const RELAX_PASSES: usize = 24;

/// The cell of a vertex at one level: its component and integer coordinates.
type CellKey = (u32, [i32; 3]);

/// The subset's octree, built level by level as the samples' radii come in.
pub(crate) struct Subset<'m> {
    mesh: &'m TriMesh,
    lo: Vec3,
    coarsest: f32,
    finest: f32,
    /// Cells narrower than this are not split ([`FINEST_SHARE`] of the diagonal, or
    /// `finest` when that is wider).
    narrowest: f32,
    /// The vertices of the cells still to split, and the level they are at.
    active: Vec<u32>,
    level: u32,
    /// Samples so far, and whether each vertex is one.
    samples: Vec<u32>,
    is_sample: Vec<bool>,
    /// The current level's cells, grouped by [`Subset::next_samples`] and split by
    /// [`Subset::refine`] (the same active vertices at the same level: grouped once).
    cells: Vec<(CellKey, Vec<u32>)>,
}

impl<'m> Subset<'m> {
    /// The octree's root level over every vertex of `mesh`.
    pub(crate) fn new(mesh: &'m TriMesh) -> Self {
        let n = mesh.vertex_count();
        let (lo, _) = mesh.bbox();
        let coarsest = (COARSEST * mesh.bbox_diagonal()).max(f32::MIN_POSITIVE);
        let finest = FINEST_EDGES * mean_edge_length(mesh);
        let narrowest = (FINEST_SHARE * mesh.bbox_diagonal()).max(finest);
        Subset {
            mesh,
            lo,
            coarsest,
            finest,
            narrowest,
            active: (0..n as u32).collect(),
            level: 0,
            samples: Vec::new(),
            is_sample: vec![false; n],
            cells: Vec::new(),
        }
    }

    /// Every vertex that is a sample.
    pub(crate) fn samples(&self) -> &[u32] {
        &self.samples
    }

    fn edge(&self, level: u32) -> f32 {
        self.coarsest / (1u64 << level.min(62)) as f32
    }

    fn key(&self, v: u32, h: f32) -> CellKey {
        let q = ((self.mesh.position(v as usize) - self.lo) / h).floor();
        (self.mesh.component_per_vertex()[v as usize], [q.x as i32, q.y as i32, q.z as i32])
    }

    /// The active vertices grouped by their cell at the current level: (key, members).
    fn cells(&self) -> Vec<(CellKey, Vec<u32>)> {
        let h = self.edge(self.level);
        let mut keyed: Vec<(CellKey, u32)> = self.active.par_iter().map(|&v| (self.key(v, h), v)).collect();
        keyed.par_sort_unstable();
        let mut out: Vec<(CellKey, Vec<u32>)> = Vec::new();
        for (k, v) in keyed {
            match out.last_mut() {
                Some((last, members)) if *last == k => members.push(v),
                _ => out.push((k, vec![v])),
            }
        }
        out
    }

    /// New samples of the current level: in every cell without one, the vertex nearest the
    /// cell's centre (ties: the smaller position, so the choice does not follow the
    /// numbering); in a cell at the finest edge, every vertex. Returns them (not yet in
    /// [`Subset::samples`]: [`Subset::refine`] adds them).
    pub(crate) fn next_samples(&mut self) -> Vec<u32> {
        let h = self.edge(self.level);
        let all = h < self.finest || self.level >= MAX_LEVELS;
        self.cells = self.cells();
        let cells = &self.cells;
        let mut out: Vec<u32> = cells
            .par_iter()
            .flat_map_iter(|((_, q), members)| {
                let chosen: Vec<u32> = if all {
                    members.iter().copied().filter(|&v| !self.is_sample[v as usize]).collect()
                } else if members.iter().any(|&v| self.is_sample[v as usize]) {
                    Vec::new()
                } else {
                    let centre = self.lo + (Vec3::new(q[0] as f32, q[1] as f32, q[2] as f32) + 0.5) * h;
                    let key = |v: u32| {
                        let p = self.mesh.position(v as usize);
                        (p.distance_squared(centre), p.to_array())
                    };
                    let best = members.iter().copied().min_by(|&a, &b| {
                        let (da, pa) = key(a);
                        let (db, pb) = key(b);
                        da.total_cmp(&db).then_with(|| pa.partial_cmp(&pb).unwrap_or(std::cmp::Ordering::Equal))
                    });
                    best.into_iter().collect()
                };
                chosen
            })
            .collect();
        out.par_sort_unstable();
        out
    }

    /// Adds `new` (with their diameters now in `diameter`, NaN for no valid ray) and goes
    /// one level down: only the cells whose edge is more than [`SPACING`] times the
    /// smallest shape radius among their own and their 26 neighbours' samples, or where
    /// those radii differ by more than [`VARIATION`] of the smallest (a cell with no valid
    /// ray there is split too), stay active. Returns `false` when nothing is left.
    pub(crate) fn refine(&mut self, new: &[u32], diameter: &[f32]) -> bool {
        for &v in new {
            self.is_sample[v as usize] = true;
        }
        self.samples.extend_from_slice(new);
        let h = self.edge(self.level);
        if h < self.narrowest || self.level >= MAX_LEVELS {
            self.active.clear();
            self.cells.clear();
            return false;
        }
        let cells = if self.cells.is_empty() { self.cells() } else { std::mem::take(&mut self.cells) };
        // The smallest and largest radius sampled in each cell (NaN: none valid).
        let radius_of: HashMap<CellKey, (f32, f32)> = cells
            .iter()
            .map(|(k, members)| {
                let r = members
                    .iter()
                    .filter(|&&v| self.is_sample[v as usize])
                    .map(|&v| 0.5 * diameter[v as usize])
                    .filter(|r| !r.is_nan())
                    .fold((f32::NAN, f32::NAN), |(lo, hi), r| (lo.min(r), hi.max(r)));
                (*k, r)
            })
            .collect();
        let split = |(c, q): &CellKey| {
            let (mut lo, mut hi) = (f32::INFINITY, 0.0f32);
            for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        if let Some(&(a, b)) = radius_of.get(&(*c, [q[0] + dx, q[1] + dy, q[2] + dz])) {
                            // A cell whose samples found no exit face is split.
                            if a.is_nan() && dx == 0 && dy == 0 && dz == 0 {
                                return true;
                            }
                            lo = lo.min(a);
                            hi = hi.max(b);
                        }
                    }
                }
            }
            h > SPACING * lo || hi > (1.0 + VARIATION) * lo
        };
        self.active = cells.into_iter().filter(|(k, _)| split(k)).flat_map(|(_, m)| m).collect();
        self.level += 1;
        !self.active.is_empty()
    }
}

/// The mean length of the mesh's edges (each counted once).
pub(crate) fn mean_edge_length(mesh: &TriMesh) -> f32 {
    // Every edge is listed once per direction: the mean over the list is the mean per edge.
    let lengths = mesh.edge_lengths();
    let sum: f64 = lengths.par_iter().map(|&l| f64::from(l)).sum();
    if lengths.is_empty() { 0.0 } else { (sum / lengths.len() as f64) as f32 }
}

/// Fills every non-sample entry of `d` (NaN there, or anything) from the samples along the
/// surface: the value of the nearest valid sample by edge-length distance, then
/// [`RELAX_PASSES`] Jacobi passes towards the neighbours' mean with the samples held.
/// Vertices no valid sample reaches stay NaN (for [`super::compute`]'s filling).
pub(crate) fn interpolate(mesh: &TriMesh, is_sample: &[bool], d: &mut [f32]) {
    let n = mesh.vertex_count();
    let adj = mesh.adjacency();
    let lengths = mesh.edge_lengths();
    let held: Vec<bool> = (0..n).map(|v| is_sample[v] && !d[v].is_nan()).collect();
    let mut dist = vec![f32::INFINITY; n];
    let mut heap = crate::mesh::NearestQueue::new();
    for v in 0..n {
        if held[v] {
            dist[v] = 0.0;
            heap.push(0.0, v as u32);
        } else {
            d[v] = f32::NAN;
        }
    }
    while let Some((dv, v)) = heap.pop() {
        let v = v as usize;
        if dv > dist[v] {
            continue;
        }
        let range = adj.edge_range(v);
        for (&j, &l) in adj.neighbors(v).iter().zip(&lengths[range]) {
            let j = j as usize;
            let dj = dv + l;
            if dj < dist[j] {
                dist[j] = dj;
                d[j] = d[v];
                heap.push(dj, j as u32);
            }
        }
    }
    let mut next = d.to_vec();
    for _ in 0..RELAX_PASSES {
        next.par_iter_mut().enumerate().for_each(|(i, out)| {
            if held[i] || d[i].is_nan() {
                *out = d[i];
                return;
            }
            let (s, c) = adj.neighbors(i).iter().fold((0.0f32, 0u32), |(s, c), &j| {
                let x = d[j as usize];
                if x.is_nan() { (s, c) } else { (s + x, c + 1) }
            });
            *out = if c == 0 { d[i] } else { s / c as f32 };
        });
        d.copy_from_slice(&next);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sdf::{Sample, SdfContext, SdfParams};

    /// A thick body with a thin limb, dense enough for the subset to matter.
    fn dense_limb() -> TriMesh {
        let (v, t) = crate::shapes::body_with_limb(1.0, 0.25, 2.5, 240, 120);
        TriMesh::new(v, t).unwrap()
    }

    fn radius(mesh: &TriMesh, sample: Sample) -> crate::sdf::SdfResult {
        let params = SdfParams { sample, ..SdfParams::default() };
        SdfContext::new(mesh).compute(&params, &crate::progress::Silent).unwrap()
    }

    /// The subset's shape radius against every vertex's own: the same within a few tenths
    /// of a percent at the median, from a fraction of the rays.
    #[test]
    fn sparse_radius_matches_the_full_one() {
        let mesh = dense_limb();
        let all = radius(&mesh, Sample::All);
        let sparse = radius(&mesh, Sample::Sparse);
        assert_eq!(all.sampled_vertices, mesh.vertex_count());
        assert!(
            sparse.sampled_vertices * 3 < mesh.vertex_count(),
            "{} of {}",
            sparse.sampled_vertices,
            mesh.vertex_count()
        );
        assert_eq!(sparse.rays_cast, sparse.sampled_vertices as u64 * 30);
        let mut rel: Vec<f32> =
            all.radius_per_vertex.iter().zip(&sparse.radius_per_vertex).map(|(f, g)| (g - f).abs() / f).collect();
        rel.sort_unstable_by(f32::total_cmp);
        let q = |p: f32| rel[((rel.len() - 1) as f32 * p) as usize];
        assert!(q(0.5) < 0.01 && q(0.95) < 0.05, "median {} p95 {}", q(0.5), q(0.95));
    }

    /// Thin parts keep their samples: every vertex has one within about a cell's diagonal,
    /// and a cell is at most SPACING of the shape radius there (a factor 2 of slack for
    /// the estimate from the cells around).
    #[test]
    fn samples_are_spaced_by_the_shape_radius() {
        let mesh = dense_limb();
        let f = radius(&mesh, Sample::All).radius_per_vertex;
        let mut subset = Subset::new(&mesh);
        let mut d = vec![f32::NAN; mesh.vertex_count()];
        loop {
            let new = subset.next_samples();
            for &v in &new {
                d[v as usize] = 2.0 * f[v as usize];
            }
            if !subset.refine(&new, &d) {
                break;
            }
        }
        let pts: Vec<[f32; 3]> = subset.samples().iter().map(|&v| mesh.vertices()[v as usize]).collect();
        let tree: kiddo::ImmutableKdTree<f32, 3> = kiddo::ImmutableKdTree::new_from_slice(&pts).unwrap();
        for (v, p) in mesh.vertices().iter().enumerate() {
            let nn = tree.query(p).nearest_one::<kiddo::SquaredEuclidean<f32>>().execute();
            let reach = (2.0 * 3f32.sqrt() * SPACING * f[v]).max(3f32.sqrt() * subset.finest);
            assert!(nn.distance.sqrt() <= reach, "vertex {v}: nearest sample {} > {reach}", nn.distance.sqrt());
        }
        // Samples on the limb (radius 0.25, above z 1.3) are closer together than on the
        // body (a unit sphere, below z 0.5): the median distance to the next sample.
        let two = std::num::NonZero::new(2).unwrap();
        let spacing = |keep: &dyn Fn(f32) -> bool| {
            let mut d: Vec<f32> = pts
                .iter()
                .filter(|p| keep(p[2]))
                .map(|p| tree.query(p).nearest_n::<kiddo::SquaredEuclidean<f32>>(two).execute()[1].distance.sqrt())
                .collect();
            d.sort_unstable_by(f32::total_cmp);
            d[d.len() / 2]
        };
        let (limb, body) = (spacing(&|z| z > 1.3), spacing(&|z| z < 0.5));
        assert!(limb < 0.6 * body, "limb {limb} body {body}");
    }

    /// The subset is keyed by position: the same mesh with its vertices renumbered casts
    /// from the same points.
    #[test]
    fn subset_does_not_follow_the_numbering() {
        let (v, t) = crate::shapes::body_with_limb(1.0, 0.25, 2.5, 120, 60);
        let n = v.len();
        let perm: Vec<u32> = (0..n as u32).map(|i| (i * 7919 + 13) % n as u32).collect();
        assert!(n % 7919 != 0);
        let mut v2 = vec![[0.0f32; 3]; n];
        for (i, &p) in perm.iter().enumerate() {
            v2[p as usize] = v[i];
        }
        let t2: Vec<[u32; 3]> = t.iter().map(|f| f.map(|i| perm[i as usize])).collect();
        let points = |mesh: &TriMesh| {
            let mut s = Subset::new(mesh);
            let mut p: Vec<[u32; 3]> =
                s.next_samples().iter().map(|&i| mesh.vertices()[i as usize].map(f32::to_bits)).collect();
            p.sort_unstable();
            p
        };
        assert_eq!(points(&TriMesh::new(v, t).unwrap()), points(&TriMesh::new(v2, t2).unwrap()));
    }

    /// A mesh whose vertices all coincide (no valid ray anywhere, every cell split) ends
    /// at the deepest level with every vertex cast, and the shape radius reports no
    /// interior rather than looping.
    #[test]
    fn a_point_like_mesh_ends() {
        let v = vec![[1.0f32, 2.0, 3.0]; 4];
        let t = vec![[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]];
        let Ok(mesh) = TriMesh::new(v, t) else { return };
        let params = SdfParams { sample: Sample::Sparse, ..SdfParams::default() };
        let r = SdfContext::new(&mesh).compute(&params, &crate::progress::Silent);
        assert!(r.is_err() || r.unwrap().radius_per_vertex.iter().all(|x| x.is_finite()));
    }

    /// Sample::Auto casts from every vertex of a small mesh.
    #[test]
    fn auto_is_all_below_its_size() {
        let (v, t) = crate::shapes::body_with_limb(1.0, 0.25, 2.5, 60, 24);
        let mesh = TriMesh::new(v, t).unwrap();
        let auto = radius(&mesh, Sample::Auto);
        assert_eq!(auto, radius(&mesh, Sample::All));
        assert!(Sample::Auto.is_sparse(Sample::AUTO_VERTICES + 1) && !Sample::Auto.is_sparse(Sample::AUTO_VERTICES));
        assert_eq!("sparse".parse::<Sample>().unwrap(), Sample::Sparse);
        assert!("some".parse::<Sample>().is_err());
    }
}
