//! The pipeline fuzz harness: arbitrary bytes → a mesh and parameters → every stage, with
//! the outputs checked.
//!
//! Shared by the libFuzzer target (`fuzz/fuzz_targets/pipeline.rs`, run by `make fuzz`) and
//! the fixed-count run of `cargo test` (`tests/fuzz_pipeline.rs`). The bytes are decoded
//! by [`decode`] into a [`Case`]: a base shape (raw vertex and index buffers, icospheres,
//! cylinders, a body with a limb, the built-in figure, open grids, single triangles,
//! triangle soups, loose pieces, non-manifold fans and bow ties, a torus), then up to a
//! dozen edits (non-finite, huge, tiny and coincident coordinates, collinear points, huge
//! offsets, flattening, duplicated and seamed vertices, repeated, flipped, degenerate and
//! out-of-range faces, fans on one edge, loose pieces, noise), then every parameter of the
//! pipeline (valid ones most of the time, each edge of its range and past it otherwise).
//!
//! [`run`] feeds the case through [`TriMesh::new`], the baselines, the descriptor, the
//! extraction on given fields and [`analyze`], then re-extracts from the analysis. Any
//! `Err` is a fine answer; a failure is a panic (the caller sees it), an `Ok` holding a NaN
//! or infinite value, or an index out of range ([`check_extraction`]). Meshes are kept small
//! (at most a few thousand vertices and rays per vertex × vertices ≤ 2¹⁵) so that one case
//! takes well under a second; [`run`]'s caller times it.

#![allow(dead_code, reason = "each includer uses a different part")]

use junctura::TriMesh;
use junctura::analysis::{AnalyzeParams, Denoise, DescriptorKind, analyze};
use junctura::junction::{ExtractParams, Extraction, Method, extract_junctions};
use junctura::progress::Silent;
use junctura::sdf::{Aggregate, Sample, SdfParams};
use junctura::shapes::{self, Figure};

/// Vertex and index buffers may grow to these sizes through the edits (not past).
pub const MAX_VERTICES: usize = 2500;
/// The faces' bound.
pub const MAX_FACES: usize = 5000;
/// ray_count × vertex count is clamped to this, so that the rays of one case stay cheap.
pub const MAX_RAYS: usize = 1 << 15;

/// A reader over the fuzzer's bytes that yields zeros once they run out.
pub struct Bytes<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> Bytes<'a> {
    /// Reads `data` from the start.
    pub fn new(data: &'a [u8]) -> Self {
        Bytes { data, pos: 0 }
    }
    /// The next byte, 0 past the end.
    pub fn u8(&mut self) -> u8 {
        let b = self.data.get(self.pos).copied().unwrap_or(0);
        self.pos += 1;
        b
    }
    /// Two bytes, little endian.
    pub fn u16(&mut self) -> u16 {
        u16::from(self.u8()) | (u16::from(self.u8()) << 8)
    }
    /// Four bytes, little endian.
    pub fn u32(&mut self) -> u32 {
        u32::from(self.u16()) | (u32::from(self.u16()) << 16)
    }
    /// Whether bytes are left.
    pub fn is_empty(&self) -> bool {
        self.pos >= self.data.len()
    }
    /// A number in `0..n` (0 for `n == 0`).
    pub fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            return 0;
        }
        if n <= 256 { self.u8() as usize % n } else { self.u32() as usize % n }
    }
    /// A number in `lo..=hi`.
    pub fn range(&mut self, lo: usize, hi: usize) -> usize {
        lo + self.below(hi - lo + 1)
    }
    /// A coin.
    pub fn bool(&mut self) -> bool {
        self.u8() & 1 == 1
    }
    /// `true` with probability about `1 / n`.
    pub fn one_in(&mut self, n: u8) -> bool {
        self.u8().is_multiple_of(n.max(1))
    }
    /// One of `items`.
    pub fn pick<T: Copy>(&mut self, items: &[T]) -> T {
        items[self.below(items.len())]
    }
    /// A fraction in [0, 1].
    pub fn unit(&mut self) -> f32 {
        f32::from(self.u16()) / f32::from(u16::MAX)
    }
    /// A float: mostly in [-2, 2], sometimes on a quarter grid (coincident points),
    /// from a palette of awkward values, or raw bits (half of which are beyond 1e15).
    pub fn float(&mut self) -> f32 {
        match self.u8() % 32 {
            0 | 1 => self.pick(&SPECIAL),
            2 => f32::from_bits(self.u32()),
            3..=10 => (self.u8() as i8) as f32 * 0.25,
            _ => (self.unit() - 0.5) * 4.0,
        }
    }
}

