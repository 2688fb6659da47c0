//! The executed-goal journal: the ids of goals the adapter has executed (or found already met),
//! one decimal id per line, appended as they complete and read back at start, so a restarted
//! adapter (after a crash or `kill -9`) never executes a goal a second time. Lines that are not an
//! id are reported and skipped.

use std::collections::HashSet;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

/// An open journal.
pub struct Journal {
    path: PathBuf,
    written: HashSet<u64>,
}

impl Journal {
    /// Opens (creating its folder) the journal at `path`; returns it with the ids it holds and
    /// the problems of unreadable lines.
    pub fn open(path: &Path) -> Result<(Self, Vec<String>)> {
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        let text = match std::fs::read_to_string(path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
            Err(e) => return Err(e).with_context(|| format!("reading {}", path.display())),
        };
        let mut written = HashSet::new();
        let mut problems = Vec::new();
        for (i, line) in text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty()) {
            match line.trim().parse::<u64>() {
                Ok(id) => {
                    written.insert(id);
                }
                Err(_) => problems.push(format!(
                    "{} line {}: not a goal id: {line:?}",
                    path.display(),
                    i + 1
                )),
            }
        }
        Ok((
            Self {
                path: path.to_owned(),
                written,
            },
            problems,
        ))
    }

    /// The ids in the journal.
    pub fn ids(&self) -> &HashSet<u64> {
        &self.written
    }

    /// Appends every id of `executed` not yet in the journal (flushed to disk before returning).
    pub fn record(&mut self, executed: &HashSet<u64>) -> Result<()> {
        let new: Vec<u64> = executed.difference(&self.written).copied().collect();
        if new.is_empty() {
            return Ok(());
        }
        let mut f = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&self.path)
            .with_context(|| format!("opening {}", self.path.display()))?;
        for id in &new {
            writeln!(f, "{id}").with_context(|| format!("writing {}", self.path.display()))?;
        }
        f.sync_data()
            .with_context(|| format!("syncing {}", self.path.display()))?;
        self.written.extend(new);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_survive_a_reopen_and_bad_lines_are_reported() {
        let dir = std::env::temp_dir().join(format!("assist-journal-{}", std::process::id()));
        let path = dir.join("robot.journal");
        let _ = std::fs::remove_dir_all(&dir);
        let (mut j, problems) = Journal::open(&path).unwrap();
        assert!(j.ids().is_empty() && problems.is_empty());
        j.record(&HashSet::from([7, 131073])).unwrap();
        j.record(&HashSet::from([7, 131073])).unwrap();
        std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .unwrap()
            .write_all(b"garbage\n")
            .unwrap();
        let (j, problems) = Journal::open(&path).unwrap();
        assert_eq!(j.ids(), &HashSet::from([7, 131073]));
        assert_eq!(
            std::fs::read_to_string(&path).unwrap().lines().count(),
            3,
            "no id written twice"
        );
        assert_eq!(problems.len(), 1, "{problems:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
