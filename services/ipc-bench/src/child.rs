//! The subscriber child process of one measurement: this binary in `subscriber` mode, which
//! prints `ready` once it listens and one JSON [`Latency`] line when it is done.

use std::io::{BufRead, BufReader, Lines};
use std::path::Path;
use std::process::{Child, ChildStdout, Command, Stdio};

use anyhow::{bail, Context, Result};

use crate::Latency;

/// A running subscriber child; killed on drop unless [`SubscriberChild::finish`] collected it.
pub struct SubscriberChild {
    child: Child,
    lines: Lines<BufReader<ChildStdout>>,
    kind: String,
}

impl SubscriberChild {
    /// Starts the subscriber of `count` messages of `kind` (on the iceoryx2 topic, or reading
    /// from the Unix socket `socket`) and waits until it is ready.
    pub fn spawn(kind: &str, count: usize, socket: Option<&Path>) -> Result<Self> {
        let mut cmd = Command::new(std::env::current_exe()?);
        cmd.args(["subscriber", "--kind", kind, "--count", &count.to_string()]);
        if let Some(s) = socket {
            cmd.arg("--socket").arg(s);
        }
        let mut child = cmd.stdout(Stdio::piped()).spawn()?;
        let stdout = child.stdout.take().context("child stdout")?;
        let mut me = Self {
            child,
            lines: BufReader::new(stdout).lines(),
            kind: kind.to_owned(),
        };
        if me.lines.next().transpose()?.as_deref() != Some("ready") {
            bail!("the {kind} subscriber did not start");
        }
        Ok(me)
    }

    /// Its result line, once it has received its messages (or given up), and its exit.
    pub fn finish(mut self) -> Result<Latency> {
        let line = self
            .lines
            .next()
            .transpose()?
            .with_context(|| format!("no result from the {} subscriber", self.kind))?;
        self.child.wait()?;
        Ok(serde_json::from_str(&line)?)
    }
}

impl Drop for SubscriberChild {
    fn drop(&mut self) {
        // After `finish` the child has exited and this is a no-op.
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}
