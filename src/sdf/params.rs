//! Parameters of the shape-radius stage.

use crate::error::{JuncturaError, Result};
use std::str::FromStr;

/// How the kept ray lengths of a vertex are combined.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Aggregate {
    /// The median of the kept lengths (`"median"`, the default).
    #[default]
    Median,
    /// The mean of the kept lengths weighted by 1/θ, θ the ray's angle to the cone axis,
    /// as in [Shapira08] (`"weighted_mean"`).
    WeightedMean,
}

impl FromStr for Aggregate {
    type Err = JuncturaError;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "median" => Ok(Aggregate::Median),
            "weighted_mean" | "mean" => Ok(Aggregate::WeightedMean),
            _ => Err(JuncturaError::invalid("aggregate", format!("{s:?}"), "\"median\" or \"weighted_mean\"")),
        }
    }
}

impl Aggregate {
    /// The name used in the Python API and the CLI.
    pub fn name(self) -> &'static str {
        match self {
            Aggregate::Median => "median",
            Aggregate::WeightedMean => "weighted_mean",
        }
    }
}

/// Which vertices cast rays.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Sample {
    /// [`Sample::Sparse`] on a mesh of more than [`Sample::AUTO_VERTICES`] vertices, else
    /// [`Sample::All`] (`"auto"`, the default).
    #[default]
    Auto,
    /// Every vertex (`"all"`).
    All,
    /// A well-spread subset, spaced by the shape radius around it, the rest interpolated
    /// along the surface (`"sparse"`; [`crate::sdf`]'s `subset` module).
    Sparse,
}

impl Sample {
    /// Above this many vertices `"auto"` casts from a subset (the densest PSB model has
    /// 25,491).
    pub const AUTO_VERTICES: usize = 50_000;

    /// Whether a mesh of `n` vertices casts from a subset.
    pub fn is_sparse(self, n: usize) -> bool {
        match self {
            Sample::Auto => n > Self::AUTO_VERTICES,
            Sample::All => false,
            Sample::Sparse => true,
        }
    }

    /// The name used in the Python API and the CLI.
    pub fn name(self) -> &'static str {
        match self {
            Sample::Auto => "auto",
            Sample::All => "all",
            Sample::Sparse => "sparse",
        }
    }
}

impl FromStr for Sample {
    type Err = JuncturaError;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "auto" => Ok(Sample::Auto),
            "all" => Ok(Sample::All),
            "sparse" => Ok(Sample::Sparse),
            _ => Err(JuncturaError::invalid("sample", format!("{s:?}"), "\"auto\", \"all\" or \"sparse\"")),
        }
    }
}

/// Parameters of [`crate::sdf::compute_shape_radius`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SdfParams {
    /// Rays cast per vertex. Default 30, range 1..=4096.
    pub ray_count: u32,
    /// Full opening angle of the ray cone around the inward normal, in degrees.
    /// Default 120 (CGAL's and [Shapira08]'s), range (0, 180).
    pub cone_angle: f32,
    /// How the kept lengths are combined. Default [`Aggregate::Median`].
    pub aggregate: Aggregate,
    /// Ray origin offset along the ray, relative to the bounding-box diagonal, so a ray does
    /// not hit the faces around its own vertex. Default 1e-5, range [0, 1e-2].
    pub origin_offset_rel: f32,
    /// Seed of the rotation of each vertex's ray spiral (hashed with the vertex index).
    /// Default 0. Another seed casts another, equally valid sample of the cone: the spread
    /// of results over seeds measures how much of a score is ray noise.
    pub ray_seed: u32,
    /// Which vertices cast rays. Default [`Sample::Auto`].
    pub sample: Sample,
}

impl Default for SdfParams {
    fn default() -> Self {
        SdfParams {
            ray_count: 30,
            cone_angle: 120.0,
            aggregate: Aggregate::Median,
            origin_offset_rel: 1e-5,
            ray_seed: 0,
            sample: Sample::Auto,
        }
    }
}

impl SdfParams {
    /// Checks every field's range.
    ///
    /// # Errors
    /// [`JuncturaError::InvalidParameter`] naming the first field out of range.
    pub fn validate(&self) -> Result<()> {
        if !(1..=4096).contains(&self.ray_count) {
            return Err(JuncturaError::invalid("ray_count", self.ray_count, "an integer in 1..=4096"));
        }
        if !(self.cone_angle > 0.0 && self.cone_angle < 180.0) {
            return Err(JuncturaError::invalid("cone_angle", self.cone_angle, "degrees in (0, 180)"));
        }
        if !(0.0..=1e-2).contains(&self.origin_offset_rel) {
            return Err(JuncturaError::invalid("origin_offset_rel", self.origin_offset_rel, "a value in [0, 0.01]"));
        }
        Ok(())
    }
}
