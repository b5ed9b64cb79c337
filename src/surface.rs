//! The surface an analysis walks, made from a mesh before any ray is cast, and a cache of
//! the last one made through the Python API.
//!
//! [`Surface::new`] does every step that depends on the mesh alone: the prepared surface
//! ([`Prepared`]: welded, at unit scale), its smoothed copy when it is noisy
//! ([`analysed_mesh`]), and the copy the extraction walks on, refined when coarse
//! ([`refine`]) or simplified when dense ([`dense_proxy`], made on first use, as is the
//! BVH). On a 1M-vertex mesh these take
//! seconds (welding and rebuilding the mesh about 1.9 s, the proxy 1.3-1.6 s) where the
//! extraction itself takes 0.6 s; so [`cached`] keeps the last surface made, with its mesh,
//! and gives it back when the same vertices and triangles (bit for bit), method and denoise
//! setting come again: the add-on's threshold slider re-extracts without making it again.
//! It holds one mesh at a time: a pipeline over many meshes replaces it on every call.

use crate::analysis::{Denoise, DenoiseInfo, Timings, analysed_mesh};
use crate::bvh::MeshBvh;
use crate::error::Result;
use crate::junction::{CandidateCache, Method};
use crate::mesh::proxy::{Proxy, dense_proxy};
use crate::mesh::refine::{MIN_VERTICES, Refined, refine};
use crate::mesh::{Prepared, TriMesh};
use crate::progress::{Monitor, checkpoint};
use std::sync::{Arc, Mutex, OnceLock, PoisonError};
use std::time::Instant;

/// The mesh an analysis walks, and the copies it walks on.
pub struct Surface {
    /// The input welded and at unit scale, with the maps back to the input's vertices.
    pub prepared: Prepared<'static>,
    /// The smoothed copy of a noisy prepared mesh ([`analysed_mesh`]).
    smoothed: Option<TriMesh>,
    /// What the smoothing measured and did.
    pub denoise: DenoiseInfo,
    /// A coarse mesh's refined copy ([`refine`]; `method="junctura"` only).
    pub refined: Option<Refined>,
    /// Whether a dense mesh is walked on a simplified copy (`method="junctura"`, not refined).
    simplifies: bool,
    /// That copy ([`dense_proxy`]), made on first use ([`Surface::proxy`]).
    proxy: OnceLock<Result<Option<Proxy>>>,
    /// The method and the denoise setting it was made for.
    pub method: Method,
    /// See [`Surface::method`].
    pub denoise_setting: Denoise,
    /// Seconds spent making it: "prepare" (welding, scaling, the refined or simplified copy)
    /// and "denoise" when the mesh was measured.
    pub timings: Timings,
    /// The BVH of [`Surface::mesh`], built on first use ([`Surface::bvh`]).
    bvh: OnceLock<MeshBvh>,
    /// The candidate cuts of the last extraction on [`Surface::walked`] (junctura's method),
    /// for the next from the same fields ([`CandidateCache`]).
    pub candidates: CandidateCache,
}

impl std::fmt::Debug for Surface {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Surface")
            .field("vertices", &self.mesh().vertex_count())
            .field("refined", &self.refined.is_some())
            .field("proxy_made", &self.proxy.get().is_some())
            .field("method", &self.method)
            .field("denoise_setting", &self.denoise_setting)
            .field("bvh_built", &self.bvh.get().is_some())
            .finish_non_exhaustive()
    }
}

