//! The root part's axis as a chain of joints (a rigger's hips, spine and chest).
//!
//! The parts leaving the root part (legs, arms, a neck, a tail) attach at a few *levels*
//! along its main axis (the principal axis of its vertices): the legs at one end, the arms
//! and the neck near the other. A joint sits at every level, at the centroid of the root
//! part's vertices in a slab around it (the torso's centre there, not its surface), and
//! [`SPINE_JOINTS`] more evenly between two levels farther apart than [`SPINE_GAP`] radii
//! of their junctions. The chain starts at the end level whose parts are largest (the hips
//! of a biped or a quadruped: legs outweigh arms and a head), which becomes the root.

use crate::loops::symmetric_eigen;
use crate::mesh::TriMesh;
use glam::{DMat3, DVec3, Vec3};

/// Attachments whose positions along the axis differ by less than this many junction
/// radii are one level.
pub const LEVEL_MERGE: f32 = 1.0;
/// Two levels farther apart than this many junction radii get [`SPINE_JOINTS`] between them.
pub const SPINE_GAP: f32 = 3.0;
/// Joints between two distant levels (a rigger's spine between the hips and the chest:
/// two, as `Spine`, `Spine1`, `Spine2` over three bones).
pub const SPINE_JOINTS: usize = 2;

/// Where a part leaves the root part: its entry joint, the radius of its junction and the
/// area of everything below it.
#[derive(Debug, Clone, Copy)]
pub struct Attachment {
    /// The entry joint.
    pub at: Vec3,
    /// The junction's radius (the length scale there).
    pub radius: f32,
    /// The area of the part and of every part below it.
    pub area: f64,
}

/// One level: its position along the axis, its mean radius, the area hanging from it.
#[derive(Debug, Clone, Copy)]
struct Level {
    t: f32,
    radius: f32,
    area: f64,
}

/// The chain of joint positions along the root part (`member` of `mesh`, vertex `areas`)
/// for the parts attached to it, from the root end; `None` when they attach at fewer than
/// two levels (a star: every limb leaves the same place), where one joint is the torso.
pub fn torso_chain(mesh: &TriMesh, member: &[bool], areas: &[f32], attachments: &[Attachment]) -> Option<Vec<Vec3>> {
    if attachments.len() < 2 {
        return None;
    }
    let verts: Vec<(Vec3, f64)> = (0..mesh.vertex_count())
        .filter(|&v| member[v])
        .map(|v| (mesh.position(v), f64::from(areas[v].max(1e-12))))
        .collect();
    let total: f64 = verts.iter().map(|x| x.1).sum();
    if verts.len() < 4 || total <= 0.0 {
        return None;
    }
    let mean = verts.iter().fold(DVec3::ZERO, |s, (p, a)| s + p.as_dvec3() * *a) / total;
    let mut cov = DMat3::ZERO;
    for (p, a) in &verts {
        let d = p.as_dvec3() - mean;
        cov += DMat3::from_cols(d * d.x, d * d.y, d * d.z) * *a;
    }
    let axis = symmetric_eigen(cov).vectors[0];
    if !axis.is_finite() {
        return None;
    }
    let (mean, axis) = (mean.as_vec3(), axis.as_vec3());
    let along = |p: Vec3| (p - mean).dot(axis);
    let mut sorted: Vec<&Attachment> = attachments.iter().collect();
    sorted.sort_by(|a, b| along(a.at).total_cmp(&along(b.at)));
    // Levels: runs of attachments closer than LEVEL_MERGE radii along the axis.
    let mut levels: Vec<(Vec<&Attachment>, f32)> = Vec::new();
    for a in sorted {
        let t = along(a.at);
        match levels.last_mut() {
            Some((members, last)) if t - *last < LEVEL_MERGE * a.radius.max(members[0].radius) => {
                members.push(a);
                *last = t;
            }
            _ => levels.push((vec![a], t)),
        }
    }
    if levels.len() < 2 {
        return None;
    }
    let levels: Vec<Level> = levels
        .iter()
        .map(|(m, _)| Level {
            t: m.iter().map(|a| along(a.at)).sum::<f32>() / m.len() as f32,
            radius: m.iter().map(|a| a.radius).sum::<f32>() / m.len() as f32,
            area: m.iter().map(|a| a.area).sum(),
        })
        .collect();
    let mut ts: Vec<(f32, f32)> = Vec::new();
    for (k, l) in levels.iter().enumerate() {
        if k > 0 {
            let prev = levels[k - 1];
            let r = 0.5 * (prev.radius + l.radius);
            if l.t - prev.t > SPINE_GAP * r {
                for s in 1..=SPINE_JOINTS {
                    let f = s as f32 / (SPINE_JOINTS + 1) as f32;
                    ts.push((prev.t + f * (l.t - prev.t), r));
                }
            }
        }
        ts.push((l.t, l.radius));
    }
    // The torso's centre at each position: the centroid of a slab of its vertices.
    let chain: Vec<Vec3> = ts
        .iter()
        .map(|&(t, r)| {
            let half = r.max(f32::MIN_POSITIVE);
            let (mut s, mut w) = (DVec3::ZERO, 0.0f64);
            for (p, a) in &verts {
                if (along(*p) - t).abs() <= half {
                    s += p.as_dvec3() * *a;
                    w += a;
                }
            }
            if w > 0.0 { (s / w).as_vec3() } else { mean + axis * t }
        })
        .collect();
    let (first, last) = (levels[0].area, levels[levels.len() - 1].area);
    Some(if last > first { chain.into_iter().rev().collect() } else { chain })
}

