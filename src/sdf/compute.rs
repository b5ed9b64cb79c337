//! The per-vertex shape radius: rays, outlier removal, aggregation, filling.

use super::params::{Aggregate, SdfParams};
use super::sampling::{ConeSamples, hashed_angle, orthonormal_basis};
use super::subset::{self, Subset};
use crate::bvh::MeshBvh;
use crate::error::{JuncturaError, Result};
use crate::mesh::TriMesh;
use crate::progress::{Monitor, checkpoint};
use rayon::prelude::*;

/// Per-vertex shape radius and what it took.
#[derive(Debug, Clone, PartialEq)]
pub struct SdfResult {
    /// f(p) per vertex, in mesh units (half the aggregated diameter).
    pub radius_per_vertex: Vec<f32>,
    /// Vertices that had no valid ray and were filled from their neighbours.
    pub filled_vertices: usize,
    /// Rays cast in total.
    pub rays_cast: u64,
    /// Rays that hit no exit face.
    pub rays_missed: u64,
    /// Vertices that cast rays: all of them, or with [`super::Sample::Sparse`] the subset
    /// (the others interpolated).
    pub sampled_vertices: usize,
}

/// Reusable state for the shape radius of one mesh: the BVH and the ray pattern.
pub struct SdfContext<'m> {
    mesh: &'m TriMesh,
    bvh: Held<'m>,
}

/// A BVH built for the context, or one lent to it (kept with the mesh's surface).
enum Held<'m> {
    Own(MeshBvh),
    Lent(&'m MeshBvh),
}

impl std::ops::Deref for Held<'_> {
    type Target = MeshBvh;
    fn deref(&self) -> &MeshBvh {
        match self {
            Held::Own(b) => b,
            Held::Lent(b) => b,
        }
    }
}

/// Vertices per block between progress reports and cancel checks.
const BLOCK: usize = 4096;

impl<'m> SdfContext<'m> {
    /// Builds the BVH of `mesh` once.
    pub fn new(mesh: &'m TriMesh) -> Self {
        SdfContext { mesh, bvh: Held::Own(MeshBvh::new(mesh)) }
    }

    /// The context of `mesh` with its BVH already built (`MeshBvh::new(mesh)`).
    pub fn with_bvh(mesh: &'m TriMesh, bvh: &'m MeshBvh) -> Self {
        SdfContext { mesh, bvh: Held::Lent(bvh) }
    }

    /// The BVH, for other queries.
    pub fn bvh(&self) -> &MeshBvh {
        &self.bvh
    }

    /// A tangent frame about `axis` that moves with the mesh: b1 points to the vertex's
    /// first one-ring neighbour (by index), so a rigid motion or a uniform scaling of the
    /// mesh moves every ray with it and the shape radius is invariant, not just on average.
    fn tangent_frame(&self, v: usize, axis: glam::Vec3) -> (glam::Vec3, glam::Vec3) {
        let p = self.mesh.position(v);
        for &j in self.mesh.adjacency().neighbors(v) {
            let e = self.mesh.position(j as usize) - p;
            let t = e - axis * e.dot(axis);
            if t.length_squared() > 1e-12 * e.length_squared().max(f32::MIN_POSITIVE) {
                let b1 = t.normalize();
                return (b1, axis.cross(b1));
            }
        }
        orthonormal_basis(axis)
    }

    /// Diameter estimate (before halving) of vertex `v` with any ray caster (the BVH, or
    /// every triangle), or `None` when no ray is valid; also the count of missed rays.
    fn vertex_diameter_with(
        &self,
        v: usize,
        samples: &ConeSamples,
        params: &SdfParams,
        eps: f32,
        scratch: &mut Vec<(f32, f32)>,
        cast: impl Fn(glam::Vec3, glam::Vec3, f32) -> Option<crate::bvh::Hit>,
    ) -> (Option<f32>, u32) {
        let axis = -self.mesh.normal(v);
        if axis == glam::Vec3::ZERO {
            return (None, 0);
        }
        let p = self.mesh.position(v);
        let (b1, b2) = self.tangent_frame(v, axis);
        let phi0 = hashed_angle(self.mesh.source_id(v), params.ray_seed);
        scratch.clear();
        let mut missed = 0;
        for i in 0..samples.len() {
            let d = samples.direction(i, axis, b1, b2, phi0);
            // The origin is offset by eps along the ray (as tmin), then eps is part of t.
            match cast(p, d, eps) {
                Some(h) => scratch.push((h.t, samples.theta(i))),
                None => missed += 1,
            }
        }
        (aggregate_lengths(scratch, params.aggregate), missed)
    }

