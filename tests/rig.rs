//! From junctions to a rig: parts, skeleton and skin weights on figures with a known
//! skeleton.

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use glam::{Quat, Vec3};
use junctura::analysis::{AnalyzeParams, analyze};
use junctura::progress::Silent;
use junctura::rig::{Rig, build_rig};
use junctura::shapes::Figure;
use junctura::{JuncturaError, TriMesh};

fn rigged(fig: &Figure, cell: f32) -> (TriMesh, junctura::analysis::Analysis, Rig) {
    let (v, t) = fig.mesh(cell);
    let mesh = TriMesh::new(v, t).unwrap();
    let a = analyze(&mesh, &AnalyzeParams::new(), &Silent).unwrap();
    let rig = build_rig(&mesh, &a.extraction, &a.shape_radius, None).unwrap();
    (mesh, a, rig)
}

/// Whether every part can be reached from every other over the junctions.
fn connected(rig: &Rig) -> bool {
    let n = rig.parts.len();
    let mut seen = vec![false; n];
    let mut stack = vec![0u32];
    seen[0] = true;
    while let Some(x) = stack.pop() {
        for &[a, b] in &rig.junction_parts {
            for (p, q) in [(a, b), (b, a)] {
                if p == x && !seen[q as usize] {
                    seen[q as usize] = true;
                    stack.push(q);
                }
            }
        }
    }
    seen.iter().all(|&s| s)
}

fn check_tree_and_skin(rig: &Rig, vertex_count: usize) {
    let sk = &rig.skeleton;
    let j = sk.joints.len();
    assert_eq!(sk.parent[0], -1);
    for c in 1..j {
        let mut x = c as i32;
        let mut steps = 0;
        while x > 0 {
            x = sk.parent[x as usize];
            steps += 1;
            assert!(steps <= j && x >= 0, "joint {} does not reach the root", sk.names[c]);
        }
    }
    let mut names = sk.names.clone();
    names.sort();
    names.dedup();
    assert_eq!(names.len(), j, "joint names are unique");
    for b in &sk.bones {
        assert!(sk.joints[b.head as usize].distance(sk.joints[b.tail as usize]) > 0.0, "bone {} has no length", b.name);
        assert_eq!(sk.parent[b.tail as usize], b.head as i32);
    }
    assert_eq!(rig.skin.weights.len(), vertex_count);
    for (bones, w) in rig.skin.bones.iter().zip(&rig.skin.weights) {
        assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-5, "{w:?}");
        for (&b, &x) in bones.iter().zip(w) {
            assert!((b >= 0 && (b as usize) < sk.bones.len() && x > 0.0) || (b == -1 && x == 0.0), "{bones:?} {w:?}");
        }
    }
}

#[test]
fn a_humanoid_is_cut_into_a_body_and_limbs_with_elbows_and_tips() {
    let fig = Figure::humanoid(0.3, 0.7);
    let (mesh, a, rig) = rigged(&fig, 0.06);
    let m = mesh.face_count();
    assert_eq!(rig.part_per_face.len(), m);
    assert!(rig.part_per_face.iter().all(|&p| (p as usize) < rig.parts.len()));
    assert_eq!(rig.parts.iter().map(|p| p.faces).sum::<usize>(), m, "every face in exactly one part");
    assert!(connected(&rig), "parts are connected over the junctions");
    for (k, [body, limb]) in rig.junction_parts.iter().enumerate() {
        assert_ne!(body, limb, "junction {k} separates two parts");
        // The part on the limb side lies on the side its normal points to.
        let j = &a.extraction.junctions[k];
        let c = rig.parts[*limb as usize].center;
        assert!((c - j.center).dot(j.normal) > 0.0, "junction {k}: limb part behind its loop");
    }
    let sk = &rig.skeleton;
    check_tree_and_skin(&rig, mesh.vertex_count());
    let (ba, bb, br) = fig.body;
    // The torso's chain (root, spine) runs inside the body from one end to the other.
    let inside = |p: Vec3| {
        let t = ((p - ba).dot(bb - ba) / (bb - ba).length_squared()).clamp(0.0, 1.0);
        p.distance(ba + (bb - ba) * t) < br
    };
    let torso = &sk.chains[sk.root_part as usize];
    assert!(torso.len() >= 3 && torso[0] == 0, "a torso chain of one joint: {:?}", sk.names);
    for &j in torso {
        assert!(inside(sk.joints[j as usize]), "{} at {} not in the body", sk.names[j as usize], sk.joints[j as usize]);
    }
    let span = sk.joints[torso[0] as usize].distance(sk.joints[*torso.last().unwrap() as usize]);
    assert!(span > 0.5 * ba.distance(bb), "the torso chain spans {span} of a body {} long", ba.distance(bb));
    let near = |p: Vec3, r: f32| sk.joints.iter().any(|q| q.distance(p) <= r);
    let d: Vec<f32> = fig
        .limbs
        .iter()
        .map(|l| {
            l.joints[1..]
                .iter()
                .map(|&p| sk.joints.iter().map(|q| q.distance(p) / l.radius).fold(f32::INFINITY, f32::min))
                .fold(0.0, f32::max)
        })
        .collect();
    println!(
        "{} parts, {} joints {:?}; worst joint distance per limb in limb radii {d:.2?}",
        rig.parts.len(),
        sk.joints.len(),
        sk.names
    );
    for (i, l) in fig.limbs.iter().enumerate().skip(1) {
        // Elbows and knees (bent by 40 degrees) and the limb's end.
        assert!(near(l.joints[1], 2.5 * l.radius), "limb {i}: no joint at its elbow {}", l.joints[1]);
        assert!(near(l.joints[2], 2.5 * l.radius), "limb {i}: no joint at its end {}", l.joints[2]);
    }
    for at in fig.attachments() {
        assert!(near(at.point, 2.0 * at.radius), "no joint at the attachment {}", at.point);
    }
}

