//! Plane–mesh slicing: the polylines where a plane cuts a triangle mesh (or a subset of its
//! faces), with every point on a mesh edge.
//!
//! Signs are decided once per vertex, `d(v) = (p_v − point)·n`, in two steps. Sign
//! snapping: `|d(v)| <= 8 ε s` (ε = `f32::EPSILON`, `s` the largest absolute coordinate of
//! the mesh plus that of the plane point) is rounding noise and becomes
//! `d(v) = 0`, so a vertex meant to be on the plane is on it. Then a vertex with `d(v) = 0`
//! counts as positive: the symbolic perturbation of \[Edelsbrunner90\] that lifts every
//! on-plane vertex infinitesimally along `+n`. No vertex is then on the plane, each cut
//! face is crossed by exactly two edges, and the cut is a set of disjoint curves of the
//! perturbed mesh. A crossing on an edge whose positive end has `d = 0` is that vertex
//! itself ([`Site::Vertex`]); consecutive points at the same vertex (or equal coordinates)
//! are merged, so a plane through a ring of vertices gives that ring once.
//!
//! The curves are traced on the graph whose nodes are the crossed edges and whose arcs are
//! the cut faces, so no face orientation is needed. A node of degree 1 (a boundary edge) or
//! of degree 3 or more (a non-manifold edge) ends an open chain (`closed: false`); a chain
//! that comes back to its first node is closed. Closed loops are oriented counter-clockwise
//! about the plane normal (their [`Polyline::vector_area`] points along `+n`).
//!
//! Known limit: where the plane passes exactly through a saddle vertex (on-plane vertex with
//! two separate fans of negative neighbours), the perturbed curves pass on either side of it
//! and both snap to it, so one loop can visit the vertex twice or two loops can share it;
//! [`Polyline::self_intersects`] reports the first case. Meshes with split (unwelded)
//! vertices cut into open chains at the seams.
//!
//! Reference: \[Edelsbrunner90\] H. Edelsbrunner, E. P. Mücke, "Simulation of simplicity: a
//! technique to cope with degenerate cases in geometric algorithms", ACM Trans. Graph.
//! 9(1):66–104, 1990, doi:10.1145/77635.77639.

use super::polyline::{Polyline, Site};
use crate::TriMesh;
use crate::error::{JuncturaError, Result};
use glam::Vec3;

/// Polylines where the plane through `point` with normal `normal` cuts the mesh, restricted to
/// the faces listed in `faces` when given (repeated indices count once). Faces with a
/// repeated vertex index are skipped; zero-area faces with three distinct vertices are cut
/// like any other, so they do not break loops.
///
/// The normal need not be unit length. See the module docs for the handling of vertices on
/// the plane, boundaries and non-manifold edges. Closed loops with fewer than three distinct
/// points (a plane touching a vertex) and open chains of one point are dropped.
///
/// # Errors
/// [`JuncturaError::InvalidParameter`] for a non-finite `point`, a zero or non-finite
/// `normal`, or a face index not below [`TriMesh::face_count`].
///
/// # Examples
/// ```
/// use glam::Vec3;
/// use junctura::{loops::slice_mesh, shapes, TriMesh};
/// let (v, t) = shapes::cylinder(1.0, 4.0, 32, 8);
/// let mesh = TriMesh::new(v, t).unwrap();
/// let cut = slice_mesh(&mesh, Vec3::new(0.0, 0.0, 1.3), Vec3::Z, None).unwrap();
/// assert_eq!(cut.len(), 1);
/// // One point on each vertical and each diagonal edge of the band, all on the 32-gon.
/// assert!(cut[0].closed && cut[0].len() == 64);
/// assert!((cut[0].perimeter() - 32.0 * 2.0 * (std::f32::consts::PI / 32.0).sin()).abs() < 1e-4);
/// ```
pub fn slice_mesh(mesh: &TriMesh, point: Vec3, normal: Vec3, faces: Option<&[u32]>) -> Result<Vec<Polyline>> {
    if !point.is_finite() {
        return Err(JuncturaError::invalid("point", format!("{point:?}"), "finite coordinates"));
    }
    let n = normal.normalize_or_zero();
    if n == Vec3::ZERO || !n.is_finite() {
        return Err(JuncturaError::invalid("normal", format!("{normal:?}"), "a finite non-zero vector"));
    }
    let vertices = mesh.vertices();
    let triangles = mesh.triangles();
    let tol = snap_tolerance(mesh, point);
    let dist = |v: u32| snap((Vec3::from(vertices[v as usize]) - point).dot(n), tol);
    let corner = |f: usize| {
        let t = triangles[f];
        (t, [dist(t[0]), dist(t[1]), dist(t[2])])
    };
    let mut scratch = Scratch::default();
    let mut out = Vec::new();
    match faces {
        None => trace(vertices, (0..triangles.len()).map(corner), n, &mut scratch, &mut out),
        Some(list) => {
            let mut seen = vec![0u64; triangles.len().div_ceil(64)];
            for &f in list {
                if f as usize >= triangles.len() {
                    return Err(JuncturaError::invalid(
                        "faces",
                        f,
                        &format!("face indices below the face count {}", triangles.len()),
                    ));
                }
            }
            let unique = list.iter().filter(move |&&f| {
                let (word, bit) = (f as usize / 64, 1u64 << (f % 64));
                let fresh = seen[word] & bit == 0;
                seen[word] |= bit;
                fresh
            });
            trace(vertices, unique.map(|&f| corner(f as usize)), n, &mut scratch, &mut out);
        }
    }
    Ok(out)
}