    /// The BVH diameter estimate of vertex `v` ([`SdfContext::vertex_diameter_with`] with
    /// [`MeshBvh::closest_exit_avx2`], the traversal of [`MeshBvh::closest_exit`] with all
    /// eight children of a node tested at once) compiled for x86-64-v3 (AVX2, BMI, FMA), the
    /// ray traversal inlined: the same operations in the same order, so the same bits (no
    /// operation is fused: Rust never contracts a multiply and an add, and glam picks its
    /// fused paths at compile time for the whole crate, where FMA is off); only the
    /// instructions differ. [`SdfContext::compute`] calls it where the CPU has them.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx,avx2,bmi1,bmi2,fma,lzcnt,popcnt,sse3,ssse3,sse4.1,sse4.2")]
    fn vertex_diameter_bvh_v3(
        &self,
        v: usize,
        samples: &ConeSamples,
        params: &SdfParams,
        eps: f32,
        scratch: &mut Vec<(f32, f32)>,
    ) -> (Option<f32>, u32) {
        let group = self.bvh.group_of_vertex(v);
        self.vertex_diameter_with(v, samples, params, eps, scratch, |p, d, e| {
            self.bvh.closest_exit_avx2(p, d, e, group)
        })
    }

    /// The shape radius of one vertex from the same rays as [`SdfContext::compute`], each
    /// tested against every triangle instead of the BVH: an oracle for tests. `None` when no
    /// ray is valid (`compute` fills such vertices from their neighbours).
    pub fn vertex_radius_brute_force(&self, v: usize, params: &SdfParams) -> Option<f32> {
        let samples = ConeSamples::new(params.ray_count, params.cone_angle);
        let eps = params.origin_offset_rel * self.mesh.bbox_diagonal();
        let group = self.bvh.group_of_vertex(v);
        let cast = |p, d, eps| self.bvh.closest_exit_brute_force(p, d, eps, group);
        self.vertex_diameter_with(v, &samples, params, eps, &mut Vec::new(), cast).0.map(|d| 0.5 * d)
    }

    /// f(p) for every vertex.
    ///
    /// # Errors
    /// [`JuncturaError::InvalidParameter`] for parameters out of range,
    /// [`JuncturaError::Cancelled`] when `monitor` asks to stop,
    /// [`JuncturaError::NoInterior`] when no ray of any vertex found an exit face.
    pub fn compute(&self, params: &SdfParams, monitor: &dyn Monitor) -> Result<SdfResult> {
        self.compute_with(params, monitor, RayCode::best())
    }

    /// [`SdfContext::compute`] with a chosen copy of the ray loop (tests compare them).
    pub(crate) fn compute_with(&self, params: &SdfParams, monitor: &dyn Monitor, code: RayCode) -> Result<SdfResult> {
        params.validate()?;
        // Never a copy the CPU cannot run, whatever the caller asked for.
        let code = if code == RayCode::best() { code } else { RayCode::Portable };
        // Only x86-64 has a copy other than the portable one.
        #[cfg(not(target_arch = "x86_64"))]
        let _ = code;
        let mesh = self.mesh;
        let n = mesh.vertex_count();
        let samples = ConeSamples::new(params.ray_count, params.cone_angle);
        let eps = params.origin_offset_rel * mesh.bbox_diagonal();
        let mut diameter = vec![f32::NAN; n];
        let (missed_total, cast_from) = if params.sample.is_sparse(n) {
            self.cast_sparse(&samples, params, eps, code, &mut diameter, monitor)?
        } else {
            let order = morton_order(mesh);
            (self.cast(&order, &samples, params, eps, code, &mut diameter, monitor, (0.0, 1.0))?, n)
        };
        let filled = fill_missing(mesh, &mut diameter)?;
        checkpoint(monitor, 1.0, "shape_radius")?;
        Ok(SdfResult {
            radius_per_vertex: diameter.into_iter().map(|d| 0.5 * d).collect(),
            filled_vertices: filled,
            rays_cast: cast_from as u64 * u64::from(params.ray_count),
            rays_missed: missed_total,
            sampled_vertices: cast_from,
        })
    }