/// Linear blend skinning with bone `b` turned by `q` about its head.
fn posed(mesh: &TriMesh, rig: &Rig, b: usize, q: Quat) -> Vec<Vec3> {
    let sk = &rig.skeleton;
    let moved: Vec<bool> = (0..sk.bones.len())
        .map(|mut x| {
            loop {
                if x == b {
                    break true;
                }
                match sk.bones[x].parent {
                    -1 => break false,
                    p => x = p as usize,
                }
            }
        })
        .collect();
    let pivot = sk.joints[sk.bones[b].head as usize];
    (0..mesh.vertex_count())
        .map(|v| {
            let p = mesh.position(v);
            let turned = pivot + q * (p - pivot);
            rig.skin.bones[v]
                .iter()
                .zip(&rig.skin.weights[v])
                .filter(|(b, _)| **b >= 0)
                .map(|(&x, &w)| w * if moved[x as usize] { turned } else { p })
                .sum()
        })
        .collect()
}

#[test]
fn turning_a_limb_moves_it_rigidly_and_leaves_the_body_alone() {
    let fig = Figure::humanoid(0.3, 0.0);
    let (mesh, a, rig) = rigged(&fig, 0.06);
    let sk = &rig.skeleton;
    let diag = mesh.bbox_diagonal();
    let mut turned = 0;
    for (k, j) in a.extraction.junctions.iter().enumerate() {
        let joint = sk.joint_of_junction[k];
        if joint < 0 || sk.bone_of_joint[joint as usize] < 0 {
            continue;
        }
        let b = sk.bone_of_joint[joint as usize] as usize;
        let [body, limb] = rig.junction_parts[k];
        if sk.part_of_joint[joint as usize] != limb {
            continue;
        }
        let axis = j.normal.any_orthonormal_vector();
        let q = Quat::from_axis_angle(axis, 45f32.to_radians());
        let pivot = sk.joints[joint as usize];
        let out = posed(&mesh, &rig, b, q);
        let mut band = vec![false; mesh.vertex_count()];
        for (&v, &w) in j.vertices.iter().zip(&j.weights) {
            band[v as usize] = w > 0.0;
        }
        // Parts below the limb's part in the hierarchy.
        let below: Vec<bool> = (0..rig.parts.len() as u32)
            .map(|p| {
                sk.part_of_joint.iter().enumerate().any(|(jj, &pp)| {
                    pp == p && {
                        let mut x = jj as i32;
                        while x >= 0 && x != joint {
                            x = sk.parent[x as usize];
                        }
                        x == joint
                    }
                })
            })
            .collect();
        let in_any_band = |v: usize| {
            a.extraction
                .junctions
                .iter()
                .any(|jj| jj.vertices.binary_search(&(v as u32)).is_ok_and(|i| jj.weights[i] > 0.0))
        };
        let mut tip = 0.0f32;
        for v in 0..mesh.vertex_count() {
            let p = rig.part_per_vertex[v];
            if below[p as usize] && !band[v] {
                tip = tip.max(out[v].distance(mesh.position(v)));
            }
        }
        for v in 0..mesh.vertex_count() {
            let p = mesh.position(v);
            let part = rig.part_per_vertex[v];
            if below[part as usize] && !band[v] {
                let rigid = pivot + q * (p - pivot);
                assert!(
                    out[v].distance(rigid) <= 1e-4 * diag,
                    "junction {k}: limb vertex {v} moved {} off the rigid turn",
                    out[v].distance(rigid)
                );
            } else if part == body && !in_any_band(v) {
                assert!(
                    out[v].distance(p) <= 1e-4 * diag,
                    "junction {k}: body vertex {v} moved by {}",
                    out[v].distance(p)
                );
            } else if band[v] {
                assert!(
                    out[v].distance(p) <= tip + 1e-4 * diag,
                    "junction {k}: band vertex {v} moved farther than the tip"
                );
            }
        }
        turned += 1;
    }
    assert!(turned >= 4, "{turned} limbs turned");
}

