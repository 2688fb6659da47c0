//! The daemons' log: `tracing` events to stderr, one line each with its level, filtered by
//! `RUST_LOG` (default `info`; e.g. `RUST_LOG=warn`, `RUST_LOG=assist_ipc=debug`). With a
//! timestamp (RFC 3339, UTC) when run by hand or by `assistctl up` (whose log files keep stderr);
//! without one, and without colour, under systemd, where the journal stamps each line itself
//! (`JOURNAL_STREAM` is set for a unit whose stderr goes to the journal).

use tracing_subscriber::EnvFilter;

/// The filter when `RUST_LOG` is unset or unreadable.
pub const DEFAULT_FILTER: &str = "info";

/// Installs the log for this process (once; a second call keeps the first). Every binary calls it
/// first thing in `main`.
pub fn init() {
    let filter = EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new(DEFAULT_FILTER));
    let builder = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(false)
        .with_target(false);
    let installed = if std::env::var_os("JOURNAL_STREAM").is_some() {
        builder.without_time().try_init()
    } else {
        builder.try_init()
    };
    // Already installed (a test calling it twice): the first one stays.
    drop(installed);
}
