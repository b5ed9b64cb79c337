//! Artist rigs in RigNet's text format, and how close predicted joints come to them.
//!
//! The format (Xu et al., "RigNet: Neural Rigging for Articulated Characters", SIGGRAPH
//! 2020, doi:10.1145/3386569.3392379; the format of its ModelsResource data) holds one
//! record a line: `joints NAME x y z`, `root NAME`, `hier PARENT CHILD` (a bone) and
//! `skin VERTEX NAME w NAME w ...` (the skin weights of a vertex). [`Rig::parse`] reads it,
//! [`Rig::to_text`] writes it.
//!
//! Scoring follows the data's README (`../shared/rigged/README.md`):
//! - joints closer than 1 % of the bounding-box diagonal are merged first
//!   ([`Rig::merged`]: artists' rigs hold chains of nearly coincident `*_dup_*` joints);
//! - the **attachment joints** are the first joint of every chain that leaves a joint with
//!   two or more children ([`Rig::attachment_joints`]): shoulders, hips, the neck's base,
//!   finger bases, the tail's base; what a junction should find;
//! - a predicted point *finds* an artist joint within 5 % of the diagonal.
//!
//! [`JunctionRigScore`] counts, for the junction centres of one character, the attachment
//! joints found (recall) and the centres near some artist joint (precision).

use crate::error::{JuncturaError, Result};
use glam::Vec3;
use std::collections::HashMap;
use std::path::Path;

/// Artist joints closer than this share of the bounding-box diagonal are one joint.
pub const MERGE_DISTANCE_REL: f32 = 0.01;
/// A predicted point finds an artist joint within this share of the diagonal.
pub const FIND_DISTANCE_REL: f32 = 0.05;

/// A skeleton with names, a hierarchy and (optionally) skin weights.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Rig {
    /// Joint names, unique.
    pub names: Vec<String>,
    /// Joint positions, in the mesh's frame.
    pub joints: Vec<Vec3>,
    /// Parent of every joint (`None` for the root and for joints no bone reaches).
    pub parent: Vec<Option<usize>>,
    /// The root joint.
    pub root: usize,
    /// Per skinned vertex: (vertex, [(joint, weight)]), in file order.
    pub skin: Vec<(u32, Vec<(usize, f32)>)>,
}

/// A skin record as read: (line, vertex, [(joint name, weight)]).
type SkinRecord = (usize, u32, Vec<(String, f32)>);

fn bad(line: usize, what: impl std::fmt::Display) -> JuncturaError {
    JuncturaError::invalid("rig", format!("line {line}: {what}"), "RigNet's joints / root / hier / skin records")
}

