//! The native Python module `junctura._native`, re-exported by the package `junctura`
//! (`python/junctura/__init__.py`): the only file that uses pyo3.
//!
//! Each function converts its numpy inputs (float32 or float64 vertices, any integer index
//! dtype, C-contiguous or not), validates them into a [`TriMesh`], runs the core with the GIL
//! released (`py.detach`), and returns numpy arrays. Every [`JuncturaError`] becomes a
//! `junctura.JuncturaError` (a `ValueError`); no panic crosses the boundary: every function
//! and method body runs under [`guarded`], which turns a panic (on the calling thread,
//! inside `py.detach`, or in a rayon worker, which rayon re-raises on the caller) into
//! `junctura.JuncturaError("internal error: ... (please report it)")` instead of pyo3's
//! `PanicException`, a `BaseException` that `except Exception` misses.

use crate::error::JuncturaError as CoreError;
use crate::mesh::TriMesh;
use crate::progress::{CancelFlag, Monitor};
use crate::sdf::{Aggregate, SdfParams};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray2};
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Mutex;

create_exception!(
    junctura,
    JuncturaError,
    PyValueError,
    "Raised for every bad input or failed analysis; the message names the argument and what was wrong."
);

impl From<CoreError> for PyErr {
    fn from(e: CoreError) -> PyErr {
        // One place turns every core error into the Python exception; the message is the
        // core's own, which names the argument or the element at fault.
        match e {
            CoreError::EmptyMesh { .. }
            | CoreError::NonFinite { .. }
            | CoreError::HugeCoordinate { .. }
            | CoreError::IndexOutOfRange { .. }
            | CoreError::AllFacesDegenerate { .. }
            | CoreError::Shape { .. }
            | CoreError::InvalidParameter { .. }
            | CoreError::Io { .. }
            | CoreError::NoInterior { .. }
            | CoreError::Cancelled
            | CoreError::Internal { .. } => JuncturaError::new_err(e.to_string()),
        }
    }
}

/// The message of a panic's payload (`panic!` gives a `&str` or a `String`).
fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic with no message".to_owned())
}

/// Runs a binding's body, turning a panic into [`CoreError::Internal`] (raised as
/// `junctura.JuncturaError`). The body's objects are dropped or returned as they are: a
/// panic leaves nothing half-built that Python could see.
fn guarded<T>(body: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    catch_unwind(AssertUnwindSafe(body))
        .unwrap_or_else(|payload| Err(CoreError::Internal { message: panic_message(&*payload) }.into()))
}

fn shape_of(arr: &Bound<'_, PyAny>) -> String {
    arr.getattr("shape").and_then(|s| s.str().map(|s| s.to_string())).unwrap_or_else(|_| "?".into())
}

/// `np.asarray(obj)` with its dtype kind (`"f"`, `"i"`, `"u"`, ...).
fn as_ndarray<'py>(obj: &Bound<'py, PyAny>) -> PyResult<(Bound<'py, PyAny>, String)> {
    let np = obj.py().import("numpy")?;
    let arr = np.call_method1("asarray", (obj,))?;
    let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
    Ok((arr, kind))
}

fn require_rows3(arr: &Bound<'_, PyAny>, name: &str, what: &str) -> PyResult<()> {
    let ndim: usize = arr.getattr("ndim")?.extract()?;
    let cols: usize = if ndim == 2 { arr.getattr("shape")?.get_item(1)?.extract()? } else { 0 };
    if ndim != 2 || cols != 3 {
        return Err(CoreError::Shape { name: name.into(), got: shape_of(arr), expected: format!("({what}, 3)") }.into());
    }
    Ok(())
}

