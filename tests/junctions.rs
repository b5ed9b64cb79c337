//! The junction pipeline on synthetic articulated figures with known attachments.

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "test code: a panic is a failure")]

use glam::Vec3;
use junctura::TriMesh;
use junctura::analysis::{AnalyzeParams, analyze};
use junctura::junction::{ExtractParams, Junction, Method, extract_junctions};
use junctura::loops::Polyline;
use junctura::progress::Silent;
use junctura::shapes::{Attachment, Figure};

fn run(fig: &Figure, cell: f32, extract: ExtractParams) -> (TriMesh, Vec<Junction>) {
    let (v, t) = fig.mesh(cell);
    let mesh = TriMesh::new(v, t).expect("figure mesh");
    let params = AnalyzeParams { extract, ..AnalyzeParams::new() };
    let a = analyze(&mesh, &params, &Silent).expect("analysis");
    (mesh, a.extraction.junctions)
}

/// Distance from `p` to the triangle `a, b, c` (Ericson, Real-Time Collision Detection 5.1.5).
fn point_triangle_distance(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> f32 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return p.distance(a);
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return p.distance(b);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return p.distance(a + ab * (d1 / (d1 - d3)));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return p.distance(c);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return p.distance(a + ac * (d2 / (d2 - d6)));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return p.distance(b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))));
    }
    let denom = 1.0 / (va + vb + vc);
    p.distance(a + ab * (vb * denom) + ac * (vc * denom))
}

fn assert_loop_valid(mesh: &TriMesh, j: &Junction, what: &str) {
    let ring = Polyline::new(j.loop_points.clone(), true);
    assert!(ring.len() >= 3, "{what}: loop of {} points", ring.len());
    assert!(!ring.self_intersects(), "{what}: loop self-intersects");
    let tol = 1e-4 * mesh.bbox_diagonal();
    let v = mesh.vertices();
    for (k, p) in j.loop_points.iter().enumerate().step_by(3) {
        let p = Vec3::from(*p);
        let d = mesh
            .triangles()
            .iter()
            .map(|t| {
                point_triangle_distance(
                    p,
                    Vec3::from(v[t[0] as usize]),
                    Vec3::from(v[t[1] as usize]),
                    Vec3::from(v[t[2] as usize]),
                )
            })
            .fold(f32::INFINITY, f32::min);
        assert!(d <= tol, "{what}: loop point {k} is {d} off the surface (tolerance {tol})");
    }
    assert!((j.normal.length() - 1.0).abs() < 1e-4, "{what}: normal {:?}", j.normal);
    assert_eq!(j.vertices.len(), j.weights.len());
    assert!(j.weights.iter().all(|w| (0.0..=1.0).contains(w)), "{what}: weights outside [0, 1]");
    assert!(j.weights.iter().any(|&w| w > 0.9), "{what}: no vertex near the loop has weight ~1");
}

/// For every attachment, the junction nearest to it; asserts it is within `tol` limb radii
/// and that its loop encircles the limb.
fn match_attachments(junctions: &[Junction], truth: &[Attachment], tol: f32, what: &str) -> Vec<usize> {
    truth
        .iter()
        .enumerate()
        .map(|(k, a)| {
            let (best, d) = junctions
                .iter()
                .enumerate()
                .map(|(i, j)| (i, j.center.distance(a.point)))
                .min_by(|x, y| x.1.total_cmp(&y.1))
                .unwrap_or((usize::MAX, f32::INFINITY));
            assert!(
                d <= tol * a.radius,
                "{what}: limb {k} attached at {:?} (radius {}): nearest junction {d} away (tolerance {tol} radii); junctions at {:?}",
                a.point,
                a.radius,
                junctions.iter().map(|j| j.center).collect::<Vec<_>>()
            );
            let ring = Polyline::new(junctions[best].loop_points.clone(), true);
            assert!(ring.encircles(a.point + a.axis * a.radius, a.axis), "{what}: loop of limb {k} does not encircle it");
            best
        })
        .collect()
}

#[test]
fn humanoid_limbs_are_found_at_their_attachments() {
    for (pose, cell) in [(0.3, 0.04), (0.3, 0.03), (-0.2, 0.04)] {
        let fig = Figure::humanoid(pose, 0.0);
        let (mesh, junctions) = run(&fig, cell, ExtractParams::default());
        let what = format!("pose {pose} cell {cell}");
        let truth = fig.attachments();
        // Arms and legs (the head's neck is short and wide: not asserted here).
        let limbs = &truth[1..];
        let hit = match_attachments(&junctions, limbs, 1.0, &what);
        let mut distinct = hit.clone();
        distinct.sort_unstable();
        distinct.dedup();
        assert_eq!(distinct.len(), limbs.len(), "{what}: two limbs share a junction");
        assert!(junctions.len() <= truth.len() + 1, "{what}: {} junctions for {} limbs", junctions.len(), truth.len());
        for (i, j) in junctions.iter().enumerate() {
            assert_loop_valid(&mesh, j, &format!("{what} junction {i}"));
        }
    }
}