/// The sign-snapping tolerance of a plane through `point`: `8 ε s` with `s` the largest
/// absolute coordinate of the mesh's bounding box plus the largest of `point`.
pub(crate) fn snap_tolerance(mesh: &TriMesh, point: Vec3) -> f32 {
    let (lo, hi) = mesh.bbox();
    8.0 * f32::EPSILON * (lo.abs().max(hi.abs()).max_element() + point.abs().max_element())
}

/// `d`, or zero when it is within `tol` of zero.
#[inline]
pub(crate) fn snap(d: f32, tol: f32) -> f32 {
    if d.abs() <= tol { 0.0 } else { d }
}

/// Faces that may come within `radius` of `point`: every face that does is included (its
/// bounding sphere about the centroid reaches the ball), so a few slightly farther faces can
/// be too. Meant to restrict [`slice_mesh`] to a neighbourhood.
///
/// # Errors
/// [`JuncturaError::InvalidParameter`] for a non-finite `point` or a negative or non-finite
/// `radius`.
pub fn faces_near(mesh: &TriMesh, point: Vec3, radius: f32) -> Result<Vec<u32>> {
    if !point.is_finite() {
        return Err(JuncturaError::invalid("point", format!("{point:?}"), "finite coordinates"));
    }
    if !(radius.is_finite() && radius >= 0.0) {
        return Err(JuncturaError::invalid("radius", radius, "a finite length >= 0"));
    }
    let v = mesh.vertices();
    Ok(mesh
        .triangles()
        .iter()
        .enumerate()
        .filter(|(_, t)| {
            let p = t.map(|i| Vec3::from(v[i as usize]));
            let g = (p[0] + p[1] + p[2]) / 3.0;
            let bound = p.iter().map(|q| q.distance(g)).fold(0.0f32, f32::max);
            g.distance(point) - bound <= radius
        })
        .map(|(f, _)| f as u32)
        .collect())
}

/// One crossed edge seen from one cut face.
#[derive(Debug, Clone, Copy)]
struct Crossing {
    /// `min(a, b) << 32 | max(a, b)`.
    key: u64,
    /// Negative end and its signed distance.
    a: u32,
    da: f32,
    /// Non-negative end and its signed distance.
    b: u32,
    db: f32,
    /// The cut face (arc) it belongs to.
    arc: u32,
}

/// Buffers reused across slices.
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    crossings: Vec<Crossing>,
    /// First index in `crossings` of every node, plus the end.
    node_start: Vec<u32>,
    /// The two nodes of every arc.
    arc_nodes: Vec<[u32; 2]>,
    arc_used: Vec<bool>,
    chain: Vec<u32>,
    /// The faces a scanner's slice cuts: (face, corners, axial coordinates).
    pub(super) faces: Vec<(u32, [u32; 3], [f32; 3])>,
}

