//! The motion journal: what the adapter started and how each goal ended, one record per line,
//! flushed to disk (`fdatasync`) before the adapter acts on it, so that a restarted adapter
//! (after a crash or `kill -9`) never executes a goal a second time.
//!
//! Records (`object` is the object's name; the target `t_table_object`, m and quaternion x y z w):
//! - `start <id> <object> <x> <y> <z> <qx> <qy> <qz> <qw> <arm> <points>` — written before the
//!   motion's first command point reaches the driver;
//! - `end <id> completed` after its last point, `end <id> satisfied` for a goal found already met,
//!   `end <id> aborted <reason>` for a motion stopped before its end (e-stop, watchdog,
//!   separation) and for a started goal without an end found at start-up (the adapter died
//!   mid-motion: [`Journal::open`] writes its end);
//! - `not-started <id> <reason>` when the driver refused the command after its start was
//!   recorded (nothing moved: the goal may start later);
//! - a bare decimal id: an ended goal (the journal's first format, still read).
//!
//! Every ended or started goal is never executed again; only a new goal id moves the robot.
//! Lines that cannot be read are reported and skipped (they end nothing).

use std::collections::{HashMap, HashSet};
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use assist_model::Pose;
use nalgebra::UnitQuaternion;

/// How a goal ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Ending {
    /// Its motion ran to its last point.
    Completed,
    /// Found already at the target; nothing moved.
    Satisfied,
    /// Stopped before its end, with the reason.
    Aborted(String),
}

impl Ending {
    fn record(&self) -> String {
        match self {
            Ending::Completed => "completed".into(),
            Ending::Satisfied => "satisfied".into(),
            Ending::Aborted(why) => format!("aborted {}", why.replace(['\n', '\r'], " ")),
        }
    }
}

/// A motion started and not ended when the journal was opened: the adapter died mid-motion.
#[derive(Debug, Clone, PartialEq)]
pub struct Interrupted {
    /// The goal's id.
    pub id: u64,
    /// The object it moved (its name).
    pub object: String,
}

/// An open journal.
pub struct Journal {
    path: PathBuf,
    ended: HashSet<u64>,
}

/// What [`Journal::open`] found.
pub struct Opened {
    /// The journal.
    pub journal: Journal,
    /// Goals that ended (never executed again).
    pub ended: HashSet<u64>,
    /// Motions started and never ended: now recorded as aborted (never executed again); their
    /// objects must be observed again before anything plans with them.
    pub interrupted: Vec<Interrupted>,
    /// Lines that could not be read (file and line number, the line).
    pub problems: Vec<String>,
}

/// One parsed line.
enum Record {
    Start { id: u64, object: String },
    NotStarted(u64),
    End(u64),
}

fn parse(line: &str) -> Option<Record> {
    let mut words = line.split_whitespace();
    let first = words.next()?;
    match first {
        "start" => {
            let id = words.next()?.parse().ok()?;
            let object = words.next()?.to_owned();
            let numbers: Vec<f64> = words
                .by_ref()
                .take(7)
                .map(str::parse)
                .collect::<Result<_, _>>()
                .ok()?;
            (numbers.len() == 7 && numbers.iter().all(|v| v.is_finite()))
                .then_some(Record::Start { id, object })
        }
        "not-started" => words.next()?.parse().ok().map(Record::NotStarted),
        "end" => {
            let id = words.next()?.parse().ok()?;
            matches!(words.next()?, "completed" | "satisfied" | "aborted").then_some(Record::End(id))
        }
        bare => bare
            .parse()
            .ok()
            .filter(|_| words.next().is_none())
            .map(Record::End),
    }
}

