//! Meshes as real assets come: in any unit, split into copies along seams (a triangle soup
//! at worst). The analysis gives them the junctions of the clean mesh.

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "test code: a panic is a failure")]

use glam::Vec3;
use junctura::TriMesh;
use junctura::analysis::{Analysis, AnalyzeParams, analyze};
use junctura::eval::loop_agreement_f1;
use junctura::progress::Silent;
use junctura::shapes::Figure;

fn figure() -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
    Figure::humanoid(0.3, 0.0).mesh(0.05)
}

fn run(v: Vec<[f32; 3]>, t: Vec<[u32; 3]>) -> Analysis {
    analyze(&TriMesh::new(v, t).unwrap(), &AnalyzeParams::new(), &Silent).unwrap()
}

fn loops(a: &Analysis) -> Vec<Vec<[f32; 3]>> {
    a.extraction.junctions.iter().map(|j| j.loop_points.clone()).collect()
}

fn centres(a: &Analysis) -> Vec<Vec3> {
    a.extraction.junctions.iter().map(|j| j.center).collect()
}

/// Every centre of `a` within `tol` of one of `b` and back (the same junctions, in any order).
fn same_centres(a: &[Vec3], b: &[Vec3], tol: f32) -> bool {
    let near = |p: &Vec3, set: &[Vec3]| set.iter().any(|q| q.distance(*p) <= tol);
    a.len() == b.len() && a.iter().all(|p| near(p, b)) && b.iter().all(|p| near(p, a))
}

/// The figure in micrometres, metres and megametres has the same junctions, at the same
/// places (relative to its size), with loops and radii scaled.
#[test]
fn a_mesh_in_any_unit_has_the_same_junctions() {
    let (v, t) = figure();
    let base = run(v.clone(), t.clone());
    assert!(base.extraction.junctions.len() >= 4, "{}", base.extraction.junctions.len());
    let diag = TriMesh::new(v.clone(), t.clone()).unwrap().bbox_diagonal();
    for scale in [1e-6f32, 1e6, 0.001, 37.0] {
        let scaled: Vec<[f32; 3]> = v.iter().map(|p| p.map(|c| c * scale)).collect();
        let a = run(scaled, t.clone());
        let back: Vec<Vec3> = centres(&a).into_iter().map(|c| c / scale).collect();
        assert!(
            same_centres(&back, &centres(&base), 1e-3 * diag),
            "scale {scale}: {} junctions at {back:?}, {} at scale 1 at {:?}",
            back.len(),
            base.extraction.junctions.len(),
            centres(&base)
        );
        // Rounding the coordinates to another unit moves a few rays across an edge: the
        // shape radius is the same at almost every vertex, within ray noise at the others.
        let mut rel: Vec<f32> =
            a.shape_radius.iter().zip(&base.shape_radius).map(|(r, f)| (r / scale - f).abs() / f).collect();
        rel.sort_by(f32::total_cmp);
        let at = |q: f32| rel[((rel.len() - 1) as f32 * q) as usize];
        assert!(
            at(0.5) <= 1e-5 && at(0.99) <= 0.05,
            "scale {scale}: relative shape radius change {} / {}",
            at(0.5),
            at(0.99)
        );
        let radii = |x: &Analysis| {
            let mut r: Vec<f32> = x.extraction.junctions.iter().map(|j| j.radius).collect();
            r.sort_by(f32::total_cmp);
            r
        };
        for (r, q) in radii(&a).iter().zip(radii(&base)) {
            assert!((r / scale - q).abs() <= 1e-3 * q, "scale {scale}: loop radius {} against {q}", r / scale);
        }
    }
}

/// A power-of-two unit changes no bit of the results, only their unit.
#[test]
fn a_power_of_two_unit_gives_the_same_bits() {
    let (v, t) = figure();
    let base = run(v.clone(), t.clone());
    let a = run(v.iter().map(|p| p.map(|c| c * 1024.0)).collect(), t);
    assert_eq!(a.extraction.junction_per_vertex, base.extraction.junction_per_vertex);
    for (x, y) in a.shape_radius.iter().zip(&base.shape_radius) {
        assert_eq!(*x, y * 1024.0);
    }
    for (j, k) in a.extraction.junctions.iter().zip(&base.extraction.junctions) {
        assert_eq!(j.center, k.center * 1024.0);
        assert_eq!(j.weights, k.weights);
    }
}