impl Surface {
    /// The surface `method` walks on `input`, smoothed if `denoise` says so and it is noisy.
    ///
    /// # Errors
    /// Those of [`analysed_mesh`], [`refine`] and [`dense_proxy`] ([`crate::JuncturaError::Cancelled`]
    /// when `monitor` is cancelled).
    pub fn new(input: &TriMesh, method: Method, denoise: Denoise, monitor: &dyn Monitor) -> Result<Surface> {
        let t0 = Instant::now();
        let prepared = Prepared::new(input).into_owned();
        let mut prepare = t0.elapsed().as_secs_f64();
        checkpoint(monitor, 0.0, "denoise")?;
        let t0 = Instant::now();
        let (smoothed, info) = analysed_mesh(&prepared.mesh, method, denoise, monitor)?;
        let smoothing = t0.elapsed().as_secs_f64();
        let t0 = Instant::now();
        let mesh = smoothed.as_ref().unwrap_or(&prepared.mesh);
        // A coarse mesh is walked on a refined copy of its surface, a dense one on a
        // simplified copy (junctura's method only); rays are cast from its own vertices.
        let refined = if method == Method::Junctura { refine(mesh, MIN_VERTICES)? } else { None };
        let simplifies = method == Method::Junctura && refined.is_none();
        prepare += t0.elapsed().as_secs_f64();
        let mut timings = vec![("prepare", prepare)];
        if info.measured() {
            timings.push(("denoise", smoothing));
        }
        Ok(Surface {
            prepared,
            smoothed,
            denoise: info,
            refined,
            simplifies,
            proxy: OnceLock::new(),
            method,
            denoise_setting: denoise,
            timings,
            bvh: OnceLock::new(),
            candidates: CandidateCache::default(),
        })
    }

    /// The mesh the rays are cast on: the prepared mesh, or its smoothed copy.
    pub fn mesh(&self) -> &TriMesh {
        self.smoothed.as_ref().unwrap_or(&self.prepared.mesh)
    }

    /// The BVH of [`Surface::mesh`]: built by the first call, kept with the surface, so
    /// that a surface kept by [`cached`] casts rays again without building it.
    pub fn bvh(&self) -> &MeshBvh {
        self.bvh.get_or_init(|| MeshBvh::new(self.mesh()))
    }

    /// Whether [`Surface::bvh`] has been built.
    pub fn has_bvh(&self) -> bool {
        self.bvh.get().is_some()
    }

    /// A dense mesh's simplified copy ([`dense_proxy`]; `method="junctura"` only): made by
    /// the first call (which `analyze` makes beside the BVH build, which leaves a thread
    /// idle), kept with the surface.
    ///
    /// # Errors
    /// Those of [`dense_proxy`].
    pub fn proxy(&self) -> Result<Option<&Proxy>> {
        if !self.simplifies {
            return Ok(None);
        }
        self.proxy.get_or_init(|| dense_proxy(self.mesh())).as_ref().map(Option::as_ref).map_err(Clone::clone)
    }

    /// The mesh the extraction walks: the refined or simplified copy of [`Surface::mesh`],
    /// or that mesh itself.
    ///
    /// # Errors
    /// Those of [`Surface::proxy`].
    pub fn walked(&self) -> Result<&TriMesh> {
        Ok(match (&self.refined, self.proxy()?) {
            (Some(r), _) => &r.mesh,
            (None, Some(p)) => &p.mesh,
            (None, None) => self.mesh(),
        })
    }
}

/// A validated mesh and its surface, as [`cached`] keeps them.
#[derive(Debug)]
pub struct CachedSurface {
    /// The mesh made from the vertices and triangles given ([`TriMesh::new`]).
    pub mesh: TriMesh,
    /// Its surface.
    pub surface: Surface,
    /// The triangles as given ([`TriMesh::new`] may turn some faces).
    triangles: Vec<[u32; 3]>,
}

impl CachedSurface {
    fn made_from(&self, vertices: &[[f32; 3]], triangles: &[[u32; 3]], method: Method, denoise: Denoise) -> bool {
        let same_bits = |a: &[[f32; 3]], b: &[[f32; 3]]| {
            a.len() == b.len() && a.iter().zip(b).all(|(p, q)| p.map(f32::to_bits) == q.map(f32::to_bits))
        };
        self.surface.method == method
            && self.surface.denoise_setting == denoise
            && self.triangles == triangles
            && same_bits(self.mesh.vertices(), vertices)
    }
}

