//! A skeleton from the part graph ([`super::parts`]): a joint at every junction's joint
//! position, inner joints where a part's medial axis bends, a tip joint where every leaf
//! part's terminal segment (a hand, a foot, a head) begins, the root at the central part;
//! bones from each joint to the next along the parts' axes.
//!
//! - The root part is the one whose removal leaves the most balanced pieces (the largest
//!   piece left is the smallest), or the caller's.
//! - A part's medial axis: the area-weighted centroids of its vertices in bands of equal
//!   distance along the surface from the cut it is entered by (the front's rings on a limb),
//!   simplified (Douglas–Peucker, a tolerance of [`BEND_TOLERANCE`] junction radii); the
//!   corners left that turn by at least [`MIN_BEND_DEGREES`] are inner joints (an elbow, a
//!   knee, a tentacle's segments). A part entered by one cut and left by one (an upper arm
//!   between a shoulder's and an elbow's junction) gets its axis between the two joints; a
//!   part with several children (a palm, a torso) gets none.
//! - The root part's joints: where its children attach at several levels along its axis,
//!   a chain from the heaviest end (hips, spine, chest: [`super::torso`]), each child
//!   hanging from the nearest; else one joint at its centre.
//! - Pieces of the surface no junction links to the rest (a limb modelled apart, sunk into
//!   the body) are attached where they come closest to it (a contact joint).
//! - A junction that would close a cycle of parts (the second end of a handle) is left out
//!   of the hierarchy.

use super::parts::PartGraph;
use super::torso::{Attachment, torso_chain};
use crate::junction::{Junction, quantile, vertex_areas};
use crate::mesh::TriMesh;
use glam::Vec3;

/// Douglas–Peucker tolerance of a part's axis, in radii of the junction it is entered by.
pub const BEND_TOLERANCE: f32 = 0.5;
/// An axis corner that turns by less than this is no joint.
pub const MIN_BEND_DEGREES: f32 = 20.0;
/// The axis bands' width, in radii of the junction the part is entered by.
const BAND_WIDTH: f32 = 0.5;
/// Inner joints closer than this many junction radii to the next are one.
const BEND_GAP: f32 = 1.0;
/// A leaf part's tip joint lies at least this many radii of the part's junction inside
/// the part's end.
pub(crate) const TIP_INSET: f32 = 2.0;
/// ... and at least this share of the straight distance from the part's entry joint to its
/// end inside it: a hand is about a quarter of an arm, a foot of a leg.
pub(crate) const TIP_SHARE: f32 = 0.25;
/// Smoothing passes over a part's axis before its bends are looked for.
const AXIS_SMOOTHING: usize = 1;

/// A bone: from its head joint to its tail joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Bone {
    /// Head joint (the bone turns about it).
    pub head: u32,
    /// Tail joint.
    pub tail: u32,
    /// The bone's parent bone, −1 for the root bone.
    pub parent: i32,
    /// The head joint's name.
    pub name: String,
}

/// Joints, their hierarchy and the bones.
#[derive(Debug, Clone, PartialEq)]
pub struct Skeleton {
    /// Joint positions.
    pub joints: Vec<Vec3>,
    /// Parent joint of every joint, −1 for the root.
    pub parent: Vec<i32>,
    /// Joint names, unique: `root`, `spine_01` (the root part's chain),
    /// `joint_07` (at junction 7), `joint_07_bend1`,
    /// `joint_07_tip`, `contact_03` (where part 3, linked by no junction, touches the rest).
    pub names: Vec<String>,
    /// The part every joint belongs to (the part a junction's joint leads into).
    pub part_of_joint: Vec<u32>,
    /// One bone per joint with children, named after it.
    pub bones: Vec<Bone>,
    /// The bone of every joint, −1 for a joint without children (a tip).
    pub bone_of_joint: Vec<i32>,
    /// The root part.
    pub root_part: u32,
    /// Per part: the joints along its axis whose segments carry its vertices (one joint for
    /// the root part and for a part with several children).
    pub chains: Vec<Vec<u32>>,
    /// The joint at every junction, −1 for a junction left out of the hierarchy.
    pub joint_of_junction: Vec<i32>,
    /// The centre of every part: the area-weighted mean of its vertices pushed inward by
    /// their shape radius (near its medial axis).
    pub part_centres: Vec<Vec3>,
    /// Pieces attached by contact.
    pub contacts: usize,
    /// Junctions left out of the hierarchy (they close a cycle of parts).
    pub cycle_junctions: usize,
}