/// Converts `(n, 3)` float32 / float64 (or integer) coordinates.
fn vertices_from(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<[f32; 3]>> {
    let (arr, kind) = as_ndarray(obj)?;
    if !matches!(kind.as_str(), "f" | "i" | "u") {
        return Err(CoreError::invalid(
            name,
            format!("an array of dtype {}", arr.getattr("dtype")?),
            "float32 or float64 coordinates",
        )
        .into());
    }
    require_rows3(&arr, name, "N")?;
    let np = obj.py().import("numpy")?;
    let arr = np.call_method1("ascontiguousarray", (arr, np.getattr("float32")?))?;
    let arr: PyReadonlyArray2<'_, f32> = arr.extract()?;
    let flat = arr.as_slice().map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
}

/// Converts `(m, 3)` integer indices, checking their range against `vertex_count`.
fn triangles_from(obj: &Bound<'_, PyAny>, vertex_count: usize) -> PyResult<Vec<[u32; 3]>> {
    let (arr, kind) = as_ndarray(obj)?;
    if !matches!(kind.as_str(), "i" | "u") {
        return Err(CoreError::invalid(
            "triangles",
            format!("an array of dtype {}", arr.getattr("dtype")?),
            "integer vertex indices",
        )
        .into());
    }
    require_rows3(&arr, "triangles", "M")?;
    let np = obj.py().import("numpy")?;
    let arr = np.call_method1("ascontiguousarray", (arr, np.getattr("int64")?))?;
    let arr: PyReadonlyArray2<'_, i64> = arr.extract()?;
    let flat = arr.as_slice().map_err(|e| PyValueError::new_err(e.to_string()))?;
    let mut out = Vec::with_capacity(flat.len() / 3);
    for (face, c) in flat.chunks_exact(3).enumerate() {
        let mut t = [0u32; 3];
        for k in 0..3 {
            if c[k] < 0 || c[k] as u64 >= vertex_count as u64 {
                return Err(CoreError::IndexOutOfRange { face, vertex: c[k], vertex_count }.into());
            }
            t[k] = c[k] as u32;
        }
        out.push(t);
    }
    Ok(out)
}

/// A per-vertex float array of length `n`.
fn values_from(obj: &Bound<'_, PyAny>, name: &str, n: usize) -> PyResult<Vec<f32>> {
    let (arr, kind) = as_ndarray(obj)?;
    if !matches!(kind.as_str(), "f" | "i" | "u") {
        return Err(
            CoreError::invalid(name, format!("an array of dtype {}", arr.getattr("dtype")?), "float values").into()
        );
    }
    let ndim: usize = arr.getattr("ndim")?.extract()?;
    let len: usize = if ndim == 1 { arr.getattr("shape")?.get_item(0)?.extract()? } else { 0 };
    if ndim != 1 || len != n {
        return Err(CoreError::Shape { name: name.into(), got: shape_of(&arr), expected: format!("({n},)") }.into());
    }
    let np = obj.py().import("numpy")?;
    let arr = np.call_method1("ascontiguousarray", (arr, np.getattr("float32")?))?;
    let arr: numpy::PyReadonlyArray1<'_, f32> = arr.extract()?;
    Ok(arr.as_slice().map_err(|e| PyValueError::new_err(e.to_string()))?.to_vec())
}

/// The arrays are read with the GIL held; the mesh is validated and prepared without it
/// (about 1.7 s at 1M vertices, which other Python threads no longer wait for).
fn mesh_from(vertices: &Bound<'_, PyAny>, triangles: &Bound<'_, PyAny>) -> PyResult<TriMesh> {
    let v = vertices_from(vertices, "vertices")?;
    let t = triangles_from(triangles, v.len())?;
    Ok(vertices.py().detach(|| TriMesh::new(v, t))?)
}

/// `k_neighbors` as a count of at least 1.
fn k_neighbors_param(k_neighbors: i64) -> Result<usize, CoreError> {
    usize::try_from(k_neighbors)
        .ok()
        .filter(|&k| k >= 1)
        .ok_or_else(|| CoreError::invalid("k_neighbors", k_neighbors, "an integer >= 1"))
}

fn sdf_params(ray_count: i64, cone_angle: f64, aggregate: &str, ray_seed: i64, sample: &str) -> PyResult<SdfParams> {
    let ray_count =
        u32::try_from(ray_count).map_err(|_| CoreError::invalid("ray_count", ray_count, "an integer in 1..=4096"))?;
    let ray_seed = u32::try_from(ray_seed)
        .map_err(|_| CoreError::invalid("ray_seed", ray_seed, "an integer in 0..=4294967295"))?;
    let p = SdfParams {
        ray_count,
        cone_angle: cone_angle as f32,
        aggregate: aggregate.parse::<Aggregate>()?,
        ray_seed,
        sample: sample.parse::<crate::sdf::Sample>()?,
        ..SdfParams::default()
    };
    p.validate()?;
    Ok(p)
}

/// A cancel flag shared between a running analysis and the thread that may stop it.
#[pyclass(name = "CancelToken", module = "junctura", frozen)]
#[derive(Default)]
pub struct PyCancelToken(CancelFlag);

#[pymethods]
impl PyCancelToken {
    #[new]
    fn new() -> PyResult<Self> {
        guarded(|| Ok(Self::default()))
    }
    /// Asks the analysis watching this token to stop; it raises `JuncturaError`.
    fn cancel(&self) -> PyResult<()> {
        guarded(|| {
            self.0.cancel();
            Ok(())
        })
    }
    /// `True` once `cancel()` was called.
    #[getter]
    fn cancelled(&self) -> PyResult<bool> {
        guarded(|| Ok(self.0.is_set()))
    }
}

/// Forwards progress to a Python callable (re-acquiring the GIL) and watches a cancel token.
/// An exception raised by the callback stops the run and is re-raised afterwards.
pub(crate) struct PyMonitor {
    callback: Option<Py<PyAny>>,
    cancel: Option<CancelFlag>,
    error: Mutex<Option<PyErr>>,
}

impl PyMonitor {
    pub(crate) fn new(callback: Option<Bound<'_, PyAny>>, cancel: Option<PyRef<'_, PyCancelToken>>) -> Self {
        PyMonitor {
            callback: callback.map(Bound::unbind),
            cancel: cancel.map(|c| c.0.clone()),
            error: Mutex::new(None),
        }
    }
    /// The callback's exception if it raised, else `e` converted.
    pub(crate) fn into_error(self, e: CoreError) -> PyErr {
        match self.error.into_inner().ok().flatten() {
            Some(err) => err,
            None => e.into(),
        }
    }
}

impl Monitor for PyMonitor {
    fn report(&self, fraction: f32, stage: &str) {
        if let Some(cb) = &self.callback {
            Python::attach(|py| {
                if let Err(e) = cb.call1(py, (fraction, stage))
                    && let Ok(mut slot) = self.error.lock()
                {
                    slot.get_or_insert(e);
                }
            });
        }
    }
    fn is_cancelled(&self) -> bool {
        self.cancel.as_ref().is_some_and(CancelFlag::is_set) || self.error.lock().map(|e| e.is_some()).unwrap_or(true)
    }
}

/// An `(n, 3)` numpy array from rows.
pub(crate) fn rows<T: numpy::Element + Copy, const N: usize>(
    py: Python<'_>,
    rows: Vec<[T; N]>,
) -> PyResult<Bound<'_, PyArray2<T>>> {
    let n = rows.len();
    let flat: Vec<T> = rows.into_iter().flatten().collect();
    let a = Array2::from_shape_vec((n, N), flat).map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(a.into_pyarray(py))
}