impl Rig {
    /// Parses a rig text.
    ///
    /// # Errors
    /// [`JuncturaError::InvalidParameter`] naming the line of a malformed record, an unknown
    /// joint name, a joint with two parents, a missing root or a cycle.
    ///
    /// # Examples
    /// ```
    /// let rig = junctura::eval::Rig::parse(
    ///     "joints hip 0 1 0\njoints knee 0 0.5 0\njoints foot 0 0 0\nroot hip\nhier hip knee\nhier knee foot\n",
    /// ).unwrap();
    /// assert_eq!(rig.parent, vec![None, Some(0), Some(1)]);
    /// assert_eq!(rig.to_text(), "joints hip 0 1 0\njoints knee 0 0.5 0\njoints foot 0 0 0\nroot hip\nhier hip knee\nhier knee foot\n");
    /// ```
    pub fn parse(text: &str) -> Result<Rig> {
        let mut rig = Rig::default();
        let mut index: HashMap<String, usize> = HashMap::new();
        let mut root: Option<(usize, String)> = None;
        let mut bones: Vec<(usize, String, String)> = Vec::new();
        let mut skins: Vec<SkinRecord> = Vec::new();
        for (k, line) in text.lines().enumerate() {
            let line_no = k + 1;
            let w: Vec<&str> = line.split_whitespace().collect();
            match w.first().copied() {
                None => {}
                Some("joints") => {
                    if w.len() != 5 {
                        return Err(bad(line_no, "a joints record needs a name and 3 coordinates"));
                    }
                    let mut p = [0.0f32; 3];
                    for (c, s) in p.iter_mut().zip(&w[2..5]) {
                        *c = s
                            .parse::<f32>()
                            .ok()
                            .filter(|x| x.is_finite())
                            .ok_or_else(|| bad(line_no, "a coordinate"))?;
                    }
                    if index.insert(w[1].to_string(), rig.names.len()).is_some() {
                        return Err(bad(line_no, format!("joint {} named twice", w[1])));
                    }
                    rig.names.push(w[1].to_string());
                    rig.joints.push(Vec3::from(p));
                }
                Some("root") if w.len() == 2 => root = Some((line_no, w[1].to_string())),
                Some("hier") if w.len() == 3 => bones.push((line_no, w[1].to_string(), w[2].to_string())),
                Some("skin") if w.len() >= 2 && w.len().is_multiple_of(2) => {
                    let v = w[1].parse::<u32>().map_err(|_| bad(line_no, "a vertex index"))?;
                    let mut pairs = Vec::new();
                    for c in w[2..].chunks_exact(2) {
                        let x = c[1]
                            .parse::<f32>()
                            .ok()
                            .filter(|x| x.is_finite())
                            .ok_or_else(|| bad(line_no, "a weight"))?;
                        pairs.push((c[0].to_string(), x));
                    }
                    skins.push((line_no, v, pairs));
                }
                Some(other) => return Err(bad(line_no, format!("a malformed {other} record"))),
            }
        }
        let find =
            |line: usize, name: &str| index.get(name).copied().ok_or_else(|| bad(line, format!("no joint {name}")));
        rig.parent = vec![None; rig.names.len()];
        for (line, p, c) in &bones {
            let (p, c) = (find(*line, p)?, find(*line, c)?);
            if rig.parent[c].is_some_and(|q| q != p) || p == c {
                return Err(bad(*line, format!("joint {} has two parents", rig.names[c])));
            }
            rig.parent[c] = Some(p);
        }
        let (line, name) = root.ok_or_else(|| bad(text.lines().count(), "no root record"))?;
        rig.root = find(line, &name)?;
        // Every chain of parents ends (no cycle).
        for start in 0..rig.names.len() {
            let (mut j, mut steps) = (start, 0);
            while let Some(p) = rig.parent[j] {
                j = p;
                steps += 1;
                if steps > rig.names.len() {
                    return Err(bad(0, format!("the bones through {} form a cycle", rig.names[start])));
                }
            }
        }
        for (line, v, pairs) in skins {
            let pairs = pairs.into_iter().map(|(n, x)| Ok((find(line, &n)?, x))).collect::<Result<Vec<_>>>()?;
            rig.skin.push((v, pairs));
        }
        Ok(rig)
    }

