//! The candidate cuts of one extraction, kept for the next on the same mesh.
//!
//! junctura's extraction ([`super::improved`]) spends most of its time proposing and
//! measuring candidate cuts (scanning sections at every descriptor peak, the skeleton's
//! cuts, their features), and those depend on the mesh, its fields and the seeds' quantile
//! only: not on anything the add-on's threshold slider moves above it. A
//! [`CandidateCache`], held by the surface an analysis walks ([`crate::surface::Surface`]),
//! keeps the last set made with the fields it was made from (bit for bit); an extraction
//! with the same fields and a seed quantile at or above theirs takes them and drops the
//! peak candidates under its own floor, which gives the candidates it would have made: the
//! peaks above a higher floor are a prefix of those above a lower one in descending order,
//! so the suppression keeps the same ones among them, and each seed's cut depends on that
//! seed alone.

use super::improved::{CandidateCut, CandidateKind};
use crate::mesh::parts::Parts;
use std::sync::{Arc, Mutex, PoisonError};

/// The candidate cuts of a mesh and its fields, with what the selection reads beside them.
#[derive(Debug)]
pub(crate) struct Candidates {
    /// The mesh's vertex and face counts (a cache serves one mesh).
    size: (usize, usize),
    /// The fields they were cut from.
    shape_radius: Vec<f32>,
    descriptor: Vec<f32>,
    /// The seeds' descriptor quantile.
    floor_quantile: f32,
    /// Every candidate, peaks first (in seed order), then the skeleton's.
    pub cuts: Vec<CandidateCut>,
    /// The mesh's mean curvature per vertex (the loops follow its creases).
    pub curvature: Vec<f32>,
    /// The mesh's loose parts, classified.
    pub parts: Parts,
}

impl Candidates {
    /// The candidates `cuts`, cut on a mesh of `size` (vertices, faces) from `shape_radius`
    /// and `descriptor` with seeds above their `floor_quantile`.
    pub fn new(
        size: (usize, usize),
        shape_radius: &[f32],
        descriptor: &[f32],
        floor_quantile: f32,
        cuts: Vec<CandidateCut>,
        curvature: Vec<f32>,
        parts: Parts,
    ) -> Self {
        Candidates {
            size,
            shape_radius: shape_radius.to_vec(),
            descriptor: descriptor.to_vec(),
            floor_quantile,
            cuts,
            curvature,
            parts,
        }
    }

    /// Whether an extraction on a mesh of `size` from these fields with seeds above
    /// `floor_quantile` can take these candidates.
    fn serves(&self, size: (usize, usize), shape_radius: &[f32], descriptor: &[f32], floor_quantile: f32) -> bool {
        let same =
            |a: &[f32], b: &[f32]| a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
        self.size == size
            && self.floor_quantile <= floor_quantile
            && same(&self.shape_radius, shape_radius)
            && same(&self.descriptor, descriptor)
    }

    /// The candidates of an extraction with seeds above the descriptor value `floor` (at or
    /// above this set's own floor): the peaks above it and every skeleton candidate, in order.
    pub fn above(&self, floor: f32) -> impl Iterator<Item = &CandidateCut> {
        self.cuts.iter().filter(move |c| c.kind != CandidateKind::Peak || c.strength > floor)
    }
}

/// The last [`Candidates`] made on one mesh; see the module docs.
#[derive(Debug, Default)]
pub struct CandidateCache(Mutex<Option<Arc<Candidates>>>);

impl CandidateCache {
    /// The kept candidates when they serve an extraction on a mesh of `size` from these
    /// fields with seeds above `floor_quantile`.
    pub(crate) fn get(
        &self,
        size: (usize, usize),
        shape_radius: &[f32],
        descriptor: &[f32],
        floor_quantile: f32,
    ) -> Option<Arc<Candidates>> {
        let kept = self.0.lock().unwrap_or_else(PoisonError::into_inner).clone()?;
        kept.serves(size, shape_radius, descriptor, floor_quantile).then_some(kept)
    }

