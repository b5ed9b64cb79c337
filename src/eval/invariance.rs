//! Remesh, rescale and perturbation invariance: the junctions of copies of a mesh that
//! stand for the same shape ([`Variant`]) scored against those of the original.
//!
//! For one mesh: the original is analysed, then each variant; the variant's loops (brought
//! back to the original's unit) are scored against the original's loops taken as a
//! segmentation's cuts ([`loop_agreement`]: EVALUATION.md's matching, each original loop a
//! cut of radius perimeter / 2π, samples every 0.5 % of the original's diagonal). The
//! matching is in 3D, as the PSB scoring's is: a subdivided copy has the very surface of the
//! original and a decimated one lies within [`super::variants::DECIMATION_MAX_ERROR`] of it,
//! far inside a limb radius, so no transfer onto the original surface is needed.
//!
//! Per category and overall, the counts are summed as in the PSB table ([`Table`]): F1 of
//! `#Matched / #Original loops` and `#Matched / #Variant loops`. Beside it, how many models
//! got another junction count.

use super::agreement::loop_agreement;
use super::score::{ModelScore, SegmentationScore};
use super::table::{CategoryRow, Table};
use super::variants::Variant;
use crate::TriMesh;
use crate::analysis::{AnalyzeParams, analyze};
use crate::error::Result;
use crate::progress::Monitor;
use serde::Serialize;
use std::fmt;
use std::time::Instant;

/// The loops of one analysis (closed polylines, in the analysed mesh's unit).
pub type Loops = Vec<Vec<[f32; 3]>>;

/// The loops of a mesh's analysis.
///
/// # Errors
/// Those of [`analyze`] and [`TriMesh::new`].
pub fn junction_loops(
    vertices: Vec<[f32; 3]>,
    triangles: Vec<[u32; 3]>,
    params: &AnalyzeParams,
    monitor: &dyn Monitor,
) -> Result<Loops> {
    let mesh = TriMesh::new(vertices, triangles)?;
    let a = analyze(&mesh, params, monitor)?;
    Ok(a.extraction.junctions.into_iter().map(|j| j.loop_points).collect())
}

/// One variant of one model, scored against the original.
#[derive(Debug, Clone, Serialize)]
pub struct VariantScore {
    /// The variant's name ([`Variant`]'s `Display`).
    pub variant: String,
    /// Its faces.
    pub faces: usize,
    /// Its loops scored against the original's: `matched`, `cuts` (the original's loops),
    /// `loops` (its own).
    pub score: SegmentationScore,
    /// Seconds of its analysis.
    pub seconds: f64,
}

/// The invariance of one model.
#[derive(Debug, Clone, Serialize)]
pub struct ModelInvariance {
    /// The model id.
    pub id: u32,
    /// Its category.
    pub category: String,
    /// Faces of the original.
    pub faces: usize,
    /// Junctions of the original.
    pub loops: usize,
    /// Seconds of the original's analysis.
    pub seconds: f64,
    /// One score per variant, in the order asked.
    pub variants: Vec<VariantScore>,
}

/// Analyses a mesh and each of its variants and scores every variant's loops against the
/// original's.
///
/// # Errors
/// Those of [`Variant::apply`] and [`junction_loops`].
///
/// # Examples
/// ```
/// use junctura::analysis::AnalyzeParams;
/// use junctura::eval::{model_invariance, Variant};
/// // A power-of-two unit is exact: the very same junctions.
/// let (v, t) = junctura::shapes::Figure::humanoid(0.3, 0.0).mesh(0.06);
/// let m = model_invariance(1, "Figure", &v, &t, &[Variant::Scaled(0.25)], &AnalyzeParams::new(),
///     &junctura::progress::Silent).unwrap();
/// assert_eq!(m.variants[0].score.matched, m.loops);
/// ```
pub fn model_invariance(
    id: u32,
    category: &str,
    vertices: &[[f32; 3]],
    triangles: &[[u32; 3]],
    variants: &[Variant],
    params: &AnalyzeParams,
    monitor: &dyn Monitor,
) -> Result<ModelInvariance> {
    let diagonal = f64::from(TriMesh::new(vertices.to_vec(), triangles.to_vec())?.bbox_diagonal());
    let t0 = Instant::now();
    let original = junction_loops(vertices.to_vec(), triangles.to_vec(), params, monitor)?;
    let seconds = t0.elapsed().as_secs_f64();
    let mut scores = Vec::with_capacity(variants.len());
    for variant in variants {
        let ((v, t), scale) = variant.apply(vertices, triangles)?;
        let faces = t.len();
        let t0 = Instant::now();
        let loops = junction_loops(v, t, params, monitor)?;
        let seconds = t0.elapsed().as_secs_f64();
        let back: Loops = loops.into_iter().map(|l| l.into_iter().map(|p| p.map(|c| c / scale)).collect()).collect();
        scores.push(VariantScore {
            variant: variant.to_string(),
            faces,
            score: loop_agreement(&back, &original, diagonal),
            seconds,
        });
    }
    Ok(ModelInvariance {
        id,
        category: category.to_owned(),
        faces: triangles.len(),
        loops: original.len(),
        seconds,
        variants: scores,
    })
}