/// Reads a triangle mesh from an OFF, OBJ or PLY file.
#[pyfunction]
fn read_mesh<'py>(py: Python<'py>, path: std::path::PathBuf) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    guarded(|| {
        let (v, t) = py.detach(|| crate::mesh::read_mesh(&path))?;
        Ok((rows(py, v)?.into_any(), rows(py, t)?.into_any()))
    })
}

/// Shape radius f(p) per vertex: half the shape diameter.
#[pyfunction]
#[pyo3(signature = (vertices, triangles, *, ray_count=30, cone_angle=120.0, aggregate="median", ray_seed=0, sample="auto"))]
#[allow(clippy::too_many_arguments, reason = "keyword arguments of the Python API")]
fn shape_radius<'py>(
    py: Python<'py>,
    vertices: &Bound<'py, PyAny>,
    triangles: &Bound<'py, PyAny>,
    ray_count: i64,
    cone_angle: f64,
    aggregate: &str,
    ray_seed: i64,
    sample: &str,
) -> PyResult<Bound<'py, PyArray1<f32>>> {
    guarded(|| {
        let params = sdf_params(ray_count, cone_angle, aggregate, ray_seed, sample)?;
        let mesh = mesh_from(vertices, triangles)?;
        let out = py.detach(|| crate::analysis::shape_radius(&mesh, &params, &crate::progress::Silent))?;
        Ok(out.radius_per_vertex.into_pyarray(py))
    })
}

/// Junction descriptor F(p) per vertex ([JASD] Eq. 2).
#[pyfunction]
#[pyo3(signature = (vertices, shape_radius, *, k_neighbors=20))]
fn junction_descriptor<'py>(
    py: Python<'py>,
    vertices: &Bound<'py, PyAny>,
    shape_radius: &Bound<'py, PyAny>,
    k_neighbors: i64,
) -> PyResult<Bound<'py, PyArray1<f32>>> {
    guarded(|| {
        let v = vertices_from(vertices, "vertices")?;
        let f = values_from(shape_radius, "shape_radius", v.len())?;
        let k = usize::try_from(k_neighbors)
            .map_err(|_| CoreError::invalid("k_neighbors", k_neighbors, "an integer >= 1"))?;
        let out = py.detach(|| crate::descriptor::junction_descriptor(&v, &f, k))?;
        Ok(out.into_pyarray(py))
    })
}

/// Diagnostics of a mesh as a dict (what validation found).
#[pyfunction]
fn mesh_diagnostics<'py>(
    py: Python<'py>,
    vertices: &Bound<'py, PyAny>,
    triangles: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    guarded(|| {
        let mesh = mesh_from(vertices, triangles)?;
        let d = mesh.diagnostics();
        let out = PyDict::new(py);
        out.set_item("vertex_count", d.vertex_count)?;
        out.set_item("face_count", d.face_count)?;
        out.set_item("boundary_edges", d.boundary_edges)?;
        out.set_item("non_manifold_edges", d.non_manifold_edges)?;
        out.set_item("degenerate_faces", d.degenerate_faces)?;
        out.set_item("isolated_vertices", d.isolated_vertices)?;
        out.set_item("components", d.components)?;
        out.set_item("flipped_components", d.flipped_components)?;
        out.set_item("reoriented_faces", d.reoriented_faces)?;
        Ok(out)
    })
}

/// Mean curvature H per vertex (cotangent Laplacian, [Meyer03]); convex is positive.
#[pyfunction]
fn mean_curvature<'py>(
    py: Python<'py>,
    vertices: &Bound<'py, PyAny>,
    triangles: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f32>>> {
    guarded(|| {
        let mesh = mesh_from(vertices, triangles)?;
        Ok(py.detach(|| crate::baselines::mean_curvature(&mesh)).into_pyarray(py))
    })
}

