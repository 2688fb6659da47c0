//! The latched e-stop: a file whose presence means "halted", kept across restarts of the robot
//! adapter and of the whole daemon set. `assistctl estop` and the adapter (on any halt event) set
//! it; only `assistctl estop --release` removes it, and an adapter releases only when it is gone.
//! Every halt and release is appended, with who did it, to a history beside it.
//!
//! Where: `$ASSIST_STATE_DIR` (the robot PC: `/var/lib/assist`, see the systemd units), else
//! `$XDG_STATE_HOME/assist`, else `$HOME/.local/state/assist`, else `/var/tmp/assist`; the files
//! are `<prefix>estop.latch` and `<prefix>estop.log` of the iceoryx2 domain's prefix, so that
//! every domain (each test's, each daemon set's) has its own. Like the domain's variables, every
//! process of a set must see the same `ASSIST_STATE_DIR`.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::{Domain, IpcError, Result};

/// Environment variable naming the folder of persistent state (the e-stop latch).
pub const STATE_DIR_ENV: &str = "ASSIST_STATE_DIR";

/// The e-stop latch of one domain.
#[derive(Debug, Clone)]
pub struct EstopLatch {
    latch: PathBuf,
    history: PathBuf,
}

/// The folder of persistent state, from the environment.
pub fn state_dir() -> PathBuf {
    let var = |k: &str| std::env::var_os(k).filter(|v| !v.is_empty()).map(PathBuf::from);
    var(STATE_DIR_ENV)
        .or_else(|| var("XDG_STATE_HOME").map(|d| d.join("assist")))
        .or_else(|| var("HOME").map(|h| h.join(".local/state/assist")))
        .unwrap_or_else(|| PathBuf::from("/var/tmp/assist"))
}

/// Who this process is, for the history: user (when the environment names one), uid, pid.
pub fn who() -> String {
    // SAFETY: getuid has no preconditions and cannot fail.
    let uid = unsafe { libc::getuid() };
    let ids = format!("uid {uid}, pid {}", std::process::id());
    match std::env::var("USER").or_else(|_| std::env::var("LOGNAME")) {
        Ok(user) => format!("{user} ({ids})"),
        Err(_) => ids,
    }
}

fn io(what: String) -> impl FnOnce(std::io::Error) -> IpcError {
    move |e| IpcError::new(what, e)
}

impl EstopLatch {
    /// The latch of `domain` in [`state_dir`].
    pub fn of(domain: &Domain) -> Self {
        Self::in_dir(&state_dir(), &domain.prefix)
    }

    /// The latch of the domain with `prefix` in folder `dir`.
    pub fn in_dir(dir: &Path, prefix: &str) -> Self {
        Self {
            latch: dir.join(format!("{prefix}estop.latch")),
            history: dir.join(format!("{prefix}estop.log")),
        }
    }

    /// The latch file.
    pub fn path(&self) -> &Path {
        &self.latch
    }

    /// True when the e-stop is latched. A latch that cannot be read counts as latched.
    pub fn is_set(&self) -> bool {
        match std::fs::symlink_metadata(&self.latch) {
            Ok(_) => true,
            Err(e) => e.kind() != std::io::ErrorKind::NotFound,
        }
    }

    /// What the latch file says (when and by whom it was set), if it is set and readable.
    pub fn reason(&self) -> Option<String> {
        std::fs::read_to_string(&self.latch)
            .ok()
            .map(|s| s.trim().to_owned())
    }

    /// Latches the e-stop (`by` says who and why); on disk before it returns. Setting a set latch
    /// keeps its first record.
    pub fn set(&self, by: &str) -> Result<()> {
        let line = format!("{} halt by {by}", unix_s());
        if !self.is_set() {
            self.create_dir()?;
            let mut f = std::fs::File::create(&self.latch)
                .map_err(io(format!("creating {}", self.latch.display())))?;
            writeln!(f, "{line}")
                .and_then(|()| f.sync_all())
                .map_err(io(format!("writing {}", self.latch.display())))?;
            self.sync_dir()?;
        }
        self.append_history(&line)
    }

    /// Releases the latch on purpose (`by` says who); true if it was set.
    pub fn release(&self, by: &str) -> Result<bool> {
        // Whether it was set is what the removal found (no separate check to race with).
        let was = match std::fs::remove_file(&self.latch) {
            Ok(()) => {
                self.sync_dir()?;
                true
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => false,
            Err(e) => return Err(IpcError::new(format!("removing {}", self.latch.display()), e)),
        };
        self.append_history(&format!("{} release by {by}", unix_s()))?;
        Ok(was)
    }

    /// The newest line of the history, if any.
    pub fn last_event(&self) -> Option<String> {
        let text = std::fs::read_to_string(&self.history).ok()?;
        text.lines().last().map(str::to_owned)
    }

    /// Removes the latch and its history (a test's cleanup).
    #[cfg(test)]
    fn remove_all(&self) {
        let _ = std::fs::remove_file(&self.latch);
        let _ = std::fs::remove_file(&self.history);
    }

    fn create_dir(&self) -> Result<()> {
        match self.latch.parent() {
            Some(d) => std::fs::create_dir_all(d).map_err(io(format!("creating {}", d.display()))),
            None => Ok(()),
        }
    }

    fn sync_dir(&self) -> Result<()> {
        match self.latch.parent() {
            Some(d) => std::fs::File::open(d)
                .and_then(|f| f.sync_all())
                .map_err(io(format!("syncing {}", d.display()))),
            None => Ok(()),
        }
    }

    fn append_history(&self, line: &str) -> Result<()> {
        self.create_dir()?;
        std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&self.history)
            .and_then(|mut f| writeln!(f, "{line}").and_then(|()| f.sync_data()))
            .map_err(io(format!("writing {}", self.history.display())))
    }
}

/// Seconds since the Unix epoch, with ms.
fn unix_s() -> String {
    let ns = crate::now_ns();
    format!("{}.{:03}", ns / 1_000_000_000, ns / 1_000_000 % 1000)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_latch_holds_until_released_and_the_history_says_who() {
        let dir = std::env::temp_dir().join(format!("assist-latch-{}", std::process::id()));
        let latch = EstopLatch::in_dir(&dir, "t_");
        assert!(!latch.is_set());
        latch.set("tester (test)").unwrap();
        latch.set("second").unwrap();
        // Another process (a restarted adapter) sees the same latch.
        let again = EstopLatch::in_dir(&dir, "t_");
        assert!(again.is_set());
        assert!(
            again.reason().unwrap().ends_with("halt by tester (test)"),
            "{:?}",
            again.reason()
        );
        assert!(
            EstopLatch::in_dir(&dir, "other_")
                .is_set()
                .then_some(())
                .is_none(),
            "per domain"
        );
        assert!(again.release("releaser").unwrap());
        assert!(!latch.is_set());
        assert!(latch.last_event().unwrap().ends_with("release by releaser"));
        let history = std::fs::read_to_string(dir.join("t_estop.log")).unwrap();
        assert_eq!(history.lines().count(), 3, "{history}");
        latch.remove_all();
        std::fs::remove_dir(&dir).unwrap();
    }
}
