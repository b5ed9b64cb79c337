//! Built-in test shapes with known answers: icospheres, closed cylinders, and (later)
//! articulated figures. Used by the tests, the benchmarks and `make demo`.
//!
//! Every shape is a closed, outward-oriented (counter-clockwise seen from outside) mesh.

mod implicit;

pub use implicit::{capsule_distance, mesh_implicit, smooth_min};

use glam::{Quat, Vec3};
use std::collections::HashMap;

/// Vertices and triangles of a generated shape.
pub type Shape = (Vec<[f32; 3]>, Vec<[u32; 3]>);

/// An icosphere of `radius` about `center`: an icosahedron subdivided `subdivisions` times,
/// with `10 * 4^s + 2` vertices (s = 4 gives 2,562, s = 5 gives 10,242).
pub fn icosphere(radius: f32, subdivisions: u32, center: [f32; 3]) -> Shape {
    let t = (1.0 + 5.0f32.sqrt()) / 2.0;
    let mut v: Vec<Vec3> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .iter()
    .map(|p| Vec3::from(*p).normalize())
    .collect();
    let mut f: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..subdivisions {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut midpoint = |a: u32, b: u32, v: &mut Vec<Vec3>| -> u32 {
            let key = (a.min(b), a.max(b));
            *mid.entry(key).or_insert_with(|| {
                v.push(((v[a as usize] + v[b as usize]) * 0.5).normalize());
                (v.len() - 1) as u32
            })
        };
        let mut nf = Vec::with_capacity(f.len() * 4);
        for &[a, b, c] in &f {
            let ab = midpoint(a, b, &mut v);
            let bc = midpoint(b, c, &mut v);
            let ca = midpoint(c, a, &mut v);
            nf.extend_from_slice(&[[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        f = nf;
    }
    let c = Vec3::from(center);
    (v.into_iter().map(|p| (p * radius + c).to_array()).collect(), f)
}

/// A closed cylinder of `radius` and `length` along +z from the origin, with `segments`
/// around and `rings` rings along it; each cap is a fan around a centre vertex.
pub fn cylinder(radius: f32, length: f32, segments: u32, rings: u32) -> Shape {
    let mut v = Vec::new();
    let mut f = Vec::new();
    for r in 0..=rings {
        let z = length * r as f32 / rings as f32;
        for s in 0..segments {
            let a = std::f32::consts::TAU * s as f32 / segments as f32;
            v.push([radius * a.cos(), radius * a.sin(), z]);
        }
    }
    let idx = |r: u32, s: u32| r * segments + s % segments;
    for r in 0..rings {
        for s in 0..segments {
            let (a, b, c, d) = (idx(r, s), idx(r, s + 1), idx(r + 1, s + 1), idx(r + 1, s));
            f.push([a, b, c]);
            f.push([a, c, d]);
        }
    }
    let bottom = v.len() as u32;
    v.push([0.0, 0.0, 0.0]);
    let top = v.len() as u32;
    v.push([0.0, 0.0, length]);
    for s in 0..segments {
        f.push([bottom, idx(0, s + 1), idx(0, s)]);
        f.push([top, idx(rings, s), idx(rings, s + 1)]);
    }
    (v, f)
}

/// A closed solid of revolution about the z axis: `profile` gives the radius at heights
/// `z0 < z1 < ...`; the first and last radius should be 0 (poles). `segments` around.
pub fn revolution(profile: &[(f32, f32)], segments: u32) -> Shape {
    let mut v: Vec<[f32; 3]> = Vec::new();
    let mut f = Vec::new();
    let inner = &profile[1..profile.len() - 1];
    let south = 0u32;
    v.push([0.0, 0.0, profile[0].0]);
    for &(z, r) in inner {
        for s in 0..segments {
            let a = std::f32::consts::TAU * s as f32 / segments as f32;
            v.push([r * a.cos(), r * a.sin(), z]);
        }
    }
    let north = v.len() as u32;
    v.push([0.0, 0.0, profile[profile.len() - 1].0]);
    let idx = |ring: u32, s: u32| 1 + ring * segments + s % segments;
    let rings = inner.len() as u32;
    for s in 0..segments {
        f.push([south, idx(0, s + 1), idx(0, s)]);
        f.push([north, idx(rings - 1, s), idx(rings - 1, s + 1)]);
    }
    for r in 0..rings - 1 {
        for s in 0..segments {
            let (a, b, c, d) = (idx(r, s), idx(r, s + 1), idx(r + 1, s + 1), idx(r + 1, s));
            f.push([a, b, c]);
            f.push([a, c, d]);
        }
    }
    (v, f)
}

/// A torus about the z axis: tube radius `minor` around a circle of radius `major`, with
/// `segments` around z and `sides` around the tube.
pub fn torus(major: f32, minor: f32, segments: u32, sides: u32) -> Shape {
    let mut v = Vec::with_capacity((segments * sides) as usize);
    for i in 0..segments {
        let u = std::f32::consts::TAU * i as f32 / segments as f32;
        for j in 0..sides {
            let w = std::f32::consts::TAU * j as f32 / sides as f32;
            let r = major + minor * w.cos();
            v.push([r * u.cos(), r * u.sin(), minor * w.sin()]);
        }
    }
    let idx = |i: u32, j: u32| (i % segments) * sides + j % sides;
    let mut f = Vec::with_capacity(2 * v.len());
    for i in 0..segments {
        for j in 0..sides {
            let (a, b, c, d) = (idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1));
            f.push([a, b, c]);
            f.push([a, c, d]);
        }
    }
    (v, f)
}

/// A capsule along z: a cylinder of `radius` and `length` between two half-spheres, as a
/// solid of revolution with `segments` around.
pub fn capsule(radius: f32, length: f32, segments: u32) -> Shape {
    let cap = (segments / 4).max(2);
    let mut prof = Vec::new();
    for i in 0..=cap {
        let a = std::f32::consts::FRAC_PI_2 * i as f32 / cap as f32;
        prof.push((-0.5 * length - radius * a.cos(), radius * a.sin()));
    }
    let along = (length / (std::f32::consts::TAU * radius / segments as f32)).ceil().max(1.0) as u32;
    for i in 1..along {
        prof.push((-0.5 * length + length * i as f32 / along as f32, radius));
    }
    for i in (0..=cap).rev() {
        let a = std::f32::consts::FRAC_PI_2 * i as f32 / cap as f32;
        prof.push((0.5 * length + radius * a.cos(), radius * a.sin()));
    }
    prof[0].1 = 0.0;
    let last = prof.len() - 1;
    prof[last].1 = 0.0;
    revolution(&prof, segments)
}

/// An axis-aligned cube of side 2 about the origin, each face an `n` × `n` grid of squares
/// split into triangles, corners shared between faces.
pub fn cube(n: u32) -> Shape {
    let mut index: HashMap<[i64; 3], u32> = HashMap::new();
    let mut v = Vec::new();
    let mut f = Vec::new();
    let n = n.max(1);
    let mut vid = |g: [i64; 3], v: &mut Vec<[f32; 3]>| -> u32 {
        *index.entry(g).or_insert_with(|| {
            v.push(g.map(|c| 2.0 * c as f32 / n as f32 - 1.0));
            (v.len() - 1) as u32
        })
    };
    for axis in 0..3 {
        for side in [0i64, i64::from(n)] {
            for i in 0..i64::from(n) {
                for j in 0..i64::from(n) {
                    let at = |a: i64, b: i64| {
                        let mut g = [0i64; 3];
                        g[axis] = side;
                        g[(axis + 1) % 3] = a;
                        g[(axis + 2) % 3] = b;
                        g
                    };
                    let q = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)].map(|g| vid(g, &mut v));
                    if side > 0 {
                        f.push([q[0], q[1], q[2]]);
                        f.push([q[0], q[2], q[3]]);
                    } else {
                        f.push([q[0], q[2], q[1]]);
                        f.push([q[0], q[3], q[2]]);
                    }
                }
            }
        }
    }
    (v, f)
}

/// A thick body with a thin limb, as one solid of revolution about z: a sphere of radius
/// `body` centred at the origin, a limb of radius `limb` along +z up to height `length`
/// with a round tip, joined by a smooth fillet. The junction (where the radius changes) is
/// near `z = sqrt(body^2 - limb^2)`. `rings` profile samples, `segments` around.
pub fn body_with_limb(body: f32, limb: f32, length: f32, rings: u32, segments: u32) -> Shape {
    let z_join = (body * body - limb * limb).sqrt();
    let blend = 0.35 * body;
    let radius = |z: f32| -> f32 {
        let sphere = (body * body - z * z).max(0.0).sqrt();
        let tip = length - limb;
        let tube = if z <= tip { limb } else { (limb * limb - (z - tip).powi(2)).max(0.0).sqrt() };
        let tube = if z < -body * 0.5 { 0.0 } else { tube };
        // A smooth maximum of the two radii around the joint (polynomial smooth max).
        let h = (0.5 + 0.5 * (sphere - tube) / blend).clamp(0.0, 1.0);
        let m = tube + (sphere - tube) * h + blend * h * (1.0 - h);
        if z < z_join { sphere.max(m) } else { m.max(tube) }
    };
    let mut prof = Vec::with_capacity(rings as usize + 1);
    for i in 0..=rings {
        let z = -body + (length + body) * i as f32 / rings as f32;
        let r = if i == 0 || i == rings { 0.0 } else { radius(z).max(1e-4 * body) };
        prof.push((z, r));
    }
    revolution(&prof, segments)
}

/// A limb: a chain of capsules through `joints` (the first one lies inside the body, at the
/// limb's root), all of one `radius`.
#[derive(Debug, Clone, PartialEq)]
pub struct Limb {
    /// Joint positions from the root to the tip.
    pub joints: Vec<Vec3>,
    /// Limb radius.
    pub radius: f32,
}

/// Where a limb meets the body: the point where the limb's axis leaves the body's surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attachment {
    /// The point on the limb axis at the body surface.
    pub point: Vec3,
    /// Unit direction of the limb there (away from the body).
    pub axis: Vec3,
    /// The limb's radius.
    pub radius: f32,
}