#[test]
fn an_eye_in_the_head_is_bound_to_the_head() {
    let fig = Figure::humanoid(0.3, 0.0);
    let (mut v, mut t) = fig.mesh(0.06);
    let head = *fig.limbs[0].joints.last().unwrap();
    let (ev, et) = junctura::shapes::icosphere(0.08, 2, (head + Vec3::new(0.0, -0.2, 0.05)).to_array());
    let base = v.len() as u32;
    v.extend(ev);
    t.extend(et.into_iter().map(|f| f.map(|i| i + base)));
    let mesh = TriMesh::new(v, t).unwrap();
    let a = analyze(&mesh, &AnalyzeParams::new(), &Silent).unwrap();
    let rig = build_rig(&mesh, &a.extraction, &a.shape_radius, None).unwrap();
    check_tree_and_skin(&rig, mesh.vertex_count());
    let joined = rig.counters.iter().find(|c| c.0 == "joined_pieces").unwrap().1;
    assert_eq!(joined, 1.0);
    let eye: Vec<usize> = (base as usize..mesh.vertex_count()).collect();
    let first = rig.skin.bones[eye[0]];
    for &e in &eye {
        assert_eq!(rig.skin.bones[e], first, "the eye moves as one");
        assert_eq!(rig.skin.weights[e][0], 1.0);
        // The part of the head's surface around it.
        assert_eq!(rig.part_per_vertex[e], rig.part_per_vertex[nearest_other(&mesh, e, base as usize)]);
    }
}

fn nearest_other(mesh: &TriMesh, v: usize, below: usize) -> usize {
    (0..below)
        .min_by(|&a, &b| {
            mesh.position(a).distance(mesh.position(v)).total_cmp(&mesh.position(b).distance(mesh.position(v)))
        })
        .unwrap()
}

#[test]
fn the_root_can_be_chosen_and_a_bad_one_is_refused() {
    let fig = Figure::humanoid(0.3, 0.0);
    let (mesh, a, rig) = rigged(&fig, 0.07);
    let leaf = rig.junction_parts[0][1] as usize;
    let other = build_rig(&mesh, &a.extraction, &a.shape_radius, Some(leaf)).unwrap();
    assert_eq!(other.skeleton.root_part as usize, leaf);
    assert_eq!(other.part_per_face, rig.part_per_face);
    check_tree_and_skin(&other, mesh.vertex_count());
    let bad = build_rig(&mesh, &a.extraction, &a.shape_radius, Some(rig.parts.len()));
    assert!(matches!(bad, Err(JuncturaError::InvalidParameter { .. })), "{bad:?}");
    let short = build_rig(&mesh, &a.extraction, &a.shape_radius[1..], None);
    assert!(matches!(short, Err(JuncturaError::Shape { .. })), "{short:?}");
}