/// Mesh saliency per vertex ([Lee05]).
#[pyfunction]
fn mesh_saliency<'py>(
    py: Python<'py>,
    vertices: &Bound<'py, PyAny>,
    triangles: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f32>>> {
    guarded(|| {
        let mesh = mesh_from(vertices, triangles)?;
        Ok(py.detach(|| crate::baselines::mesh_saliency(&mesh)).into_pyarray(py))
    })
}

/// One junction: joint frame, handle loop, vertices and weights.
#[pyclass(name = "Junction", module = "junctura", frozen)]
pub struct PyJunction {
    #[pyo3(get)]
    index: usize,
    #[pyo3(get)]
    center: Py<PyAny>,
    #[pyo3(get)]
    normal: Py<PyAny>,
    #[pyo3(get)]
    radius: f64,
    #[pyo3(get, name = "loop")]
    loop_points: Py<PyAny>,
    #[pyo3(get)]
    vertices: Py<PyAny>,
    #[pyo3(get)]
    weights: Py<PyAny>,
    #[pyo3(get)]
    score: f64,
    #[pyo3(get)]
    parts: Py<PyAny>,
}

#[pymethods]
impl PyJunction {
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        guarded(|| {
            let n: usize = self.vertices.bind(py).len()?;
            let k: usize = self.loop_points.bind(py).len()?;
            Ok(format!("Junction(index={}, radius={:.4}, vertices={n}, loop_points={k})", self.index, self.radius))
        })
    }
}

/// One part of the mesh cut along the handle loops.
#[pyclass(name = "Part", module = "junctura", frozen)]
pub struct PyPart {
    #[pyo3(get)]
    index: usize,
    #[pyo3(get)]
    face_count: usize,
    #[pyo3(get)]
    area: f64,
    #[pyo3(get)]
    center: Py<PyAny>,
    #[pyo3(get)]
    junctions: Py<PyAny>,
}

#[pymethods]
impl PyPart {
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        guarded(|| {
            let j: usize = self.junctions.bind(py).len()?;
            Ok(format!(
                "Part(index={}, face_count={}, area={:.4}, junctions={j})",
                self.index, self.face_count, self.area
            ))
        })
    }
}

/// Joints, hierarchy and bones.
#[pyclass(name = "Skeleton", module = "junctura", frozen)]
pub struct PySkeleton {
    #[pyo3(get)]
    joints: Py<PyAny>,
    #[pyo3(get)]
    parents: Py<PyAny>,
    #[pyo3(get)]
    names: Py<PyAny>,
    #[pyo3(get)]
    part_of_joint: Py<PyAny>,
    #[pyo3(get)]
    bones: Py<PyAny>,
    #[pyo3(get)]
    bone_names: Py<PyAny>,
    #[pyo3(get)]
    bone_parents: Py<PyAny>,
    #[pyo3(get)]
    root_part: usize,
}

#[pymethods]
impl PySkeleton {
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        guarded(|| {
            let j: usize = self.names.bind(py).len()?;
            let b: usize = self.bone_names.bind(py).len()?;
            Ok(format!("Skeleton(joints={j}, bones={b}, root_part={})", self.root_part))
        })
    }
}

/// The result of `analyze` / `extract_junctions`.
#[pyclass(name = "Analysis", module = "junctura", frozen)]
pub struct PyAnalysis {
    #[pyo3(get)]
    shape_radius: Py<PyAny>,
    #[pyo3(get)]
    descriptor: Py<PyAny>,
    #[pyo3(get)]
    junction_per_vertex: Py<PyAny>,
    #[pyo3(get)]
    junctions: Py<PyAny>,
    #[pyo3(get)]
    diagnostics: Py<PyAny>,
    #[pyo3(get)]
    part_per_face: Py<PyAny>,
    #[pyo3(get)]
    parts: Py<PyAny>,
    #[pyo3(get)]
    skeleton: Py<PyAny>,
    #[pyo3(get)]
    skin_bones: Py<PyAny>,
    #[pyo3(get)]
    skin_weights: Py<PyAny>,
}

#[pymethods]
impl PyAnalysis {
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        guarded(|| {
            let n: usize = self.shape_radius.bind(py).len()?;
            let j: usize = self.junctions.bind(py).len()?;
            Ok(format!("Analysis(vertices={n}, junctions={j})"))
        })
    }
}

fn vec3(py: Python<'_>, v: glam::Vec3) -> Py<PyAny> {
    v.to_array().to_vec().into_pyarray(py).into_any().unbind()
}