/// An articulated test figure: a capsule body with limbs, blended smoothly.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Body capsule (a, b, radius).
    pub body: (Vec3, Vec3, f32),
    /// The limbs (head and neck included).
    pub limbs: Vec<Limb>,
    /// Smooth-union blend width.
    pub blend: f32,
}

impl Figure {
    /// A body with a head, two arms and two legs. `pose` (radians) rotates every limb about
    /// its root (arms up/down, legs forward/back, head sideways); `elbow` (radians) bends the
    /// arms and legs at their middle joint (0 = straight).
    pub fn humanoid(pose: f32, elbow: f32) -> Figure {
        let body = (Vec3::new(0.0, 0.0, -0.5), Vec3::new(0.0, 0.0, 0.5), 0.5);
        let chain = |root: Vec3, dir: Vec3, bend_axis: Vec3, len: f32, r: f32, swing: f32| {
            let q = Quat::from_axis_angle(bend_axis, swing);
            let d = q * dir;
            let mid = root + d * (len * 0.55);
            let d2 = Quat::from_axis_angle(bend_axis, elbow) * d;
            Limb { joints: vec![root, mid, mid + d2 * (len * 0.45)], radius: r }
        };
        let limbs = vec![
            // Head on a short neck.
            Limb {
                joints: vec![
                    Vec3::new(0.0, 0.0, 0.6),
                    Quat::from_rotation_y(pose * 0.5) * Vec3::new(0.0, 0.0, 0.75) + Vec3::new(0.0, 0.0, 0.6),
                ],
                radius: 0.3,
            },
            chain(Vec3::new(0.25, 0.0, 0.55), Vec3::X, Vec3::Y, 1.5, 0.14, -pose),
            chain(Vec3::new(-0.25, 0.0, 0.55), -Vec3::X, Vec3::Y, 1.5, 0.14, pose),
            chain(Vec3::new(0.22, 0.0, -0.6), -Vec3::Z, Vec3::X, 1.6, 0.17, pose),
            chain(Vec3::new(-0.22, 0.0, -0.6), -Vec3::Z, Vec3::X, 1.6, 0.17, -pose),
        ];
        Figure { body, limbs, blend: 0.06 }
    }