impl Journal {
    /// Opens (creating its folder) the journal at `path`. A motion started and never ended is
    /// recorded as aborted here, before anything else can run.
    pub fn open(path: &Path) -> Result<Opened> {
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        let text = match std::fs::read_to_string(path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
            Err(e) => return Err(e).with_context(|| format!("reading {}", path.display())),
        };
        let mut ended = HashSet::new();
        let mut started: HashMap<u64, String> = HashMap::new();
        let mut problems = Vec::new();
        for (i, line) in text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty()) {
            match parse(line) {
                Some(Record::Start { id, object }) => {
                    started.insert(id, object);
                }
                Some(Record::NotStarted(id)) => {
                    started.remove(&id);
                }
                Some(Record::End(id)) => {
                    ended.insert(id);
                }
                None => problems.push(format!(
                    "{} line {}: not a journal record: {line:?}",
                    path.display(),
                    i + 1
                )),
            }
        }
        let mut journal = Self {
            path: path.to_owned(),
            ended: ended.clone(),
        };
        let mut interrupted: Vec<Interrupted> = started
            .into_iter()
            .filter(|(id, _)| !ended.contains(id))
            .map(|(id, object)| Interrupted { id, object })
            .collect();
        interrupted.sort_by_key(|i| i.id);
        for i in &interrupted {
            journal.end(
                i.id,
                &Ending::Aborted("the adapter stopped mid-motion (restarted)".into()),
            )?;
        }
        ended = journal.ended.clone();
        Ok(Opened {
            journal,
            ended,
            interrupted,
            problems,
        })
    }

    /// The goals ended so far.
    pub fn ended(&self) -> &HashSet<u64> {
        &self.ended
    }

    /// Records that goal `id` starts moving `object` to `target` with `arm` in `points` command
    /// points; on disk before it returns.
    pub fn start(&mut self, id: u64, object: &str, target: &Pose, arm: &str, points: usize) -> Result<()> {
        let (t, q) = (
            target.translation.vector,
            UnitQuaternion::from_rotation_matrix(&target.rotation)
                .into_inner()
                .coords,
        );
        self.append(&format!(
            "start {id} {object} {:.6} {:.6} {:.6} {:.6} {:.6} {:.6} {:.6} {arm} {points}",
            t.x, t.y, t.z, q.x, q.y, q.z, q.w
        ))
    }

    /// Records how goal `id` ended (once; a second end of the same goal is not written).
    pub fn end(&mut self, id: u64, ending: &Ending) -> Result<()> {
        if self.ended.contains(&id) {
            return Ok(());
        }
        self.append(&format!("end {id} {}", ending.record()))?;
        self.ended.insert(id);
        Ok(())
    }

    /// Records that goal `id`, whose start was recorded, did not start after all (`why`).
    pub fn not_started(&mut self, id: u64, why: &str) -> Result<()> {
        self.append(&format!("not-started {id} {}", why.replace(['\n', '\r'], " ")))
    }

    fn append(&self, line: &str) -> Result<()> {
        let mut f = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&self.path)
            .with_context(|| format!("opening {}", self.path.display()))?;
        writeln!(f, "{line}").with_context(|| format!("writing {}", self.path.display()))?;
        f.sync_data()
            .with_context(|| format!("syncing {}", self.path.display()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str) -> (PathBuf, PathBuf) {
        let dir = std::env::temp_dir().join(format!("assist-journal-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        (dir.clone(), dir.join("robot.journal"))
    }

    #[test]
    fn ends_survive_a_reopen_and_bad_lines_are_reported() {
        let (dir, path) = temp("ends");
        let mut j = Journal::open(&path).unwrap().journal;
        assert!(j.ended().is_empty());
        j.end(7, &Ending::Completed).unwrap();
        j.end(7, &Ending::Completed).unwrap();
        j.end(131073, &Ending::Aborted("e-stop\nnext line".into()))
            .unwrap();
        let mut f = std::fs::OpenOptions::new().append(true).open(&path).unwrap();
        f.write_all(b"garbage\n65538\nend x completed\nstart 9 glass 1 2 nan 0 0 0 1 right 3\n")
            .unwrap();
        let o = Journal::open(&path).unwrap();
        assert_eq!(o.ended, HashSet::from([7, 131073, 65538]));
        assert!(
            o.interrupted.is_empty(),
            "a start that cannot be read starts nothing"
        );
        assert_eq!(o.problems.len(), 3, "{:?}", o.problems);
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(text.matches("end 7 ").count(), 1, "no goal ended twice:\n{text}");
        assert!(text.contains("end 131073 aborted e-stop next line\n"), "{text}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_start_without_an_end_is_aborted_at_the_next_open() {
        let (dir, path) = temp("start");
        let mut j = Journal::open(&path).unwrap().journal;
        let target = Pose::translation(-0.5, -0.3, 0.0);
        j.start(65539, "glass", &target, "right", 120).unwrap();
        j.start(65540, "bottle", &target, "left", 80).unwrap();
        j.end(65540, &Ending::Completed).unwrap();
        // The adapter dies here (kill -9): the next open finds goal 65539 started, not ended.
        let o = Journal::open(&path).unwrap();
        assert_eq!(
            o.interrupted,
            vec![Interrupted {
                id: 65539,
                object: "glass".into()
            }]
        );
        assert_eq!(o.ended, HashSet::from([65539, 65540]));
        let again = Journal::open(&path).unwrap();
        assert!(again.interrupted.is_empty(), "the abort is on disk");
        assert!(std::fs::read_to_string(&path)
            .unwrap()
            .contains("end 65539 aborted the adapter stopped mid-motion"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