    /// Casts the rays of `vertices` (in this order, in blocks of [`BLOCK`] between progress
    /// reports within `range` of the stage) and writes their diameters (NaN: no valid ray)
    /// into `diameter`; returns the rays missed.
    #[allow(clippy::too_many_arguments, reason = "the ray loop's inputs, passed through from compute")]
    fn cast(
        &self,
        vertices: &[u32],
        samples: &ConeSamples,
        params: &SdfParams,
        eps: f32,
        code: RayCode,
        diameter: &mut [f32],
        monitor: &dyn Monitor,
        range: (f32, f32),
    ) -> Result<u64> {
        #[cfg(not(target_arch = "x86_64"))]
        let _ = code;
        let mut missed_total = 0u64;
        let total = vertices.len().max(1) as f32;
        for (b, block) in vertices.chunks(BLOCK).enumerate() {
            let done = (b * BLOCK) as f32 / total;
            checkpoint(monitor, range.0 + (range.1 - range.0) * done, "shape_radius")?;
            let out: Vec<(Option<f32>, u32)> = block
                .par_iter()
                .map_init(Vec::new, |scratch, &v| {
                    #[cfg(target_arch = "x86_64")]
                    if code == RayCode::X86_64V3 {
                        // SAFETY: `code` is X86_64V3 only where `RayCode::best` found every feature
                        // the function is compiled for.
                        #[allow(
                            unsafe_code,
                            reason = "calling a function compiled for CPU features checked at run time"
                        )]
                        return unsafe { self.vertex_diameter_bvh_v3(v as usize, samples, params, eps, scratch) };
                    }
                    let group = self.bvh.group_of_vertex(v as usize);
                    self.vertex_diameter_with(v as usize, samples, params, eps, scratch, |p, d, e| {
                        self.bvh.closest_exit_in(p, d, e, group)
                    })
                })
                .collect();
            for (&v, (d, m)) in block.iter().zip(out) {
                diameter[v as usize] = d.unwrap_or(f32::NAN);
                missed_total += u64::from(m);
            }
        }
        Ok(missed_total)
    }

    /// [`Sample::Sparse`]: rays from the samples of [`Subset`], level by level, the other
    /// vertices interpolated along the surface ([`subset::interpolate`]). Returns the rays
    /// missed and the vertices that cast.
    fn cast_sparse(
        &self,
        samples: &ConeSamples,
        params: &SdfParams,
        eps: f32,
        code: RayCode,
        diameter: &mut [f32],
        monitor: &dyn Monitor,
    ) -> Result<(u64, usize)> {
        let mut subset = Subset::new(self.mesh);
        let mut missed = 0;
        // Each level reports within the first half of what is left below 0.95 of the stage
        // (the level count is not known in advance); the interpolation fills the rest.
        let mut lo = 0.0f32;
        loop {
            let new = subset.next_samples();
            let hi = lo + 0.5 * (0.95 - lo);
            missed += self.cast(&new, samples, params, eps, code, diameter, monitor, (lo, hi))?;
            lo = hi;
            if !subset.refine(&new, diameter) {
                break;
            }
        }
        checkpoint(monitor, 0.95, "shape_radius")?;
        let mut is_sample = vec![false; diameter.len()];
        for &v in subset.samples() {
            is_sample[v as usize] = true;
        }
        subset::interpolate(self.mesh, &is_sample, diameter);
        Ok((missed, subset.samples().len()))
    }
}