fn build_analysis<'py>(
    py: Python<'py>,
    kept: &crate::surface::CachedSurface,
    shape_radius: Vec<f32>,
    descriptor: Vec<f32>,
    extraction: crate::junction::Extraction,
    extra: &[(&str, f64)],
    root_part: Option<usize>,
) -> PyResult<Bound<'py, PyAnalysis>> {
    let mesh = &kept.mesh;
    let t0 = std::time::Instant::now();
    let rig =
        py.detach(|| crate::rig::build_rig_on(mesh, &kept.surface.prepared, &extraction, &shape_radius, root_part))?;
    let rig_seconds = t0.elapsed().as_secs_f64();
    let junctions = pyo3::types::PyList::empty(py);
    for (index, j) in extraction.junctions.into_iter().enumerate() {
        let jp = rig.junction_parts.get(index).copied().unwrap_or([0, 0]);
        let pj = PyJunction {
            index,
            center: vec3(py, j.center),
            normal: vec3(py, j.normal),
            radius: f64::from(j.radius),
            loop_points: rows(py, j.loop_points)?.into_any().unbind(),
            vertices: j.vertices.into_pyarray(py).into_any().unbind(),
            weights: j.weights.into_pyarray(py).into_any().unbind(),
            score: f64::from(j.score),
            parts: jp.map(|p| p as i32).to_vec().into_pyarray(py).into_any().unbind(),
        };
        junctions.append(Bound::new(py, pj)?)?;
    }
    let diag = PyDict::new(py);
    let d = mesh.diagnostics();
    for (k, v) in [
        ("vertex_count", d.vertex_count),
        ("face_count", d.face_count),
        ("boundary_edges", d.boundary_edges),
        ("non_manifold_edges", d.non_manifold_edges),
        ("degenerate_faces", d.degenerate_faces),
        ("isolated_vertices", d.isolated_vertices),
        ("components", d.components),
        ("flipped_components", d.flipped_components),
        ("reoriented_faces", d.reoriented_faces),
    ] {
        diag.set_item(k, v)?;
    }
    let timings = PyDict::new(py);
    for &(k, v) in extra {
        if let Some(stage) = k.strip_prefix("seconds_") {
            timings.set_item(stage, v)?;
        } else if v.fract() == 0.0 && v.abs() < 9e15 {
            diag.set_item(k, v as i64)?;
        } else {
            diag.set_item(k, v)?;
        }
    }
    for (k, v) in extraction.counters.into_iter().chain(rig.counters.iter().copied()) {
        diag.set_item(k, v as i64)?;
    }
    timings.set_item("rig", rig_seconds)?;
    diag.set_item("timings", timings)?;
    let parts = pyo3::types::PyList::empty(py);
    for (index, p) in rig.parts.iter().enumerate() {
        let pp = PyPart {
            index,
            face_count: p.faces,
            area: f64::from(p.area),
            center: vec3(py, p.center),
            junctions: p.junctions.iter().map(|&j| j as i32).collect::<Vec<i32>>().into_pyarray(py).into_any().unbind(),
        };
        parts.append(Bound::new(py, pp)?)?;
    }
    let sk = &rig.skeleton;
    let skeleton = PySkeleton {
        joints: rows(py, sk.joints.iter().map(|p| p.to_array()).collect())?.into_any().unbind(),
        parents: sk.parent.clone().into_pyarray(py).into_any().unbind(),
        names: pyo3::types::PyList::new(py, &sk.names)?.into_any().unbind(),
        part_of_joint: sk
            .part_of_joint
            .iter()
            .map(|&p| p as i32)
            .collect::<Vec<i32>>()
            .into_pyarray(py)
            .into_any()
            .unbind(),
        bones: {
            let flat: Vec<i32> = sk.bones.iter().flat_map(|b| [b.head as i32, b.tail as i32]).collect();
            Array2::from_shape_vec((sk.bones.len(), 2), flat)
                .map_err(|e| PyValueError::new_err(e.to_string()))?
                .into_pyarray(py)
                .into_any()
                .unbind()
        },
        bone_names: pyo3::types::PyList::new(py, sk.bones.iter().map(|b| b.name.as_str()))?.into_any().unbind(),
        bone_parents: sk.bones.iter().map(|b| b.parent).collect::<Vec<i32>>().into_pyarray(py).into_any().unbind(),
        root_part: sk.root_part as usize,
    };
    let a = PyAnalysis {
        shape_radius: shape_radius.into_pyarray(py).into_any().unbind(),
        descriptor: descriptor.into_pyarray(py).into_any().unbind(),
        junction_per_vertex: extraction.junction_per_vertex.into_pyarray(py).into_any().unbind(),
        junctions: junctions.into_any().unbind(),
        diagnostics: diag.into_any().unbind(),
        part_per_face: rig
            .part_per_face
            .iter()
            .map(|&p| p as i32)
            .collect::<Vec<i32>>()
            .into_pyarray(py)
            .into_any()
            .unbind(),
        parts: parts.into_any().unbind(),
        skeleton: Bound::new(py, skeleton)?.into_any().unbind(),
        skin_bones: rows(py, rig.skin.bones)?.into_any().unbind(),
        skin_weights: rows(py, rig.skin.weights)?.into_any().unbind(),
    };
    Bound::new(py, a)
}