/// Re-posing (limbs rotated about their roots) keeps one junction per limb, the head's
/// included, at its attachment, and at most one other (in pose 0, where the figure's mesh is
/// axis-aligned and marching cubes leaves 1,513 coincident vertices that the analysis
/// welds, a cut two radii down an arm scores 0.46, above the 0.4 threshold).
#[test]
fn reposed_figure_gives_the_same_junctions() {
    for pose in [0.0, 0.25, 0.5] {
        let fig = Figure::humanoid(pose, 0.0);
        let (_, j) = run(&fig, 0.04, ExtractParams::default());
        let what = format!("pose {pose}");
        let mut hit = match_attachments(&j, &fig.attachments(), 1.0, &what);
        hit.sort_unstable();
        hit.dedup();
        assert_eq!(hit.len(), 5, "{what}: limbs share junctions");
        let most = if pose == 0.0 { 6 } else { 5 };
        assert!(j.len() <= most, "{what}: {} junctions for 5 limbs", j.len());
    }
}

#[test]
fn junction_count_forces_exactly_k() {
    let fig = Figure::humanoid(0.3, 0.0);
    for k in [1, 2, 3] {
        let (mesh, j) = run(&fig, 0.05, ExtractParams { junction_count: Some(k), ..ExtractParams::default() });
        assert_eq!(j.len(), k, "junction_count = {k}");
        for (i, x) in j.iter().enumerate() {
            assert_loop_valid(&mesh, x, &format!("k {k} junction {i}"));
        }
    }
}

#[test]
fn extraction_from_the_fields_reproduces_analyze() {
    let (v, t) = Figure::humanoid(0.1, 0.0).mesh(0.05);
    let mesh = TriMesh::new(v, t).unwrap();
    for method in [Method::Junctura, Method::Paper] {
        let params =
            AnalyzeParams { extract: ExtractParams { method, ..ExtractParams::default() }, ..AnalyzeParams::new() };
        let a = analyze(&mesh, &params, &Silent).unwrap();
        let (e, _, _) = junctura::analysis::extract(
            &mesh,
            &a.shape_radius,
            &a.descriptor,
            &params.extract,
            params.denoise,
            &Silent,
        )
        .unwrap();
        assert_eq!(e, a.extraction, "{method:?}");
        // A higher threshold re-extracts without rays and never finds more candidates.
        let hi = ExtractParams { threshold_quantile: 0.9, ..params.extract };
        let e2 = extract_junctions(&mesh, &a.shape_radius, &a.descriptor, &hi).unwrap();
        assert!(e2.junction_per_vertex.iter().all(|&l| l >= -1 && l < e2.junctions.len() as i32));
    }
}

#[test]
fn labels_and_weights_agree() {
    let (v, t) = Figure::humanoid(0.3, 0.0).mesh(0.05);
    let mesh = TriMesh::new(v, t).unwrap();
    let params = AnalyzeParams::new();
    let a = analyze(&mesh, &params, &Silent).unwrap();
    let e = &a.extraction;
    assert_eq!(e.junction_per_vertex.len(), mesh.vertex_count());
    for (id, j) in e.junctions.iter().enumerate() {
        for (&v, &w) in j.vertices.iter().zip(&j.weights) {
            let label = e.junction_per_vertex[v as usize];
            assert!(label >= 0, "vertex {v} of junction {id} is unlabelled");
            if label as usize != id {
                // Labelled by another junction with a higher weight there.
                let other = &e.junctions[label as usize];
                let k = other.vertices.binary_search(&v).expect("in the other junction");
                assert!(other.weights[k] >= w);
            }
        }
    }
    let labelled = e.junction_per_vertex.iter().filter(|&&l| l >= 0).count();
    let total: usize = e.junctions.iter().map(|j| j.vertices.len()).sum();
    assert!(labelled <= total && labelled > 0);
}

#[test]
fn paper_method_runs_and_its_loops_are_valid() {
    let fig = Figure::humanoid(0.3, 0.0);
    let (mesh, j) = run(&fig, 0.05, ExtractParams { method: Method::Paper, ..ExtractParams::default() });
    assert!(!j.is_empty());
    for (i, x) in j.iter().enumerate() {
        assert_loop_valid(&mesh, x, &format!("paper junction {i}"));
    }
}

