//! The prior across runs: how often this person took each branch of this scenario before, as a
//! Dirichlet count, in a small TOML file of the state folder (one per subject and scenario).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Why a prior file cannot be used.
#[derive(Debug, Error)]
pub enum PriorError {
    /// Reading or writing failed.
    #[error("branch prior {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The error.
        source: std::io::Error,
    },
    /// The file is not a prior, or of another tree.
    #[error("branch prior {path}: {problem}")]
    Invalid {
        /// The file.
        path: String,
        /// What is wrong.
        problem: String,
    },
}

/// Branches taken before, by name (the first keyframe of each branch).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BranchPrior {
    /// The branches, in the scenario's order.
    pub branches: Vec<String>,
    /// Runs in which the person took each.
    pub taken: Vec<u32>,
}

impl BranchPrior {
    /// No run yet.
    pub fn new(branches: &[String]) -> Self {
        Self {
            branches: branches.to_vec(),
            taken: vec![0; branches.len()],
        }
    }

    /// Where the prior of `subject` in `scenario` lives under `state_dir`.
    pub fn path(state_dir: &Path, subject: &str, scenario: &str) -> PathBuf {
        state_dir
            .join("belief")
            .join(format!("{subject}.{scenario}.toml"))
    }

    /// Reads `path`; a missing file is no run yet. A file of other branches than `branches` (the
    /// scenario changed) or a malformed one is an error naming the file.
    pub fn load(path: &Path, branches: &[String]) -> Result<Self, PriorError> {
        let name = path.display().to_string();
        let text = match std::fs::read_to_string(path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Self::new(branches)),
            Err(source) => return Err(PriorError::Io { path: name, source }),
        };
        let invalid = |problem: String| PriorError::Invalid {
            path: name.clone(),
            problem,
        };
        let p: Self = toml::from_str(&text).map_err(|e| invalid(e.to_string()))?;
        if p.branches != branches || p.taken.len() != branches.len() {
            return Err(invalid(format!(
                "it counts branches {:?} ({} counts), the scenario has {branches:?}",
                p.branches,
                p.taken.len()
            )));
        }
        Ok(p)
    }

    /// Writes it to `path` (a temporary file renamed over it: a crash leaves the old or the new).
    pub fn save(&self, path: &Path) -> Result<(), PriorError> {
        let io = |source| PriorError::Io {
            path: path.display().to_string(),
            source,
        };
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        let text = toml::to_string(self).expect("a prior serialises");
        let tmp = path.with_extension("toml.tmp");
        std::fs::write(&tmp, text).map_err(io)?;
        std::fs::rename(&tmp, path).map_err(io)
    }

    /// Counts one more run in which branch `b` was taken.
    pub fn record(&mut self, b: usize) {
        self.taken[b] += 1;
    }

    /// The Dirichlet mean with `prior_count` pseudo-counts per branch: (α + nᵦ) / Σ (α + n).
    pub fn mean(&self, prior_count: f64) -> Vec<f64> {
        let total: f64 = self.taken.iter().map(|&n| prior_count + n as f64).sum();
        self.taken
            .iter()
            .map(|&n| (prior_count + n as f64) / total)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names() -> Vec<String> {
        vec!["power_right".into(), "power_left".into()]
    }

    #[test]
    fn counts_persist_and_give_the_dirichlet_mean() {
        let dir = std::env::temp_dir().join(format!("assist_prior_{}", std::process::id()));
        let path = BranchPrior::path(&dir, "wheelchair", "tree_mug");
        let mut p = BranchPrior::load(&path, &names()).unwrap();
        assert_eq!(p.mean(1.0), vec![0.5, 0.5]);
        for b in [1, 1, 1, 0, 1] {
            p.record(b);
        }
        p.save(&path).unwrap();
        let back = BranchPrior::load(&path, &names()).unwrap();
        assert_eq!(back.taken, vec![1, 4]);
        let m = back.mean(1.0);
        assert!((m[1] - 5.0 / 7.0).abs() < 1e-12);
        let other = BranchPrior::load(&path, &["a".to_string(), "b".to_string()]);
        assert!(other.unwrap_err().to_string().contains("the scenario has"));
        std::fs::write(&path, "taken = \"x\"").unwrap();
        assert!(BranchPrior::load(&path, &names()).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
