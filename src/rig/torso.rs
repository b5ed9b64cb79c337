//! The root part's axis as a chain of joints (a rigger's hips, spine and chest).
//!
//! The parts leaving the root part (legs, arms, a neck, a tail) attach at a few *levels*
//! along its main axis (the principal axis of its vertices): the legs at one end, the arms
//! and the neck near the other. A joint sits at every level, at the centroid of the root
//! part's vertices in a slab around it (the torso's centre there, not its surface), and
//! [`SPINE_JOINTS`] more evenly between two levels farther apart than [`SPINE_GAP`] radii
//! of their junctions. Where the part reaches on beyond an end level by more than
//! [`SPINE_GAP`] radii and narrows there before it widens again by [`NECK_WIDENING`] (a
//! head that no junction cut off: the descriptor found no neck), a joint sits at the centre
//! of its narrowest cross-section, the neck, and a tip inside the head as in a leaf part.
//! The chain starts at the end with no head beyond it; else at the end level whose parts
//! are largest (the hips of a biped or a quadruped: legs outweigh arms and a head), which
//! becomes the root.

use super::skeleton::{TIP_INSET, TIP_SHARE};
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
/// A neck beyond an end level: the part widens beyond its narrowest section by this
/// factor (a head a quarter wider than its neck).
pub const NECK_WIDENING: f32 = 1.25;
/// Steps of the search for that section, in junction radii ...
const NECK_STEP: f32 = 0.25;
/// ... and at most this many sections.
const NECK_SECTIONS: usize = 128;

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

/// The root part's joints: the chain from the root end, and where the part reaches on
/// beyond the far end (a head no junction cuts off) the neck and the head's tip.
#[derive(Debug, Clone, PartialEq)]
pub struct Torso {
    /// Hips, spine and chest: one joint per level and the spine between distant levels.
    pub chain: Vec<Vec3>,
    /// The narrowest section beyond the far level ([`neck`]).
    pub neck: Option<Vec3>,
    /// Where the head beyond the neck begins its last segment (the tip rule of leaf parts).
    pub head_tip: Option<Vec3>,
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
pub fn torso_chain(mesh: &TriMesh, member: &[bool], areas: &[f32], attachments: &[Attachment]) -> Option<Torso> {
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
    let slab = |t: f32, half: f32| -> Option<Vec3> {
        let (mut s, mut w) = (DVec3::ZERO, 0.0f64);
        for (p, a) in &verts {
            if (along(*p) - t).abs() <= half {
                s += p.as_dvec3() * *a;
                w += a;
            }
        }
        (w > 0.0).then(|| (s / w).as_vec3())
    };
    // The part's cross-sections by the planes across the axis at offsets `ts`: the centre of
    // the points where its edges cross each plane and their mean distance from it (exact on
    // a coarse mesh, where a slab of vertices holds one or two).
    let faces = || {
        mesh.triangles()
            .iter()
            .filter(|f| f.iter().all(|&v| member[v as usize]))
            .map(|f| f.map(|v| (mesh.position(v as usize), along(mesh.position(v as usize)))))
    };
    let sections = |ts: &[f32]| cross_sections(faces(), ts);
    let mut chain: Vec<Vec3> =
        ts.iter().map(|&(t, r)| slab(t, r.max(f32::MIN_POSITIVE)).unwrap_or(mean + axis * t)).collect();
    // Beyond an end level the part may reach on (a head or a tail no junction cut off): a
    // joint where it is narrowest, if it widens again beyond (a neck below its head).
    let (lo, hi) = verts.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), (p, _)| {
        let t = along(*p);
        (lo.min(t), hi.max(t))
    });
    let (first, last) = (levels[0], levels[levels.len() - 1]);
    let neck_lo = neck(&sections, first.t, lo, first.radius);
    let neck_hi = neck(&sections, last.t, hi, last.radius);
    // The chain starts at the end with no head beyond it; else at the end level with the
    // larger parts below it (a biped's or a quadruped's hips).
    let from_hi = match (neck_lo.is_some(), neck_hi.is_some()) {
        (true, false) => true,
        (false, true) => false,
        _ => last.area > first.area,
    };
    if from_hi {
        chain.reverse();
    }
    // The far end's neck continues the chain (one at the root end would hang beside it),
    // and the head beyond it ends in a tip as a leaf part does.
    let (neck, end_t) = if from_hi { (neck_lo, lo) } else { (neck_hi, hi) };
    let head_tip = neck.map(|q| {
        // The head's end: its section just short of the part's extremity.
        let end = sections(&[along(q) + 0.95 * (end_t - along(q))])[0].map_or(q, |s| s.0);
        let r = if from_hi { first.radius } else { last.radius };
        let back = (TIP_INSET * r).max(TIP_SHARE * end.distance(q)).min(0.5 * end.distance(q));
        end + (q - end).normalize_or_zero() * back
    });
    Some(Torso { chain, neck, head_tip })
}

