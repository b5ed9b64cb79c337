//! The one error type of the crate, [`JuncturaError`].
//!
//! Every variant carries the offending data, and its message is lowercase with no
//! trailing period, saying what was wrong and where (for example
//! `face 12 references vertex 9001 but the mesh has 9000 vertices`).

use thiserror::Error;

/// Everything that can go wrong in junctura, from bad input to a cancelled run.
#[derive(Debug, Clone, Error, PartialEq)]
#[non_exhaustive]
pub enum JuncturaError {
    /// The mesh has no vertices or no faces.
    #[error("{what} is empty: the mesh needs at least one vertex and one triangle")]
    EmptyMesh {
        /// Which part is empty (`"vertices"` or `"triangles"`).
        what: &'static str,
    },
    /// A vertex coordinate is NaN or infinite.
    #[error("vertex {vertex} has a non-finite coordinate ({x}, {y}, {z})")]
    NonFinite {
        /// Index of the vertex.
        vertex: usize,
        /// Its x coordinate.
        x: f32,
        /// Its y coordinate.
        y: f32,
        /// Its z coordinate.
        z: f32,
    },
    /// A vertex coordinate is finite but beyond [`crate::mesh::MAX_COORDINATE`] in
    /// magnitude, where the f32 arithmetic of the analysis (the BVH's boxes, squared
    /// distances) overflows.
    #[error("vertex {vertex} has a coordinate beyond ±{limit:e} ({x}, {y}, {z}): scale the mesh down")]
    HugeCoordinate {
        /// Index of the vertex.
        vertex: usize,
        /// Its x coordinate.
        x: f32,
        /// Its y coordinate.
        y: f32,
        /// Its z coordinate.
        z: f32,
        /// The largest magnitude accepted.
        limit: f32,
    },
    /// A face refers to a vertex that does not exist.
    #[error("face {face} references vertex {vertex} but the mesh has {vertex_count} vertices")]
    IndexOutOfRange {
        /// Index of the face.
        face: usize,
        /// The vertex index it holds.
        vertex: i64,
        /// The number of vertices of the mesh.
        vertex_count: usize,
    },
    /// Every face has zero area (or repeats a vertex).
    #[error("all {face_count} triangles are degenerate (zero area or a repeated vertex)")]
    AllFacesDegenerate {
        /// The number of faces.
        face_count: usize,
    },
    /// An array has the wrong shape or length.
    #[error("{name} has shape {got} but {expected} was expected")]
    Shape {
        /// The argument's name.
        name: String,
        /// The shape received, e.g. `(10, 2)`.
        got: String,
        /// The shape expected, e.g. `(N, 3)`.
        expected: String,
    },
    /// A parameter is outside its range.
    #[error("{name} = {value} is invalid: expected {expected}")]
    InvalidParameter {
        /// The parameter's name, as in the Python API.
        name: String,
        /// The value given.
        value: String,
        /// What was expected.
        expected: String,
    },
    /// A file could not be read or parsed.
    #[error("cannot read {path}: {reason}")]
    Io {
        /// The file's path.
        path: String,
        /// What went wrong.
        reason: String,
    },
    /// No ray of any vertex found the inside of the surface (an open sheet, say).
    #[error(
        "no ray from any of the {vertex_count} vertices found an exit face: the mesh encloses no volume (is it an open surface?)"
    )]
    NoInterior {
        /// The number of vertices.
        vertex_count: usize,
    },
    /// The run was cancelled through its cancel flag.
    #[error("the analysis was cancelled")]
    Cancelled,
    /// A bug in junctura: a panic, caught where the Python binding calls the core and
    /// reported instead of crossing into Python.
    #[error("internal error: {message} (please report it)")]
    Internal {
        /// The panic's message.
        message: String,
    },
}

/// The crate's result type.
pub type Result<T, E = JuncturaError> = std::result::Result<T, E>;

impl JuncturaError {
    /// Shorthand for [`JuncturaError::InvalidParameter`].
    pub fn invalid(name: &str, value: impl std::fmt::Display, expected: &str) -> Self {
        JuncturaError::InvalidParameter {
            name: name.to_owned(),
            value: value.to_string(),
            expected: expected.to_owned(),
        }
    }
}