fn extract_params(
    threshold_quantile: f64,
    junction_count: Option<i64>,
    method: &str,
) -> PyResult<crate::junction::ExtractParams> {
    let junction_count = match junction_count {
        None => None,
        Some(k) if k >= 1 => Some(k as usize),
        Some(k) => return Err(CoreError::invalid("junction_count", k, "a count >= 1, or None for automatic").into()),
    };
    let p = crate::junction::ExtractParams {
        threshold_quantile: threshold_quantile as f32,
        junction_count,
        method: method.parse()?,
        ..crate::junction::ExtractParams::default()
    };
    p.validate()?;
    Ok(p)
}

/// `root_part`: a part index, or None / -1 for the central part.
fn root_part_from(root_part: Option<i64>) -> PyResult<Option<usize>> {
    match root_part {
        None | Some(-1) => Ok(None),
        Some(r) if r >= 0 => Ok(Some(r as usize)),
        Some(r) => {
            Err(CoreError::invalid("root_part", r, "a part index >= 0, or -1 / None for the central part").into())
        }
    }
}

/// Shape radius, descriptor and junctions in one call.
#[pyfunction]
#[pyo3(signature = (vertices, triangles, *, ray_count=30, cone_angle=120.0, aggregate="median", k_neighbors=20,
                    threshold_quantile=0.5, junction_count=None, descriptor="junction", method="junctura",
                    denoise=true, ray_seed=0, sample="auto", root_part=None, progress=None, cancel=None))]
#[allow(clippy::too_many_arguments, reason = "keyword arguments of the Python API")]
fn analyze<'py>(
    py: Python<'py>,
    vertices: &Bound<'py, PyAny>,
    triangles: &Bound<'py, PyAny>,
    ray_count: i64,
    cone_angle: f64,
    aggregate: &str,
    k_neighbors: i64,
    threshold_quantile: f64,
    junction_count: Option<i64>,
    descriptor: &str,
    method: &str,
    denoise: bool,
    ray_seed: i64,
    sample: &str,
    root_part: Option<i64>,
    progress: Option<Bound<'py, PyAny>>,
    cancel: Option<PyRef<'py, PyCancelToken>>,
) -> PyResult<Bound<'py, PyAnalysis>> {
    guarded(|| {
        let k = k_neighbors_param(k_neighbors)?;
        let params = crate::analysis::AnalyzeParams {
            sdf: sdf_params(ray_count, cone_angle, aggregate, ray_seed, sample)?,
            k_neighbors: k,
            descriptor: descriptor.parse()?,
            extract: extract_params(threshold_quantile, junction_count, method)?,
            denoise: denoise.into(),
        };
        if let Some(cb) = &progress
            && !cb.is_callable()
        {
            return Err(
                CoreError::invalid("progress", "a non-callable object", "a callable(fraction, stage) or None").into()
            );
        }
        let root_part = root_part_from(root_part)?;
        let v = vertices_from(vertices, "vertices")?;
        let t = triangles_from(triangles, v.len())?;
        let monitor = PyMonitor::new(progress, cancel);
        let result = py.detach(|| {
            let (kept, took) = crate::surface::cached(v, t, params.extract.method, params.denoise, &monitor)?;
            crate::analysis::analyze_surface(&kept.surface, took, &params, &monitor).map(|a| (kept, a))
        });
        let (kept, a) = match result {
            Ok(a) => a,
            Err(e) => return Err(monitor.into_error(e)),
        };
        if let Some(err) = monitor.error.lock().ok().and_then(|mut e| e.take()) {
            return Err(err);
        }
        let names: Vec<String> = a.timings.iter().map(|(k, _)| format!("seconds_{k}")).collect();
        let mut info: Vec<(&str, f64)> = names.iter().map(String::as_str).zip(a.timings.iter().map(|t| t.1)).collect();
        info.push(("filled_vertices", a.filled_vertices as f64));
        info.push(("rays_cast", a.rays.0 as f64));
        info.push(("rays_missed", a.rays.1 as f64));
        info.push(("sampled_vertices", a.sampled_vertices as f64));
        info.push(("welded_vertices", a.welded_vertices as f64));
        info.extend(a.denoise.entries());
        build_analysis(py, &kept, a.shape_radius, a.descriptor, a.extraction, &info, root_part)
    })
}

