//! Copies of a mesh that stand for the same shape: another triangulation of its surface
//! (subdivided, or decimated to about half its faces), another unit (rescaled), or the same
//! vertices moved by a rounding-sized amount (perturbed). An analysis that is invariant gives
//! every copy the junctions of the original ([`super::invariance`] measures how far it does).
//!
//! - **Subdivided**: every face split into four at its edges' midpoints, `levels` times
//!   ([`crate::mesh::refine::refine`]); the surface is the same, the original vertices keep
//!   their indices.
//! - **Decimated**: edge collapses by the quadric error metric \[Garland97\] of meshoptimizer
//!   (the `meshopt` crate), down to about half the faces; unused vertices dropped, the kept
//!   ones in their order.
//! - **Scaled**: every coordinate multiplied by a factor (1e-3 and 1e3 by default, which are
//!   not powers of two, so every coordinate is rounded anew).
//! - **Perturbed**: every vertex moved in a random direction by [`PERTURBATION_REL`] of the
//!   bounding-box diagonal (a fixed seed).
//!
//! \[Garland97\] M. Garland, P. Heckbert, "Surface simplification using quadric error
//! metrics", SIGGRAPH 1997, doi:10.1145/258734.258849.

use crate::TriMesh;
use crate::error::{JuncturaError, Result};
use crate::junction::Rng;
use crate::shapes::Shape;
use glam::Vec3;
use std::fmt;
use std::str::FromStr;

/// How far [`Variant::Perturbed`] moves every vertex, as a share of the bounding-box diagonal.
pub const PERTURBATION_REL: f32 = 1e-6;

/// The share of the faces [`Variant::Decimated`] aims at.
pub const DECIMATION_RATIO: f32 = 0.5;

/// The largest geometric error the decimation may make, as a share of the mesh's extent
/// (meshoptimizer's relative error): far above what halving a PSB model needs, so that the
/// face target is what stops it.
pub const DECIMATION_MAX_ERROR: f32 = 0.02;

/// The seed of [`Variant::Perturbed`]'s directions.
pub const PERTURBATION_SEED: u64 = 0x1D_E6;

/// One way of making a copy of a mesh that stands for the same shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Variant {
    /// Split into four at the edge midpoints, this many times (`subdivided`, `subdivided-2`).
    Subdivided(u32),
    /// Decimated to about [`DECIMATION_RATIO`] of the faces (`decimated`).
    Decimated,
    /// Every coordinate multiplied by the factor (`scaled-1e-3`).
    Scaled(f32),
    /// Every vertex moved by [`PERTURBATION_REL`] of the diagonal (`perturbed`).
    Perturbed,
}

impl Variant {
    /// The variants `evaluate-invariance` runs by default.
    pub const DEFAULT: [Variant; 5] =
        [Variant::Subdivided(1), Variant::Decimated, Variant::Scaled(1e-3), Variant::Scaled(1e3), Variant::Perturbed];

    /// The copy of the mesh `(vertices, triangles)`: its vertices and faces, and the factor
    /// its coordinates were multiplied by (loops found on it, divided by that factor, are in
    /// the original's unit).
    ///
    /// # Errors
    /// Those of [`TriMesh::new`] for a subdivided copy (none for a valid mesh).
    ///
    /// # Examples
    /// ```
    /// use junctura::eval::Variant;
    /// let (v, t) = junctura::shapes::icosphere(1.0, 4, [0.0; 3]);
    /// let ((sv, st), scale) = Variant::Subdivided(1).apply(&v, &t).unwrap();
    /// assert_eq!((st.len(), scale), (4 * t.len(), 1.0));
    /// assert_eq!(&sv[..v.len()], &v[..]);
    /// let ((_, dt), _) = Variant::Decimated.apply(&v, &t).unwrap();
    /// assert!(dt.len() <= t.len() / 2 + 8 && dt.len() >= t.len() / 3, "{}", dt.len());
    /// ```
    pub fn apply(&self, vertices: &[[f32; 3]], triangles: &[[u32; 3]]) -> Result<(Shape, f32)> {
        Ok(match *self {
            Variant::Subdivided(levels) => (subdivide(vertices, triangles, levels)?, 1.0),
            Variant::Decimated => (decimate(vertices, triangles, DECIMATION_RATIO), 1.0),
            Variant::Scaled(s) => ((vertices.iter().map(|p| p.map(|c| c * s)).collect(), triangles.to_vec()), s),
            Variant::Perturbed => ((perturb(vertices, PERTURBATION_REL, PERTURBATION_SEED), triangles.to_vec()), 1.0),
        })
    }
}