/// The part whose removal leaves the smallest largest piece, over the parts of `members`.
fn central_part(members: &[u32], edges: &[(u32, u32, usize)], area: &[f64]) -> u32 {
    let mut best = (f64::INFINITY, 0.0, members[0]);
    for &p in members {
        let mut seen: std::collections::HashSet<u32> = [p].into_iter().collect();
        let mut worst = 0.0f64;
        for &s in members {
            if seen.contains(&s) {
                continue;
            }
            seen.insert(s);
            let (mut stack, mut total) = (vec![s], 0.0);
            while let Some(x) = stack.pop() {
                total += area[x as usize];
                for &(a, b, _) in edges {
                    let y = if a == x {
                        b
                    } else if b == x {
                        a
                    } else {
                        continue;
                    };
                    if seen.insert(y) {
                        stack.push(y);
                    }
                }
            }
            worst = worst.max(total);
        }
        if worst < best.0 || (worst == best.0 && area[p as usize] > best.1) {
            best = (worst, area[p as usize], p);
        }
    }
    best.2
}

/// How a part is entered: its joint, the vertices its walk starts from, a length scale, the
/// parent part, and the name stem.
struct Entry {
    joint: u32,
    sources: Vec<u32>,
    radius: f32,
    parent_part: u32,
}

/// Area-weighted centroids of a part's vertices in bands of `width` along the surface
/// from `sources`, nearest band first, each with its distance.
fn axis_bands(mesh: &TriMesh, member: &[bool], sources: &[u32], width: f32, areas: &[f32]) -> Vec<(f32, Vec3)> {
    let mut dist = Vec::new();
    let src: Vec<(u32, f32)> = sources.iter().filter(|&&s| member[s as usize]).map(|&s| (s, 0.0)).collect();
    let reached = crate::junction::dijkstra(mesh, &src, Some(member), f32::INFINITY, &mut dist);
    let mut bands: Vec<(f64, [f64; 3], f64)> = Vec::new();
    for (v, d) in reached {
        let b = (d / width.max(f32::MIN_POSITIVE)) as usize;
        if bands.len() <= b {
            bands.resize(b + 1, (0.0, [0.0; 3], 0.0));
        }
        let a = f64::from(areas[v as usize].max(1e-12));
        let p = mesh.position(v as usize);
        let e = &mut bands[b];
        e.0 += a * f64::from(d);
        for k in 0..3 {
            e.1[k] += a * f64::from(p[k]);
        }
        e.2 += a;
    }
    bands
        .into_iter()
        .filter(|e| e.2 > 0.0)
        .map(|e| ((e.0 / e.2) as f32, Vec3::new((e.1[0] / e.2) as f32, (e.1[1] / e.2) as f32, (e.1[2] / e.2) as f32)))
        .collect()
}

/// Douglas–Peucker: the indices of `pts` kept at `tol`, first and last always.
fn simplify(pts: &[Vec3], tol: f32) -> Vec<usize> {
    fn rec(pts: &[Vec3], lo: usize, hi: usize, tol: f32, out: &mut Vec<usize>) {
        if hi <= lo + 1 {
            return;
        }
        let (a, b) = (pts[lo], pts[hi]);
        let (mut far, mut at) = (0.0f32, lo);
        for (i, &p) in pts.iter().enumerate().take(hi).skip(lo + 1) {
            let d = point_segment_distance(p, a, b);
            if d > far {
                (far, at) = (d, i);
            }
        }
        if far > tol {
            rec(pts, lo, at, tol, out);
            out.push(at);
            rec(pts, at, hi, tol, out);
        }
    }
    if pts.len() < 2 {
        return (0..pts.len()).collect();
    }
    let mut out = vec![0];
    rec(pts, 0, pts.len() - 1, tol, &mut out);
    out.push(pts.len() - 1);
    out
}

