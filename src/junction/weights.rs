//! Per-junction vertex weights: 1 on the handle loop, falling smoothly to 0 at the border of
//! the junction's region, from edge-path distances on the mesh.

use super::graph::dijkstra;
use crate::loops::{Polyline, Site};
use crate::mesh::TriMesh;

/// Mesh vertices next to the loop's points, with their distance to the point.
fn loop_sources(mesh: &TriMesh, ring: &Polyline) -> Vec<(u32, f32)> {
    let mut s = Vec::with_capacity(ring.sites.len() * 2);
    for (k, site) in ring.sites.iter().enumerate() {
        let p = ring.point(k);
        match *site {
            Site::Vertex(v) => s.push((v, 0.0)),
            Site::Edge { a, b, .. } => {
                s.push((a, (mesh.position(a as usize) - p).length()));
                s.push((b, (mesh.position(b as usize) - p).length()));
            }
        }
    }
    s
}

/// The vertices within edge-path distance `radius` of the loop (a band around it).
pub(crate) fn vertices_near_loop(mesh: &TriMesh, ring: &Polyline, radius: f32, _shape_radius: &[f32]) -> Vec<u32> {
    let mut scratch = Vec::new();
    let mut v: Vec<u32> =
        dijkstra(mesh, &loop_sources(mesh, ring), None, radius, &mut scratch).into_iter().map(|(v, _)| v).collect();
    v.sort_unstable();
    v
}

/// Smooth step 3x² − 2x³ on [0, 1].
fn smoothstep(x: f32) -> f32 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// Weights over `region` (returned sorted): with a the edge-path distance to the loop and b
/// the distance to the region's border (both inside the region), w = smoothstep(b / (a + b)),
/// 0 on the border, then divided by its largest value so that the vertices next to the loop
/// have 1 (a loop that crosses edges passes between vertices, none of which lies on it). A
/// region with no vertex off its border (a band one vertex wide) falls off with the
/// distance to the loop alone, and one cut off from the loop gets 1 everywhere: every
/// junction has vertices of weight 1.
pub fn junction_weights(mesh: &TriMesh, region: &[u32], ring: &Polyline) -> (Vec<u32>, Vec<f32>) {
    let n = mesh.vertex_count();
    let mut vertices = region.to_vec();
    vertices.sort_unstable();
    vertices.dedup();
    let mut member = vec![false; n];
    for &v in &vertices {
        member[v as usize] = true;
    }
    let mut scratch = Vec::new();
    let sources: Vec<(u32, f32)> = loop_sources(mesh, ring).into_iter().filter(|s| member[s.0 as usize]).collect();
    let mut to_loop = vec![f32::INFINITY; n];
    for (v, d) in dijkstra(mesh, &sources, Some(&member), f32::INFINITY, &mut scratch) {
        to_loop[v as usize] = d;
    }
    let border: Vec<(u32, f32)> = vertices
        .iter()
        .filter(|&&v| mesh.adjacency().neighbors(v as usize).iter().any(|&w| !member[w as usize]))
        .map(|&v| (v, 0.0))
        .collect();
    let mut to_border = vec![f32::INFINITY; n];
    for (v, d) in dijkstra(mesh, &border, Some(&member), f32::INFINITY, &mut scratch) {
        to_border[v as usize] = d;
    }
    let far = vertices.iter().map(|&v| to_loop[v as usize]).filter(|d| d.is_finite()).fold(0.0f32, f32::max);
    // Falling off with the distance to the loop alone, to half at the farthest vertex.
    let by_loop = |a: f32| smoothstep(1.0 - 0.5 * a / far.max(f32::MIN_POSITIVE));
    let mut w: Vec<f32> = vertices
        .iter()
        .map(|&v| {
            let (a, b) = (to_loop[v as usize], to_border[v as usize]);
            match (a.is_finite(), b.is_finite()) {
                (true, true) if a + b > 0.0 => smoothstep(b / (a + b)),
                (true, true) => 1.0,
                // No border: fall off with the distance to the loop alone.
                (true, false) => by_loop(a),
                // Cut off from the loop inside the region.
                (false, _) => 0.0,
            }
        })
        .collect();
    let mut top = w.iter().copied().fold(0.0f32, f32::max);
    if top <= 0.0 && !vertices.is_empty() {
        // Every vertex on the border, or none reached from the loop.
        w = vertices
            .iter()
            .map(|&v| if to_loop[v as usize].is_finite() { by_loop(to_loop[v as usize]) } else { 1.0 })
            .collect();
        top = w.iter().copied().fold(0.0f32, f32::max);
    }
    if top > 0.0 {
        for x in &mut w {
            *x /= top;
        }
    }
    (vertices, w)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]
mod tests {
    use super::*;
    use crate::loops::Polyline;

    /// A ring of faces around a cylinder, cut by a loop through the middle of its edges: a
    /// region that is all border still gets weights, 1 next to the loop.
    #[test]
    fn a_band_one_vertex_wide_gets_weight_one_next_to_the_loop() {
        let (v, t) = crate::shapes::cylinder(1.0, 4.0, 16, 8);
        let mesh = TriMesh::new(v, t).unwrap();
        let z = |i: usize| mesh.position(i).z;
        // The loop between two rings of vertices, on their vertical edges.
        let rings: Vec<f32> = {
            let mut r: Vec<f32> = (0..mesh.vertex_count()).map(z).collect();
            r.sort_by(f32::total_cmp);
            r.dedup_by(|a, b| (*a - *b).abs() < 1e-5);
            r
        };
        let (lo, hi) = (rings[rings.len() / 2 - 1], rings[rings.len() / 2]);
        let mid = 0.5 * (lo + hi);
        let mut sites = Vec::new();
        for a in 0..mesh.vertex_count() {
            for &b in mesh.adjacency().neighbors(a) {
                let (za, zb) = (z(a), z(b as usize));
                if (za - lo).abs() < 1e-5 && (zb - hi).abs() < 1e-5 {
                    let tt = (mid - za) / (zb - za);
                    let p = mesh.position(a).lerp(mesh.position(b as usize), tt);
                    sites.push((p.y.atan2(p.x), Site::Edge { a: a as u32, b, t: tt }, p.to_array()));
                }
            }
        }
        sites.sort_by(|x, y| x.0.total_cmp(&y.0));
        let ring = Polyline {
            sites: sites.iter().map(|s| s.1).collect(),
            ..Polyline::new(sites.iter().map(|s| s.2).collect(), true)
        };
        // The region: the two rings of vertices next to the loop, all on its border.
        let region: Vec<u32> = (0..mesh.vertex_count() as u32)
            .filter(|&i| (z(i as usize) - lo).abs() < 1e-5 || (z(i as usize) - hi).abs() < 1e-5)
            .collect();
        let (vs, w) = junction_weights(&mesh, &region, &ring);
        assert_eq!(vs.len(), region.len());
        assert!(w.iter().all(|&x| x > 0.0 && x <= 1.0), "{w:?}");
        assert!(w.contains(&1.0));
        assert!(ring.len() >= 8);
    }
}