impl fmt::Display for Variant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Variant::Subdivided(1) => write!(f, "subdivided"),
            Variant::Subdivided(n) => write!(f, "subdivided-{n}"),
            Variant::Decimated => write!(f, "decimated"),
            Variant::Scaled(s) => write!(f, "scaled-{s:e}"),
            Variant::Perturbed => write!(f, "perturbed"),
        }
    }
}

impl FromStr for Variant {
    type Err = JuncturaError;
    /// `subdivided`, `subdivided-N` (N in 1..=4), `decimated`, `scaled-F` (F a positive
    /// factor, `scaled-1e-3`), `perturbed`.
    fn from_str(s: &str) -> Result<Self> {
        let bad = || {
            JuncturaError::invalid(
                "variant",
                format!("{s:?}"),
                "subdivided, subdivided-N (N in 1..=4), decimated, scaled-F (F > 0, e.g. scaled-1e-3), perturbed",
            )
        };
        Ok(match s {
            "subdivided" => Variant::Subdivided(1),
            "decimated" => Variant::Decimated,
            "perturbed" => Variant::Perturbed,
            _ => {
                if let Some(n) = s.strip_prefix("subdivided-") {
                    let n: u32 = n.parse().map_err(|_| bad())?;
                    if !(1..=4).contains(&n) {
                        return Err(bad());
                    }
                    Variant::Subdivided(n)
                } else if let Some(f) = s.strip_prefix("scaled-") {
                    let f: f32 = f.parse().map_err(|_| bad())?;
                    if !(f.is_finite() && f > 0.0) {
                        return Err(bad());
                    }
                    Variant::Scaled(f)
                } else {
                    return Err(bad());
                }
            }
        })
    }
}

/// The mesh with every face split into four at its edges' midpoints, `levels` times (the
/// refinement the analysis applies to coarse meshes; small loose pieces stay as they are).
///
/// # Errors
/// Those of [`TriMesh::new`].
pub fn subdivide(vertices: &[[f32; 3]], triangles: &[[u32; 3]], levels: u32) -> Result<Shape> {
    let mut mesh = TriMesh::new(vertices.to_vec(), triangles.to_vec())?;
    for _ in 0..levels {
        match crate::mesh::refine::refine(&mesh, mesh.vertex_count() + 1)? {
            Some(r) => mesh = r.mesh,
            None => break,
        }
    }
    Ok((mesh.vertices().to_vec(), mesh.triangles().to_vec()))
}

/// The mesh decimated by quadric edge collapses to about `ratio` of its faces, within
/// [`DECIMATION_MAX_ERROR`] of its extent; the vertices no face uses are dropped.
pub fn decimate(vertices: &[[f32; 3]], triangles: &[[u32; 3]], ratio: f32) -> Shape {
    let indices: Vec<u32> = triangles.iter().flatten().copied().collect();
    let target = 3 * ((triangles.len() as f32 * ratio.clamp(0.0, 1.0)).round() as usize);
    let kept = meshopt::simplify_decoder(
        &indices,
        vertices,
        target,
        DECIMATION_MAX_ERROR,
        meshopt::SimplifyOptions::None,
        None,
    );
    let mut new_index = vec![u32::MAX; vertices.len()];
    for &i in &kept {
        new_index[i as usize] = 0;
    }
    let mut out_v = Vec::new();
    for (i, p) in vertices.iter().enumerate() {
        if new_index[i] == 0 {
            new_index[i] = out_v.len() as u32;
            out_v.push(*p);
        }
    }
    let out_t = kept.chunks_exact(3).map(|f| [f[0], f[1], f[2]].map(|i| new_index[i as usize])).collect();
    (out_v, out_t)
}

