//! The whole pipeline in one call: validate, shape radius, descriptor, junctions.
//!
//! [`analyze`] is the convenience entry point behind `junctura.analyze` and the CLI; every
//! stage is also public on its own ([`crate::sdf`], [`crate::descriptor`],
//! [`crate::junction`]); the Python `extract_junctions` reruns only the extraction, on the
//! surface [`analysed_mesh`] gives.

use crate::baselines::{mean_curvature, mesh_saliency};
use crate::descriptor::{KnnGraph, junction_descriptor, junction_descriptor_with};
use crate::error::{JuncturaError, Result};
use crate::junction::improved::{junctura_descriptor, junctura_descriptor_with, smoothed_log_radius};
use crate::junction::{ExtractParams, Extraction, Method, Rng, extract_junctions_with};
use crate::mesh::{Prepared, TriMesh};
use crate::progress::{Monitor, checkpoint};
use crate::sdf::{SdfContext, SdfParams};
use crate::surface::Surface;
use std::str::FromStr;
use std::time::Instant;

/// The per-vertex field the extraction runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DescriptorKind {
    /// The junction descriptor: [JASD] Eq. (2) for `method="paper"`, junctura's log-radius
    /// variation for `method="junctura"` (`"junction"`).
    #[default]
    Junction,
    /// The shape radius itself (`"shape_radius"`; the paper's "SDF alone").
    ShapeRadius,
    /// |H|, the magnitude of the mean curvature [Meyer03] (`"mean_curvature"`).
    MeanCurvature,
    /// Mesh saliency [Lee05] (`"saliency"`).
    Saliency,
    /// Seeded uniform random values in [0, 1) (`"random"`), the chance control.
    Random,
}

impl FromStr for DescriptorKind {
    type Err = JuncturaError;
    fn from_str(s: &str) -> Result<Self> {
        Ok(match s {
            "junction" => DescriptorKind::Junction,
            "shape_radius" => DescriptorKind::ShapeRadius,
            "mean_curvature" => DescriptorKind::MeanCurvature,
            "saliency" => DescriptorKind::Saliency,
            "random" => DescriptorKind::Random,
            _ => {
                return Err(JuncturaError::invalid(
                    "descriptor",
                    format!("{s:?}"),
                    "one of \"junction\", \"shape_radius\", \"mean_curvature\", \"saliency\", \"random\"",
                ));
            }
        })
    }
}

impl DescriptorKind {
    /// The name used in the Python API and the CLI.
    pub fn name(self) -> &'static str {
        match self {
            DescriptorKind::Junction => "junction",
            DescriptorKind::ShapeRadius => "shape_radius",
            DescriptorKind::MeanCurvature => "mean_curvature",
            DescriptorKind::Saliency => "saliency",
            DescriptorKind::Random => "random",
        }
    }
}

/// Everything [`analyze`] takes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AnalyzeParams {
    /// Shape-radius parameters.
    pub sdf: SdfParams,
    /// Neighbours of the descriptor (default 20).
    pub k_neighbors: usize,
    /// The field to extract junctions from.
    pub descriptor: DescriptorKind,
    /// Extraction parameters (threshold, count, method).
    pub extract: ExtractParams,
    /// Whether `method="junctura"` smooths a rough (noisy) mesh first
    /// ([`crate::mesh::denoise`]); the paper's method never does.
    pub denoise: Denoise,
}

/// [`AnalyzeParams::denoise`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Denoise {
    /// Smooth only a mesh rougher than [`crate::mesh::denoise::ROUGH`] (a clean mesh is
    /// analysed as it is).
    #[default]
    Auto,
    /// Never smooth.
    Off,
}

impl From<bool> for Denoise {
    /// `true` is [`Denoise::Auto`] (the Python `denoise=` keyword and the CLI flag).
    fn from(on: bool) -> Self {
        if on { Denoise::Auto } else { Denoise::Off }
    }
}