/// The figure written as a triangle soup (every face with three vertices of its own, as an
/// exporter splitting every edge writes it) is welded back: the same junctions as the
/// welded mesh, the same shape radius on every copy, every copy of a junction's vertex in
/// the junction, and the welded copies counted.
#[test]
fn a_triangle_soup_has_the_junctions_of_the_welded_mesh() {
    let (v, t) = figure();
    let welded = run(v.clone(), t.clone());
    let soup_v: Vec<[f32; 3]> = t.iter().flat_map(|f| f.map(|i| v[i as usize])).collect();
    let soup_t: Vec<[u32; 3]> = (0..t.len() as u32).map(|k| [3 * k, 3 * k + 1, 3 * k + 2]).collect();
    let soup = run(soup_v.clone(), soup_t);
    // The figure's own mesh has a few coincident vertices too.
    assert_eq!(soup.welded_vertices, soup_v.len() - v.len() + welded.welded_vertices);
    assert!(welded.welded_vertices < 20, "{}", welded.welded_vertices);
    // The soup's vertices come in another order, so each casts other rays (the ray spiral
    // turns with the vertex index): the same junctions up to ray noise. (A soup's lone
    // triangles have no volume to orient them by, so they keep their winding.)
    let diag = TriMesh::new(v.clone(), t.clone()).unwrap().bbox_diagonal();
    let f1 = loop_agreement_f1(&loops(&soup), &loops(&welded), f64::from(diag));
    println!("soup against welded: F1 {f1:.3}; centres {:?} against {:?}", centres(&soup), centres(&welded));
    assert_eq!(soup.extraction.junctions.len(), welded.extraction.junctions.len());
    assert!(f1 >= 0.99, "F1 {f1}");
    assert!(same_centres(&centres(&soup), &centres(&welded), 0.02 * diag));
    // Copies of a position: the same shape radius and label, each in every junction of
    // the others, with the same weight.
    let mut copies: std::collections::HashMap<[u32; 3], Vec<usize>> = std::collections::HashMap::new();
    for (k, p) in soup_v.iter().enumerate() {
        copies.entry(p.map(f32::to_bits)).or_default().push(k);
    }
    for group in copies.values() {
        for &k in group {
            assert_eq!(soup.shape_radius[k], soup.shape_radius[group[0]]);
            assert_eq!(soup.extraction.junction_per_vertex[k], soup.extraction.junction_per_vertex[group[0]]);
        }
    }
    // Every copy of a junction's vertex is in the junction, with its weight.
    for j in &soup.extraction.junctions {
        for (&k, &w) in j.vertices.iter().zip(&j.weights) {
            for &c in &copies[&soup_v[k as usize].map(f32::to_bits)] {
                let at = j.vertices.binary_search(&(c as u32)).expect("every copy listed");
                assert_eq!(j.weights[at], w);
            }
        }
    }
}

/// Shapes with nothing attached to anything get no junction, at a coarse and a fine
/// resolution: a sphere (UV and icosphere), a torus, a cube, a capsule and a cylinder.
#[test]
fn featureless_shapes_have_no_junctions() {
    use junctura::shapes;
    let uv = |segments: u32, rings: u32| {
        let prof: Vec<(f32, f32)> = (0..=rings)
            .map(|i| {
                let a = std::f32::consts::PI * i as f32 / rings as f32;
                (-a.cos(), a.sin())
            })
            .collect();
        shapes::revolution(&prof, segments)
    };
    let cases = [
        ("UV sphere 32x16", uv(32, 16)),
        ("UV sphere 96x48", uv(96, 48)),
        ("icosphere 3", shapes::icosphere(1.0, 3, [0.0; 3])),
        ("icosphere 5", shapes::icosphere(1.0, 5, [0.0; 3])),
        ("torus 48x24", shapes::torus(1.0, 0.35, 48, 24)),
        ("torus 120x48", shapes::torus(1.0, 0.35, 120, 48)),
        ("cube 8", shapes::cube(8)),
        ("cube 40", shapes::cube(40)),
        ("capsule 32", shapes::capsule(0.5, 2.0, 32)),
        ("capsule 96", shapes::capsule(0.5, 2.0, 96)),
        ("cylinder", shapes::cylinder(0.5, 3.0, 48, 30)),
    ];
    for (name, (v, t)) in cases {
        let a = run(v, t);
        let scores: Vec<f32> = a.extraction.junctions.iter().map(|j| j.score).collect();
        assert!(scores.is_empty(), "{name}: {} junctions, scores {scores:?}", scores.len());
    }
}