/// Cuts the faces given as `(triangle, signed distance per corner)` and appends the
/// polylines to `out`. The distances must be a function of the vertex (equal for a vertex in
/// every face), which makes the topology consistent.
pub(crate) fn trace(
    vertices: &[[f32; 3]],
    faces: impl Iterator<Item = ([u32; 3], [f32; 3])>,
    normal: Vec3,
    s: &mut Scratch,
    out: &mut Vec<Polyline>,
) {
    s.crossings.clear();
    let mut arcs = 0u32;
    for (t, d) in faces {
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            continue;
        }
        let neg = [d[0] < 0.0, d[1] < 0.0, d[2] < 0.0];
        if neg[0] == neg[1] && neg[1] == neg[2] {
            continue;
        }
        for (i, j) in [(0, 1), (1, 2), (2, 0)] {
            if neg[i] != neg[j] {
                let (a, b) = if neg[i] { (i, j) } else { (j, i) };
                let (va, vb) = (t[a], t[b]);
                let key = (u64::from(va.min(vb)) << 32) | u64::from(va.max(vb));
                s.crossings.push(Crossing { key, a: va, da: d[a], b: vb, db: d[b], arc: arcs });
            }
        }
        arcs += 1;
    }
    if arcs == 0 {
        return;
    }
    s.crossings.sort_unstable_by_key(|c| (c.key, c.arc));
    s.node_start.clear();
    s.arc_nodes.clear();
    s.arc_nodes.resize(arcs as usize, [u32::MAX; 2]);
    for (k, c) in s.crossings.iter().enumerate() {
        if k == 0 || s.crossings[k - 1].key != c.key {
            s.node_start.push(k as u32);
        }
        let node = (s.node_start.len() - 1) as u32;
        let slots = &mut s.arc_nodes[c.arc as usize];
        if slots[0] == u32::MAX {
            slots[0] = node;
        } else {
            slots[1] = node;
        }
    }
    let nodes = s.node_start.len();
    s.node_start.push(s.crossings.len() as u32);
    s.arc_used.clear();
    s.arc_used.resize(arcs as usize, false);

    let degree = |s: &Scratch, node: u32| s.node_start[node as usize + 1] - s.node_start[node as usize];
    let free_arc = |s: &Scratch, node: u32| -> Option<u32> {
        let range = s.node_start[node as usize] as usize..s.node_start[node as usize + 1] as usize;
        s.crossings[range].iter().map(|c| c.arc).find(|&a| !s.arc_used[a as usize])
    };
    let other = |s: &Scratch, arc: u32, node: u32| {
        let [x, y] = s.arc_nodes[arc as usize];
        if x == node { y } else { x }
    };

    // Chains from the ends (boundary or non-manifold nodes), then the remaining cycles.
    for start in 0..nodes as u32 {
        if degree(s, start) == 2 {
            continue;
        }
        while let Some(first) = free_arc(s, start) {
            s.chain.clear();
            s.chain.push(start);
            let (mut node, mut arc) = (start, first);
            loop {
                s.arc_used[arc as usize] = true;
                node = other(s, arc, node);
                s.chain.push(node);
                if degree(s, node) != 2 {
                    break;
                }
                match free_arc(s, node) {
                    Some(a) => arc = a,
                    None => break,
                }
            }
            let closed = s.chain.len() > 2 && s.chain.first() == s.chain.last();
            if closed {
                s.chain.pop();
            }
            emit(vertices, s, closed, normal, out);
        }
    }
    for first in 0..arcs {
        if s.arc_used[first as usize] {
            continue;
        }
        let start = s.arc_nodes[first as usize][0];
        s.chain.clear();
        s.chain.push(start);
        let (mut node, mut arc) = (start, first);
        let closed = loop {
            s.arc_used[arc as usize] = true;
            node = other(s, arc, node);
            if node == start {
                break true;
            }
            s.chain.push(node);
            match free_arc(s, node) {
                Some(a) => arc = a,
                None => break false,
            }
        };
        emit(vertices, s, closed, normal, out);
    }
}

/// Converts the node chain in `s.chain` to a polyline (merging points at the same vertex
/// or with equal coordinates) and appends it to `out` unless it is degenerate.
fn emit(vertices: &[[f32; 3]], s: &Scratch, closed: bool, normal: Vec3, out: &mut Vec<Polyline>) {
    let mut line =
        Polyline { points: Vec::with_capacity(s.chain.len()), closed, sites: Vec::with_capacity(s.chain.len()) };
    for &node in &s.chain {
        let c = s.crossings[s.node_start[node as usize] as usize];
        let (site, p) = crossing_point(vertices, &c);
        let same = match (line.sites.last(), line.points.last()) {
            (Some(&last_site), Some(&last_p)) => last_p == p || (matches!(site, Site::Vertex(_)) && last_site == site),
            _ => false,
        };
        if !same {
            line.sites.push(site);
            line.points.push(p);
        }
    }
    if closed {
        while line.points.len() > 1
            && (line.points.first() == line.points.last() || line.sites.first() == line.sites.last())
        {
            line.points.pop();
            line.sites.pop();
        }
        if line.points.len() < 3 {
            return;
        }
        if line.vector_area().dot(normal) < 0.0 {
            line.reverse();
        }
    } else if line.points.len() < 2 {
        return;
    }
    out.push(line);
}

/// Where the plane crosses the edge of `c`, from its negative end `a` to its non-negative
/// end `b`.
fn crossing_point(vertices: &[[f32; 3]], c: &Crossing) -> (Site, [f32; 3]) {
    let t = c.da / (c.da - c.db);
    if c.db == 0.0 || t.is_nan() || t >= 1.0 {
        return (Site::Vertex(c.b), vertices[c.b as usize]);
    }
    if t <= 0.0 {
        return (Site::Vertex(c.a), vertices[c.a as usize]);
    }
    let (pa, pb) = (Vec3::from(vertices[c.a as usize]), Vec3::from(vertices[c.b as usize]));
    (Site::Edge { a: c.a, b: c.b, t }, (pa + (pb - pa) * t).to_array())
}