/// Distance from `p` to the segment `a`–`b`.
pub(crate) fn point_segment_distance(p: Vec3, a: Vec3, b: Vec3) -> f32 {
    let ab = b - a;
    let t = if ab.length_squared() > 0.0 { ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
    p.distance(a + ab * t)
}

/// The inner corners of the simplified axis `pts[kept]` that turn by at least
/// [`MIN_BEND_DEGREES`] and are at least `min_gap` from their neighbours.
fn bends(pts: &[Vec3], kept: &[usize], min_gap: f32) -> Vec<Vec3> {
    let mut corners: Vec<Vec3> = kept.iter().map(|&i| pts[i]).collect();
    loop {
        let mut weakest: Option<(usize, f32)> = None;
        for i in 1..corners.len().saturating_sub(1) {
            let (a, b, c) = (corners[i - 1], corners[i], corners[i + 1]);
            let (u, w) = ((b - a).normalize_or_zero(), (c - b).normalize_or_zero());
            let turn = u.dot(w).clamp(-1.0, 1.0).acos().to_degrees();
            let short = b.distance(a).min(b.distance(c)) < min_gap;
            let strength = if short { -1.0 } else { turn };
            if strength < MIN_BEND_DEGREES && weakest.is_none_or(|(_, s)| strength < s) {
                weakest = Some((i, strength));
            }
        }
        match weakest {
            Some((i, _)) => {
                corners.remove(i);
            }
            None => break,
        }
    }
    corners[1..corners.len().saturating_sub(1)].to_vec()
}

/// The skeleton of `mesh` cut into `parts` by `junctions` (its frame), with the shape
/// radius `shape_radius` (for the parts' centres), rooted at `root_part` or the central one.
pub fn build_skeleton(
    mesh: &TriMesh,
    junctions: &[Junction],
    parts: &PartGraph,
    shape_radius: &[f32],
    root_part: Option<u32>,
) -> Skeleton {
    let n = mesh.vertex_count();
    let areas = vertex_areas(mesh);
    let mut area = vec![0.0f64; parts.count];
    let mut centre_sum = vec![[0.0f64; 3]; parts.count];
    for (v, &av) in areas.iter().enumerate() {
        let p = parts.part_per_vertex[v] as usize;
        let a = f64::from(av.max(1e-12));
        area[p] += a;
        let r = mesh.position(v) - mesh.normal(v) * shape_radius.get(v).copied().unwrap_or(0.0);
        for k in 0..3 {
            centre_sum[p][k] += a * f64::from(r[k]);
        }
    }
    let centre: Vec<Vec3> = (0..parts.count)
        .map(|p| {
            let s = centre_sum[p];
            let a = area[p].max(1e-300);
            Vec3::new((s[0] / a) as f32, (s[1] / a) as f32, (s[2] / a) as f32)
        })
        .collect();
    let edges: Vec<(u32, u32, usize)> = parts
        .junction_parts
        .iter()
        .enumerate()
        .filter(|(_, jp)| jp[0] != jp[1])
        .map(|(k, jp)| (jp[0], jp[1], k))
        .collect();
    // Part-graph components.
    let mut comp = vec![u32::MAX; parts.count];
    let mut comps: Vec<Vec<u32>> = Vec::new();
    for s in 0..parts.count as u32 {
        if comp[s as usize] != u32::MAX {
            continue;
        }
        let c = comps.len() as u32;
        let mut members = vec![s];
        comp[s as usize] = c;
        let mut i = 0;
        while i < members.len() {
            let x = members[i];
            i += 1;
            for &(a, b, _) in &edges {
                let y = if a == x {
                    b
                } else if b == x {
                    a
                } else {
                    continue;
                };
                if comp[y as usize] == u32::MAX {
                    comp[y as usize] = c;
                    members.push(y);
                }
            }
        }
        comps.push(members);
    }
    let comp_area: Vec<f64> = comps.iter().map(|m| m.iter().map(|&p| area[p as usize]).sum()).collect();
    let root = match root_part {
        Some(r) => r,
        None => {
            let main = (0..comps.len()).max_by(|&a, &b| comp_area[a].total_cmp(&comp_area[b])).unwrap_or(0);
            central_part(&comps[main], &edges, &area)
        }
    };
    let mut sk = Skeleton {
        joints: vec![centre[root as usize]],
        parent: vec![-1],
        names: vec!["root".into()],
        part_of_joint: vec![root],
        bones: Vec::new(),
        bone_of_joint: Vec::new(),
        root_part: root,
        chains: vec![Vec::new(); parts.count],
        joint_of_junction: vec![-1; junctions.len()],
        part_centres: centre.clone(),
        contacts: 0,
        cycle_junctions: 0,
    };
    let mut entry: Vec<Option<Entry>> = (0..parts.count).map(|_| None).collect();
    let mut order: Vec<u32> = Vec::new();
    let mut reached = vec![false; parts.count];
    let mut used_junction = vec![false; junctions.len()];
    // Breadth first from a part over the junction edges.
    let mut grow = |start: u32,
                    sk: &mut Skeleton,
                    entry: &mut Vec<Option<Entry>>,
                    reached: &mut Vec<bool>,
                    order: &mut Vec<u32>| {
        reached[start as usize] = true;
        let mut queue = std::collections::VecDeque::from([start]);
        while let Some(x) = queue.pop_front() {
            order.push(x);
            let mut out: Vec<(u32, usize)> = edges
                .iter()
                .filter_map(|&(a, b, k)| {
                    if a == x {
                        Some((b, k))
                    } else if b == x {
                        Some((a, k))
                    } else {
                        None
                    }
                })
                .collect();
            out.sort_by_key(|&(_, k)| k);
            for (y, k) in out {
                if reached[y as usize] {
                    continue;
                }
                reached[y as usize] = true;
                used_junction[k] = true;
                let j = &junctions[k];
                sk.joints.push(j.center);
                sk.parent.push(-1);
                sk.names.push(format!("joint_{k:02}"));
                sk.part_of_joint.push(y);
                sk.joint_of_junction[k] = sk.joints.len() as i32 - 1;
                // The walk along the part starts at the cut on its side (the limb side when
                // the part is the junction's limb, the body side's otherwise).
                let sources = if parts.junction_parts[k][1] == y {
                    parts.cut_vertices[k].clone()
                } else {
                    (0..n as u32)
                        .filter(|&v| {
                            parts.part_per_vertex[v as usize] == y
                                && mesh.position(v as usize).distance(j.center) <= 2.0 * j.radius
                        })
                        .collect()
                };
                entry[y as usize] =
                    Some(Entry { joint: sk.joints.len() as u32 - 1, sources, radius: j.radius, parent_part: x });
                queue.push_back(y);
            }
        }
    };
    grow(root, &mut sk, &mut entry, &mut reached, &mut order);
    // Components no junction links to the rest: attached where they come closest.
    loop {
        let rest: Vec<u32> = (0..parts.count as u32).filter(|&p| !reached[p as usize]).collect();
        if rest.is_empty() {
            break;
        }
        use kiddo::{ImmutableKdTree, SquaredEuclidean};
        let inside: Vec<u32> = (0..n as u32).filter(|&v| reached[parts.part_per_vertex[v as usize] as usize]).collect();
        let pts: Vec<[f32; 3]> = inside.iter().map(|&v| mesh.vertices()[v as usize]).collect();
        let tree: Option<ImmutableKdTree<f32, 3>> = ImmutableKdTree::new_from_slice(&pts).ok();
        // The largest component left.
        let c = rest
            .iter()
            .map(|&p| comp[p as usize])
            .max_by(|&a, &b| comp_area[a as usize].total_cmp(&comp_area[b as usize]))
            .unwrap_or(0);
        let outside: Vec<u32> =
            (0..n as u32).filter(|&v| comp[parts.part_per_vertex[v as usize] as usize] == c).collect();
        let step = outside.len().div_ceil(4096).max(1);
        let mut best = (f32::INFINITY, outside[0], inside.first().copied().unwrap_or(0));
        for &v in outside.iter().step_by(step) {
            if pts.is_empty() {
                break;
            }
            let Some(tree) = &tree else { break };
            let nn = tree.query(&mesh.vertices()[v as usize]).nearest_one::<SquaredEuclidean<f32>>().execute();
            if nn.distance < best.0 {
                best = (nn.distance, v, inside[nn.item as usize]);
            }
        }
        let (_, u, w) = best;
        let start = parts.part_per_vertex[u as usize];
        let parent_part = parts.part_per_vertex[w as usize];
        sk.joints.push(0.5 * (mesh.position(u as usize) + mesh.position(w as usize)));
        sk.parent.push(-1);
        sk.names.push(format!("contact_{start:02}"));
        sk.part_of_joint.push(start);
        sk.contacts += 1;
        // The piece's length scale: its median shape radius (one vertex's can be tiny).
        let radii: Vec<f32> = outside
            .iter()
            .filter_map(|&v| shape_radius.get(v as usize).copied())
            .filter(|r| r.is_finite() && *r > 0.0)
            .collect();
        let radius = if radii.is_empty() { 0.05 * mesh.bbox_diagonal() } else { quantile(&radii, 0.5) };
        entry[start as usize] =
            Some(Entry { joint: sk.joints.len() as u32 - 1, sources: vec![u], radius, parent_part });
        grow(start, &mut sk, &mut entry, &mut reached, &mut order);
    }
    sk.cycle_junctions = edges.iter().filter(|e| !used_junction[e.2]).count();
    // Children parts of every part.
    let mut child_parts: Vec<Vec<u32>> = vec![Vec::new(); parts.count];
    for &p in &order {
        if let Some(e) = &entry[p as usize] {
            child_parts[e.parent_part as usize].push(p);
        }
    }
    // Axes, parents of entry joints, bends and tips, in breadth-first order.
    let mut member = vec![false; n];
    for &p in &order {
        let pi = p as usize;
        let Some(e) = &entry[pi] else {
            // The root part: a chain of joints along its axis where its children attach at
            // several levels (hips, spine, chest), else one joint; a rig with no junction
            // gets a tip along its axis.
            sk.chains[pi] = vec![0];
            let attachments: Vec<Attachment> = child_parts[pi]
                .iter()
                .filter_map(|&c| entry[c as usize].as_ref().map(|ce| (c, ce)))
                .map(|(c, ce)| Attachment {
                    at: sk.joints[ce.joint as usize],
                    radius: ce.radius,
                    area: subtree_area(&child_parts, &area, c),
                })
                .collect();
            for (m, &pv) in member.iter_mut().zip(&parts.part_per_vertex) {
                *m = pv == p;
            }
            if let Some(torso) = torso_chain(mesh, &member, &areas, &attachments) {
                sk.joints[0] = torso.chain[0];
                let spine = torso.chain.iter().enumerate().skip(1).map(|(m, &q)| (q, format!("spine_{m:02}")));
                let head = [(torso.neck, "neck"), (torso.head_tip, "neck_tip")];
                let head = head.into_iter().filter_map(|(q, name)| q.map(|q| (q, name.to_string())));
                for (q, name) in spine.chain(head) {
                    let up = *sk.chains[pi].last().unwrap_or(&0);
                    sk.joints.push(q);
                    sk.parent.push(up as i32);
                    sk.names.push(name);
                    sk.part_of_joint.push(p);
                    sk.chains[pi].push(sk.joints.len() as u32 - 1);
                }
            }
            if child_parts[pi].is_empty() {
                let tip = principal_tip(mesh, &parts.part_per_vertex, p, centre[pi]);
                sk.joints.push(tip);
                sk.parent.push(0);
                sk.names.push("root_tip".into());
                sk.part_of_joint.push(p);
                sk.chains[pi].push(sk.joints.len() as u32 - 1);
            }
            continue;
        };
        // The entry joint's parent: the head of the segment of the parent's axis nearest it.
        let pc = &sk.chains[e.parent_part as usize];
        let at = sk.joints[e.joint as usize];
        let head = if pc.len() < 2 {
            pc.first().copied().unwrap_or(0)
        } else if e.parent_part == sk.root_part {
            // On the torso's chain: the nearest joint (a shoulder hangs from the chest).
            pc.iter()
                .copied()
                .min_by(|&a, &b| sk.joints[a as usize].distance(at).total_cmp(&sk.joints[b as usize].distance(at)))
                .unwrap_or(0)
        } else {
            let seg = (0..pc.len() - 1)
                .min_by(|&a, &b| {
                    let da = point_segment_distance(at, sk.joints[pc[a] as usize], sk.joints[pc[a + 1] as usize]);
                    let db = point_segment_distance(at, sk.joints[pc[b] as usize], sk.joints[pc[b + 1] as usize]);
                    da.total_cmp(&db)
                })
                .unwrap_or(0);
            pc[seg]
        };
        sk.parent[e.joint as usize] = head as i32;
        let children = &child_parts[pi];
        if children.len() >= 2 {
            sk.chains[pi] = vec![e.joint];
            continue;
        }
        for (m, &pv) in member.iter_mut().zip(&parts.part_per_vertex) {
            *m = pv == p;
        }
        let width = BAND_WIDTH * e.radius;
        let mut bands = axis_bands(mesh, &member, &e.sources, width, &areas);
        let start = sk.joints[e.joint as usize];
        let (end, end_joint) = match children.first() {
            Some(&c) => {
                let ce = entry[c as usize].as_ref().map_or(0, |x| x.joint);
                let end = sk.joints[ce as usize];
                // Bands up to the child's cut: nearer the start than the child's joint is.
                let reach = start.distance(end);
                bands.retain(|b| b.1.distance(start) < reach && b.1.distance(end) > 0.5 * width);
                (end, Some(ce))
            }
            None => match bands.pop() {
                Some(last) => (last.1, None),
                None => (start + Vec3::Z * e.radius, None),
            },
        };
        let mut pts = vec![start];
        pts.extend(bands.iter().map(|b| b.1));
        pts.push(end);
        let pts = smoothed(&pts, AXIS_SMOOTHING);
        let kept = simplify(&pts, BEND_TOLERANCE * e.radius);
        let mut inner = bends(&pts, &kept, BEND_GAP * e.radius);
        // A leaf part's last joint is where its terminal segment (a hand, a foot, a head)
        // begins, [`TIP_SHARE`] of the part's length or [`TIP_INSET`] radii from its end:
        // the bends found within that segment (a coarse hand's or foot's wobble) are no
        // joints of an artist's, who stops at the wrist or the ankle.
        let leaf_end = match end_joint {
            Some(_) => None,
            None => Some(if end.distance(start) > 0.0 { end } else { end + Vec3::Z * e.radius }),
        };
        let tip_back = leaf_end.map_or(0.0, |end| (TIP_INSET * e.radius).max(TIP_SHARE * end.distance(start)));
        if let Some(end) = leaf_end {
            inner.retain(|b| b.distance(end) > tip_back + BEND_GAP * e.radius);
        }
        let stem = sk.names[e.joint as usize].clone();
        let mut chain = vec![e.joint];
        for (m, b) in inner.into_iter().enumerate() {
            sk.joints.push(b);
            sk.parent.push(*chain.last().unwrap_or(&e.joint) as i32);
            sk.names.push(format!("{stem}_bend{}", m + 1));
            sk.part_of_joint.push(p);
            chain.push(sk.joints.len() as u32 - 1);
        }
        match end_joint {
            Some(ce) => chain.push(ce),
            None => {
                let end = leaf_end.unwrap_or(start + Vec3::Z * e.radius);
                // The tip joint: where the terminal segment begins (where an artist's last
                // joint is, not the surface's extremity), on the last segment, at most
                // halfway back to the joint before it.
                let prev = sk.joints[*chain.last().unwrap_or(&e.joint) as usize];
                let back = tip_back.min(0.5 * end.distance(prev));
                let end = end + (prev - end).normalize_or_zero() * back;
                sk.joints.push(end);
                sk.parent.push(*chain.last().unwrap_or(&e.joint) as i32);
                sk.names.push(format!("{stem}_tip"));
                sk.part_of_joint.push(p);
                chain.push(sk.joints.len() as u32 - 1);
            }
        }
        sk.chains[pi] = chain;
    }
    // The child part's entry joint (a one-child part's chain end) hangs from the chain's
    // previous joint: fix those set before the chain was known.
    for &p in &order {
        let chain = &sk.chains[p as usize];
        if chain.len() >= 2
            && let Some(&last) = chain.last()
            && sk.part_of_joint[last as usize] != p
        {
            sk.parent[last as usize] = chain[chain.len() - 2] as i32;
        }
    }
    build_bones(&mut sk);
    sk
}

/// `pts` with every inner point averaged with its neighbours (¼, ½, ¼) `passes` times; the
/// ends stay. A coarse mesh's band centroids zig-zag across the axis; a bend spans several
/// bands and stays.
fn smoothed(pts: &[Vec3], passes: usize) -> Vec<Vec3> {
    let mut cur = pts.to_vec();
    for _ in 0..passes {
        let prev = cur.clone();
        for i in 1..cur.len().saturating_sub(1) {
            cur[i] = 0.25 * prev[i - 1] + 0.5 * prev[i] + 0.25 * prev[i + 1];
        }
    }
    cur
}

/// The area of part `p` and of every part below it.
fn subtree_area(child_parts: &[Vec<u32>], area: &[f64], p: u32) -> f64 {
    let mut stack = vec![p];
    let mut total = 0.0;
    while let Some(x) = stack.pop() {
        total += area[x as usize];
        stack.extend(&child_parts[x as usize]);
    }
    total
}

/// A point along the principal axis of part `p`'s vertices from `centre`, at their extent.
fn principal_tip(mesh: &TriMesh, part_per_vertex: &[u32], p: u32, centre: Vec3) -> Vec3 {
    let pts: Vec<Vec3> =
        (0..mesh.vertex_count()).filter(|&v| part_per_vertex[v] == p).map(|v| mesh.position(v)).collect();
    let mean = pts.iter().copied().sum::<Vec3>() / pts.len().max(1) as f32;
    let mut cov = glam::Mat3::ZERO;
    for &q in &pts {
        let d = q - mean;
        cov += glam::Mat3::from_cols(d * d.x, d * d.y, d * d.z);
    }
    // Power iteration for the main axis.
    let mut axis = Vec3::Z;
    for _ in 0..32 {
        let next = cov * axis;
        if next.length_squared() <= 0.0 {
            break;
        }
        axis = next.normalize();
    }
    if axis.z < 0.0 {
        axis = -axis;
    }
    let extent = pts.iter().map(|q| (*q - centre).dot(axis)).fold(0.0f32, f32::max);
    let extent = if extent > 0.0 { extent } else { 0.1 * mesh.bbox_diagonal().max(f32::MIN_POSITIVE) };
    centre + axis * extent
}

/// One bone per joint with children: to the next joint of its part's axis, or to the child
/// with the most joints below it.
fn build_bones(sk: &mut Skeleton) {
    let j = sk.joints.len();
    let mut children: Vec<Vec<u32>> = vec![Vec::new(); j];
    for (c, &p) in sk.parent.iter().enumerate() {
        if p >= 0 {
            children[p as usize].push(c as u32);
        }
    }
    // Joints below each joint (children come after their parents except entry joints fixed
    // late: count by walking up).
    let mut below = vec![0usize; j];
    for c in 0..j {
        let mut x = sk.parent[c];
        while x >= 0 {
            below[x as usize] += 1;
            x = sk.parent[x as usize];
        }
    }
    let mut next_in_chain = vec![u32::MAX; j];
    for chain in &sk.chains {
        for w in chain.windows(2) {
            next_in_chain[w[0] as usize] = w[1];
        }
    }
    sk.bone_of_joint = vec![-1; j];
    for h in 0..j {
        if children[h].is_empty() {
            continue;
        }
        let tail = if next_in_chain[h] != u32::MAX && children[h].contains(&next_in_chain[h]) {
            next_in_chain[h]
        } else {
            *children[h]
                .iter()
                .max_by(|&&a, &&b| below[a as usize].cmp(&below[b as usize]).then(b.cmp(&a)))
                .unwrap_or(&children[h][0])
        };
        sk.bone_of_joint[h] = sk.bones.len() as i32;
        sk.bones.push(Bone { head: h as u32, tail, parent: -1, name: sk.names[h].clone() });
    }
    for b in 0..sk.bones.len() {
        let head = sk.bones[b].head as usize;
        let p = sk.parent[head];
        sk.bones[b].parent = if p >= 0 { sk.bone_of_joint[p as usize] } else { -1 };
    }
}