/// The invariance table: per category (and overall), per variant, the pooled score of the
/// variants' loops against the originals' and the models whose junction count changed.
#[derive(Debug, Clone)]
pub struct InvarianceTable {
    /// The variants' names, in column order.
    pub variants: Vec<String>,
    /// One PSB-style table per variant (the original's loops as cuts).
    pub tables: Vec<Table>,
    /// `(category, per variant: models whose junction count changed, sum of |Δ count|)`,
    /// the categories in the tables' order, then `"all"`.
    pub count_changes: Vec<(String, Vec<(usize, usize)>)>,
}

impl InvarianceTable {
    /// Pools model results by category, in `category_order`.
    pub fn new<S: AsRef<str>>(models: &[ModelInvariance], category_order: &[S]) -> Self {
        let variants: Vec<String> =
            models.first().map(|m| m.variants.iter().map(|v| v.variant.clone()).collect()).unwrap_or_default();
        let tables: Vec<Table> = (0..variants.len())
            .map(|k| {
                let scores: Vec<ModelScore> = models
                    .iter()
                    .map(|m| ModelScore::mean_of(m.id, &m.category, &[m.variants[k].score], m.variants[k].seconds))
                    .collect();
                Table::from_models(&scores, category_order)
            })
            .collect();
        let changes = |ms: &mut dyn Iterator<Item = &ModelInvariance>| -> Vec<(usize, usize)> {
            let mut out = vec![(0, 0); variants.len()];
            for m in ms {
                for (o, v) in out.iter_mut().zip(&m.variants) {
                    let d = v.score.loops.abs_diff(m.loops);
                    *o = (o.0 + usize::from(d > 0), o.1 + d);
                }
            }
            out
        };
        let mut count_changes: Vec<(String, Vec<(usize, usize)>)> = tables
            .first()
            .map(|t| t.categories.iter().map(|(c, _)| c.clone()).collect::<Vec<_>>())
            .unwrap_or_default()
            .into_iter()
            .map(|c| {
                let row = changes(&mut models.iter().filter(|m| m.category == c));
                (c, row)
            })
            .collect();
        count_changes.push((super::table::ALL_KEY.to_owned(), changes(&mut models.iter())));
        InvarianceTable { variants, tables, count_changes }
    }

    /// The pooled row of a variant (by column) and category (`"all"` for the overall row).
    pub fn row(&self, variant: usize, category: &str) -> Option<&CategoryRow> {
        self.tables.get(variant)?.row(category)
    }

    /// The JSON form: per variant, per category, the row and the count changes.
    pub fn to_json(&self) -> serde_json::Value {
        let mut out = serde_json::Map::new();
        for (k, name) in self.variants.iter().enumerate() {
            let mut cats = serde_json::Map::new();
            for (c, changes) in &self.count_changes {
                if let Some(r) = self.row(k, c) {
                    let (changed, delta) = changes[k];
                    let mut v = serde_json::to_value(r).unwrap_or_default();
                    v["count_changed_models"] = changed.into();
                    v["count_change_sum"] = delta.into();
                    cats.insert(c.clone(), v);
                }
            }
            out.insert(name.clone(), cats.into());
        }
        out.into()
    }
}