/// The last surface [`cached`] made.
static LAST: Mutex<Option<Arc<CachedSurface>>> = Mutex::new(None);

/// The mesh of `vertices` and `triangles` and its [`Surface`] for `method` and `denoise`:
/// the last one made when it was made from the same arrays, bit for bit, and the same
/// settings; else made now (and kept in its place). The timings are this call's: when the
/// surface was kept, the lookup's time as "prepare" (and 0 for "denoise" when the mesh
/// was measured for noise, so that the stages named are the same), else [`Surface::timings`].
///
/// # Errors
/// Those of [`TriMesh::new`] and [`Surface::new`]; nothing is kept then.
pub fn cached(
    vertices: Vec<[f32; 3]>,
    triangles: Vec<[u32; 3]>,
    method: Method,
    denoise: Denoise,
    monitor: &dyn Monitor,
) -> Result<(Arc<CachedSurface>, Timings)> {
    let t0 = Instant::now();
    let last = LAST.lock().unwrap_or_else(PoisonError::into_inner).clone();
    if let Some(last) = last.filter(|c| c.made_from(&vertices, &triangles, method, denoise)) {
        let mut timings = vec![("prepare", t0.elapsed().as_secs_f64())];
        if last.surface.denoise.measured() {
            timings.push(("denoise", 0.0));
        }
        return Ok((last, timings));
    }
    // The kept surface goes first: two large meshes are not held at once.
    *LAST.lock().unwrap_or_else(PoisonError::into_inner) = None;
    let mesh = TriMesh::new(vertices, triangles.clone())?;
    let surface = Surface::new(&mesh, method, denoise, monitor)?;
    let timings = surface.timings.clone();
    let made = Arc::new(CachedSurface { mesh, surface, triangles });
    *LAST.lock().unwrap_or_else(PoisonError::into_inner) = Some(Arc::clone(&made));
    Ok((made, timings))
}

#[cfg(test)]
#[allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]
mod tests {
    use super::*;
    use crate::progress::Silent;
    use crate::shapes::Figure;

    /// The same arrays give the kept surface back; a vertex moved by one bit, another
    /// method or another denoise setting make a new one.
    #[test]
    fn the_same_arrays_get_the_kept_surface_and_any_change_a_new_one() {
        let (v, t) = Figure::humanoid(0.3, 0.0).mesh(0.1);
        let junctura = Method::Junctura;
        let (a, _) = cached(v.clone(), t.clone(), junctura, Denoise::Auto, &Silent).unwrap();
        let (b, timings) = cached(v.clone(), t.clone(), junctura, Denoise::Auto, &Silent).unwrap();
        assert!(Arc::ptr_eq(&a, &b), "the same arrays made a new surface");
        // The BVH is built once and kept with it.
        assert!(!b.surface.has_bvh());
        let first: *const MeshBvh = a.surface.bvh();
        assert!(b.surface.has_bvh() && std::ptr::eq(first, b.surface.bvh()));
        assert_eq!(timings.iter().map(|t| t.0).collect::<Vec<_>>(), vec!["prepare", "denoise"]);
        let mut moved = v.clone();
        moved[7][1] = f32::from_bits(moved[7][1].to_bits() + 1);
        let (c, _) = cached(moved, t.clone(), junctura, Denoise::Auto, &Silent).unwrap();
        assert!(!Arc::ptr_eq(&b, &c));
        assert_ne!(c.mesh.vertices()[7], b.mesh.vertices()[7]);
        let (d, _) = cached(v.clone(), t.clone(), Method::Paper, Denoise::Auto, &Silent).unwrap();
        assert!(!Arc::ptr_eq(&c, &d) && d.surface.method == Method::Paper);
        let (e, _) = cached(v, t, Method::Paper, Denoise::Off, &Silent).unwrap();
        assert!(!Arc::ptr_eq(&d, &e) && e.surface.denoise_setting == Denoise::Off);
    }
}
