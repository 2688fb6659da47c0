//! The keyframe graph: keyframes linked by `parent`, forming a linear sequence or a tree of possible
//! futures. Keyframe 0 is the sensed present (the root, fixed to the measurement).
//!
//! Each keyframe has a time slice (0 for the present, parent's + 1 along a branch unless the scenario
//! says otherwise) and a branch; keyframes of the same time slice in different branches may be tied by
//! constancy constraints. A branch's probability weights its keyframes in the expectation of the
//! secondary cost.

use std::collections::HashSet;

use thiserror::Error;

/// Index of a keyframe.
pub type KeyframeId = usize;

/// Errors in a keyframe graph.
#[derive(Debug, Error, PartialEq)]
pub enum GraphError {
    /// Keyframe 0 must be the root.
    #[error("keyframe 0 (\"{0}\") is the sensed present and must have no parent")]
    RootHasParent(String),
    /// Only keyframe 0 may lack a parent.
    #[error("keyframe {index} (\"{name}\") has no parent; only keyframe 0 may be a root")]
    SecondRoot {
        /// Index.
        index: usize,
        /// Name.
        name: String,
    },
    /// A parent index out of range.
    #[error("keyframe \"{name}\" names parent {parent}, but there are only {count} keyframes")]
    UnknownParent {
        /// Name of the child.
        name: String,
        /// Its parent index.
        parent: usize,
        /// Number of keyframes.
        count: usize,
    },
    /// The parent links do not reach keyframe 0.
    #[error("keyframe \"{0}\" is on a cycle of parent links")]
    Cycle(String),
    /// Two keyframes share a name.
    #[error("two keyframes are named \"{0}\"")]
    DuplicateName(String),
    /// Branch probabilities must be in (0, 1].
    #[error("keyframe \"{name}\" has probability {probability}, not in (0, 1]")]
    BadProbability {
        /// Name.
        name: String,
        /// The probability given.
        probability: f64,
    },
    /// A name not in the graph.
    #[error("no keyframe is named \"{0}\"")]
    UnknownName(String),
}

/// One keyframe.
#[derive(Debug, Clone, PartialEq)]
pub struct Keyframe {
    /// Name, e.g. `pick_bottle`.
    pub name: String,
    /// Parent keyframe (`None` only for keyframe 0).
    pub parent: Option<KeyframeId>,
    /// Time slice (0 = present).
    pub time_slice: u32,
    /// Branch label (0 on a linear sequence).
    pub branch: u32,
    /// Probability that this keyframe's future happens, in (0, 1].
    pub probability: f64,
}

/// A validated tree of keyframes rooted at keyframe 0.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyframeGraph {
    keyframes: Vec<Keyframe>,
}

impl KeyframeGraph {
    /// Validates parents (a tree rooted at 0, no cycles), names and probabilities.
    pub fn new(keyframes: Vec<Keyframe>) -> Result<Self, GraphError> {
        let count = keyframes.len();
        let mut names = HashSet::new();
        for (i, k) in keyframes.iter().enumerate() {
            if !names.insert(k.name.as_str()) {
                return Err(GraphError::DuplicateName(k.name.clone()));
            }
            if !(k.probability > 0.0 && k.probability <= 1.0) {
                return Err(GraphError::BadProbability {
                    name: k.name.clone(),
                    probability: k.probability,
                });
            }
            match (i, k.parent) {
                (0, Some(_)) => return Err(GraphError::RootHasParent(k.name.clone())),
                (0, None) => {}
                (_, None) => {
                    return Err(GraphError::SecondRoot {
                        index: i,
                        name: k.name.clone(),
                    })
                }
                (_, Some(p)) if p >= count => {
                    return Err(GraphError::UnknownParent {
                        name: k.name.clone(),
                        parent: p,
                        count,
                    })
                }
                _ => {}
            }
        }
        for (i, k) in keyframes.iter().enumerate() {
            let mut steps = 0;
            let mut cur = i;
            while let Some(p) = keyframes[cur].parent {
                cur = p;
                steps += 1;
                if steps > count {
                    return Err(GraphError::Cycle(k.name.clone()));
                }
            }
        }
        Ok(Self { keyframes })
    }

    /// A linear sequence `0 → 1 → … → n−1` with time slices 0..n and branch 0.
    pub fn linear(names: &[&str]) -> Result<Self, GraphError> {
        Self::new(
            names
                .iter()
                .enumerate()
                .map(|(i, n)| Keyframe {
                    name: (*n).to_owned(),
                    parent: i.checked_sub(1),
                    time_slice: i as u32,
                    branch: 0,
                    probability: 1.0,
                })
                .collect(),
        )
    }

    /// All keyframes, in index order.
    pub fn keyframes(&self) -> &[Keyframe] {
        &self.keyframes
    }

    /// Number of keyframes.
    pub fn len(&self) -> usize {
        self.keyframes.len()
    }

    /// True if there are no keyframes.
    pub fn is_empty(&self) -> bool {
        self.keyframes.is_empty()
    }

    /// The keyframe named `name`.
    pub fn id(&self, name: &str) -> Result<KeyframeId, GraphError> {
        self.keyframes
            .iter()
            .position(|k| k.name == name)
            .ok_or_else(|| GraphError::UnknownName(name.to_owned()))
    }

    /// Parent of `k`.
    pub fn parent(&self, k: KeyframeId) -> Option<KeyframeId> {
        self.keyframes[k].parent
    }

    /// Children of `k`, in index order.
    pub fn children(&self, k: KeyframeId) -> impl Iterator<Item = KeyframeId> + '_ {
        self.keyframes
            .iter()
            .enumerate()
            .filter(move |(_, c)| c.parent == Some(k))
            .map(|(i, _)| i)
    }

    /// Number of leaves (distinct possible futures).
    pub fn branch_count(&self) -> usize {
        (0..self.len())
            .filter(|&k| self.children(k).next().is_none())
            .count()
    }

    /// True if `a` is `b` or one of its ancestors.
    pub fn is_ancestor_or_self(&self, a: KeyframeId, b: KeyframeId) -> bool {
        let mut cur = Some(b);
        while let Some(c) = cur {
            if c == a {
                return true;
            }
            cur = self.keyframes[c].parent;
        }
        false
    }

    /// Pairs (i, j), i < j, of keyframes in the same time slice on different branches (neither an
    /// ancestor of the other): where cross-branch constancy constraints may stand.
    pub fn same_time_slice_pairs(&self) -> Vec<(KeyframeId, KeyframeId)> {
        let mut pairs = Vec::new();
        for i in 0..self.len() {
            for j in i + 1..self.len() {
                let (a, b) = (&self.keyframes[i], &self.keyframes[j]);
                if a.time_slice == b.time_slice
                    && !self.is_ancestor_or_self(i, j)
                    && !self.is_ancestor_or_self(j, i)
                {
                    pairs.push((i, j));
                }
            }
        }
        pairs
    }
}
