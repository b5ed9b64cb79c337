//! The cut classifier as a value: gradient-boosted regression trees over
//! [`super::improved::cut_features`], either the compiled one ([`CutModel::compiled`], the
//! constants of `cut_model.rs`) or another fit of the same layout (a cross-validation fold's,
//! `scripts/fit_cut_model.py --json`), read from its JSON text by the caller.
//!
//! JSON form: `{"base": f, "nodes": [[feature, threshold, left, right, value], ...],
//! "roots": [i, ...]}`, the node layout of `cut_model.rs` (a feature of −1 marks a leaf;
//! elsewhere a sample goes left when its feature is at most the threshold; leaf values
//! include the learning rate).

use super::improved::FEATURES;
use crate::error::{JuncturaError, Result};
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use std::fmt;

/// One tree node: (feature, threshold, left, right, leaf value).
pub type Node = (i8, f32, u16, u16, f32);

/// A tree ensemble predicting the fraction of people who cut at a candidate.
#[derive(Clone, PartialEq, Serialize, Deserialize)]
pub struct CutModel {
    base: f32,
    nodes: Cow<'static, [Node]>,
    roots: Cow<'static, [u16]>,
}

static COMPILED: CutModel = CutModel {
    base: super::cut_model::BASE,
    nodes: Cow::Borrowed(super::cut_model::NODES),
    roots: Cow::Borrowed(super::cut_model::ROOTS),
};

impl fmt::Debug for CutModel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let which = if self == &COMPILED { "compiled" } else { "loaded" };
        write!(f, "CutModel({which}, {} trees, {} nodes)", self.roots.len(), self.nodes.len())
    }
}

impl CutModel {
    /// The classifier compiled into the crate (`src/junction/cut_model.rs`), the default.
    pub fn compiled() -> &'static CutModel {
        &COMPILED
    }

    /// A model from its parts, checked: every feature is −1 or below [`FEATURES`], every
    /// child comes after its node (so that a walk ends) and is a node, every root is a node,
    /// every number is finite.
    ///
    /// # Errors
    /// [`JuncturaError::InvalidParameter`] naming `cut_model` and the first bad node.
    pub fn new(base: f32, nodes: Vec<Node>, roots: Vec<u16>) -> Result<Self> {
        let bad =
            |what: String| JuncturaError::invalid("cut_model", what, "a tree ensemble in the layout of cut_model.rs");
        let n = nodes.len();
        if n > usize::from(u16::MAX) + 1 {
            return Err(bad(format!("{n} nodes")));
        }
        if !base.is_finite() {
            return Err(bad(format!("base {base}")));
        }
        for (i, &(feature, threshold, left, right, value)) in nodes.iter().enumerate() {
            let ok = if feature < 0 {
                feature == -1 && value.is_finite()
            } else {
                let (l, r) = (usize::from(left), usize::from(right));
                (feature as usize) < FEATURES && threshold.is_finite() && l > i && r > i && l < n && r < n
            };
            if !ok {
                return Err(bad(format!("node {i} ({feature}, {threshold}, {left}, {right}, {value})")));
            }
        }
        if let Some(r) = roots.iter().find(|&&r| usize::from(r) >= n) {
            return Err(bad(format!("root {r} of {n} nodes")));
        }
        Ok(CutModel { base, nodes: Cow::Owned(nodes), roots: Cow::Owned(roots) })
    }

    /// A model from its JSON text (see the module docs), checked as [`CutModel::new`].
    ///
    /// # Errors
    /// [`JuncturaError::InvalidParameter`] naming `cut_model` when the text is not such a
    /// model.
    pub fn from_json(text: &str) -> Result<Self> {
        let m: CutModel = serde_json::from_str(text)
            .map_err(|e| JuncturaError::invalid("cut_model", e, "JSON {\"base\", \"nodes\", \"roots\"}"))?;
        CutModel::new(m.base, m.nodes.into_owned(), m.roots.into_owned())
    }

    /// The JSON text [`CutModel::from_json`] reads back to an equal model.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }

    /// Number of trees.
    pub fn trees(&self) -> usize {
        self.roots.len()
    }

    /// The prediction for one candidate's features: the base plus one leaf value per tree.
    pub fn predict(&self, x: &[f32; FEATURES]) -> f32 {
        self.roots.iter().fold(self.base, |acc, &root| {
            let mut i = usize::from(root);
            loop {
                let (feature, threshold, left, right, value) = self.nodes[i];
                if feature < 0 {
                    break acc + value;
                }
                i = usize::from(if x[feature as usize] <= threshold { left } else { right });
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compiled_model_survives_json() {
        let m = CutModel::compiled();
        let back = CutModel::from_json(&m.to_json()).unwrap();
        assert_eq!(&back, m);
        assert!(back.trees() > 0);
        let x = [0.3; FEATURES];
        assert_eq!(back.predict(&x).to_bits(), m.predict(&x).to_bits());
    }

    #[test]
    fn bad_models_are_refused() {
        // A child before its node would loop forever.
        assert!(CutModel::new(0.0, vec![(0, 0.5, 0, 1, 0.0), (-1, 0.0, 0, 0, 0.1)], vec![0]).is_err());
        // A feature past the end.
        let f = FEATURES as i8;
        assert!(
            CutModel::new(0.0, vec![(f, 0.5, 1, 2, 0.0), (-1, 0.0, 0, 0, 0.1), (-1, 0.0, 0, 0, 0.2)], vec![0]).is_err()
        );
        assert!(CutModel::new(0.0, vec![(-1, 0.0, 0, 0, 0.1)], vec![1]).is_err());
        assert!(CutModel::from_json("{\"base\": 0.1}").is_err());
        let stump =
            CutModel::new(0.5, vec![(4, 0.0, 1, 2, 0.0), (-1, 0.0, 0, 0, -0.25), (-1, 0.0, 0, 0, 0.25)], vec![0])
                .unwrap();
        let mut x = [0.0; FEATURES];
        assert_eq!(stump.predict(&x), 0.25);
        x[4] = 1.0;
        assert_eq!(stump.predict(&x), 0.75);
    }
}