/// Every vertex moved by `amplitude_rel` × the bounding-box diagonal in a direction drawn
/// uniformly on the sphere (seeded).
pub fn perturb(vertices: &[[f32; 3]], amplitude_rel: f32, seed: u64) -> Vec<[f32; 3]> {
    let (lo, hi) = vertices.iter().fold((Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)), |(lo, hi), p| {
        (lo.min(Vec3::from(*p)), hi.max(Vec3::from(*p)))
    });
    let step = if vertices.is_empty() { 0.0 } else { amplitude_rel * (hi - lo).length() };
    let mut rng = Rng::new(seed);
    vertices
        .iter()
        .map(|p| {
            let d = loop {
                let d = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - Vec3::ONE;
                let l = d.length();
                if l > 1e-3 && l <= 1.0 {
                    break d / l;
                }
            };
            (Vec3::from(*p) + step * d).to_array()
        })
        .collect()
}

#[cfg(test)]
#[allow(clippy::unwrap_used, reason = "test code: a failed unwrap is a failed test")]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for v in Variant::DEFAULT.into_iter().chain([Variant::Subdivided(3), Variant::Scaled(37.0)]) {
            assert_eq!(v.to_string().parse::<Variant>().unwrap(), v);
        }
        assert_eq!(Variant::Scaled(1e-3).to_string(), "scaled-1e-3");
        for bad in ["subdivided-0", "subdivided-9", "scaled-0", "scaled--1", "scaled-x", "remeshed"] {
            assert!(bad.parse::<Variant>().is_err(), "{bad}");
        }
    }

    #[test]
    fn subdivision_keeps_the_surface() {
        let (v, t) = crate::shapes::cube(3);
        let (sv, st) = subdivide(&v, &t, 2).unwrap();
        assert_eq!(st.len(), 16 * t.len());
        // Every new vertex lies on the cube's surface (a face plane at ±1 or its own).
        let extent = v.iter().flatten().fold(0.0f32, |m, c| m.max(c.abs()));
        for p in &sv {
            assert!(p.iter().any(|c| (c.abs() - extent).abs() < 1e-6), "{p:?} off the surface");
        }
        assert!(TriMesh::new(sv, st).unwrap().diagnostics().boundary_edges == 0);
    }

    #[test]
    fn decimation_halves_the_faces_of_a_closed_mesh() {
        let (v, t) = crate::shapes::icosphere(1.0, 4, [0.0; 3]);
        let (dv, dt) = decimate(&v, &t, 0.5);
        let ratio = dt.len() as f32 / t.len() as f32;
        assert!((0.45..=0.51).contains(&ratio), "{ratio}");
        assert!(dv.len() < v.len());
        let m = TriMesh::new(dv.clone(), dt).unwrap();
        assert_eq!(m.diagnostics().boundary_edges, 0);
        // Still the unit sphere, within a few percent.
        for p in &dv {
            assert!((Vec3::from(*p).length() - 1.0).abs() < 0.02);
        }
    }

    #[test]
    fn perturbation_moves_every_vertex_by_its_amplitude() {
        let (v, _) = crate::shapes::icosphere(100.0, 2, [0.0; 3]);
        let diag = 200.0 * 3f32.sqrt();
        let w = perturb(&v, 1e-3, 7);
        for (p, q) in v.iter().zip(&w) {
            let d = Vec3::from(*p).distance(Vec3::from(*q));
            assert!((d / (1e-3 * diag) - 1.0).abs() < 1e-2, "{d}");
        }
        assert_eq!(w, perturb(&v, 1e-3, 7));
        assert_ne!(w, perturb(&v, 1e-3, 8));
    }
}