impl AnalyzeParams {
    /// Checks every parameter.
    ///
    /// # Errors
    /// [`JuncturaError::InvalidParameter`] naming the first one out of range.
    pub fn validate(&self) -> Result<()> {
        self.sdf.validate()?;
        self.extract.validate()?;
        if self.k_neighbors == 0 {
            return Err(JuncturaError::invalid("k_neighbors", 0, "an integer >= 1"));
        }
        Ok(())
    }

    /// The defaults of the Python API.
    pub fn new() -> Self {
        AnalyzeParams { k_neighbors: 20, ..Default::default() }
    }
}

/// The result of [`analyze`].
#[derive(Debug, Clone)]
pub struct Analysis {
    /// f per vertex.
    pub shape_radius: Vec<f32>,
    /// The field the junctions were extracted from.
    pub descriptor: Vec<f32>,
    /// The junctions.
    pub extraction: Extraction,
    /// Seconds per stage, by name, in order: `denoise` (when measured), `bvh`,
    /// `neighbour_graph`, `shape_radius`, `descriptor`, `junctions`. The descriptor's
    /// k-nearest-neighbour graph is built on other threads during the BVH build:
    /// `neighbour_graph` is its own duration, inside `bvh`'s (only for the junction
    /// descriptors); the other stages follow one another.
    pub timings: Vec<(&'static str, f64)>,
    /// Vertices whose shape radius was filled from neighbours.
    pub filled_vertices: usize,
    /// Rays cast and missed.
    pub rays: (u64, u64),
    /// Vertices that cast rays (of the prepared surface): all, or the subset of
    /// [`crate::sdf::Sample::Sparse`].
    pub sampled_vertices: usize,
    /// Taubin passes run on a noisy mesh before the analysis (0: the mesh was analysed as
    /// given), the input's roughness and concave share ([`crate::mesh::denoise`]; NaN when
    /// not measured). After smoothing, the shape radius and the loops are those of the
    /// smoothed surface (same vertices, moved by at most a few noise amplitudes).
    pub denoise: DenoiseInfo,
    /// Input vertices welded into another before the analysis ([`Prepared`]): the copies
    /// along seams and hard edges; every copy gets its vertex's results.
    pub welded_vertices: usize,
}

/// Seconds per stage, by name, in order.
pub type Timings = Vec<(&'static str, f64)>;

/// The seed of the `random` control.
pub const RANDOM_SEED: u64 = 20_240_917;

/// The descriptor field of `kind` from a mesh and its shape radius.
///
/// # Errors
/// Those of the descriptor stages.
pub fn descriptor_field(
    mesh: &TriMesh,
    shape_radius: &[f32],
    kind: DescriptorKind,
    method: Method,
    k: usize,
) -> Result<Vec<f32>> {
    Ok(match (kind, method) {
        (DescriptorKind::Junction, Method::Paper) => junction_descriptor(mesh.vertices(), shape_radius, k)?,
        (DescriptorKind::Junction, Method::Junctura) => junctura_descriptor(mesh, shape_radius, k)?,
        (DescriptorKind::ShapeRadius, _) => shape_radius.to_vec(),
        (DescriptorKind::MeanCurvature, _) => mean_curvature(mesh).into_iter().map(f32::abs).collect(),
        (DescriptorKind::Saliency, _) => mesh_saliency(mesh),
        (DescriptorKind::Random, _) => {
            let mut rng = Rng::new(RANDOM_SEED);
            (0..mesh.vertex_count()).map(|_| rng.next_f32()).collect()
        }
    })
}

impl DescriptorKind {
    /// The power of a length the field of this kind has with `method` (1 for a length,
    /// −1 for a curvature, 0 for a dimensionless field): how it goes back to the input's
    /// unit from the prepared surface's.
    fn length_power(self, method: Method) -> i32 {
        match (self, method) {
            (DescriptorKind::Junction, Method::Paper) | (DescriptorKind::ShapeRadius, _) => 1,
            (DescriptorKind::MeanCurvature, _) => -1,
            (DescriptorKind::Junction, Method::Junctura)
            | (DescriptorKind::Saliency, _)
            | (DescriptorKind::Random, _) => 0,
        }
    }
}

/// What [`analysed_mesh`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DenoiseInfo {
    /// Taubin passes run (0: the mesh was analysed as given).
    pub passes: usize,
    /// The input's [`crate::mesh::denoise::roughness`], NaN when it was not measured.
    pub roughness: f32,
    /// The input's [`crate::mesh::denoise::concave_share`], NaN when not measured.
    pub concave_share: f32,
    /// How far the smoothing moved the vertices ([`crate::mesh::denoise::Denoised::removed`]:
    /// RMS over the bounding-box diagonal, about the noise's σ); 0 when nothing was smoothed.
    pub removed: f32,
}

impl DenoiseInfo {
    /// Nothing measured, nothing smoothed (`Denoise::Off`, or the paper's method).
    pub const NOT_MEASURED: DenoiseInfo =
        DenoiseInfo { passes: 0, roughness: f32::NAN, concave_share: f32::NAN, removed: 0.0 };