/// Coordinates that break naive code.
pub const SPECIAL: [f32; 23] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    0.5,
    f32::NAN,
    f32::INFINITY,
    f32::NEG_INFINITY,
    f32::MAX,
    f32::MIN,
    f32::MIN_POSITIVE,
    1.0e-45, // the smallest subnormal
    1.0e-38,
    1.0e-30,
    1.0e-20,
    1.0e-7,
    1.0e7,
    1.0e15, // junctura::mesh::MAX_COORDINATE
    1.0e18,
    1.0e20,
    1.0e30,
    3.0e38,
    f32::EPSILON,
];

/// One fuzz case: the buffers given to [`TriMesh::new`] and every parameter.
#[derive(Debug, Clone)]
pub struct Case {
    /// Vertex buffer.
    pub vertices: Vec<[f32; 3]>,
    /// Index buffer.
    pub triangles: Vec<[u32; 3]>,
    /// The parameters of [`analyze`].
    pub params: AnalyzeParams,
    /// The parameters of the re-extraction from the analysis' fields.
    pub reextract: ExtractParams,
    /// The neighbours of the stand-alone descriptor call.
    pub k_neighbors: usize,
    /// Per-vertex fields for the extraction on given fields: `(shape radius, descriptor)`,
    /// as generated (any length, any value).
    pub fields: (Vec<f32>, Vec<f32>),
    /// Whether to run the baselines (mean curvature, saliency).
    pub baselines: bool,
}

/// How far [`run`] got, for the run's statistics.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// [`TriMesh::new`] refused the buffers.
    MeshRejected,
    /// The mesh was built; [`analyze`] returned an error.
    AnalysisFailed,
    /// [`analyze`] succeeded, with this many junctions.
    Analysed(usize),
}

fn tetra(c: [f32; 3], s: f32) -> shapes::Shape {
    let v = vec![c, [c[0] + s, c[1], c[2]], [c[0], c[1] + s, c[2]], [c[0], c[1], c[2] + s]];
    (v, vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
}

fn cube(c: [f32; 3], s: f32) -> shapes::Shape {
    let mut v = Vec::new();
    for i in 0..8u32 {
        let bit = |b: u32| if i & b != 0 { s } else { 0.0 };
        v.push([c[0] + bit(1), c[1] + bit(2), c[2] + bit(4)]);
    }
    let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
    let t = quads.iter().flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]).collect();
    (v, t)
}

fn torus(big: f32, small: f32, around: u32, tube: u32) -> shapes::Shape {
    let mut v = Vec::new();
    let mut t = Vec::new();
    for i in 0..around {
        let a = std::f32::consts::TAU * i as f32 / around as f32;
        for j in 0..tube {
            let b = std::f32::consts::TAU * j as f32 / tube as f32;
            let r = big + small * b.cos();
            v.push([r * a.cos(), r * a.sin(), small * b.sin()]);
        }
    }
    let id = |i: u32, j: u32| (i % around) * tube + j % tube;
    for i in 0..around {
        for j in 0..tube {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            t.push([a, b, c]);
            t.push([a, c, d]);
        }
    }
    (v, t)
}