/// Which compiled copy of the ray loop [`SdfContext::compute`] runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum RayCode {
    /// The crate's own target (x86-64-v1 for the wheels).
    Portable,
    /// Compiled for x86-64-v3, with the AVX2 node test of [`MeshBvh::closest_exit_avx2`]:
    /// the same bits, about 25 % faster on the teddy than the portable copy (9 % from the
    /// features, then 15-20 % from the node test; scratch A/Bs, `docs/benchmarks.md`).
    #[cfg(target_arch = "x86_64")]
    X86_64V3,
}

impl RayCode {
    /// The fastest copy this CPU runs (the feature checks are cached by the standard library).
    pub(crate) fn best() -> Self {
        #[cfg(target_arch = "x86_64")]
        // Every feature `vertex_diameter_bvh_v3` is compiled for.
        if crate::bvh::has_x86_64_v3() {
            return RayCode::X86_64V3;
        }
        RayCode::Portable
    }
}

/// Median of a non-empty slice (the mean of the two middle values for an even count), by
/// selection; reorders the slice.
pub(crate) fn median_in_place(x: &mut [f32]) -> f32 {
    let odd = x.len() % 2 == 1;
    let (below, &mut mid, _) = x.select_nth_unstable_by(x.len() / 2, f32::total_cmp);
    if odd {
        mid
    } else {
        // The largest value below the upper middle one is the lower middle one.
        0.5 * (below.iter().copied().fold(f32::NEG_INFINITY, f32::max) + mid)
    }
}

/// Outlier removal and aggregation of (length, θ) pairs.
///
/// Keeps the lengths within 1.5 median absolute deviations of the median (CGAL's rule;
/// with MAD = 0 only the lengths equal to the median), then takes their median or their
/// 1/θ-weighted mean. `None` for an empty input.
pub fn aggregate_lengths(rays: &mut [(f32, f32)], aggregate: Aggregate) -> Option<f32> {
    if rays.is_empty() {
        return None;
    }
    let mut lengths: Vec<f32> = rays.iter().map(|r| r.0).collect();
    let med = median_in_place(&mut lengths);
    let mut dev: Vec<f32> = lengths.iter().map(|l| (l - med).abs()).collect();
    let mad = median_in_place(&mut dev);
    let limit = 1.5 * mad;
    match aggregate {
        Aggregate::Median => {
            lengths.retain(|l| (l - med).abs() <= limit);
            Some(median_in_place(&mut lengths))
        }
        Aggregate::WeightedMean => {
            let (mut sw, mut swl) = (0.0f64, 0.0f64);
            for &(l, theta) in rays.iter() {
                if (l - med).abs() <= limit {
                    let w = 1.0 / f64::from(theta.max(1e-3));
                    sw += w;
                    swl += w * f64::from(l);
                }
            }
            Some((swl / sw) as f32)
        }
    }
}

/// Fills NaN entries from valid mesh neighbours, wave by wave (the mean of the neighbours
/// known before the wave), then any unreachable ones with the median of the valid values.
/// Returns how many were filled.
fn fill_missing(mesh: &TriMesh, d: &mut [f32]) -> Result<usize> {
    let missing: Vec<usize> = (0..d.len()).filter(|&i| d[i].is_nan()).collect();
    if missing.is_empty() {
        return Ok(0);
    }
    if missing.len() == d.len() {
        return Err(JuncturaError::NoInterior { vertex_count: d.len() });
    }
    let adj = mesh.adjacency();
    let mut todo = missing.clone();
    loop {
        let updates: Vec<(usize, f32)> = todo
            .iter()
            .filter_map(|&i| {
                let (s, c) = adj.neighbors(i).iter().fold((0.0f64, 0u32), |(s, c), &j| {
                    let x = d[j as usize];
                    if x.is_nan() { (s, c) } else { (s + f64::from(x), c + 1) }
                });
                (c > 0).then(|| (i, (s / f64::from(c)) as f32))
            })
            .collect();
        if updates.is_empty() {
            break;
        }
        for &(i, x) in &updates {
            d[i] = x;
        }
        todo.retain(|&i| d[i].is_nan());
    }
    if !todo.is_empty() {
        let mut valid: Vec<f32> = d.iter().copied().filter(|x| !x.is_nan()).collect();
        let med = median_in_place(&mut valid);
        for i in todo {
            d[i] = med;
        }
    }
    Ok(missing.len())
}