/// A cross-section's centre and mean radius, if it has three points or more.
type Section = Option<(Vec3, f32)>;

/// The cross-sections of the `faces` (corners with their offsets along the axis) by the planes
/// at the offsets `ts`, in one pass over the faces: per offset, the centre of the points
/// where the edges cross the plane (in face order) and their mean distance from it, or
/// `None` under three points. An edge from offset `a` to `b` crosses `t` when
/// `min(a, b) < t <= max(a, b)`, so a face is tested only at the offsets in its range.
fn cross_sections(faces: impl Iterator<Item = [(Vec3, f32); 3]>, ts: &[f32]) -> Vec<Section> {
    let mut by_offset: Vec<usize> = (0..ts.len()).filter(|&i| !ts[i].is_nan()).collect();
    by_offset.sort_by(|&a, &b| ts[a].total_cmp(&ts[b]));
    let sorted: Vec<f32> = by_offset.iter().map(|&i| ts[i]).collect();
    let mut pts: Vec<Vec<Vec3>> = vec![Vec::new(); ts.len()];
    for f in faces {
        let lo = f[0].1.min(f[1].1).min(f[2].1);
        let hi = f[0].1.max(f[1].1).max(f[2].1);
        let (start, end) = (sorted.partition_point(|&t| t <= lo), sorted.partition_point(|&t| t <= hi));
        for &i in &by_offset[start..end] {
            let t = ts[i];
            for k in 0..3 {
                let ((a, ta), (b, tb)) = (f[k], f[(k + 1) % 3]);
                let (ta, tb) = (ta - t, tb - t);
                if (ta < 0.0) != (tb < 0.0) {
                    pts[i].push(a.lerp(b, ta / (ta - tb)));
                }
            }
        }
    }
    pts.into_iter()
        .map(|pts| {
            if pts.len() < 3 {
                return None;
            }
            let c = pts.iter().copied().sum::<Vec3>() / pts.len() as f32;
            Some((c, pts.iter().map(|p| p.distance(c)).sum::<f32>() / pts.len() as f32))
        })
        .collect()
}

/// Between an end level at `from` and the part's extent at `to` along the axis (either
/// direction), the narrowest slab's centre, when the part reaches on more than
/// [`SPINE_GAP`] `radius` beyond the level and widens by [`NECK_WIDENING`] beyond that
/// section: the base of a head (or a tail) that no junction cuts off. `sections(ts)` are the
/// centre and width of the part's cross-section at each offset of `ts`.
fn neck(sections: &dyn Fn(&[f32]) -> Vec<Section>, from: f32, to: f32, radius: f32) -> Option<Vec3> {
    let reach = (to - from).abs();
    let r = radius.max(f32::MIN_POSITIVE);
    if reach <= SPINE_GAP * r {
        return None;
    }
    let dir = (to - from).signum();
    // Sections every NECK_STEP radii, at most NECK_SECTIONS of them (made in one pass over
    // the faces).
    let step = (NECK_STEP * r).max(reach / NECK_SECTIONS as f32);
    let steps = ((reach - 2.0 * r) / step).floor().max(0.0) as usize;
    let ts: Vec<f32> = (0..=steps).map(|k| from + dir * (r + k as f32 * step)).collect();
    let profile: Vec<(f32, (Vec3, f32))> =
        ts.iter().zip(sections(&ts)).filter_map(|(&t, s)| s.map(|s| (t, s))).collect();
    let (at, narrowest) =
        profile.iter().enumerate().min_by(|a, b| a.1.1.1.total_cmp(&b.1.1.1)).map(|(k, &(t, s))| (k, (t, s)))?;
    let widest_beyond = profile[at..].iter().map(|p| p.1.1).fold(0.0f32, f32::max);
    (widest_beyond >= NECK_WIDENING * narrowest.1.1).then_some(narrowest.1.0)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]
mod tests {
    use super::*;

