//! MCAP telemetry logs that Foxglove opens: one writer for the CLI and the
//! Python bindings.
//!
//! Every channel is JSON: schema encoding `jsonschema`, message encoding
//! `json`. [`McapLog`] is the generic writer; [`TelemetryLog`] opens the
//! standard wbc channels of [`schemas`] and writes them from plain slices.
//!
//! # What survives an interruption
//!
//! Messages are written in chunks, each compressed on its own and written to
//! the file whole. A chunk is closed and handed to the operating system (the
//! file's buffer is flushed) as soon as one of these holds:
//!
//! - [`LogOptions::flush_interval_ns`] of log time has passed since the last
//!   flush (default 100 ms),
//! - [`LogOptions::chunk_bytes`] of message data have been written since then
//!   (default 256 KiB),
//! - [`LogOptions::flush_messages`] messages have been written since then
//!   (default 2000),
//! - [`MAX_FLUSH_WALL_TIME`] (1 s) of wall-clock time has passed since then,
//! - [`McapLog::flush`] is called.
//!
//! So when the process dies (a crash, `SIGKILL`, a panic that aborts) the file
//! holds every message up to the last flush, in complete chunks, followed at
//! most by part of one chunk. Such a file has no summary and no end magic, and
//! a file cut at any byte offset is of the same kind. Streaming readers read it
//! up to the cut and yield every message of the chunks wholly before it:
//!
//! - Rust, lenient (ends quietly at the cut):
//!   `mcap::MessageStream::new_with_options(&bytes, mcap::read::Options::IgnoreEndMagic.into())`,
//!   or over `std::io::Read`, `mcap::io::MessageReader::new_with_options(file,
//!   mcap::sans_io::LinearReaderOptions::default().with_skip_end_magic(true))`;
//! - Rust, strict: `mcap::MessageStream::new(&bytes)` yields the same messages
//!   and then `Err(UnexpectedEof)`;
//! - Python (`mcap` 1.6):
//!   `mcap.reader.NonSeekingReader(f).iter_messages(log_time_order=False)`
//!   yields them, then raises `EndOfFile` at the cut. With the default
//!   `log_time_order=True` it sorts first and so yields nothing before it
//!   raises; `make_reader` needs the summary, which such a file lacks.
//!
//! The unit tests of `mcap_writer.rs` cut a file at offsets all along it and
//! check this. [`recover`] (the CLI's `wbc log recover IN OUT`) rewrites such a
//! file into a complete, indexed one that every reader opens, `make_reader` too.
//! The operating system writes the data to the disk on its own schedule: a
//! power loss can lose more; [`McapLog::finish`] syncs the file to the disk.
//!
//! A finished file (after [`McapLog::finish`], or when the log is dropped) is
//! a complete MCAP file with summary, indexes and statistics.

mod controller_step;
mod mcap_writer;
mod messages;
mod number;
mod recover;
pub mod schemas;

pub use mcap_writer::{ChannelId, Compression, Encoding, LogOptions, McapLog, MAX_FLUSH_WALL_TIME};
pub use recover::{recover, Recovered};
pub use schemas::{log_time, unix_now_ns, TelemetryLog, TelemetryNames};

use std::path::PathBuf;

/// Errors of the MCAP log.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// The file could not be created, written, flushed or synced.
    #[error("log file {path}: {source}")]
    Io {
        /// The log file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The MCAP writer failed (most often on I/O underneath).
    #[error("log file {path}: MCAP writer: {source}")]
    Mcap {
        /// The log file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: mcap::McapError,
    },
    /// The JSON schema of a channel is not valid JSON.
    #[error("channel {topic}: JSON schema is not valid JSON: {source}")]
    BadSchema {
        /// The channel's topic.
        topic: String,
        /// The parse error.
        #[source]
        source: serde_json::Error,
    },
    /// A channel id that this log did not hand out.
    #[error("unknown channel id {0}")]
    UnknownChannel(u16),
    /// A write, channel or flush after [`McapLog::finish`].
    #[error("the log is already finished")]
    Finished,
    /// A file to read that does not begin as an MCAP file does.
    #[error("log file {}: not an MCAP file (no MCAP magic at its start)", path.display())]
    NotMcap {
        /// The file.
        path: PathBuf,
    },
    /// A telemetry array whose length does not match the channel's layout.
    #[error("{topic}: {field} has {got} values, the channel expects {expected}")]
    Length {
        /// The channel's topic.
        topic: &'static str,
        /// The field, e.g. `position`.
        field: &'static str,
        /// The length of the channel's layout.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// A time that is negative or not finite.
    #[error("{topic}: time {t} s is negative or not finite")]
    BadTime {
        /// The channel's topic.
        topic: &'static str,
        /// The time given, in s.
        t: f64,
    },
    /// A name (joint or task) that cannot go into a schema, e.g. a duplicate.
    #[error("bad name {name:?}: {reason}")]
    BadName {
        /// The name.
        name: String,
        /// Why it is refused.
        reason: &'static str,
    },
}

/// A fresh file path in the temporary directory for a test, removed on drop.
#[cfg(test)]
pub(crate) struct TestPath(pub(crate) PathBuf);

#[cfg(test)]
impl TestPath {
    pub(crate) fn new(name: &str) -> Self {
        use std::sync::atomic::{AtomicUsize, Ordering};
        static NEXT: AtomicUsize = AtomicUsize::new(0);
        let n = NEXT.fetch_add(1, Ordering::Relaxed);
        let file = format!("wbc-log-{}-{n}-{name}.mcap", std::process::id());
        Self(std::env::temp_dir().join(file))
    }
}

#[cfg(test)]
impl Drop for TestPath {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}