/// Vertex indices sorted by the Morton (Z-order) code of their position, so consecutive
/// vertices cast rays into the same part of the BVH.
pub fn morton_order(mesh: &TriMesh) -> Vec<u32> {
    let (lo, hi) = mesh.bbox();
    let ext = (hi - lo).max(glam::Vec3::splat(f32::MIN_POSITIVE));
    let spread = |mut x: u64| {
        x &= 0x1f_ffff;
        x = (x | x << 32) & 0x1f_0000_0000_ffff;
        x = (x | x << 16) & 0x1f_0000_ff00_00ff;
        x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
        x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
        (x | x << 2) & 0x1249_2492_4924_9249
    };
    let mut keyed: Vec<(u64, u32)> = (0..mesh.vertex_count())
        .map(|i| {
            let q = ((mesh.position(i) - lo) / ext * 2_097_151.0).as_uvec3();
            (spread(q.x.into()) | spread(q.y.into()) << 1 | spread(q.z.into()) << 2, i as u32)
        })
        .collect();
    keyed.par_sort_unstable();
    keyed.into_iter().map(|(_, i)| i).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mad_rule_drops_far_lengths() {
        let mut rays: Vec<(f32, f32)> = [1.0, 1.1, 0.9, 1.05, 0.95, 10.0, 0.01].iter().map(|&l| (l, 0.5)).collect();
        let m = aggregate_lengths(&mut rays, Aggregate::Median).unwrap();
        assert!((m - 1.0).abs() < 1e-6, "{m}");
        let w = aggregate_lengths(&mut rays, Aggregate::WeightedMean).unwrap();
        assert!((w - 1.0).abs() < 1e-6, "{w}");
        assert_eq!(aggregate_lengths(&mut [], Aggregate::Median), None);
    }

    /// Both copies of the ray loop give the same shape radius, bit for bit, on a mesh with
    /// thin and thick parts (where this CPU runs the x86-64-v3 copy).
    #[test]
    fn every_ray_code_gives_the_same_bits() {
        let (v, t) = crate::shapes::body_with_limb(1.0, 0.3, 2.5, 60, 24);
        let mesh = TriMesh::new(v, t).unwrap();
        let ctx = SdfContext::new(&mesh);
        let params = SdfParams::default();
        let portable = ctx.compute_with(&params, &crate::progress::Silent, RayCode::Portable).unwrap();
        let best = RayCode::best();
        if best == RayCode::Portable {
            println!("this CPU has no x86-64-v3: only the portable copy ran");
            return;
        }
        let fast = ctx.compute_with(&params, &crate::progress::Silent, best).unwrap();
        let bits = |r: &SdfResult| r.radius_per_vertex.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&portable), bits(&fast));
        assert_eq!(portable.rays_missed, fast.rays_missed);
        assert!(portable.radius_per_vertex.iter().all(|r| r.is_finite() && *r > 0.0));
    }

    proptest::proptest! {
        /// The selection median is the sorted definition, bit for bit (the shape radius
        /// does not depend on how the middle values are found).
        #[test]
        fn selection_median_is_the_sorted_median(ticks in proptest::collection::vec(0u8..24, 1..64), scale in 0.01f32..10.0) {
            // Few distinct values: ties at the middle are common.
            let mut x: Vec<f32> = ticks.iter().map(|&t| f32::from(t) * scale).collect();
            let mut sorted = x.clone();
            sorted.sort_unstable_by(f32::total_cmp);
            let m = sorted.len() / 2;
            let want = if sorted.len() % 2 == 1 { sorted[m] } else { 0.5 * (sorted[m - 1] + sorted[m]) };
            proptest::prop_assert_eq!(median_in_place(&mut x).to_bits(), want.to_bits());
        }
    }
}