    /// Reads a rig file.
    ///
    /// # Errors
    /// [`JuncturaError::Io`] when the file cannot be read, else those of [`Rig::parse`].
    pub fn read(path: &Path) -> Result<Rig> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| JuncturaError::Io { path: path.display().to_string(), reason: e.to_string() })?;
        Rig::parse(&text).map_err(|e| match e {
            JuncturaError::InvalidParameter { value, .. } => {
                JuncturaError::Io { path: path.display().to_string(), reason: value }
            }
            other => other,
        })
    }

    /// The rig as text in the same format: joints, root, bones (parent order), skin.
    pub fn to_text(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        for (n, p) in self.names.iter().zip(&self.joints) {
            let _ = writeln!(s, "joints {n} {} {} {}", p.x, p.y, p.z);
        }
        if let Some(r) = self.names.get(self.root) {
            let _ = writeln!(s, "root {r}");
        }
        for (c, p) in self.parent.iter().enumerate() {
            if let Some(p) = p {
                let _ = writeln!(s, "hier {} {}", self.names[*p], self.names[c]);
            }
        }
        for (v, pairs) in &self.skin {
            let _ = write!(s, "skin {v}");
            for (j, w) in pairs {
                let _ = write!(s, " {} {w:.4}", self.names[*j]);
            }
            s.push('\n');
        }
        s
    }

    /// Children of every joint, ascending.
    pub fn children(&self) -> Vec<Vec<usize>> {
        let mut ch = vec![Vec::new(); self.names.len()];
        for (c, p) in self.parent.iter().enumerate() {
            if let Some(p) = p {
                ch[*p].push(c);
            }
        }
        ch
    }

    /// Depth of every joint below its chain's top (0 for the root).
    fn depths(&self) -> Vec<usize> {
        (0..self.names.len())
            .map(|mut j| {
                let mut d = 0;
                while let Some(p) = self.parent[j] {
                    j = p;
                    d += 1;
                }
                d
            })
            .collect()
    }

    /// The rig with every group of joints closer than `distance` (single linkage) merged
    /// into one at their mean, named after the group's joint nearest the root. A merged
    /// joint's parent is the group of the parent of that joint; bones inside a group vanish.
    /// The skin is dropped.
    pub fn merged(&self, distance: f32) -> Rig {
        let n = self.names.len();
        let mut group: Vec<usize> = (0..n).collect();
        fn find(g: &mut [usize], mut x: usize) -> usize {
            while g[x] != x {
                g[x] = g[g[x]];
                x = g[x];
            }
            x
        }
        for a in 0..n {
            for b in a + 1..n {
                if self.joints[a].distance(self.joints[b]) < distance {
                    let (ra, rb) = (find(&mut group, a), find(&mut group, b));
                    if ra != rb {
                        group[ra.max(rb)] = ra.min(rb);
                    }
                }
            }
        }
        let depth = self.depths();
        // The group's top joint: least depth, then lowest index.
        let mut top: HashMap<usize, usize> = HashMap::new();
        for j in 0..n {
            let g = find(&mut group, j);
            let t = top.entry(g).or_insert(j);
            if (depth[j], j) < (depth[*t], *t) {
                *t = j;
            }
        }
        let mut tops: Vec<usize> = top.values().copied().collect();
        tops.sort_unstable();
        let id: HashMap<usize, usize> = tops.iter().enumerate().map(|(k, &t)| (find(&mut group, t), k)).collect();
        let mut out = Rig {
            names: tops.iter().map(|&t| self.names[t].clone()).collect(),
            joints: vec![Vec3::ZERO; tops.len()],
            parent: vec![None; tops.len()],
            root: 0,
            skin: Vec::new(),
        };
        let mut count = vec![0usize; tops.len()];
        for j in 0..n {
            let k = id[&find(&mut group, j)];
            out.joints[k] += self.joints[j];
            count[k] += 1;
        }
        for (p, c) in out.joints.iter_mut().zip(&count) {
            *p /= *c as f32;
        }
        for (k, &t) in tops.iter().enumerate() {
            out.parent[k] = self.parent[t].map(|p| id[&find(&mut group, p)]);
        }
        out.root = id[&find(&mut group, self.root)];
        out
    }

    /// The attachment joints: every child of a joint with two or more children, ascending.
    pub fn attachment_joints(&self) -> Vec<usize> {
        let mut out: Vec<usize> = self.children().into_iter().filter(|c| c.len() >= 2).flatten().collect();
        out.sort_unstable();
        out
    }
}

/// Junction centres against one artist rig (merged at [`MERGE_DISTANCE_REL`]).
#[derive(Debug, Clone, PartialEq)]
pub struct JunctionRigScore {
    /// Attachment joints of the merged rig.
    pub attachments: usize,
    /// Of those, the ones with a centre within [`FIND_DISTANCE_REL`].
    pub attachments_found: usize,
    /// Junction centres.
    pub centres: usize,
    /// Of those, the ones within [`FIND_DISTANCE_REL`] of some joint of the merged rig.
    pub centres_near_joint: usize,
    /// Per attachment joint, the distance to the nearest centre over the diagonal
    /// (infinite without centres).
    pub attachment_distance: Vec<f32>,
    /// Per attachment joint, its name in the merged rig (the group's joint nearest the root).
    pub attachment_names: Vec<String>,
}

impl JunctionRigScore {
    /// Scores `centres` against `rig` for a character whose bounding-box diagonal is `diagonal`.
    pub fn new(rig: &Rig, centres: &[Vec3], diagonal: f32) -> Self {
        let merged = rig.merged(MERGE_DISTANCE_REL * diagonal);
        let att = merged.attachment_joints();
        let nearest =
            |p: Vec3, set: &mut dyn Iterator<Item = Vec3>| set.map(|q| q.distance(p)).fold(f32::INFINITY, f32::min);
        let attachment_distance: Vec<f32> =
            att.iter().map(|&a| nearest(merged.joints[a], &mut centres.iter().copied()) / diagonal).collect();
        let limit = FIND_DISTANCE_REL;
        let centres_near_joint =
            centres.iter().filter(|&&c| nearest(c, &mut merged.joints.iter().copied()) / diagonal <= limit).count();
        JunctionRigScore {
            attachments: att.len(),
            attachments_found: attachment_distance.iter().filter(|&&d| d <= limit).count(),
            centres: centres.len(),
            centres_near_joint,
            attachment_distance,
            attachment_names: att.iter().map(|&a| merged.names[a].clone()).collect(),
        }
    }