    /// Keeps `candidates` in place of the last.
    pub(crate) fn put(&self, candidates: Arc<Candidates>) {
        *self.0.lock().unwrap_or_else(PoisonError::into_inner) = Some(candidates);
    }

    /// Whether a set is kept.
    #[cfg(test)]
    fn is_filled(&self) -> bool {
        self.0.lock().unwrap_or_else(PoisonError::into_inner).is_some()
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]
mod tests {
    use super::*;
    use crate::junction::improved::junctura_descriptor;
    use crate::junction::{ExtractParams, Extraction, extract_junctions, extract_junctions_with};
    use crate::mesh::TriMesh;
    use crate::sdf::{SdfParams, compute_shape_radius};

    fn candidates(e: &Extraction) -> f64 {
        e.counters.iter().find(|c| c.0 == "candidates").unwrap().1
    }

    /// Extractions through a cache give those made without one: the first fills it, the next
    /// with the same fields take from it, at a higher seed quantile too (fewer candidates);
    /// a lower quantile or other fields make the candidates again.
    #[test]
    fn extractions_through_the_cache_are_those_without_it() {
        let (v, t) = crate::shapes::Figure::humanoid(0.3, 0.0).mesh(0.08);
        let mesh = TriMesh::new(v, t).unwrap();
        let f = compute_shape_radius(&mesh, &SdfParams::default()).unwrap().radius_per_vertex;
        let d = junctura_descriptor(&mesh, &f, 20).unwrap();
        let at = |q: f32| ExtractParams { threshold_quantile: q, ..ExtractParams::default() };
        let cache = CandidateCache::default();
        let through =
            |f: &[f32], d: &[f32], q: f32| extract_junctions_with(&mesh, f, d, &at(q), None, Some(&cache)).unwrap();
        let plain = extract_junctions(&mesh, &f, &d, &at(0.6)).unwrap();
        assert!(plain.junctions.len() >= 4, "{}", plain.junctions.len());
        assert!(!cache.is_filled());
        assert_eq!(through(&f, &d, 0.6), plain);
        assert!(cache.is_filled());
        let kept = cache.get((mesh.vertex_count(), mesh.face_count()), &f, &d, 0.7).unwrap();
        assert_eq!(through(&f, &d, 0.6), plain);
        // Served from the same set: the cache still holds it.
        assert!(Arc::ptr_eq(&kept, &cache.get((mesh.vertex_count(), mesh.face_count()), &f, &d, 0.7).unwrap()));
        let high = extract_junctions(&mesh, &f, &d, &at(0.97)).unwrap();
        assert!(candidates(&high) < candidates(&plain), "{} {}", candidates(&high), candidates(&plain));
        assert_eq!(through(&f, &d, 0.97), high);
        assert!(Arc::ptr_eq(&kept, &cache.get((mesh.vertex_count(), mesh.face_count()), &f, &d, 0.7).unwrap()));
        // Other fields: made again, and kept in place of the first.
        let mut nudged = d.clone();
        nudged[3] = f32::from_bits(nudged[3].to_bits() + 1);
        assert_eq!(through(&f, &nudged, 0.6), extract_junctions(&mesh, &f, &nudged, &at(0.6)).unwrap());
        assert!(cache.get((mesh.vertex_count(), mesh.face_count()), &f, &d, 0.7).is_none());
        assert!(cache.get((mesh.vertex_count(), mesh.face_count()), &f, &nudged, 0.7).is_some());
        // A set made at a high quantile does not serve a lower one.
        let cache_high = CandidateCache::default();
        let run = |q: f32| extract_junctions_with(&mesh, &f, &d, &at(q), None, Some(&cache_high)).unwrap();
        assert_eq!(run(0.97), high);
        assert_eq!(run(0.6), plain);
    }
}