#[test]
fn a_triangle_soup_gets_the_rig_of_the_welded_mesh() {
    let fig = Figure::humanoid(0.3, 0.0);
    let (v, t) = fig.mesh(0.07);
    let welded = TriMesh::new(v.clone(), t.clone()).unwrap();
    let sv: Vec<[f32; 3]> = t.iter().flat_map(|f| f.map(|i| v[i as usize])).collect();
    let st: Vec<[u32; 3]> = (0..t.len() as u32).map(|k| [3 * k, 3 * k + 1, 3 * k + 2]).collect();
    let soup = TriMesh::new(sv, st).unwrap();
    let aw = analyze(&welded, &AnalyzeParams::new(), &Silent).unwrap();
    let rw = build_rig(&welded, &aw.extraction, &aw.shape_radius, None).unwrap();
    let as_ = analyze(&soup, &AnalyzeParams::new(), &Silent).unwrap();
    let rs = build_rig(&soup, &as_.extraction, &as_.shape_radius, None).unwrap();
    assert_eq!(rs.parts.len(), rw.parts.len());
    assert_eq!(rs.skeleton.joints.len(), rw.skeleton.joints.len());
    let same = rs.part_per_face.iter().zip(&rw.part_per_face).filter(|(a, b)| a == b).count();
    assert!(same as f32 >= 0.99 * t.len() as f32, "{same} of {} faces in the same part", t.len());
    // Every copy of a vertex gets the same weights; the strongest bone is the welded mesh's.
    let mut first_copy: Vec<Option<usize>> = vec![None; v.len()];
    let mut agree = 0;
    for (f, tri) in t.iter().enumerate() {
        for (k, &corner) in tri.iter().enumerate() {
            let (c, w) = (3 * f + k, corner as usize);
            match first_copy[w] {
                None => first_copy[w] = Some(c),
                Some(o) => {
                    assert_eq!(rs.skin.bones[c], rs.skin.bones[o]);
                    assert_eq!(rs.skin.weights[c], rs.skin.weights[o]);
                }
            }
            let top = |r: &Rig, x: usize| r.skeleton.bones[r.skin.bones[x][0] as usize].name.clone();
            agree += usize::from(top(&rs, c) == top(&rw, w));
        }
    }
    let all = 3 * t.len();
    assert!(agree as f32 >= 0.95 * all as f32, "{agree} of {all} copies follow the welded vertex's bone");
}

#[test]
fn the_rig_reads_back_in_rignets_format() {
    let fig = Figure::humanoid(0.3, 0.0);
    let (mesh, _, rig) = rigged(&fig, 0.07);
    let text = rig.to_rignet().to_text();
    let back = junctura::eval::rig::Rig::parse(&text).unwrap();
    assert_eq!(back.names, rig.skeleton.names);
    assert_eq!(back.skin.len(), mesh.vertex_count());
    for (a, b) in back.joints.iter().zip(&rig.skeleton.joints) {
        assert!(a.distance(*b) < 1e-5);
    }
}

/// A long straight limb on a ball (10 limb radii): its tip joint is where an artist's last
/// joint is, a hand's length inside the end (at least two limb radii, about a quarter of the
/// limb), not at the extremity; the straight limb gets no bend.
#[test]
fn a_long_limb_ends_where_its_terminal_segment_begins() {
    let (body, limb, length) = (1.0f32, 0.2f32, 3.0f32);
    let (v, t) = junctura::shapes::body_with_limb(body, limb, length, 240, 40);
    let mesh = TriMesh::new(v, t).unwrap();
    let a = analyze(&mesh, &AnalyzeParams::new(), &Silent).unwrap();
    let rig = build_rig(&mesh, &a.extraction, &a.shape_radius, None).unwrap();
    check_tree_and_skin(&rig, mesh.vertex_count());
    let sk = &rig.skeleton;
    let tips: Vec<usize> = (0..sk.names.len()).filter(|&j| sk.names[j].ends_with("_tip")).collect();
    assert_eq!(tips.len(), 1, "{:?}", sk.names);
    let tip = sk.joints[tips[0]];
    let entry = sk.joints[sk.parent[tips[0]] as usize];
    assert!(sk.names.iter().all(|n| !n.contains("_bend")), "a straight limb bends: {:?}", sk.names);
    let limb_length = length - (body * body - limb * limb).sqrt();
    let inside = length - tip.z;
    assert!(tip.x.hypot(tip.y) < 0.5 * limb, "tip {tip} off the limb's axis");
    assert!(inside >= 2.0 * limb, "tip {tip} only {inside} inside the end");
    assert!(inside <= 0.4 * limb_length, "tip {tip} {inside} inside a limb {limb_length} long");
    assert!(entry.z < 0.5 * (length + body), "the tip hangs from the limb's entry joint {entry}");
}