    /// Attachment joints found over attachment joints (1 without any).
    pub fn recall(&self) -> f64 {
        if self.attachments == 0 { 1.0 } else { self.attachments_found as f64 / self.attachments as f64 }
    }

    /// Centres near a joint over centres (1 without any).
    pub fn precision(&self) -> f64 {
        if self.centres == 0 { 1.0 } else { self.centres_near_joint as f64 / self.centres as f64 }
    }
}

/// A predicted skeleton against one artist rig (merged at [`MERGE_DISTANCE_REL`]), as in
/// RigNet's evaluation: Chamfer distances joint to joint (CD-J2J), joint to bone (CD-J2B)
/// and bone to bone (CD-B2B), each the mean nearest distance averaged both ways, over the
/// bounding-box diagonal; joint precision and recall within [`FIND_DISTANCE_REL`].
#[derive(Debug, Clone, PartialEq)]
pub struct SkeletonScore {
    /// CD-J2J over the diagonal.
    pub cd_j2j: f64,
    /// CD-J2B over the diagonal.
    pub cd_j2b: f64,
    /// CD-B2B over the diagonal.
    pub cd_b2b: f64,
    /// Artist joints (merged) and those with a predicted joint within reach.
    pub joints: (usize, usize),
    /// Predicted joints and those with an artist joint within reach.
    pub predicted: (usize, usize),
    /// Artist attachment joints and those with a predicted joint within reach.
    pub attachments: (usize, usize),
    /// Per predicted joint, whether an artist joint is within reach.
    pub predicted_near: Vec<bool>,
}

/// Bones of a rig as segments (parent, child).
fn segments(joints: &[Vec3], parent: &[Option<usize>]) -> Vec<(Vec3, Vec3)> {
    parent.iter().enumerate().filter_map(|(c, p)| p.map(|p| (joints[p], joints[c]))).collect()
}

