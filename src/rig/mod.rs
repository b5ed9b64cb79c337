//! From junctions to a rig: the mesh cut into parts along the handle loops ([`parts`]), a
//! skeleton on the part graph ([`skeleton`]) and skin weights ([`skin`]).
//!
//! [`build_rig`] takes the mesh and the results of [`crate::analysis::analyze`] on it and
//! works on the welded surface ([`crate::mesh::Prepared`]), so a mesh split along its seams
//! is rigged as one surface; every result is on the caller's vertices and faces, in the
//! caller's unit. [`Rig::to_rignet`] gives the rig in RigNet's text format
//! ([`crate::eval::rig`]).

pub mod parts;
pub mod skeleton;
pub mod skin;
pub mod torso;

pub use parts::PartGraph;
pub use skeleton::{Bone, Skeleton};
pub use skin::{MAX_INFLUENCES, Skin};

use crate::error::{JuncturaError, Result};
use crate::junction::{Extraction, Junction};
use crate::mesh::{Prepared, TriMesh};
use glam::Vec3;

/// One part.
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    /// Faces of the mesh in it.
    pub faces: usize,
    /// Its area.
    pub area: f32,
    /// Its centre, near its medial axis ([`Skeleton::part_centres`]).
    pub center: Vec3,
    /// The junctions on its border, ascending.
    pub junctions: Vec<u32>,
}

/// Parts, skeleton and skin weights of a mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct Rig {
    /// Part per face of the mesh (the part most of its corners are in).
    pub part_per_face: Vec<u32>,
    /// Part per vertex.
    pub part_per_vertex: Vec<u32>,
    /// The parts, the largest first.
    pub parts: Vec<Part>,
    /// Per junction: the part on its body side and the part on its limb side.
    pub junction_parts: Vec<[u32; 2]>,
    /// The skeleton, in the mesh's frame.
    pub skeleton: Skeleton,
    /// Skin weights per vertex of the mesh.
    pub skin: Skin,
    /// Counters for diagnostics: `joined_pieces`, `merged_fragments`, `contact_joints`,
    /// `cycle_junctions`.
    pub counters: Vec<(&'static str, f64)>,
}

/// The rig of `mesh` from its junctions and shape radius (as [`crate::analysis::analyze`]
/// returns them), rooted at `root_part` (an index into [`Rig::parts`]) or at the central
/// part.
///
/// # Errors
/// [`JuncturaError::Shape`] when `shape_radius` does not have one value per vertex or the
/// extraction names vertices the mesh does not have; [`JuncturaError::InvalidParameter`]
/// for a `root_part` beyond the parts.
///
/// # Examples
/// ```
/// use junctura::analysis::{analyze, AnalyzeParams};
/// use junctura::{rig::build_rig, shapes::Figure, TriMesh};
/// let (v, t) = Figure::humanoid(0.3, 0.0).mesh(0.06);
/// let mesh = TriMesh::new(v, t).unwrap();
/// let a = analyze(&mesh, &AnalyzeParams::new(), &junctura::progress::Silent).unwrap();
/// let rig = build_rig(&mesh, &a.extraction, &a.shape_radius, None).unwrap();
/// assert!(rig.parts.len() >= 5); // a body, arms, legs, a head
/// assert_eq!(rig.part_per_face.len(), mesh.face_count());
/// for w in &rig.skin.weights {
///     assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-5);
/// }
/// ```
pub fn build_rig(
    mesh: &TriMesh,
    extraction: &Extraction,
    shape_radius: &[f32],
    root_part: Option<usize>,
) -> Result<Rig> {
    build_rig_on(mesh, &Prepared::new(mesh), extraction, shape_radius, root_part)
}