/// Junctions from per-vertex fields already computed (no rays are cast).
#[pyfunction]
#[pyo3(signature = (vertices, triangles, shape_radius, descriptor, *, threshold_quantile=0.5, junction_count=None, method="junctura", denoise=true, root_part=None))]
#[allow(clippy::too_many_arguments, reason = "keyword arguments of the Python API")]
fn extract_junctions<'py>(
    py: Python<'py>,
    vertices: &Bound<'py, PyAny>,
    triangles: &Bound<'py, PyAny>,
    shape_radius: &Bound<'py, PyAny>,
    descriptor: &Bound<'py, PyAny>,
    threshold_quantile: f64,
    junction_count: Option<i64>,
    method: &str,
    denoise: bool,
    root_part: Option<i64>,
) -> PyResult<Bound<'py, PyAnalysis>> {
    guarded(|| {
        let root_part = root_part_from(root_part)?;
        let params = extract_params(threshold_quantile, junction_count, method)?;
        let v = vertices_from(vertices, "vertices")?;
        let t = triangles_from(triangles, v.len())?;
        let f = values_from(shape_radius, "shape_radius", v.len())?;
        let d = values_from(descriptor, "descriptor", v.len())?;
        let (kept, (e, info, timings)) = py.detach(|| {
            let (kept, took) = crate::surface::cached(v, t, params.method, denoise.into(), &crate::progress::Silent)?;
            crate::analysis::extract_on(&kept.surface, took, &f, &d, &params).map(|r| (kept, r))
        })?;
        let names: Vec<String> = timings.iter().map(|(k, _)| format!("seconds_{k}")).collect();
        let mut extra: Vec<(&str, f64)> = names.iter().map(String::as_str).zip(timings.iter().map(|t| t.1)).collect();
        extra.extend(info.entries());
        build_analysis(py, &kept, f, d, e, &extra, root_part)
    })
}

/// The meshes of a batch and their result files, named as `junctura batch` names them.
/// The analysis settings are checked here too, so that a batch with a bad one stops before
/// it starts.
#[pyfunction]
#[pyo3(signature = (inputs, out_dir, *, format="json", blender=false, ray_count=30, cone_angle=120.0,
                    aggregate="median", k_neighbors=20, ray_seed=0))]
#[allow(clippy::too_many_arguments, reason = "keyword arguments of the Python API")]
fn batch_plan(
    inputs: Vec<std::path::PathBuf>,
    out_dir: std::path::PathBuf,
    format: &str,
    blender: bool,
    ray_count: i64,
    cone_angle: f64,
    aggregate: &str,
    k_neighbors: i64,
    ray_seed: i64,
) -> PyResult<Vec<(String, String)>> {
    guarded(|| {
        sdf_params(ray_count, cone_angle, aggregate, ray_seed, "auto")?;
        if k_neighbors < 1 {
            return Err(CoreError::invalid("k_neighbors", k_neighbors, "an integer >= 1").into());
        }
        let items = crate::batch::plan_with(&inputs, &out_dir, format.parse()?, blender)?;
        Ok(items.into_iter().map(|i| (i.input.display().to_string(), i.output.display().to_string())).collect())
    })
}

/// A summary row (`crate::batch::summary_row`) as a dict.
fn row_dict<'py>(py: Python<'py>, row: &serde_json::Value) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for key in ["mesh", "result", "status", "vertices", "junctions", "joints", "seconds", "error"] {
        match &row[key] {
            serde_json::Value::String(s) => d.set_item(key, s)?,
            serde_json::Value::Number(n) if key == "seconds" => d.set_item(key, n.as_f64())?,
            serde_json::Value::Number(n) => d.set_item(key, n.as_u64())?,
            _ => d.set_item(key, py.None())?,
        }
    }
    Ok(d)
}

/// Analyses and rigs one mesh of a batch into its result file, as `junctura batch` does,
/// and returns its summary row.
#[pyfunction]
#[pyo3(signature = (mesh, result, *, format="json", force=false, blender=false, blender_program=None,
                    ray_count=30, cone_angle=120.0, aggregate="median", k_neighbors=20, ray_seed=0))]
#[allow(clippy::too_many_arguments, reason = "keyword arguments of the Python API")]
fn batch_item<'py>(
    py: Python<'py>,
    mesh: std::path::PathBuf,
    result: std::path::PathBuf,
    format: &str,
    force: bool,
    blender: bool,
    blender_program: Option<std::path::PathBuf>,
    ray_count: i64,
    cone_angle: f64,
    aggregate: &str,
    k_neighbors: i64,
    ray_seed: i64,
) -> PyResult<Bound<'py, PyDict>> {
    guarded(|| {
        let k = k_neighbors_param(k_neighbors)?;
        let params = crate::analysis::AnalyzeParams {
            sdf: sdf_params(ray_count, cone_angle, aggregate, ray_seed, "auto")?,
            k_neighbors: k,
            ..crate::analysis::AnalyzeParams::new()
        };
        let format: crate::batch::Format = format.parse()?;
        let item = crate::batch::Item { input: mesh, output: result };
        let outcome = py.detach(|| {
            let needs_blender = blender && crate::blender::is_blender_file(&item.input);
            let found =
                if needs_blender { Some(crate::blender::Blender::find(blender_program.as_deref())) } else { None };
            match found {
                Some(Err(e)) if force || !item.output.is_file() => crate::batch::Outcome::Failed(e.to_string()),
                Some(b) => crate::batch::run_item_with(&item, &params, format, force, b.ok().as_ref()),
                None => crate::batch::run_item(&item, &params, format, force),
            }
        });
        row_dict(py, &crate::batch::summary_row(&item, &outcome))
    })
}