fn to_segment(p: Vec3, (a, b): (Vec3, Vec3)) -> f32 {
    let ab = b - a;
    let t = if ab.length_squared() > 0.0 { ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
    p.distance(a + ab * t)
}

/// Points every `step` along the segments (both ends included).
fn sampled(segs: &[(Vec3, Vec3)], step: f32) -> Vec<Vec3> {
    let mut out = Vec::new();
    for &(a, b) in segs {
        let k = ((a.distance(b) / step).ceil() as usize).clamp(1, 1000);
        out.extend((0..=k).map(|i| a.lerp(b, i as f32 / k as f32)));
    }
    out
}

fn mean_nearest(from: &[Vec3], dist: impl Fn(Vec3) -> f32) -> f64 {
    if from.is_empty() {
        return f64::INFINITY;
    }
    from.iter().map(|&p| f64::from(dist(p))).sum::<f64>() / from.len() as f64
}

impl SkeletonScore {
    /// Scores predicted `joints` with their `parent`s against `rig`, for a character whose
    /// bounding-box diagonal is `diagonal`.
    pub fn new(rig: &Rig, joints: &[Vec3], parent: &[Option<usize>], diagonal: f32) -> Self {
        let merged = rig.merged(MERGE_DISTANCE_REL * diagonal);
        let d = f64::from(diagonal);
        let nearest = |p: Vec3, set: &[Vec3]| set.iter().map(|q| q.distance(p)).fold(f32::INFINITY, f32::min);
        let near_seg =
            |p: Vec3, set: &[(Vec3, Vec3)]| set.iter().map(|&s| to_segment(p, s)).fold(f32::INFINITY, f32::min);
        let art = &merged.joints;
        let cd_j2j = 0.5 * (mean_nearest(art, |p| nearest(p, joints)) + mean_nearest(joints, |p| nearest(p, art))) / d;
        let (sa, sp) = (segments(art, &merged.parent), segments(joints, parent));
        let cd_j2b = 0.5 * (mean_nearest(art, |p| near_seg(p, &sp)) + mean_nearest(joints, |p| near_seg(p, &sa))) / d;
        let step = 0.005 * diagonal;
        let (ba, bp) = (sampled(&sa, step), sampled(&sp, step));
        let cd_b2b = 0.5 * (mean_nearest(&ba, |p| near_seg(p, &sp)) + mean_nearest(&bp, |p| near_seg(p, &sa))) / d;
        let limit = FIND_DISTANCE_REL * diagonal;
        let found = |set: &[Vec3], against: &[Vec3]| set.iter().filter(|&&p| nearest(p, against) <= limit).count();
        let att: Vec<Vec3> = merged.attachment_joints().into_iter().map(|a| art[a]).collect();
        SkeletonScore {
            cd_j2j,
            cd_j2b,
            cd_b2b,
            joints: (art.len(), found(art, joints)),
            predicted: (joints.len(), found(joints, art)),
            attachments: (att.len(), found(&att, joints)),
            predicted_near: joints.iter().map(|&p| nearest(p, art) <= limit).collect(),
        }
    }
}

/// The characters of a folder laid out like `../shared/rigged`: every `<id>_ori.obj` that
/// has an `<id>_ori_rig.txt` beside it, as (id, mesh path, rig path), by id.
///
/// # Errors
/// [`JuncturaError::Io`] when the folder cannot be listed or holds no such pair.
pub fn rigged_characters(dir: &Path) -> Result<Vec<(String, std::path::PathBuf, std::path::PathBuf)>> {
    let io = |reason: String| JuncturaError::Io { path: dir.display().to_string(), reason };
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(|e| io(e.to_string()))? {
        let path = entry.map_err(|e| io(e.to_string()))?.path();
        let Some(id) = path.file_name().and_then(|n| n.to_str()).and_then(|n| n.strip_suffix("_ori.obj")) else {
            continue;
        };
        let rig = dir.join(format!("{id}_ori_rig.txt"));
        if rig.is_file() {
            out.push((id.to_string(), path.clone(), rig));
        }
    }
    if out.is_empty() {
        return Err(io("no <id>_ori.obj with an <id>_ori_rig.txt beside it".into()));
    }
    out.sort_by(|a, b| a.0.cmp(&b.0));
    Ok(out)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]
mod tests {
    use super::*;

    const STAR: &str = "joints root 0 0 0\njoints root_dup 0.001 0 0\njoints a 1 0 0\njoints b -1 0 0\n\
                        joints c 0 1 0\njoints a2 2 0 0\nroot root\nhier root root_dup\nhier root_dup a\n\
                        hier root_dup b\nhier root c\nhier a a2\nskin 0 a 0.5 b 0.5\n";

    #[test]
    fn duplicates_merge_and_attachments_are_the_children_of_branches() {
        let rig = Rig::parse(STAR).unwrap();
        assert_eq!(rig.skin, vec![(0, vec![(2, 0.5), (3, 0.5)])]);
        let m = rig.merged(0.01);
        assert_eq!(m.names, vec!["root", "a", "b", "c", "a2"]);
        assert_eq!(m.parent, vec![None, Some(0), Some(0), Some(0), Some(1)]);
        assert!((m.joints[0].x - 0.0005).abs() < 1e-7);
        assert_eq!(m.attachment_joints(), vec![1, 2, 3]);
        // Without merging, root has two children (root_dup, c) and root_dup two (a, b).
        assert_eq!(rig.attachment_joints(), vec![1, 2, 3, 4]);
    }

    #[test]
    fn junction_centres_are_scored_by_distance_over_the_diagonal() {
        let rig = Rig::parse(STAR).unwrap();
        // Diagonal 2: the find distance is 0.1.
        let centres = [Vec3::new(1.05, 0.0, 0.0), Vec3::new(0.0, 1.2, 0.0), Vec3::new(2.0, 0.09, 0.0)];
        let s = JunctionRigScore::new(&rig, &centres, 2.0);
        assert_eq!((s.attachments, s.attachments_found), (3, 1));
        assert_eq!((s.centres, s.centres_near_joint), (3, 2));
        assert!((s.attachment_distance[0] - 0.025).abs() < 1e-6);
    }

    #[test]
    fn malformed_rigs_name_the_line() {
        for (text, want) in [
            ("joints a 0 0\nroot a\n", "line 1"),
            ("joints a 0 0 0\nroot b\n", "no joint b"),
            ("joints a 0 0 0\njoints b 0 0 0\nhier a b\nhier b a\nroot a\n", "cycle"),
            ("joints a 0 0 0\njoints b 0 0 0\njoints c 0 0 0\nhier a c\nhier b c\nroot a\n", "two parents"),
            ("joints a 0 0 0\n", "no root"),
            ("joints a 0 0 nan\nroot a\n", "coordinate"),
        ] {
            let e = Rig::parse(text).unwrap_err().to_string();
            assert!(e.contains(want), "{text:?}: {e}");
        }
    }
}