#[cfg(test)]
#[allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]
mod tests {
    use super::*;

    /// A box 1 × 4 × 1 along y, legs attached at y = −1.8, arms at y = 1.5, a head at 2:
    /// the chain runs from the legs' level through [`SPINE_JOINTS`] evenly spaced spine
    /// joints to the arms' and the head's, each on the box's axis.
    #[test]
    fn levels_along_a_box_make_a_spine_from_the_heavier_end() {
        let (v, t) = crate::shapes::cube(12);
        let v: Vec<[f32; 3]> = v.iter().map(|p| [0.5 * p[0], 2.0 * p[1], 0.5 * p[2]]).collect();
        let mesh = TriMesh::new(v, t).unwrap();
        let member = vec![true; mesh.vertex_count()];
        let areas = crate::junction::vertex_areas(&mesh);
        let att = |x: f32, y: f32, area: f64| Attachment { at: Vec3::new(x, y, 0.0), radius: 0.3, area };
        let attachments =
            [att(-0.3, -1.8, 2.0), att(0.3, -1.8, 2.0), att(-0.5, 1.5, 1.0), att(0.5, 1.5, 1.0), att(0.0, 2.0, 1.0)];
        let chain = torso_chain(&mesh, &member, &areas, &attachments).unwrap();
        let ys: Vec<f32> = chain.iter().map(|p| p.y).collect();
        assert_eq!(chain.len(), 3 + SPINE_JOINTS, "{ys:?}");
        let spine = (1..=SPINE_JOINTS).map(|s| -1.8 + 3.3 * s as f32 / (SPINE_JOINTS + 1) as f32);
        let want: Vec<f32> = std::iter::once(-1.8).chain(spine).chain([1.5, 2.0]).collect();
        for (got, want) in ys.iter().zip(want) {
            assert!((got - want).abs() < 0.35, "{ys:?}");
        }
        // Within a tenth of the box's width: the cube's triangles split every grid square
        // the same way, so the vertex areas (and a slab's centroid) lean to one side.
        for p in &chain {
            assert!(p.x.abs() < 0.1 && p.z.abs() < 0.1, "off the axis: {p}");
        }
        // Heavier arms: the chain starts at their end.
        let heavy_top = [attachments[0], attachments[1], att(-0.5, 1.5, 5.0), att(0.5, 1.5, 5.0)];
        let chain = torso_chain(&mesh, &member, &areas, &heavy_top).unwrap();
        assert!(chain[0].y > 1.0 && chain.last().unwrap().y < -1.0, "{chain:?}");
        // Every part at one level: no chain.
        let star = [att(-0.5, 0.0, 1.0), att(0.5, 0.1, 1.0), att(0.0, -0.1, 1.0)];
        assert!(torso_chain(&mesh, &member, &areas, &star).is_none());
    }
}
