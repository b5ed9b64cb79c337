//! Skin weights: per vertex at most [`MAX_INFLUENCES`] bones, summing to 1.
//!
//! - Inside a part a vertex follows the bone of the segment of the part's axis nearest to
//!   it, blended with the next segment's around an inner joint (an elbow) over
//!   [`BEND_BLEND`] of the shorter segment.
//! - Across a junction's band (its vertices, with their weights w: 1 on the loop, 0 at the
//!   band's border), a vertex on either side takes w/2 of the bone the other side would
//!   give it: half and half on the loop, rigid where the band ends.
//! - A loose piece joined to a part is bound rigidly to the bone its centre would follow.
//!
//! No heat diffusion or visibility: weights come from the parts, so loose pieces,
//! non-manifold and open meshes weigh like closed ones.

use super::parts::PartGraph;
use super::skeleton::{Skeleton, point_segment_distance};
use crate::mesh::TriMesh;
use glam::Vec3;

/// Influences kept per vertex.
pub const MAX_INFLUENCES: usize = 4;
/// Around an inner joint, vertices blend over this share of the shorter segment on each
/// side.
pub const BEND_BLEND: f32 = 0.35;

/// Per vertex: bones (−1 for an unused slot) and weights (summing to 1), strongest first.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Skin {
    /// Bone indices ([`Skeleton::bones`]).
    pub bones: Vec<[i32; MAX_INFLUENCES]>,
    /// Weights.
    pub weights: Vec<[f32; MAX_INFLUENCES]>,
}

/// A few (bone, weight) pairs.
type Mix = Vec<(i32, f32)>;

/// The bones part `p` gives a point `x`.
fn bone_at(sk: &Skeleton, p: u32, x: Vec3) -> Mix {
    let chain = &sk.chains[p as usize];
    let bone = |j: u32| sk.bone_of_joint[j as usize];
    if chain.len() < 2 {
        return chain.first().map_or_else(Vec::new, |&j| vec![(bone(j), 1.0)]);
    }
    let seg = |i: usize| (sk.joints[chain[i] as usize], sk.joints[chain[i + 1] as usize]);
    let i = (0..chain.len() - 1)
        .min_by(|&a, &b| {
            let (a0, a1) = seg(a);
            let (b0, b1) = seg(b);
            point_segment_distance(x, a0, a1).total_cmp(&point_segment_distance(x, b0, b1))
        })
        .unwrap_or(0);
    let (a, b) = seg(i);
    let len = a.distance(b).max(f32::MIN_POSITIVE);
    let t = ((x - a).dot(b - a) / (len * len)).clamp(0.0, 1.0) * len;
    let mut mix: Mix = vec![(bone(chain[i]), 1.0)];
    // Blend with the previous segment near this one's head, the next near its tail.
    if i >= 1 {
        let (p0, _) = seg(i - 1);
        let h = BEND_BLEND * len.min(p0.distance(a));
        if t < h {
            let w = 0.5 * (1.0 - t / h);
            mix = vec![(bone(chain[i]), 1.0 - w), (bone(chain[i - 1]), w)];
        }
    }
    if i + 2 < chain.len() {
        let (_, n1) = seg(i + 1);
        let h = BEND_BLEND * len.min(b.distance(n1));
        if len - t < h {
            let w = 0.5 * (1.0 - (len - t) / h);
            mix = vec![(bone(chain[i]), 1.0 - w), (bone(chain[i + 1]), w)];
        }
    }
    mix.retain(|&(b, _)| b >= 0);
    mix
}

/// `cur` · (1 − s) + `other` · s.
fn blend(cur: &mut Mix, other: &Mix, s: f32) {
    for e in cur.iter_mut() {
        e.1 *= 1.0 - s;
    }
    for &(b, w) in other {
        match cur.iter_mut().find(|e| e.0 == b) {
            Some(e) => e.1 += w * s,
            None => cur.push((b, w * s)),
        }
    }
}

/// The skin of `mesh` (the surface the parts were cut from). `bands` gives every junction's
/// vertices and weights on this surface.
pub fn skin_weights(mesh: &TriMesh, parts: &PartGraph, sk: &Skeleton, bands: &[(Vec<u32>, Vec<f32>)]) -> Skin {
    use rayon::prelude::*;
    let n = mesh.vertex_count();
    let mut mix: Vec<Mix> =
        (0..n).into_par_iter().map(|v| bone_at(sk, parts.part_per_vertex[v], mesh.position(v))).collect();
    // The junctions of the hierarchy: those whose limb part is entered through them.
    let in_tree = |k: usize| sk.joint_of_junction.get(k).is_some_and(|&j| j >= 0);
    for (k, (verts, ws)) in bands.iter().enumerate() {
        if k >= parts.junction_parts.len() || !in_tree(k) {
            continue;
        }
        let [a, b] = parts.junction_parts[k];
        for (&v, &w) in verts.iter().zip(ws) {
            let v = v as usize;
            if v >= n || w.is_nan() || w <= 0.0 {
                continue;
            }
            let here = parts.part_per_vertex[v];
            let other = if here == b {
                a
            } else if here == a {
                b
            } else {
                continue;
            };
            let o = bone_at(sk, other, mesh.position(v));
            blend(&mut mix[v], &o, 0.5 * w.min(1.0));
        }
    }
    for piece in &parts.joined {
        if piece.is_empty() {
            continue;
        }
        let c = piece.iter().map(|&v| mesh.position(v as usize)).sum::<Vec3>() / piece.len() as f32;
        let p = parts.part_per_vertex[piece[0] as usize];
        let m = bone_at(sk, p, c);
        let top = m.iter().copied().max_by(|a, b| a.1.total_cmp(&b.1));
        for &v in piece {
            mix[v as usize] = top.map_or_else(Vec::new, |(b, _)| vec![(b, 1.0)]);
        }
    }
    let (bones, weights) = mix
        .into_par_iter()
        .map(|mut m| {
            m.retain(|e| e.1 > 0.0 && e.0 >= 0);
            m.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
            m.truncate(MAX_INFLUENCES);
            let total: f32 = m.iter().map(|e| e.1).sum();
            let mut bones = [-1i32; MAX_INFLUENCES];
            let mut weights = [0.0f32; MAX_INFLUENCES];
            if total > 0.0 {
                for (k, e) in m.iter().enumerate() {
                    bones[k] = e.0;
                    weights[k] = e.1 / total;
                }
            } else if !sk.bones.is_empty() {
                bones[0] = 0;
                weights[0] = 1.0;
            }
            (bones, weights)
        })
        .unzip();
    Skin { bones, weights }
}
