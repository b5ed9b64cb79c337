//! Which parts of a mesh are convex: a closed component whose volume nearly fills its convex
//! hull (a sphere, a cube, a capsule, an eye, a button) has nothing attached to anything,
//! so it has no junction however its shape radius varies (on a cube it falls toward every
//! corner). The hull is parry3d's quickhull.

use super::TriMesh;
use glam::DVec3;

/// A closed component whose volume is at least this share of its convex hull's is convex.
/// The least convex PSB models are vases at 0.89; a tessellated sphere, cube or capsule is
/// at 0.99 or more.
pub const CONVEX_VOLUME_SHARE: f64 = 0.95;

/// Hull vertices are taken from at most this many points of a component (every k-th
/// vertex beyond it): the hull of a dense surface's subsample is within a fraction of a
/// percent of its own.
const HULL_POINTS: usize = 100_000;

/// The volume of a component over its convex hull's, per component (`None` for a component
/// that is open or non-manifold, whose volume is not defined, or too small for a hull).
pub fn hull_volume_shares(mesh: &TriMesh) -> Vec<Option<f64>> {
    let parts = mesh.diagnostics().components;
    let open: Vec<bool> = mesh.closed_components().into_iter().map(|c| !c).collect();
    let volume = signed_volumes(mesh);
    let hulls = hull_volumes(mesh, &open.iter().map(|o| !o).collect::<Vec<_>>());
    (0..parts)
        .map(|c| {
            if open[c] || volume[c] <= 0.0 {
                return None;
            }
            hulls[c].filter(|&h| h > 0.0).map(|h| volume[c] / h)
        })
        .collect()
}

/// Per component, its signed volume (about the origin: meaningful when it is closed).
fn signed_volumes(mesh: &TriMesh) -> Vec<f64> {
    let comp = mesh.component_per_vertex();
    let mut volume = vec![0.0f64; mesh.diagnostics().components];
    for (f, t) in mesh.triangles().iter().enumerate() {
        if mesh.is_degenerate(f) {
            continue;
        }
        let c = comp[t[0] as usize];
        let p = |i: u32| DVec3::from(mesh.vertices()[i as usize].map(f64::from));
        volume[c as usize] += p(t[0]).dot(p(t[1]).cross(p(t[2]))) / 6.0;
    }
    volume
}

/// The volume of the convex hull of every component `which` selects (`None` for the others
/// and where no hull can be built).
pub(crate) fn hull_volumes(mesh: &TriMesh, which: &[bool]) -> Vec<Option<f64>> {
    hull_volumes_thinned(mesh, which, 1)
}

/// [`hull_volumes`] of every `thin`-th of the points it takes (a subset of them, so each
/// hull is inside the full one and its volume no larger).
fn hull_volumes_thinned(mesh: &TriMesh, which: &[bool], thin: usize) -> Vec<Option<f64>> {
    let parts = which.len();
    let comp = mesh.component_per_vertex();
    let mut count = vec![0usize; parts];
    for &c in comp {
        count[c as usize] += 1;
    }
    let mut points: Vec<Vec<parry3d::math::Vector3>> = vec![Vec::new(); parts];
    for (v, &c) in comp.iter().enumerate() {
        let c = c as usize;
        let step = count[c].div_ceil(HULL_POINTS).max(1) * thin;
        if which[c] && v % step == 0 {
            let p = mesh.vertices()[v];
            points[c].push(parry3d::math::Vector3::new(p[0], p[1], p[2]));
        }
    }
    (0..parts).map(|c| if which[c] && points[c].len() >= 4 { hull_volume(&points[c]) } else { None }).collect()
}

/// A component of more vertices than this is first measured against the hull of about
/// this many of them ([`convex_components`]).
const PROBE_POINTS: usize = 1000;

/// Per component, whether it is closed (`closed`, as [`TriMesh::closed_components`] gives it)
/// and fills at least [`CONVEX_VOLUME_SHARE`] of its convex hull: [`hull_volume_shares`]'s
/// decision. A component is first measured against
/// the hull of a subset of its hull's points ([`PROBE_POINTS`]), which is no larger (up to the hull code's rounding): one that
/// fills less than the share of that fills less of the full hull too (an articulated shape,
/// at a fraction of the hull's cost); only the others get the full hull.
pub fn convex_components(mesh: &TriMesh, closed: &[bool]) -> Vec<bool> {
    let parts = mesh.diagnostics().components;
    let mut count = vec![0usize; parts];
    for &c in mesh.component_per_vertex() {
        count[c as usize] += 1;
    }
    let volume = signed_volumes(mesh);
    let solid: Vec<bool> = (0..parts).map(|c| closed[c] && volume[c] > 0.0).collect();
    let fills =
        |hull: Option<f64>, c: usize| hull.filter(|&h| h > 0.0).is_some_and(|h| volume[c] / h >= CONVEX_VOLUME_SHARE);
    // The thinning that leaves about PROBE_POINTS of the largest component's hull points.
    let largest = (0..parts).filter(|&c| solid[c]).map(|c| count[c].min(HULL_POINTS)).max().unwrap_or(0);
    let thin = (largest / PROBE_POINTS).max(1);
    let probed: Vec<bool> = if thin > 1 {
        let probe = hull_volumes_thinned(mesh, &solid, thin);
        // No hull of the subset, or a flat one (its points coplanar: a sample of one ring of
        // a sphere): no verdict, the full hull decides.
        (0..parts)
            .map(|c| solid[c] && (probe[c].is_none_or(|h| h.is_nan() || h <= 0.0) || fills(probe[c], c)))
            .collect()
    } else {
        solid.clone()
    };
    let full = hull_volumes(mesh, &probed);
    (0..parts).map(|c| probed[c] && fills(full[c], c)).collect()
}