/// [`build_rig`] with `mesh`'s prepared surface already made ([`Prepared::new`] of `mesh`).
///
/// # Errors
/// Those of [`build_rig`].
pub fn build_rig_on(
    mesh: &TriMesh,
    prepared: &Prepared<'_>,
    extraction: &Extraction,
    shape_radius: &[f32],
    root_part: Option<usize>,
) -> Result<Rig> {
    let n = mesh.vertex_count();
    if shape_radius.len() != n {
        return Err(JuncturaError::Shape {
            name: "shape_radius".into(),
            got: format!("({},)", shape_radius.len()),
            expected: format!("({n},)"),
        });
    }
    if let Some(bad) = extraction.junctions.iter().flat_map(|j| &j.vertices).find(|&&v| v as usize >= n) {
        return Err(JuncturaError::Shape {
            name: "junction vertices".into(),
            got: format!("vertex {bad}"),
            expected: format!("indices below {n}"),
        });
    }
    if prepared.input_vertex_count() != n {
        return Err(JuncturaError::Shape {
            name: "prepared surface".into(),
            got: format!("({},)", prepared.input_vertex_count()),
            expected: format!("({n},)"),
        });
    }
    let m: &TriMesh = &prepared.mesh;
    let s = prepared.scale;
    let inv = 1.0 / s;
    // The junctions and their bands on the welded surface, at its scale.
    let mut bands: Vec<(Vec<u32>, Vec<f32>)> = Vec::with_capacity(extraction.junctions.len());
    let junctions: Vec<Junction> = extraction
        .junctions
        .iter()
        .map(|j| {
            let mut w = vec![0.0f32; m.vertex_count()];
            let mut listed = vec![false; m.vertex_count()];
            for (&v, &x) in j.vertices.iter().zip(&j.weights) {
                let p = prepared.vertex_of(v as usize) as usize;
                listed[p] = true;
                w[p] = w[p].max(x);
            }
            let verts: Vec<u32> = (0..m.vertex_count() as u32).filter(|&v| listed[v as usize]).collect();
            let ws: Vec<f32> = verts.iter().map(|&v| w[v as usize]).collect();
            bands.push((verts.clone(), ws.clone()));
            Junction {
                center: j.center * inv,
                normal: j.normal,
                radius: j.radius * inv,
                loop_points: j.loop_points.iter().map(|p| p.map(|c| c * inv)).collect(),
                vertices: verts,
                weights: ws,
                score: j.score,
            }
        })
        .collect();
    let f: Vec<f32> = prepared.from_input(shape_radius).into_iter().map(|x| x * inv).collect();
    let graph = parts::cut_into_parts(m, &junctions);
    if let Some(r) = root_part
        && r >= graph.count
    {
        return Err(JuncturaError::invalid(
            "root_part",
            r,
            &format!("a part index below {} (the parts found), or -1 for the central part", graph.count),
        ));
    }
    let mut sk = skeleton::build_skeleton(m, &junctions, &graph, &f, root_part.map(|r| r as u32));
    let skin_p = skin::skin_weights(m, &graph, &sk, &bands);
    // Back to the caller's vertices, faces and unit.
    for p in sk.joints.iter_mut().chain(sk.part_centres.iter_mut()) {
        *p *= s;
    }
    let part_per_vertex: Vec<u32> = prepared.to_input(&graph.part_per_vertex);
    let skin = Skin { bones: prepared.to_input(&skin_p.bones), weights: prepared.to_input(&skin_p.weights) };
    let mut parts_out: Vec<Part> =
        sk.part_centres.iter().map(|&center| Part { faces: 0, area: 0.0, center, junctions: Vec::new() }).collect();
    let part_per_face: Vec<u32> = mesh
        .triangles()
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| part_per_vertex[v as usize]);
            if b == c && a != b { b } else { a }
        })
        .collect();
    for (fi, t) in mesh.triangles().iter().enumerate() {
        let [a, b, c] = t.map(|v| mesh.position(v as usize));
        let part = &mut parts_out[part_per_face[fi] as usize];
        part.faces += 1;
        part.area += 0.5 * (b - a).cross(c - a).length();
    }
    for (k, jp) in graph.junction_parts.iter().enumerate() {
        for &p in jp {
            let js = &mut parts_out[p as usize].junctions;
            if !js.contains(&(k as u32)) {
                js.push(k as u32);
            }
        }
    }
    let counters = vec![
        ("joined_pieces", graph.joined.len() as f64),
        ("merged_fragments", graph.merged_fragments as f64),
        ("contact_joints", sk.contacts as f64),
        ("cycle_junctions", sk.cycle_junctions as f64),
    ];
    Ok(Rig {
        part_per_face,
        part_per_vertex,
        parts: parts_out,
        junction_parts: graph.junction_parts,
        skeleton: sk,
        skin,
        counters,
    })
}

impl Rig {
    /// The rig in RigNet's terms ([`crate::eval::rig::Rig`]): its joints, hierarchy and skin
    /// (a bone's weights go to its head joint, as RigNet's skin records name joints).
    pub fn to_rignet(&self) -> crate::eval::rig::Rig {
        let sk = &self.skeleton;
        let skin = self
            .skin
            .bones
            .iter()
            .zip(&self.skin.weights)
            .enumerate()
            .map(|(v, (b, w))| {
                let pairs = b
                    .iter()
                    .zip(w)
                    .filter(|(b, w)| **b >= 0 && **w > 0.0)
                    .map(|(&b, &w)| (sk.bones[b as usize].head as usize, w))
                    .collect();
                (v as u32, pairs)
            })
            .collect();
        crate::eval::rig::Rig {
            names: sk.names.clone(),
            joints: sk.joints.clone(),
            parent: sk.parent.iter().map(|&p| usize::try_from(p).ok()).collect(),
            root: 0,
            skin,
        }
    }
}