fn grid(nx: u32, ny: u32, fold: f32) -> shapes::Shape {
    let mut v = Vec::new();
    let mut t = Vec::new();
    for j in 0..=ny {
        for i in 0..=nx {
            let x = i as f32 / nx as f32;
            let y = j as f32 / ny as f32;
            v.push([x, y, fold * (x - 0.5).abs()]);
        }
    }
    let id = |i: u32, j: u32| j * (nx + 1) + i;
    for j in 0..ny {
        for i in 0..nx {
            t.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            t.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    (v, t)
}

/// Appends `b` to `a`, shifting its indices.
fn merge(a: &mut shapes::Shape, b: shapes::Shape) {
    let off = a.0.len() as u32;
    a.0.extend(b.0);
    a.1.extend(b.1.into_iter().map(|t| t.map(|i| i + off)));
}

fn base_shape(b: &mut Bytes) -> shapes::Shape {
    match b.u8() % 16 {
        0 | 1 => {
            // Raw buffers: coordinates and indices straight from the bytes.
            let n = b.range(1, 48);
            let m = b.range(1, 64);
            let v = (0..n).map(|_| [b.float(), b.float(), b.float()]).collect();
            let t = (0..m)
                .map(|_| {
                    let mut idx = || if b.one_in(32) { b.u32() } else { b.below(n) as u32 };
                    [idx(), idx(), idx()]
                })
                .collect();
            (v, t)
        }
        2 => shapes::icosphere(0.1 + 2.0 * b.unit(), b.range(0, 2) as u32, [b.float(), b.float(), b.float()]),
        3 => shapes::cylinder(0.05 + b.unit(), 0.01 + 3.0 * b.unit(), b.range(3, 16) as u32, b.range(1, 8) as u32),
        4 => {
            let body = 0.5 + b.unit();
            shapes::body_with_limb(
                body,
                0.05 + 0.9 * body * b.unit(),
                body + 2.0 * b.unit(),
                b.range(6, 24) as u32,
                b.range(3, 12) as u32,
            )
        }
        5 => Figure::humanoid(3.0 * b.unit() - 1.5, 2.0 * b.unit()).mesh(0.2 + 0.25 * b.unit()),
        6 => grid(b.range(1, 12) as u32, b.range(1, 12) as u32, 4.0 * b.unit() - 2.0),
        7 => (
            vec![
                [b.float(), b.float(), b.float()],
                [b.float(), b.float(), b.float()],
                [b.float(), b.float(), b.float()],
            ],
            vec![[0, 1, 2]],
        ),
        8 => {
            // A triangle soup: every triangle on its own vertices.
            let m = b.range(1, 40);
            let mut v = Vec::new();
            let mut t = Vec::new();
            for f in 0..m as u32 {
                let c = [b.float(), b.float(), b.float()];
                for _ in 0..3 {
                    v.push([c[0] + b.unit() - 0.5, c[1] + b.unit() - 0.5, c[2] + b.unit() - 0.5]);
                }
                t.push([3 * f, 3 * f + 1, 3 * f + 2]);
            }
            (v, t)
        }
        9 => {
            // Loose pieces: spheres side by side, overlapping or nested.
            let mut s = shapes::icosphere(1.0, b.range(0, 2) as u32, [0.0; 3]);
            for _ in 0..b.range(1, 4) {
                let piece = shapes::icosphere(0.05 + 2.0 * b.unit(), b.range(0, 2) as u32, [3.0 * b.unit(), 0.0, 0.0]);
                merge(&mut s, piece);
            }
            s
        }
        10 => tetra([0.0; 3], 1.0),
        11 => {
            // A bow tie: two tetrahedra sharing one vertex.
            let mut s = tetra([0.0; 3], 1.0);
            let (v, t) = tetra([0.0; 3], -1.0);
            let off = s.0.len() as u32;
            s.0.extend(v.into_iter().skip(1));
            s.1.extend(t.into_iter().map(|f| f.map(|i| if i == 0 { 0 } else { i - 1 + off })));
            s
        }
        12 => {
            // Two cubes sharing an edge: four faces on it.
            let mut s = cube([0.0; 3], 1.0);
            let (v, t) = cube([1.0, 1.0, 0.0], 1.0);
            let off = s.0.len() as u32;
            let shared = |i: u32| match i {
                0 => Some(3),
                4 => Some(7),
                _ => None,
            };
            s.0.extend(v);
            s.1.extend(t.into_iter().map(|f| f.map(|i| shared(i).unwrap_or(i + off))));
            s
        }
        13 => cube([b.float(), b.float(), b.float()], 0.01 + b.unit()),
        14 => torus(1.0, 0.05 + 0.9 * b.unit(), b.range(3, 24) as u32, b.range(3, 12) as u32),
        _ => {
            // A fan: many faces around one edge.
            let k = b.range(3, 12);
            let mut v = vec![[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
            let mut t = Vec::new();
            for i in 0..k {
                let a = std::f32::consts::TAU * i as f32 / k as f32;
                v.push([a.cos(), a.sin(), 0.5]);
                t.push([0, 1, (i + 2) as u32]);
            }
            (v, t)
        }
    }
}

/// Applies one edit to the buffers.
fn edit(b: &mut Bytes, s: &mut shapes::Shape) {
    let (v, t) = s;
    let n = v.len();
    let m = t.len();
    match b.u8() % 20 {
        0 if n > 0 => {
            let i = b.below(n);
            let axis = b.below(3);
            // Half the time a value TriMesh::new accepts (finite, at most 1e15).
            let ok: Vec<f32> = SPECIAL.iter().copied().filter(|c| c.abs() <= 1e15).collect();
            v[i][axis] = if b.bool() { b.pick(&ok) } else { b.pick(&SPECIAL) };
        }
        1 => {
            let k = b.pick(&[1e-38f32, 1e-30, 1e-20, 1e-10, 1e-5, 1e5, 1e10, 1e14, 1e15, 1e20, 1e38, -1.0, 0.0]);
            v.iter_mut().for_each(|p| p.iter_mut().for_each(|c| *c *= k));
        }
        2 => {
            let d = [b.pick(&[0.0f32, 1e4, 1e7, 1e10, 1e14, -1e20]), b.float(), 0.0];
            v.iter_mut().for_each(|p| p.iter_mut().zip(d).for_each(|(c, d)| *c += d));
        }
        3 => {
            // Flatten onto a plane (or nearly).
            let axis = b.below(3);
            let k = b.pick(&[0.0f32, 1e-7, 1e-3]);
            v.iter_mut().for_each(|p| p[axis] *= k);
        }
        4 if n > 0 && n < MAX_VERTICES => {
            // Duplicate a vertex and move some of its faces onto the copy (a seam).
            let i = b.below(n);
            v.push(v[i]);
            for f in t.iter_mut() {
                for c in f.iter_mut() {
                    if *c as usize == i && b.bool() {
                        *c = n as u32;
                    }
                }
            }
        }
        5 if n > 1 => {
            let (i, j) = (b.below(n), b.below(n));
            v[i] = v[j];
        }
        6 if n > 2 => {
            let (i, j, k) = (b.below(n), b.below(n), b.below(n));
            let w = b.unit();
            v[i] = std::array::from_fn(|a| v[j][a] + w * (v[k][a] - v[j][a]));
        }
        7 if m > 0 && m < MAX_FACES => {
            let f = b.below(m);
            t.push(t[f]);
        }
        8 if m > 0 => {
            let f = b.below(m);
            t[f].swap(1, 2);
        }
        9 if m > 1 => {
            let f = b.below(m);
            t.swap_remove(f);
        }
        10 if m > 0 && n > 0 => {
            let f = b.below(m);
            let c = b.below(3);
            t[f][c] = t[f][(c + 1) % 3];
        }
        // Rarely: the mesh is refused from then on.
        11 if m > 0 && b.one_in(4) => {
            let f = b.below(m);
            t[f][b.below(3)] = b.pick(&[n as u32, n as u32 + 1, u32::MAX, u32::MAX / 2]);
        }
        12 if m > 0 && n < MAX_VERTICES - 16 => {
            // A fan of extra faces on one existing edge (non-manifold).
            let f = t[b.below(m)];
            for _ in 0..b.range(1, 4) {
                v.push([b.float(), b.float(), b.float()]);
                t.push([f[0], f[1], (v.len() - 1) as u32]);
            }
        }
        13 if n > 0 && m < MAX_FACES => {
            let f = [b.below(n) as u32, b.below(n) as u32, b.below(n) as u32];
            t.push(f);
        }
        14 if n < MAX_VERTICES - 8 => {
            let c = [b.float(), b.float(), b.float()];
            let piece = if b.bool() { tetra(c, b.pick(&SPECIAL)) } else { tetra(c, 0.01 + b.unit()) };
            merge(s, piece);
        }
        15 if n < MAX_VERTICES => {
            v.push([b.float(), b.float(), b.float()]);
        }
        16 => {
            // Noise of a given amplitude, relative to the shape's extent.
            let amp = b.pick(&[1e-4f32, 1e-3, 0.01, 0.05, 0.2]);
            let mut seed = u64::from(b.u32()) | 1;
            for p in v.iter_mut() {
                for c in p.iter_mut() {
                    seed ^= seed << 13;
                    seed ^= seed >> 7;
                    seed ^= seed << 17;
                    *c += amp * ((seed >> 40) as f32 / (1u64 << 24) as f32 - 0.5);
                }
            }
        }
        17 if m > 1 => {
            // Keep only some faces (an open sheet, or a few loose triangles).
            let keep = b.range(1, m);
            t.truncate(keep);
        }
        18 if n > 1 => {
            // Snap every coordinate to a coarse grid: many coincident points.
            let q = b.pick(&[0.25f32, 0.5, 1.0, 1e-3]);
            v.iter_mut().for_each(|p| p.iter_mut().for_each(|c| *c = (*c / q).round() * q));
        }
        _ => {
            // Reverse the vertex order (indices follow).
            let n32 = n as u32;
            v.reverse();
            t.iter_mut().for_each(|f| f.iter_mut().for_each(|c| *c = if *c < n32 { n32 - 1 - *c } else { *c }));
        }
    }
}

fn extract_params(b: &mut Bytes) -> ExtractParams {
    let threshold_quantile =
        if b.one_in(8) { b.pick(&[0.0f32, 0.999_999, 1.0, -0.1, f32::NAN, 0.95, 0.99]) } else { b.unit() * 0.999 };
    let junction_count = match b.u8() % 8 {
        0..=4 => None,
        5 => Some(b.pick(&[0usize, 1, 1000, usize::MAX])),
        _ => Some(b.range(1, 8)),
    };
    let method = if b.bool() { Method::Junctura } else { Method::Paper };
    ExtractParams { threshold_quantile, junction_count, method, ..ExtractParams::default() }
}

/// Decodes bytes into a case (any bytes give one).
pub fn decode(data: &[u8]) -> Case {
    let mut b = Bytes::new(data);
    let mut s = base_shape(&mut b);
    s.0.truncate(MAX_VERTICES);
    s.1.truncate(MAX_FACES);
    for _ in 0..b.below(13) {
        edit(&mut b, &mut s);
    }
    let (vertices, triangles) = s;
    let ray_count = if b.one_in(16) { b.pick(&[0u32, 1, 4096, 4097, u32::MAX]) } else { b.range(1, 40) as u32 };
    // The rays of one case stay cheap: ray_count × vertices is bounded.
    let ray_count = ray_count.min((MAX_RAYS / vertices.len().max(1)).max(1) as u32);
    let cone_angle = if b.one_in(8) {
        b.pick(&[0.0f32, 1e-6, 1.0, 179.99, 180.0, -1.0, f32::NAN, f32::INFINITY])
    } else {
        1.0 + 178.0 * b.unit()
    };
    let origin_offset_rel = if b.one_in(8) { b.pick(&[0.0f32, 1e-2, 0.011, -1e-5, f32::NAN, 1e-12]) } else { 1e-5 };
    let sdf = SdfParams {
        ray_count,
        cone_angle,
        aggregate: if b.bool() { Aggregate::Median } else { Aggregate::WeightedMean },
        origin_offset_rel,
        ray_seed: b.u32(),
        // The subset of the vertices on any mesh, not only dense ones, now and then.
        sample: if b.one_in(4) { Sample::Sparse } else { Sample::Auto },
    };
    // A k near the vertex count makes the neighbour graph quadratic: only on small meshes.
    let small = vertices.len() <= 300;
    let k_neighbors = if b.one_in(8) {
        if small { b.pick(&[0usize, 1, 2, 1000, 100_000, usize::MAX]) } else { b.pick(&[0usize, 1, 2, 64]) }
    } else {
        b.range(1, 40)
    };
    let descriptor = match b.u8() % 10 {
        0 => DescriptorKind::ShapeRadius,
        1 => DescriptorKind::MeanCurvature,
        2 => DescriptorKind::Saliency,
        3 => DescriptorKind::Random,
        _ => DescriptorKind::Junction,
    };
    let extract = extract_params(&mut b);
    let denoise = if b.bool() { Denoise::Auto } else { Denoise::Off };
    let params = AnalyzeParams { sdf, k_neighbors, descriptor, extract, denoise };
    let reextract = extract_params(&mut b);
    let k_neighbors = if b.one_in(8) && small { b.pick(&[0usize, 1, 100_000]) } else { b.range(1, 40) };
    // Fields for the extraction on given values: mostly one per vertex, positive.
    let n = vertices.len();
    let len = if b.one_in(16) { b.below(n + 2) } else { n };
    let field = |b: &mut Bytes, positive: bool| -> Vec<f32> {
        let style = b.u8() % 6;
        let scale = b.pick(&[1.0f32, 1e-30, 1e-6, 1e6, 1e30]);
        (0..len)
            .map(|i| match style {
                0 => scale,
                1 => b.float(),
                2 => scale * (i as f32 * 0.37).sin().abs() + if positive { f32::MIN_POSITIVE } else { 0.0 },
                _ => scale * (0.01 + b.unit()),
            })
            .collect()
    };
    let fields = (field(&mut b, true), field(&mut b, false));
    let baselines = b.one_in(3);
    Case { vertices, triangles, params, reextract, k_neighbors, fields, baselines }
}

fn all_finite(name: &str, x: &[f32]) -> Result<(), String> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(format!("{name}[{i}] = {} is not finite (length {})", x[i], x.len())),
        None => Ok(()),
    }
}

/// Checks an extraction's outputs: every number finite, every index in range, lengths that
/// agree, weights in [0, 1].
pub fn check_extraction(what: &str, e: &Extraction, n: usize) -> Result<(), String> {
    if e.junction_per_vertex.len() != n {
        return Err(format!(
            "{what}: junction_per_vertex has {} entries for {n} vertices",
            e.junction_per_vertex.len()
        ));
    }
    let count = e.junctions.len() as i64;
    if let Some((v, &j)) =
        e.junction_per_vertex.iter().enumerate().find(|(_, j)| !(-1..count).contains(&i64::from(**j)))
    {
        return Err(format!("{what}: junction_per_vertex[{v}] = {j} with {count} junctions"));
    }
    for (id, j) in e.junctions.iter().enumerate() {
        let ctx = |field: &str| format!("{what}: junction {id} {field}");
        all_finite(&ctx("center"), &j.center.to_array())?;
        all_finite(&ctx("normal"), &j.normal.to_array())?;
        all_finite(&ctx("radius"), &[j.radius])?;
        all_finite(&ctx("score"), &[j.score])?;
        all_finite(&ctx("loop"), &j.loop_points.concat())?;
        all_finite(&ctx("weights"), &j.weights)?;
        if j.vertices.len() != j.weights.len() {
            return Err(format!("{}: {} vertices, {} weights", ctx(""), j.vertices.len(), j.weights.len()));
        }
        if let Some(&v) = j.vertices.iter().find(|&&v| v as usize >= n) {
            return Err(format!("{}: vertex {v} of {n}", ctx("vertices")));
        }
        if let Some(w) = j.weights.iter().find(|w| !(0.0..=1.0).contains(*w)) {
            return Err(format!("{}: weight {w} outside [0, 1]", ctx("weights")));
        }
    }
    if let Some((name, v)) = e.counters.iter().find(|(_, v)| !v.is_finite()) {
        return Err(format!("{what}: counter {name} = {v}"));
    }
    Ok(())
}

/// Runs every stage on a case. `Err` is a failure (a wrong output); a stage's own error is
/// an accepted answer.
pub fn run(case: &Case) -> Result<Outcome, String> {
    run_traced(case, &mut |_| {})
}

/// [`run`], calling `stage` with each stage's name before it starts.
pub fn run_traced(case: &Case, stage: &mut dyn FnMut(&str)) -> Result<Outcome, String> {
    stage("TriMesh::new");
    let Ok(mesh) = TriMesh::new(case.vertices.clone(), case.triangles.clone()) else {
        return Ok(Outcome::MeshRejected);
    };
    let n = mesh.vertex_count();
    if case.baselines {
        stage("mean_curvature");
        all_finite("mean_curvature", &junctura::baselines::mean_curvature(&mesh))?;
        stage("mesh_saliency");
        all_finite("mesh_saliency", &junctura::baselines::mesh_saliency(&mesh))?;
    }
    let (f, d) = &case.fields;
    stage("junction_descriptor(given fields)");
    if let Ok(x) = junctura::descriptor::junction_descriptor(mesh.vertices(), f, case.k_neighbors) {
        all_finite("junction_descriptor(given fields)", &x)?;
    }
    stage("extract_junctions(given fields)");
    if let Ok(e) = extract_junctions(&mesh, f, d, &case.reextract) {
        check_extraction("extract_junctions(given fields)", &e, n)?;
    }
    stage("analyze");
    let a = match analyze(&mesh, &case.params, &Silent) {
        Ok(a) => a,
        Err(_) => return Ok(Outcome::AnalysisFailed),
    };
    all_finite("analysis shape_radius", &a.shape_radius)?;
    all_finite("analysis descriptor", &a.descriptor)?;
    if a.shape_radius.len() != n || a.descriptor.len() != n {
        return Err(format!(
            "analysis fields of {} and {} values for {n} vertices",
            a.shape_radius.len(),
            a.descriptor.len()
        ));
    }
    check_extraction("analyze", &a.extraction, n)?;
    if a.denoise.measured() {
        all_finite("denoise roughness, concave share", &[a.denoise.roughness, a.denoise.concave_share])?;
    }
    all_finite("denoise removed", &[a.denoise.removed])?;
    if let Some((stage, s)) = a.timings.iter().find(|(_, s)| !s.is_finite()) {
        return Err(format!("timing {stage} = {s}"));
    }
    stage("build_rig");
    // The Python `analyze` builds the rig on every result: it must hold on anything.
    match junctura::rig::build_rig(&mesh, &a.extraction, &a.shape_radius, None) {
        Ok(rig) => check_rig(&rig, &mesh)?,
        Err(e) => return Err(format!("build_rig failed on an analysis: {e}")),
    }
    stage("junction_descriptor(analysis shape_radius)");
    if let Ok(x) = junctura::descriptor::junction_descriptor(mesh.vertices(), &a.shape_radius, case.k_neighbors) {
        all_finite("junction_descriptor(analysis shape_radius)", &x)?;
    }
    stage("extract_junctions(analysis fields)");
    if let Ok(e) = extract_junctions(&mesh, &a.shape_radius, &a.descriptor, &case.reextract) {
        check_extraction("extract_junctions(analysis fields)", &e, n)?;
    }
    Ok(Outcome::Analysed(a.extraction.junctions.len()))
}

/// The rig's invariants: a part per face and vertex, a tree of finite joints, bones between
/// a joint and its child, at most four influences summing to 1 on every vertex.
fn check_rig(rig: &junctura::rig::Rig, mesh: &TriMesh) -> Result<(), String> {
    let parts = rig.parts.len() as u32;
    if rig.part_per_face.len() != mesh.face_count() || rig.part_per_vertex.len() != mesh.vertex_count() {
        return Err("rig: part arrays of the wrong length".into());
    }
    if rig.part_per_face.iter().chain(&rig.part_per_vertex).any(|&p| p >= parts) {
        return Err("rig: a part index out of range".into());
    }
    let sk = &rig.skeleton;
    let j = sk.joints.len();
    if j == 0 || sk.parent.len() != j || sk.parent[0] != -1 {
        return Err("rig: no root joint".into());
    }
    if sk.joints.iter().any(|p| !p.is_finite()) {
        return Err("rig: a joint is not finite".into());
    }
    for c in 1..j {
        let (mut x, mut steps) = (c as i32, 0);
        while x > 0 {
            x = sk.parent[x as usize];
            steps += 1;
            if x < 0 || steps > j {
                return Err(format!("rig: joint {c} does not reach the root"));
            }
        }
    }
    for b in &sk.bones {
        if b.head as usize >= j || b.tail as usize >= j || sk.parent[b.tail as usize] != b.head as i32 {
            return Err(format!("rig: bone {} is not a joint and its child", b.name));
        }
    }
    if rig.skin.weights.len() != mesh.vertex_count() {
        return Err("rig: skin of the wrong length".into());
    }
    for (bones, w) in rig.skin.bones.iter().zip(&rig.skin.weights) {
        let sum: f32 = w.iter().sum();
        if !sum.is_finite() || (sum - 1.0).abs() > 1e-4 || bones.iter().any(|&b| b >= sk.bones.len() as i32) {
            return Err(format!("rig: skin {bones:?} {w:?}"));
        }
    }
    Ok(())
}

/// Decodes and runs; panics on a failure (what the fuzzer records as a crash).
pub fn run_bytes(data: &[u8]) -> Outcome {
    let case = decode(data);
    match run(&case) {
        Ok(o) => o,
        Err(e) => panic!("wrong output: {e}"),
    }
}