impl fmt::Display for InvarianceTable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let width = self.count_changes.iter().map(|(c, _)| c.len()).chain([9]).max().unwrap_or(9);
        let col = self.variants.iter().map(String::len).chain([11]).max().unwrap_or(11);
        let header = |f: &mut fmt::Formatter<'_>, first: &str| -> fmt::Result {
            write!(f, "{first:<width$} {:>6} {:>6}", "models", "loops")?;
            for v in &self.variants {
                write!(f, " {v:>col$}")?;
            }
            writeln!(f)
        };
        writeln!(f, "F1 % of each variant's loops against the original's (the original's as cuts):")?;
        header(f, "category")?;
        for (c, _) in &self.count_changes {
            let Some(base) = self.row(0, c) else { continue };
            write!(f, "{c:<width$} {:>6} {:>6.0}", base.models, base.cuts)?;
            for k in 0..self.variants.len() {
                let r = self.row(k, c).map_or(f64::NAN, |r| 100.0 * r.f1);
                write!(f, " {r:>col$.1}")?;
            }
            writeln!(f)?;
        }
        writeln!(f)?;
        writeln!(f, "Models whose junction count changed (sum of |change|):")?;
        header(f, "category")?;
        for (c, changes) in &self.count_changes {
            let Some(base) = self.row(0, c) else { continue };
            write!(f, "{c:<width$} {:>6} {:>6.0}", base.models, base.cuts)?;
            for &(n, d) in changes {
                let cell = format!("{n} ({d})");
                write!(f, " {cell:>col$}")?;
            }
            writeln!(f)?;
        }
        Ok(())
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, reason = "test code: a failed unwrap is a failed test")]
mod tests {
    use super::*;
    use crate::progress::Silent;
    use crate::shapes::Figure;

    fn figure() -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
        Figure::humanoid(0.3, 0.0).mesh(0.05)
    }

    /// The figure rescaled (by a power of two: exact) has its own junctions exactly, F1 1;
    /// a figure in another pose scored against it does not.
    #[test]
    fn a_rescaled_figure_agrees_with_itself_and_another_pose_does_not() {
        let (v, t) = figure();
        let params = AnalyzeParams::new();
        let m = model_invariance(1, "Figure", &v, &t, &[Variant::Scaled(1024.0)], &params, &Silent).unwrap();
        assert!(m.loops >= 4, "{} junctions", m.loops);
        let s = m.variants[0].score;
        assert_eq!((s.matched, s.cuts, s.loops), (m.loops, m.loops, m.loops));
        // Against another shape: the figure's loops scored against those of a figure with
        // raised arms and bent elbows, and against the original's loops shifted by a limb.
        let original = junction_loops(v.clone(), t.clone(), &params, &Silent).unwrap();
        let (ov, ot) = Figure::humanoid(1.2, 1.0).mesh(0.05);
        let other = junction_loops(ov, ot, &params, &Silent).unwrap();
        let diag = f64::from(TriMesh::new(v, t).unwrap().bbox_diagonal());
        let s = loop_agreement(&other, &original, diag);
        assert!(s.matched < original.len().max(other.len()), "{s:?}");
        let shifted: Loops = original.iter().map(|l| l.iter().map(|p| [p[0] + 0.5, p[1], p[2]]).collect()).collect();
        let s = loop_agreement(&shifted, &original, diag);
        assert!(s.matched < original.len(), "{s:?}");
    }

    #[test]
    fn the_table_pools_by_category_and_counts_changes() {
        let score = |matched, cuts, loops| SegmentationScore::from_counts(matched, cuts, loops);
        let model = |id, category: &str, loops, a: SegmentationScore, b: SegmentationScore| ModelInvariance {
            id,
            category: category.into(),
            faces: 100,
            loops,
            seconds: 0.0,
            variants: vec![
                VariantScore { variant: "subdivided".into(), faces: 400, score: a, seconds: 0.0 },
                VariantScore { variant: "perturbed".into(), faces: 100, score: b, seconds: 0.0 },
            ],
        };
        let models = [
            model(1, "Ant", 4, score(4, 4, 4), score(4, 4, 4)),
            model(2, "Ant", 2, score(1, 2, 3), score(2, 2, 2)),
            model(3, "Vase", 3, score(0, 3, 0), score(3, 3, 4)),
        ];
        let t = InvarianceTable::new(&models, &["Vase", "Ant"]);
        assert_eq!(t.variants, ["subdivided", "perturbed"]);
        let ant = t.row(0, "Ant").unwrap();
        // 5 of 6 original loops found, 5 of 7 variant loops matched.
        assert!((ant.rate - 5.0 / 6.0).abs() < 1e-12 && (ant.precision - 5.0 / 7.0).abs() < 1e-12);
        assert_eq!(t.row(0, "Vase").unwrap().f1, 0.0);
        assert_eq!(t.row(1, "Ant").unwrap().f1, 1.0);
        assert_eq!(t.count_changes[0], ("Vase".to_string(), vec![(1, 3), (1, 1)]));
        assert_eq!(t.count_changes[2], ("all".to_string(), vec![(2, 4), (1, 1)]));
        let text = t.to_string();
        assert!(text.contains("subdivided") && text.contains("1 (3)"), "{text}");
        assert_eq!(t.to_json()["perturbed"]["all"]["count_changed_models"], 1);
    }
}