/// Writes `summary.json` and `summary.csv` into `out_dir` from summary rows, as
/// `junctura batch` does.
#[pyfunction]
fn batch_summary(out_dir: std::path::PathBuf, rows: Vec<Bound<'_, PyDict>>) -> PyResult<()> {
    use crate::batch::{Item, Outcome};
    guarded(|| {
        let mut parsed = Vec::with_capacity(rows.len());
        for (k, row) in rows.iter().enumerate() {
            let get = |key: &str| -> PyResult<Bound<'_, PyAny>> {
                row.get_item(key)?.ok_or_else(|| {
                    CoreError::invalid(&format!("rows[{k}]"), "a dict", &format!("a summary row with {key:?}")).into()
                })
            };
            let status: String = get("status")?.extract()?;
            let outcome = match status.as_str() {
                "done" => Outcome::Done {
                    vertices: get("vertices")?.extract()?,
                    junctions: get("junctions")?.extract()?,
                    joints: get("joints")?.extract()?,
                    seconds: get("seconds")?.extract()?,
                },
                "skipped" => Outcome::Skipped,
                "failed" => Outcome::Failed(get("error")?.extract()?),
                other => {
                    return Err(CoreError::invalid(
                        &format!("rows[{k}].status"),
                        format!("{other:?}"),
                        "\"done\", \"skipped\" or \"failed\"",
                    )
                    .into());
                }
            };
            let item = Item { input: get("mesh")?.extract()?, output: get("result")?.extract()? };
            parsed.push((item, outcome));
        }
        Ok(crate::batch::write_summary(&out_dir, &parsed)?)
    })
}

/// Test hook, not part of the API: panics at `site` so that a test can check that a Rust
/// panic reaches Python as `junctura.JuncturaError`. `"main"` panics on the calling thread
/// with the GIL held, `"detach"` inside `py.detach` (the GIL released, as the analysis runs),
/// `"rayon"` in a rayon worker thread inside `py.detach` (rayon re-raises it on the caller).
#[pyfunction]
#[pyo3(name = "_force_panic")]
fn force_panic(py: Python<'_>, site: &str) -> PyResult<()> {
    guarded(|| match site {
        "main" => panic!("forced panic on the calling thread"),
        "detach" => py.detach(|| panic!("forced panic inside detach")),
        "rayon" => py.detach(|| {
            use rayon::prelude::*;
            (0..64u32).into_par_iter().for_each(|i| {
                if rayon::current_thread_index().is_some() {
                    panic!("forced panic in rayon worker {i}");
                }
            });
            Err(CoreError::invalid("site", "\"rayon\"", "a rayon worker to panic in (none ran)").into())
        }),
        _ => Err(CoreError::invalid("site", format!("{site:?}"), "\"main\", \"detach\" or \"rayon\"").into()),
    })
}

/// The native module `junctura._native`; the package `junctura` re-exports its public names.
#[pymodule]
#[pyo3(name = "_native")]
fn junctura(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("JuncturaError", m.py().get_type::<JuncturaError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<PyCancelToken>()?;
    m.add_function(wrap_pyfunction!(read_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(shape_radius, m)?)?;
    m.add_function(wrap_pyfunction!(junction_descriptor, m)?)?;
    m.add_function(wrap_pyfunction!(mesh_diagnostics, m)?)?;
    m.add_function(wrap_pyfunction!(mean_curvature, m)?)?;
    m.add_function(wrap_pyfunction!(mesh_saliency, m)?)?;
    m.add_function(wrap_pyfunction!(analyze, m)?)?;
    m.add_function(wrap_pyfunction!(extract_junctions, m)?)?;
    m.add_class::<PyAnalysis>()?;
    m.add_class::<PyJunction>()?;
    m.add_class::<PyPart>()?;
    m.add_class::<PySkeleton>()?;
    m.add_function(wrap_pyfunction!(batch_plan, m)?)?;
    m.add_function(wrap_pyfunction!(batch_item, m)?)?;
    m.add_function(wrap_pyfunction!(batch_summary, m)?)?;
    m.add_function(wrap_pyfunction!(force_panic, m)?)?;
    Ok(())
}

// The Windows cross-build (`maturin build --zig --target x86_64-pc-windows-gnu`) drops
// rustc's own export list and exports only what maturin's generated .def file lists, and
// maturin (1.16 and earlier) writes the whole dotted module name there:
// `PyInit_junctura._native`, which nothing defines, so the link failed. CPython looks up
// `PyInit__native` in `_native.pyd`, the symbol pyo3 defines above. These two linker
// directives, which lld-link reads from the object's `.drectve` section (as it does for a C
// `__declspec(dllexport)`), export `PyInit__native` and resolve the .def's name to the same
// function. MSVC builds (target_env = "msvc") don't need or get them.
#[cfg(all(windows, target_env = "gnu"))]
#[allow(unsafe_code)]
#[used]
#[unsafe(link_section = ".drectve")]
static WINDOWS_GNU_EXPORTS: [u8; 77] =
    *b" -export:PyInit__native -alternatename:PyInit_junctura._native=PyInit__native";