/// A mesh exported with some faces reversed is turned back before anything is measured: the
/// same results as the consistent mesh, bit for bit, and the turned faces counted.
#[test]
fn reversed_faces_are_turned_back() {
    let (v, t) = figure();
    let base = run(v.clone(), t.clone());
    let mut bad = t.clone();
    for f in bad.iter_mut().step_by(7) {
        // Reversed as the analysis turns faces back (its last two corners swapped), so
        // that the turned face is the original one, corner for corner.
        f.swap(1, 2);
    }
    let mesh = TriMesh::new(v, bad).unwrap();
    assert_eq!(mesh.diagnostics().reoriented_faces, t.len().div_ceil(7));
    let a = analyze(&mesh, &AnalyzeParams::new(), &Silent).unwrap();
    assert_eq!(a.shape_radius, base.shape_radius);
    assert_eq!(a.extraction, base.extraction);
}

/// Appends a shape's vertices and faces to a mesh.
fn add_shape(v: &mut Vec<[f32; 3]>, t: &mut Vec<[u32; 3]>, (sv, st): junctura::shapes::Shape) {
    let o = v.len() as u32;
    v.extend(sv);
    t.extend(st.into_iter().map(|f| f.map(|i| i + o)));
}

/// Eyes modelled as small closed spheres inside the head: the head's shape radius is the
/// same as without them (its rays pass through the eyes), no junction lies on an eye, the
/// junctions are the same, and the pieces are counted.
#[test]
fn small_pieces_inside_a_part_leave_it_alone() {
    let (v, t) = figure();
    let base = run(v.clone(), t.clone());
    let (mut ve, mut te) = (v.clone(), t.clone());
    for x in [-0.12f32, 0.12] {
        add_shape(&mut ve, &mut te, junctura::shapes::icosphere(0.08, 2, [x, -0.12, 1.45]));
    }
    let a = run(ve, te);
    let n = v.len();
    let changed =
        (0..n).filter(|&i| (a.shape_radius[i] - base.shape_radius[i]).abs() > 1e-6 * base.shape_radius[i]).count();
    assert_eq!(changed, 0, "{changed} vertices of the figure got another shape radius");
    for j in &a.extraction.junctions {
        assert!(j.vertices.iter().all(|&i| (i as usize) < n), "a junction on an eye");
    }
    let diag = TriMesh::new(v, t).unwrap().bbox_diagonal();
    assert!(loop_agreement_f1(&loops(&a), &loops(&base), f64::from(diag)) >= 0.99);
    let count = |k: &str| a.extraction.counters.iter().find(|c| c.0 == k).map(|c| c.1);
    assert_eq!(count("small_pieces"), Some(2.0));
    assert_eq!(count("parts"), Some(1.0));
}

/// Holes punched in the figure away from its junctions, and an arm cut off at the elbow
/// (an open tube end): the rays that leave through a hole are misses, and the junctions
/// are those of the closed figure where the surface is there.
#[test]
fn holes_and_a_cut_off_limb_keep_the_junctions_of_the_closed_mesh() {
    let (v, t) = figure();
    let base = run(v.clone(), t.clone());
    let diag = TriMesh::new(v.clone(), t.clone()).unwrap().bbox_diagonal();
    let centroid = |f: &[u32; 3]| f.iter().fold(Vec3::ZERO, |a, &i| a + Vec3::from(v[i as usize])) / 3.0;
    // Holes: the faces within 0.06 of a few points on the body's front and back.
    let holes = [Vec3::new(0.0, -0.5, 0.0), Vec3::new(0.0, 0.5, -0.2), Vec3::new(0.2, -0.45, 0.3)];
    let holed: Vec<[u32; 3]> =
        t.iter().copied().filter(|f| holes.iter().all(|h| centroid(f).distance(*h) > 0.06)).collect();
    assert!(holed.len() < t.len());
    let a = run(v.clone(), holed);
    assert!(a.extraction.counters.iter().any(|c| c.0 == "boundary_loops" && c.1 >= 3.0));
    let f1 = loop_agreement_f1(&loops(&a), &loops(&base), f64::from(diag));
    assert!(f1 >= 0.9, "holes: F1 {f1} against the closed figure");
    // The right arm cut off beyond its middle: its shoulder is still a junction.
    let cut: Vec<[u32; 3]> = t.iter().copied().filter(|f| centroid(f).x < 1.2).collect();
    let b = run(v, cut);
    let kept: Vec<Vec<[f32; 3]>> = loops(&base).into_iter().filter(|l| l.iter().all(|p| p[0] < 1.2)).collect();
    let f1 = loop_agreement_f1(&loops(&b), &kept, f64::from(diag));
    assert!(f1 >= 0.9, "cut-off arm: F1 {f1} against the closed figure's junctions that are left");
}