    /// Signed distance (approximate, < 0 inside).
    pub fn field(&self, p: Vec3) -> f32 {
        let (a, b, r) = self.body;
        let mut d = capsule_distance(p, a, b, r);
        for limb in &self.limbs {
            let mut l = f32::INFINITY;
            for w in limb.joints.windows(2) {
                l = l.min(capsule_distance(p, w[0], w[1], limb.radius));
            }
            d = smooth_min(d, l, self.blend);
        }
        d
    }

    /// The closed mesh of the figure with grid cell `cell`.
    pub fn mesh(&self, cell: f32) -> Shape {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        let (a, b, r) = self.body;
        for (p, rr) in
            [(a, r), (b, r)].into_iter().chain(self.limbs.iter().flat_map(|l| l.joints.iter().map(|&j| (j, l.radius))))
        {
            lo = lo.min(p - Vec3::splat(rr));
            hi = hi.max(p + Vec3::splat(rr));
        }
        let pad = Vec3::splat(2.0 * cell + self.blend);
        mesh_implicit(&|p| self.field(p), lo - pad, hi + pad, cell)
    }

    /// Where each limb leaves the body (limbs in order), found by bisection on the body's
    /// distance along the limb's first segment.
    pub fn attachments(&self) -> Vec<Attachment> {
        let (a, b, r) = self.body;
        self.limbs
            .iter()
            .map(|l| {
                let (p0, p1) = (l.joints[0], l.joints[1]);
                let (mut t0, mut t1) = (0.0f32, 1.0f32);
                for _ in 0..40 {
                    let t = 0.5 * (t0 + t1);
                    if capsule_distance(p0.lerp(p1, t), a, b, r) < 0.0 { t0 = t } else { t1 = t }
                }
                Attachment { point: p0.lerp(p1, t0), axis: (p1 - p0).normalize(), radius: l.radius }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::TriMesh;

    #[test]
    fn shapes_are_closed_and_outward() {
        for (v, t) in [
            icosphere(2.0, 3, [1.0, 0.0, 0.0]),
            cylinder(1.0, 5.0, 32, 20),
            torus(1.0, 0.3, 40, 16),
            capsule(0.5, 2.0, 32),
            cube(6),
        ] {
            let m = TriMesh::new(v, t).unwrap();
            let d = m.diagnostics();
            assert_eq!((d.boundary_edges, d.non_manifold_edges, d.flipped_components), (0, 0, 0));
        }
        assert_eq!(icosphere(1.0, 4, [0.0; 3]).0.len(), 2562);
        for (v, t) in [body_with_limb(1.0, 0.3, 3.0, 200, 48), Figure::humanoid(0.3, 0.5).mesh(0.05)] {
            let m = TriMesh::new(v, t).unwrap();
            let d = m.diagnostics();
            assert_eq!(
                (d.boundary_edges, d.non_manifold_edges, d.flipped_components, d.components),
                (0, 0, 0, 1),
                "{d:?}"
            );
        }
    }
}