    /// Whether the mesh was measured at all.
    pub fn measured(&self) -> bool {
        !self.roughness.is_nan()
    }

    /// The diagnostics entries the Python API reports.
    pub fn entries(&self) -> [(&'static str, f64); 4] {
        [
            ("denoise_passes", self.passes as f64),
            ("roughness", f64::from(self.roughness)),
            ("concave_share", f64::from(self.concave_share)),
            ("noise_removed", f64::from(self.removed)),
        ]
    }
}

/// The mesh a method analyses: for `method="junctura"` with [`Denoise::Auto`], the smoothed
/// copy of a noisy mesh ([`crate::mesh::denoise::denoise`]); `None` means `mesh` itself.
/// [`analyze`] and the Python `extract_junctions` both go through it, so junctions
/// re-extracted from `analyze`'s fields are those of the same surface.
///
/// # Errors
/// Those of [`crate::mesh::denoise::denoise`] (a cancelled `monitor` included).
pub fn analysed_mesh(
    mesh: &TriMesh,
    method: Method,
    denoise: Denoise,
    monitor: &dyn Monitor,
) -> Result<(Option<TriMesh>, DenoiseInfo)> {
    if denoise == Denoise::Off || method != Method::Junctura {
        return Ok((None, DenoiseInfo::NOT_MEASURED));
    }
    let d = crate::mesh::denoise::denoise(mesh, crate::mesh::denoise::MAX_PASSES, monitor)?;
    Ok((
        d.mesh,
        DenoiseInfo { passes: d.passes, roughness: d.roughness.0, concave_share: d.concave_share, removed: d.removed },
    ))
}

/// Shape radius, descriptor and junctions of a mesh.
///
/// # Errors
/// Parameter errors, [`JuncturaError::NoInterior`], [`JuncturaError::Cancelled`].
///
/// # Examples
/// ```
/// use junctura::analysis::{analyze, AnalyzeParams};
/// use junctura::{shapes::Figure, TriMesh};
/// let (v, t) = Figure::humanoid(0.3, 0.0).mesh(0.06);
/// let mesh = TriMesh::new(v, t).unwrap();
/// let a = analyze(&mesh, &AnalyzeParams::new(), &junctura::progress::Silent).unwrap();
/// assert!(a.extraction.junctions.len() >= 3); // arms and legs at least
/// for j in &a.extraction.junctions {
///     assert!(j.loop_points.len() >= 3 && j.radius > 0.0);
/// }
/// ```
pub fn analyze(mesh: &TriMesh, params: &AnalyzeParams, monitor: &dyn Monitor) -> Result<Analysis> {
    params.validate()?;
    let surface = Surface::new(mesh, params.extract.method, params.denoise, monitor)?;
    analyze_surface(&surface, surface.timings.clone(), params, monitor)
}

/// [`analyze`] on a surface already made from the mesh ([`Surface::new`], or the cache of
/// [`crate::surface::cached`]) for the same method and denoise setting. `timings` are the
/// stages spent on the surface in this call (its [`Surface::timings`] when it was just made).
///
/// # Errors
/// Those of [`analyze`]; [`JuncturaError::InvalidParameter`] when the surface was made for
/// another method or denoise setting.
pub fn analyze_surface(
    surface: &Surface,
    timings: Timings,
    params: &AnalyzeParams,
    monitor: &dyn Monitor,
) -> Result<Analysis> {
    params.validate()?;
    check_surface(surface, params.extract.method, params.denoise)?;
    let prepared = &surface.prepared;
    let mut a = analyze_prepared(surface, params, monitor)?;
    a.timings.splice(0..0, timings);
    let s = prepared.scale;
    let unit = s.powi(params.descriptor.length_power(params.extract.method));
    Ok(Analysis {
        shape_radius: prepared.to_input(&a.shape_radius).into_iter().map(|f| f * s).collect(),
        descriptor: prepared.to_input(&a.descriptor).into_iter().map(|d| d * unit).collect(),
        extraction: a.extraction.to_input(prepared, if params.extract.method == Method::Paper { unit } else { 1.0 }),
        welded_vertices: prepared.welded_vertices,
        ..a
    })
}

/// The error for a surface made for other settings than `method` and `denoise`.
fn check_surface(surface: &Surface, method: Method, denoise: Denoise) -> Result<()> {
    if surface.method != method || surface.denoise_setting != denoise {
        return Err(JuncturaError::invalid(
            "surface",
            format!("one made for method {:?}, denoise {:?}", surface.method, surface.denoise_setting),
            &format!("one made for method {method:?}, denoise {denoise:?}"),
        ));
    }
    Ok(())
}

/// [`analyze`] on a prepared surface, in its unit. Rays are cast from the vertices of
/// [`Surface::mesh`]; a coarse mesh is walked on its refined copy and a dense one on its
/// simplified copy ([`Surface::walked`]), every field the extraction reads carried to that
/// copy's vertices, so that re-extracting from the fields returned ([`extract`]) gives the
/// same junctions.
fn analyze_prepared(surface: &Surface, params: &AnalyzeParams, monitor: &dyn Monitor) -> Result<Analysis> {
    let mut timings = Vec::new();
    let denoise = surface.denoise;
    let (mesh, refined) = (surface.mesh(), &surface.refined);
    checkpoint(monitor, 0.0, "bvh")?;
    // A dense mesh's simplified copy (one thread) and the descriptor's neighbour graph on
    // the mesh walked are made while the BVH build, which hardly runs in parallel, leaves
    // the other threads idle.
    let t0 = Instant::now();
    let junction_kind = params.descriptor == DescriptorKind::Junction;
    let (ctx, walk) = rayon::join(
        || SdfContext::with_bvh(mesh, surface.bvh()),
        || -> Result<_> {
            let t = Instant::now();
            let proxied = surface.proxy()?;
            let simplified = t.elapsed();
            let work = surface.walked()?;
            let t = Instant::now();
            let graph = junction_kind.then(|| KnnGraph::new(work.vertices(), params.k_neighbors)).transpose()?;
            Ok((proxied, simplified, work, graph, t.elapsed()))
        },
    );
    timings.push(("bvh", t0.elapsed().as_secs_f64()));
    let (proxied, simplified, work, graph, graph_took) = walk?;
    if proxied.is_some() {
        timings.push(("proxy", simplified.as_secs_f64()));
    }
    if graph.is_some() {
        timings.push(("neighbour_graph", graph_took.as_secs_f64()));
    }
    let t0 = Instant::now();
    let scaled = Scaled { inner: monitor, lo: 0.02, hi: 0.85 };
    let sdf = ctx.compute(&params.sdf, &scaled)?;
    timings.push(("shape_radius", t0.elapsed().as_secs_f64()));
    checkpoint(monitor, 0.85, "descriptor")?;
    let t0 = Instant::now();
    let lift = |x: &[f32]| match (refined, proxied) {
        (Some(r), _) => r.lift(x),
        (None, Some(p)) => p.restrict(x),
        (None, None) => x.to_vec(),
    };
    let f_work = lift(&sdf.radius_per_vertex);
    // junctura's descriptor and its extraction both start from log f smoothed on the mesh:
    // it is computed once.
    let smoothed_log =
        (junction_kind && params.extract.method == Method::Junctura).then(|| smoothed_log_radius(work, &f_work));
    // The junction descriptors on the graph built beside the BVH; the baselines as usual.
    let descriptor_work = match (&graph, &smoothed_log) {
        (Some(g), Some(s)) => junctura_descriptor_with(g, s),
        (Some(g), None) => junction_descriptor_with(g, &f_work),
        (None, _) => lift(&descriptor_field(
            mesh,
            &sdf.radius_per_vertex,
            params.descriptor,
            params.extract.method,
            params.k_neighbors,
        )?),
    };
    let descriptor = match proxied {
        Some(p) => p.spread(&descriptor_work),
        None => descriptor_work[..mesh.vertex_count()].to_vec(),
    };
    timings.push(("descriptor", t0.elapsed().as_secs_f64()));
    checkpoint(monitor, 0.92, "junctions")?;
    let t0 = Instant::now();
    // The extraction is told how much noise was smoothed off (none for a clean mesh).
    let extract = ExtractParams { removed_noise: denoise.removed, ..params.extract };
    let kept = Some(&surface.candidates);
    let extraction = match (refined, proxied) {
        (None, None) => {
            extract_junctions_with(mesh, &sdf.radius_per_vertex, &descriptor, &extract, smoothed_log.as_deref(), kept)?
        }
        (Some(r), _) => {
            let e =
                extract_junctions_with(work, &f_work, &r.lift(&descriptor), &extract, smoothed_log.as_deref(), kept)?;
            e.to_base(r, mesh)
        }
        (None, Some(p)) => {
            let e = extract_junctions_with(work, &f_work, &descriptor_work, &extract, smoothed_log.as_deref(), kept)?;
            e.from_proxy(p, mesh)
        }
    };
    timings.push(("junctions", t0.elapsed().as_secs_f64()));
    checkpoint(monitor, 1.0, "done")?;
    Ok(Analysis {
        shape_radius: sdf.radius_per_vertex,
        descriptor,
        extraction,
        timings,
        filled_vertices: sdf.filled_vertices,
        rays: (sdf.rays_cast, sdf.rays_missed),
        sampled_vertices: sdf.sampled_vertices,
        denoise,
        welded_vertices: 0,
    })
}

/// The shape radius of every vertex of `mesh`, in its unit, computed on its prepared
/// surface ([`Prepared`]: welded, at unit scale), so that every copy of a vertex gets the
/// same value and the unit does not matter.
///
/// # Errors
/// Those of [`SdfContext::compute`].
pub fn shape_radius(mesh: &TriMesh, params: &SdfParams, monitor: &dyn Monitor) -> Result<crate::sdf::SdfResult> {
    let prepared = Prepared::new(mesh);
    let r = SdfContext::new(&prepared.mesh).compute(params, monitor)?;
    let s = prepared.scale;
    Ok(crate::sdf::SdfResult {
        radius_per_vertex: prepared.to_input(&r.radius_per_vertex).into_iter().map(|f| f * s).collect(),
        ..r
    })
}

/// Junctions from per-vertex fields already computed (no rays are cast), on the surface
/// [`analyze`] analyses: the mesh prepared ([`Prepared`]) and, for `method="junctura"` with
/// [`Denoise::Auto`], smoothed when noisy ([`analysed_mesh`]). With the fields `analyze`
/// returned, this gives its junctions. `descriptor` is used as given (its peaks and
/// quantiles); `shape_radius` is in the mesh's unit.
///
/// # Errors
/// Those of [`analysed_mesh`] and [`crate::junction::extract_junctions`].
pub fn extract(
    mesh: &TriMesh,
    shape_radius: &[f32],
    descriptor: &[f32],
    params: &ExtractParams,
    denoise: Denoise,
    monitor: &dyn Monitor,
) -> Result<(Extraction, DenoiseInfo, Timings)> {
    params.validate()?;
    check_fields(mesh.vertex_count(), shape_radius, descriptor)?;
    let surface = Surface::new(mesh, params.method, denoise, monitor)?;
    extract_on(&surface, surface.timings.clone(), shape_radius, descriptor, params)
}

/// The error for per-vertex fields that are not one value per vertex of `n`.
fn check_fields(n: usize, shape_radius: &[f32], descriptor: &[f32]) -> Result<()> {
    for (name, x) in [("shape_radius", shape_radius), ("descriptor", descriptor)] {
        if x.len() != n {
            return Err(JuncturaError::Shape {
                name: name.into(),
                got: format!("({},)", x.len()),
                expected: format!("({n},)"),
            });
        }
    }
    Ok(())
}

/// [`extract`] on a surface already made from the mesh ([`Surface::new`], or the cache of
/// [`crate::surface::cached`]) for `params.method`; `timings` as in [`analyze_surface`].
///
/// # Errors
/// Those of [`extract`]; [`JuncturaError::InvalidParameter`] when the surface was made for
/// another method.
pub fn extract_on(
    surface: &Surface,
    mut timings: Timings,
    shape_radius: &[f32],
    descriptor: &[f32],
    params: &ExtractParams,
) -> Result<(Extraction, DenoiseInfo, Timings)> {
    params.validate()?;
    check_surface(surface, params.method, surface.denoise_setting)?;
    let prepared = &surface.prepared;
    check_fields(prepared.input_vertex_count(), shape_radius, descriptor)?;
    let f: Vec<f32> = prepared.from_input(shape_radius).into_iter().map(|f| f / prepared.scale).collect();
    let d = prepared.from_input(descriptor);
    let info = surface.denoise;
    let params = ExtractParams { removed_noise: info.removed, ..*params };
    let t = Instant::now();
    let proxied = surface.proxy()?;
    if proxied.is_some() {
        timings.push(("proxy", t.elapsed().as_secs_f64()));
    }
    let t0 = Instant::now();
    let (mesh, refined) = (surface.mesh(), &surface.refined);
    // The candidate cuts of these fields come from the surface's cache when it has them.
    let extract =
        |m: &TriMesh, f: &[f32], d: &[f32]| extract_junctions_with(m, f, d, &params, None, Some(&surface.candidates));
    let e = match (refined, proxied) {
        (None, None) => extract(mesh, &f, &d)?,
        (Some(r), _) => extract(&r.mesh, &r.lift(&f), &r.lift(&d))?.to_base(r, mesh),
        (None, Some(p)) => extract(&p.mesh, &p.restrict(&f), &p.restrict(&d))?.from_proxy(p, mesh),
    };
    timings.push(("junctions", t0.elapsed().as_secs_f64()));
    // The descriptor came in the input's unit: so do the paper method's scores.
    Ok((e.to_input(prepared, 1.0), info, timings))
}

/// Maps a stage's [0, 1] progress into [lo, hi] of the whole run.
struct Scaled<'a> {
    inner: &'a dyn Monitor,
    lo: f32,
    hi: f32,
}

impl Monitor for Scaled<'_> {
    fn report(&self, fraction: f32, stage: &str) {
        self.inner.report(self.lo + (self.hi - self.lo) * fraction, stage);
    }
    fn is_cancelled(&self) -> bool {
        self.inner.is_cancelled()
    }
}