/// A low-poly figure (a few hundred vertices, as game characters come) is analysed on a
/// refined copy of its surface: its limbs are found, the junction vertices are its own, and
/// re-extracting from the fields returned gives the same junctions.
#[test]
fn a_low_poly_figure_gets_its_limbs() {
    let fig = Figure::humanoid(0.3, 0.0);
    let (v, t) = fig.mesh(0.25);
    let n = v.len();
    assert!(n < 1_000, "{n} vertices: not low-poly");
    let mesh = TriMesh::new(v, t).unwrap();
    let params = AnalyzeParams::new();
    let a = analyze(&mesh, &params, &Silent).unwrap();
    let found = fig
        .attachments()
        .iter()
        .filter(|at| a.extraction.junctions.iter().any(|j| j.center.distance(at.point) <= 2.0 * at.radius))
        .count();
    let d: Vec<f32> = fig
        .attachments()
        .iter()
        .map(|at| {
            a.extraction.junctions.iter().map(|j| j.center.distance(at.point) / at.radius).fold(f32::INFINITY, f32::min)
        })
        .collect();
    println!(
        "{n} vertices: {} junctions, {found} of 5 attachments within 2 limb radii: {d:.2?}",
        a.extraction.junctions.len()
    );
    assert!(found >= 4, "{found} of 5 attachments found");
    for j in &a.extraction.junctions {
        assert!(!j.vertices.is_empty() && j.vertices.iter().all(|&i| (i as usize) < n));
        assert!(j.weights.contains(&1.0));
    }
    assert_eq!(a.extraction.junction_per_vertex.len(), n);
    let (e, _, _) =
        junctura::analysis::extract(&mesh, &a.shape_radius, &a.descriptor, &params.extract, params.denoise, &Silent)
            .unwrap();
    assert_eq!(e, a.extraction);
}

/// A head (a sphere of radius 1) with two flat ears: rounded plates 1.1 long, 0.8 wide and
/// 0.14 thick, sticking out of its sides, and a coarse copy of the same surface. The ear's
/// thickness is its shape radius, so a cut across it at that radius finds no ring: each ear
/// is cut along its plane, where it meets the head, and nothing else is a junction.
#[test]
fn flat_ears_are_junctions_where_they_meet_the_head() {
    use junctura::shapes::{mesh_implicit, smooth_min};
    // A box of half-sizes `h` about `c`, rounded by `r` (its signed distance).
    let rounded_box = |p: Vec3, c: Vec3, h: Vec3, r: f32| {
        let q = (p - c).abs() - h + Vec3::splat(r);
        q.max(Vec3::ZERO).length() + q.max_element().min(0.0) - r
    };
    let half = Vec3::new(0.55, 0.07, 0.4);
    let field = |p: Vec3| {
        let head = p.length() - 1.0;
        let left = rounded_box(p, Vec3::new(-1.4, 0.0, 0.3), half, 0.05);
        let right = rounded_box(p, Vec3::new(1.4, 0.0, 0.3), half, 0.05);
        smooth_min(smooth_min(head, left, 0.1), right, 0.1)
    };
    let (lo, hi) = (Vec3::new(-2.1, -1.2, -1.2), Vec3::new(2.1, 1.2, 1.2));
    for cell in [0.035f32, 0.07] {
        let (v, t) = mesh_implicit(&field, lo, hi, cell);
        let a = run(v.clone(), t);
        let c = centres(&a);
        assert_eq!(c.len(), 2, "cell {cell}: {} vertices, junctions at {c:?}", v.len());
        for side in [-1.0f32, 1.0] {
            // The ear meets the head at |x| of about 0.95 (the sphere at the ear's height).
            let ear = c.iter().find(|p| p.x * side > 0.0);
            assert!(
                ear.is_some_and(|p| (0.75..1.3).contains(&p.x.abs()) && p.y.abs() < 0.2 && (p.z - 0.3).abs() < 0.3),
                "cell {cell}: no junction at the ear on side {side}: {c:?}"
            );
        }
    }
}