#[test]
fn bad_extraction_inputs_are_errors() {
    let (v, t) = Figure::humanoid(0.0, 0.0).mesh(0.1);
    let mesh = TriMesh::new(v, t).unwrap();
    let n = mesh.vertex_count();
    let p = ExtractParams::default();
    assert!(extract_junctions(&mesh, &vec![1.0; n - 1], &vec![0.0; n], &p).is_err());
    assert!(extract_junctions(&mesh, &vec![0.0; n], &vec![0.0; n], &p).is_err());
    assert!(extract_junctions(&mesh, &vec![1.0; n], &vec![f32::NAN; n], &p).is_err());
    for bad in [ExtractParams { threshold_quantile: 1.0, ..p }, ExtractParams { junction_count: Some(0), ..p }] {
        assert!(extract_junctions(&mesh, &vec![1.0; n], &vec![0.0; n], &bad).is_err());
    }
}

/// Normal noise (σ = 1 % of the bounding-box diagonal, about one edge): `method="junctura"`
/// smooths the mesh first (`mesh::denoise`) and still finds the arms and legs at their
/// attachments; the clean figure is not smoothed at all.
#[test]
fn a_noisy_figure_is_smoothed_and_its_limbs_found() {
    use junctura::analysis::Denoise;
    let fig = Figure::humanoid(0.3, 0.0);
    let (v, t) = fig.mesh(0.04);
    let clean = TriMesh::new(v, t).unwrap();
    let params = AnalyzeParams::new();
    assert_eq!(analyze(&clean, &params, &Silent).unwrap().denoise.passes, 0, "the clean figure was smoothed");
    let noisy = junctura::mesh::denoise::with_normal_noise(&clean, 0.01, 11).unwrap();
    let a = analyze(&noisy, &params, &Silent).unwrap();
    assert!(
        a.denoise.passes > 0 && a.denoise.roughness > junctura::mesh::denoise::ROUGH,
        "not smoothed: {:?}",
        a.denoise
    );
    let raw = analyze(&noisy, &AnalyzeParams { denoise: Denoise::Off, ..params }, &Silent).unwrap();
    println!(
        "noisy figure: {} junctions smoothed ({} passes, roughness {:.3}), {} not smoothed",
        a.extraction.junctions.len(),
        a.denoise.passes,
        a.denoise.roughness,
        raw.extraction.junctions.len()
    );
    let limbs = &fig.attachments()[1..];
    let mut hit = match_attachments(&a.extraction.junctions, limbs, 1.0, "noisy figure");
    hit.sort_unstable();
    hit.dedup();
    assert_eq!(hit.len(), limbs.len(), "noisy figure: limbs share junctions");
    assert!(a.extraction.junctions.len() <= 8, "noisy figure: {} junctions for 5 limbs", a.extraction.junctions.len());
}

/// A figure meshed densely enough (over 100,000 vertices) to be walked on a simplified proxy
/// (`mesh::proxy`): its limbs are found at their attachments, the loops lie on the full
/// mesh's faces, every junction weighs vertices of the full mesh, and re-extracting from
/// the fields `analyze` returned gives the same junctions.
#[test]
fn a_dense_figure_walked_on_a_proxy_finds_its_limbs() {
    let fig = Figure::humanoid(0.3, 0.0);
    let (v, t) = fig.mesh(0.016);
    let mesh = TriMesh::new(v, t).unwrap();
    assert!(mesh.vertex_count() > junctura::mesh::proxy::PROXY_ABOVE, "{} vertices", mesh.vertex_count());
    let params = AnalyzeParams::new();
    let a = analyze(&mesh, &params, &Silent).unwrap();
    let e = &a.extraction;
    let proxy_vertices = e.counters.iter().find(|c| c.0 == "proxy_vertices").map(|c| c.1).expect("walked on a proxy");
    assert!(proxy_vertices < 1.1 * junctura::mesh::proxy::PROXY_VERTICES as f64, "{proxy_vertices}");
    let truth = fig.attachments();
    let hit = match_attachments(&e.junctions, &truth[1..], 1.0, "dense figure");
    let mut distinct = hit.clone();
    distinct.sort_unstable();
    distinct.dedup();
    assert_eq!(distinct.len(), 4, "two limbs share a junction");
    assert!(e.junctions.len() <= truth.len() + 1, "{} junctions", e.junctions.len());
    assert_eq!(e.junction_per_vertex.len(), mesh.vertex_count());
    for (i, j) in e.junctions.iter().enumerate() {
        assert_loop_valid(&mesh, j, &format!("dense figure junction {i}"));
        assert!(j.vertices.windows(2).all(|w| w[0] < w[1]), "junction {i}: vertices not ascending");
        assert!(j.vertices.iter().all(|&v| (v as usize) < mesh.vertex_count()));
    }
    let (again, _, _) =
        junctura::analysis::extract(&mesh, &a.shape_radius, &a.descriptor, &params.extract, params.denoise, &Silent)
            .unwrap();
    assert_eq!(&again, e, "re-extraction from the fields");
}