    /// The one-pass sections are those of a pass over every face per offset (bit for bit),
    /// offsets in any order, repeated, on vertices and beyond the faces included.
    #[test]
    fn one_pass_sections_are_those_of_a_pass_per_offset() {
        let (v, t) = crate::shapes::body_with_limb(1.0, 0.3, 2.5, 60, 24);
        let axis = Vec3::new(0.3, 0.2, 1.0).normalize();
        let faces: Vec<[(Vec3, f32); 3]> =
            t.iter().map(|f| f.map(|i| (Vec3::from(v[i as usize]), Vec3::from(v[i as usize]).dot(axis)))).collect();
        let one = |t: f32| -> Option<(Vec3, f32)> {
            let mut pts = Vec::new();
            for f in &faces {
                for k in 0..3 {
                    let ((a, ta), (b, tb)) = (f[k], f[(k + 1) % 3]);
                    let (ta, tb) = (ta - t, tb - t);
                    if (ta < 0.0) != (tb < 0.0) {
                        pts.push(a.lerp(b, ta / (ta - tb)));
                    }
                }
            }
            if pts.len() < 3 {
                return None;
            }
            let c = pts.iter().copied().sum::<Vec3>() / pts.len() as f32;
            Some((c, pts.iter().map(|p| p.distance(c)).sum::<f32>() / pts.len() as f32))
        };
        let mut ts: Vec<f32> = (0..40).map(|k| 2.9 - 0.13 * k as f32).collect();
        ts.extend([0.5, 0.5, faces[7][1].1, -10.0, 10.0, f32::NAN]);
        let got = cross_sections(faces.iter().copied(), &ts);
        assert_eq!(got.len(), ts.len());
        for (&t, g) in ts.iter().zip(&got) {
            assert_eq!(*g, one(t), "at {t}");
        }
        assert!(got.iter().filter(|g| g.is_some()).count() > 20);
    }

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
        let torso = torso_chain(&mesh, &member, &areas, &attachments).unwrap();
        // The box ends at its end levels: no neck, no head.
        assert_eq!((torso.neck, torso.head_tip), (None, None));
        let chain = torso.chain;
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
        let chain = torso_chain(&mesh, &member, &areas, &heavy_top).unwrap().chain;
        assert!(chain[0].y > 1.0 && chain.last().unwrap().y < -1.0, "{chain:?}");
        // Every part at one level: no chain.
        let star = [att(-0.5, 0.0, 1.0), att(0.5, 0.1, 1.0), att(0.0, -0.1, 1.0)];
        assert!(torso_chain(&mesh, &member, &areas, &star).is_none());
    }

    /// A torso (radius 0.5, z from −2 to 1.6) that narrows into a neck (radius 0.2 at
    /// z = 1.9 to 2.1) and widens into a head (radius 0.45) with no junction between: a
    /// joint at the neck, the head's tip above it, and the chain from the legs' end, even
    /// where the arms outweigh the legs.
    #[test]
    fn a_head_no_junction_cuts_off_gets_a_neck_and_a_tip() {
        let profile = [
            (-2.2, 0.0),
            (-2.0, 0.5),
            (-1.0, 0.5),
            (0.0, 0.5),
            (1.0, 0.5),
            (1.6, 0.5),
            (1.75, 0.35),
            (1.9, 0.2),
            (2.0, 0.2),
            (2.1, 0.2),
            (2.3, 0.45),
            (2.6, 0.45),
            (2.9, 0.4),
            (3.1, 0.0),
        ];
        let (v, t) = crate::shapes::revolution(&profile, 24);
        let mesh = TriMesh::new(v, t).unwrap();
        let member = vec![true; mesh.vertex_count()];
        let areas = crate::junction::vertex_areas(&mesh);
        let att = |x: f32, z: f32, area: f64| Attachment { at: Vec3::new(x, 0.0, z), radius: 0.1, area };
        let attachments = [att(-0.3, -1.8, 1.0), att(0.3, -1.8, 1.0), att(-0.5, 1.5, 5.0), att(0.5, 1.5, 5.0)];
        let torso = torso_chain(&mesh, &member, &areas, &attachments).unwrap();
        assert!(torso.chain[0].z < -1.5, "the chain starts at the legs: {:?}", torso.chain);
        let neck = torso.neck.expect("a neck");
        assert!((neck.z - 2.0).abs() <= 0.15 && neck.x.abs() < 0.02 && neck.y.abs() < 0.02, "{neck}");
        let tip = torso.head_tip.expect("a head tip");
        assert!(tip.z > neck.z + 0.2 && tip.z < 3.1, "{tip}");
        // Without the head (the part ends at the neck's top) there is nothing to widen into.
        let short: Vec<(f32, f32)> = profile[..10].iter().copied().chain([(2.2, 0.0)]).collect();
        let (v, t) = crate::shapes::revolution(&short, 24);
        let mesh = TriMesh::new(v, t).unwrap();
        let member = vec![true; mesh.vertex_count()];
        let areas = crate::junction::vertex_areas(&mesh);
        let torso = torso_chain(&mesh, &member, &areas, &attachments).unwrap();
        assert_eq!(torso.neck, None);
        assert!(torso.chain[0].z > 1.0, "the heavier arms' end starts it: {:?}", torso.chain);
    }
}