/// The volume of the convex hull of `points`, or `None` when the hull cannot be built
/// (flat or degenerate input).
fn hull_volume(points: &[parry3d::math::Vector3]) -> Option<f64> {
    // The hull code may still panic on inputs it cannot decide; that is no hull, not a crash.
    let hull = std::panic::catch_unwind(|| parry3d::transformation::try_convex_hull(points)).ok()?.ok()?;
    let (v, t) = hull;
    let p = |i: u32| DVec3::new(f64::from(v[i as usize].x), f64::from(v[i as usize].y), f64::from(v[i as usize].z));
    let o = p(0);
    Some(t.iter().map(|f| (p(f[0]) - o).dot((p(f[1]) - o).cross(p(f[2]) - o)) / 6.0).sum::<f64>().abs())
}

#[cfg(test)]
#[allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]
mod tests {
    use super::*;

    #[test]
    fn spheres_and_cylinders_are_convex_and_a_figure_is_not() {
        let (v, t) = crate::shapes::icosphere(1.0, 3, [0.0; 3]);
        let share = hull_volume_shares(&TriMesh::new(v, t).unwrap())[0].unwrap();
        assert!((share - 1.0).abs() < 1e-6, "{share}");
        let (v, t) = crate::shapes::cylinder(0.5, 3.0, 32, 10);
        let m = TriMesh::new(v, t).unwrap();
        assert_eq!(convex_components(&m, &m.closed_components()), vec![true]);
        let (v, t) = crate::shapes::Figure::humanoid(0.3, 0.0).mesh(0.08);
        let share = hull_volume_shares(&TriMesh::new(v, t).unwrap())[0].unwrap();
        assert!(share < 0.6, "{share}");
        // An open sheet has no volume.
        let sheet = TriMesh::new(
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.1]],
            vec![[0, 1, 2], [1, 3, 2]],
        )
        .unwrap();
        assert_eq!(hull_volume_shares(&sheet), vec![None]);
    }

    /// The probe's verdicts are the full hulls': on shapes dense enough to be probed (a
    /// sphere, a cylinder, a figure, a near-convex bulging box), alone and together.
    #[test]
    fn probed_verdicts_are_the_full_hulls() {
        let decide = |m: &TriMesh| -> Vec<bool> {
            hull_volume_shares(m).into_iter().map(|s| s.is_some_and(|s| s >= CONVEX_VOLUME_SHARE)).collect()
        };
        let (sv, st) = crate::shapes::icosphere(1.0, 5, [0.0; 3]);
        let (cv, ct) = crate::shapes::cylinder(0.5, 3.0, 96, 40);
        let (fv, ft) = crate::shapes::Figure::humanoid(0.3, 0.0).mesh(0.03);
        // A sphere pushed in along z: filling about 0.93-0.97 of its hull as the dent grows.
        let dented =
            |k: f32| -> Vec<[f32; 3]> { sv.iter().map(|p| [p[0], p[1], p[2] * (1.0 - k * p[2].abs())]).collect() };
        let mut all: (Vec<[f32; 3]>, Vec<[u32; 3]>) = (Vec::new(), Vec::new());
        let mut cases = vec![(sv.clone(), st.clone()), (cv, ct), (fv, ft)];
        for k in [0.1, 0.2, 0.3, 0.5] {
            cases.push((dented(k), st.clone()));
        }
        // A sphere of 64 segments laid out ring by ring: every 64th vertex is on one
        // meridian, so the probe's points are coplanar and its hull flat.
        let (segs, rings) = (64usize, 1000usize);
        let mut uv: Vec<[f32; 3]> = Vec::new();
        for r in 1..=rings {
            let th = std::f32::consts::PI * r as f32 / (rings + 1) as f32;
            for k in 0..segs {
                let ph = std::f32::consts::TAU * k as f32 / segs as f32;
                uv.push([th.sin() * ph.sin(), th.cos(), th.sin() * ph.cos()]);
            }
        }
        uv.push([0.0, 1.0, 0.0]);
        uv.push([0.0, -1.0, 0.0]);
        let (north, south) = ((segs * rings) as u32, (segs * rings + 1) as u32);
        let at = |r: usize, k: usize| (r * segs + k % segs) as u32;
        let mut uvt: Vec<[u32; 3]> = Vec::new();
        for k in 0..segs {
            uvt.push([north, at(0, k + 1), at(0, k)]);
            uvt.push([south, at(rings - 1, k), at(rings - 1, k + 1)]);
            for r in 0..rings - 1 {
                uvt.push([at(r, k), at(r, k + 1), at(r + 1, k + 1)]);
                uvt.push([at(r, k), at(r + 1, k + 1), at(r + 1, k)]);
            }
        }
        cases.push((uv, uvt));
        let mut seen = [false; 2];
        for (i, (v, t)) in cases.iter().enumerate() {
            let m = TriMesh::new(v.clone(), t.clone()).unwrap();
            assert!(m.vertex_count() > 2 * PROBE_POINTS, "{i}: {} vertices", m.vertex_count());
            let verdict = convex_components(&m, &m.closed_components());
            assert_eq!(verdict, decide(&m), "case {i}");
            seen[usize::from(verdict[0])] = true;
            let o = all.0.len() as u32;
            all.0.extend(v.iter().map(|p| [p[0] + 5.0 * i as f32, p[1], p[2]]));
            all.1.extend(t.iter().map(|f| f.map(|x| x + o)));
        }
        assert_eq!(seen, [true, true], "both verdicts");
        let m = TriMesh::new(all.0, all.1).unwrap();
        assert_eq!(convex_components(&m, &m.closed_components()), decide(&m));
    }
}
