//! The MCAP writer: JSON-schema channels, chunked writing, regular flushes.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use mcap::records::MessageHeader;

use super::LogError;

/// Size of the buffer between the MCAP writer and the file. A chunk larger
/// than this is written through in pieces; all of it is flushed at once.
const FILE_BUFFER_BYTES: usize = 64 * 1024;

/// Per-message overhead of an MCAP message record (opcode, length, header).
const MESSAGE_RECORD_OVERHEAD: usize = 1 + 8 + 2 + 4 + 8 + 8;

/// How a channel's schema and messages are encoded, for [`McapLog::encoded_channel`].
#[derive(Debug, Clone, Copy)]
pub struct Encoding<'a> {
    /// Schema name, e.g. `foxglove.FrameTransforms`.
    pub schema_name: &'a str,
    /// Schema encoding: `jsonschema`, `protobuf`, ...
    pub schema_encoding: &'a str,
    /// The schema itself.
    pub schema: &'a [u8],
    /// Message encoding: `json`, `protobuf`, ...
    pub message_encoding: &'a str,
}

/// A channel of a [`McapLog`], as handed out by [`McapLog::channel`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ChannelId(pub(crate) u16);

impl ChannelId {
    /// The MCAP channel id (as a reader reports it in `message.channel.id`).
    pub fn raw(self) -> u16 {
        self.0
    }

    /// The channel of MCAP id `id`; writing on an id the log never handed
    /// out is refused with [`LogError::UnknownChannel`].
    pub fn from_raw(id: u16) -> Self {
        ChannelId(id)
    }
}

/// Compression of the chunks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Compression {
    /// No compression.
    None,
    /// zstd, single-threaded (the default; JSON telemetry shrinks about 10x).
    #[default]
    Zstd,
    /// lz4: faster, compresses less.
    Lz4,
}

/// How a [`McapLog`] cuts chunks and flushes them; see the module
/// documentation for what this guarantees on an interruption.
#[derive(Debug, Clone, PartialEq)]
pub struct LogOptions {
    /// Close the chunk and flush once this much log time has passed since the
    /// last flush, in ns. Default 100 ms.
    pub flush_interval_ns: u64,
    /// Close the chunk and flush once this many bytes of messages (before
    /// compression) have been written since the last flush. Default 256 KiB.
    pub chunk_bytes: usize,
    /// Close the chunk and flush once this many messages have been written
    /// since the last flush. Default 2000.
    pub flush_messages: usize,
    /// Chunk compression. Default zstd.
    pub compression: Compression,
    /// The MCAP profile string of the header. Default empty (plain JSON).
    pub profile: String,
}

impl Default for LogOptions {
    fn default() -> Self {
        Self {
            flush_interval_ns: 100_000_000,
            chunk_bytes: 256 * 1024,
            flush_messages: 2000,
            compression: Compression::Zstd,
            profile: String::new(),
        }
    }
}

/// An MCAP file being written: JSON-schema channels with JSON messages.
///
/// Dropping the log finishes it (errors are then lost: call
/// [`McapLog::finish`] to see them).
pub struct McapLog {
    path: PathBuf,
    writer: Option<mcap::Writer<BufWriter<File>>>,
    options: LogOptions,
    /// Next sequence number, indexed by MCAP channel id.
    sequences: Vec<u32>,
    /// Log time of the last flush (or of the first message after it).
    flush_anchor_ns: Option<u64>,
    messages_since_flush: usize,
    bytes_since_flush: usize,
    /// Wall-clock time of the last flush: a slow or stalled log time still flushes.
    flushed_at: Instant,
}

/// Longest wall-clock time between two flushes while messages come in.
pub const MAX_FLUSH_WALL_TIME: Duration = Duration::from_secs(1);

impl std::fmt::Debug for McapLog {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("McapLog")
            .field("path", &self.path)
            .field("finished", &self.writer.is_none())
            .field("options", &self.options)
            .finish_non_exhaustive()
    }
}

impl McapLog {
    /// Creates (or truncates) the file at `path` with the default options.
    pub fn create(path: impl AsRef<Path>) -> Result<McapLog, LogError> {
        Self::create_with(path, LogOptions::default())
    }

    /// Creates (or truncates) the file at `path`.
    pub fn create_with(path: impl AsRef<Path>, options: LogOptions) -> Result<McapLog, LogError> {
        let path = path.as_ref().to_path_buf();
        let file = File::create(&path).map_err(|source| LogError::Io {
            path: path.clone(),
            source,
        })?;
        let compression = match options.compression {
            Compression::None => None,
            Compression::Zstd => Some(mcap::Compression::Zstd),
            Compression::Lz4 => Some(mcap::Compression::Lz4),
        };
        let writer = mcap::WriteOptions::new()
            .profile(options.profile.clone())
            .library(concat!("wbc-core/", env!("CARGO_PKG_VERSION")))
            .compression(compression)
            .compression_threads(0)
            // Chunks are cut by this log only, each at a flush, so that every
            // chunk boundary is also a point where the file is readable.
            .chunk_size(None)
            // Buffer each chunk in memory and write it whole once it is
            // complete: the file never holds a chunk header with placeholder
            // lengths.
            .disable_seeking(true)
            .create(BufWriter::with_capacity(FILE_BUFFER_BYTES, file))
            .map_err(|source| LogError::Mcap {
                path: path.clone(),
                source,
            })?;
        let mut log = McapLog {
            path,
            writer: Some(writer),
            options,
            sequences: Vec::new(),
            flush_anchor_ns: None,
            messages_since_flush: 0,
            bytes_since_flush: 0,
            flushed_at: Instant::now(),
        };
        // Put the header on disk at once: even an empty, interrupted log is
        // then recognisably an MCAP file.
        log.flush()?;
        Ok(log)
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Adds a channel with a JSON schema (schema encoding `jsonschema`,
    /// message encoding `json`). Adding the same topic, schema name and
    /// schema again returns the same channel.
    pub fn channel(
        &mut self,
        topic: &str,
        schema_name: &str,
        json_schema: &str,
    ) -> Result<ChannelId, LogError> {
        self.channel_with_metadata(topic, schema_name, json_schema, &BTreeMap::new())
    }

    /// [`McapLog::channel`] with channel metadata (string pairs stored in the
    /// channel record, shown by Foxglove and `mcap info`).
    pub fn channel_with_metadata(
        &mut self,
        topic: &str,
        schema_name: &str,
        json_schema: &str,
        metadata: &BTreeMap<String, String>,
    ) -> Result<ChannelId, LogError> {
        if let Err(source) = serde_json::from_str::<serde_json::Value>(json_schema) {
            return Err(LogError::BadSchema {
                topic: topic.to_string(),
                source,
            });
        }
        self.encoded_channel(
            topic,
            Encoding {
                schema_name,
                schema_encoding: "jsonschema",
                schema: json_schema.as_bytes(),
                message_encoding: "json",
            },
            metadata,
        )
    }

    /// Adds a channel of any encoding, e.g. a Foxglove protobuf schema
    /// (`schema_encoding` `protobuf`, the schema a serialized
    /// `FileDescriptorSet`, `message_encoding` `protobuf`). The bytes are
    /// not checked. Adding the same channel again returns the same id.
    pub fn encoded_channel(
        &mut self,
        topic: &str,
        encoding: Encoding<'_>,
        metadata: &BTreeMap<String, String>,
    ) -> Result<ChannelId, LogError> {
        let Encoding {
            schema_name,
            schema_encoding,
            schema,
            message_encoding,
        } = encoding;
        let path = &self.path;
        let writer = self.writer.as_mut().ok_or(LogError::Finished)?;
        let mcap_err = |source| LogError::Mcap {
            path: path.clone(),
            source,
        };
        let schema = writer
            .add_schema(schema_name, schema_encoding, schema)
            .map_err(mcap_err)?;
        let id = writer
            .add_channel(schema, topic, message_encoding, metadata)
            .map_err(mcap_err)?;
        let index = usize::from(id);
        if self.sequences.len() <= index {
            self.sequences.resize(index + 1, 0);
        }
        Ok(ChannelId(id))
    }

    /// Writes one JSON message on `channel` at `log_time_ns` (also used as
    /// its publish time). The bytes are not checked against the schema.
    ///
    /// Allocates nothing in this log once warm; the MCAP crate appends to its
    /// chunk buffer and message index, whose capacity is kept between chunks.
    pub fn write(
        &mut self,
        channel: ChannelId,
        log_time_ns: u64,
        json_bytes: &[u8],
    ) -> Result<(), LogError> {
        let writer = self.writer.as_mut().ok_or(LogError::Finished)?;
        let sequence = self
            .sequences
            .get_mut(usize::from(channel.0))
            .ok_or(LogError::UnknownChannel(channel.0))?;
        let header = MessageHeader {
            channel_id: channel.0,
            sequence: *sequence,
            log_time: log_time_ns,
            publish_time: log_time_ns,
        };
        *sequence = sequence.wrapping_add(1);
        writer
            .write_to_known_channel(&header, json_bytes)
            .map_err(|source| LogError::Mcap {
                path: self.path.clone(),
                source,
            })?;

        self.messages_since_flush += 1;
        self.bytes_since_flush += json_bytes.len() + MESSAGE_RECORD_OVERHEAD;
        let anchor = *self.flush_anchor_ns.get_or_insert(log_time_ns);
        let due = log_time_ns.saturating_sub(anchor) >= self.options.flush_interval_ns
            || self.bytes_since_flush >= self.options.chunk_bytes
            || self.messages_since_flush >= self.options.flush_messages
            || self.flushed_at.elapsed() >= MAX_FLUSH_WALL_TIME;
        if due {
            self.flush()?;
            self.flush_anchor_ns = Some(log_time_ns);
        }
        Ok(())
    }

    /// Attaches a file (e.g. the robot's URDF, media type `application/xml`)
    /// at `log_time_ns`. The current chunk is closed first.
    pub fn attach(
        &mut self,
        name: &str,
        media_type: &str,
        data: &[u8],
        log_time_ns: u64,
    ) -> Result<(), LogError> {
        let writer = self.writer.as_mut().ok_or(LogError::Finished)?;
        let attachment = mcap::Attachment {
            log_time: log_time_ns,
            create_time: log_time_ns,
            name: name.to_string(),
            media_type: media_type.to_string(),
            data: std::borrow::Cow::Borrowed(data),
        };
        writer
            .attach(&attachment)
            .map_err(|source| LogError::Mcap {
                path: self.path.clone(),
                source,
            })?;
        self.flush()
    }

    /// Closes the current chunk and writes it, and everything before it, to
    /// the operating system. After this returns, every message written so far
    /// is readable from the file even if the process dies.
    pub fn flush(&mut self) -> Result<(), LogError> {
        let writer = self.writer.as_mut().ok_or(LogError::Finished)?;
        writer.flush().map_err(|source| LogError::Mcap {
            path: self.path.clone(),
            source,
        })?;
        self.messages_since_flush = 0;
        self.bytes_since_flush = 0;
        self.flushed_at = Instant::now();
        Ok(())
    }

    /// Writes the last chunk, the summary (schemas, channels, statistics,
    /// indexes) and the footer, and syncs the file to the disk. Later calls
    /// of any method but this one return [`LogError::Finished`]; calling it
    /// again does nothing.
    pub fn finish(&mut self) -> Result<(), LogError> {
        let Some(mut writer) = self.writer.take() else {
            return Ok(());
        };
        let path = &self.path;
        writer.finish().map_err(|source| LogError::Mcap {
            path: path.clone(),
            source,
        })?;
        let io_err = |source| LogError::Io {
            path: path.clone(),
            source,
        };
        let file = writer
            .into_inner()
            .into_inner()
            .map_err(|e| io_err(e.into_error()))?;
        file.sync_all().map_err(io_err)
    }

    /// Whether `channel` was given out by this log (so that [`McapLog::write`] takes it).
    pub fn has_channel(&self, channel: ChannelId) -> bool {
        usize::from(channel.0) < self.sequences.len()
    }

    /// Whether [`McapLog::finish`] has been called.
    pub fn is_finished(&self) -> bool {
        self.writer.is_none()
    }
}

impl Drop for McapLog {
    fn drop(&mut self) {
        // Errors cannot be reported from drop; finish() reports them.
        let _ = self.finish();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::TestPath;
    use mcap::read::Options;
    use mcap::sans_io::LinearReaderOptions;
    use std::collections::BTreeMap;

    const SCHEMA: &str = r#"{"type":"object","properties":{"v":{"type":"number"}}}"#;

    /// Counts the messages of a file per topic with the lenient in-memory
    /// reader (no end magic needed); also says whether it ended on an error.
    fn lenient_counts(bytes: &[u8]) -> (BTreeMap<String, usize>, bool) {
        let mut counts = BTreeMap::new();
        let mut failed = false;
        match mcap::MessageStream::new_with_options(bytes, Options::IgnoreEndMagic.into()) {
            Ok(stream) => {
                for m in stream {
                    match m {
                        Ok(m) => *counts.entry(m.channel.topic.clone()).or_insert(0) += 1,
                        Err(_) => {
                            failed = true;
                            break;
                        }
                    }
                }
            }
            Err(_) => failed = true,
        }
        (counts, failed)
    }

    fn total(counts: &BTreeMap<String, usize>) -> usize {
        counts.values().sum()
    }

    #[test]
    fn finished_file_reads_back_with_every_reader() -> Result<(), Box<dyn std::error::Error>> {
        let path = TestPath::new("finished");
        let mut log = McapLog::create(&path.0)?;
        let a = log.channel("/a", "A", SCHEMA)?;
        let b = log.channel("/b", "B", SCHEMA)?;
        assert_eq!(log.channel("/a", "A", SCHEMA)?, a, "same channel twice");
        for i in 0..3000u64 {
            log.write(a, i * 1_000_000, format!("{{\"v\":{i}}}").as_bytes())?;
            if i % 3 == 0 {
                log.write(b, i * 1_000_000, b"{\"v\":0.5}")?;
            }
        }
        log.finish()?;
        assert!(matches!(log.write(a, 0, b"{}"), Err(LogError::Finished)));
        log.finish()?;

        let bytes = std::fs::read(&path.0)?;
        // Strict reader: needs the end magic.
        let mut counts = BTreeMap::<String, usize>::new();
        for m in mcap::MessageStream::new(&bytes)? {
            let m = m?;
            assert_eq!(m.channel.message_encoding, "json");
            let schema = m.channel.schema.as_ref().ok_or("no schema")?;
            assert_eq!(schema.encoding, "jsonschema");
            serde_json::from_slice::<serde_json::Value>(&m.data)?;
            *counts.entry(m.channel.topic.clone()).or_insert(0) += 1;
        }
        assert_eq!(counts["/a"], 3000);
        assert_eq!(counts["/b"], 1000);

        // The summary agrees, and shows the log was cut into many chunks.
        let summary = mcap::Summary::read(&bytes)?.ok_or("no summary")?;
        let stats = summary.stats.ok_or("no statistics")?;
        assert_eq!(stats.message_count, 4000);
        assert_eq!(stats.channel_message_counts[&a.raw()], 3000);
        assert!(
            stats.chunk_count >= 29,
            "one chunk per 100 ms: {}",
            stats.chunk_count
        );

        // Streaming reader over std::io::Read.
        let file = std::io::BufReader::new(std::fs::File::open(&path.0)?);
        let n = mcap::io::MessageReader::new(file).try_fold(0, |n, m| m.map(|_| n + 1))?;
        assert_eq!(n, 4000);
        Ok(())
    }

    #[test]
    fn interrupted_file_keeps_its_flushed_chunks() -> Result<(), Box<dyn std::error::Error>> {
        let path = TestPath::new("interrupted");
        let options = LogOptions {
            compression: Compression::Zstd,
            ..LogOptions::default()
        };
        let mut log = McapLog::create_with(&path.0, options)?;
        let a = log.channel("/a", "A", SCHEMA)?;
        let b = log.channel("/b", "B", SCHEMA)?;
        // (file length, messages written) at each point the file grew.
        let mut flushes = vec![(std::fs::metadata(&path.0)?.len(), 0usize)];
        let mut written = 0;
        for i in 0..2500u64 {
            let payload = format!("{{\"v\":{}}}", (i as f64 * 0.37).sin());
            for (channel, data) in [(a, payload.as_bytes()), (b, b"{\"v\":1}")] {
                log.write(channel, i * 1_000_000, data)?;
                written += 1;
                let len = std::fs::metadata(&path.0)?.len();
                if len != flushes[flushes.len() - 1].0 {
                    flushes.push((len, written));
                }
            }
        }
        // Die without finishing: what is buffered in this process is lost,
        // as in a crash.
        std::mem::forget(log);
        let bytes = std::fs::read(&path.0)?;
        let (last_len, last_count) = flushes[flushes.len() - 1];
        assert!(flushes.len() > 20, "flushed {} times", flushes.len());
        assert_eq!(bytes.len() as u64, last_len);

        // The whole interrupted file: everything up to the last flush. The
        // strict reader yields the same messages, then reports the missing
        // end; the lenient one (no end magic required) just ends.
        let (counts, _) = lenient_counts(&bytes);
        assert_eq!(total(&counts), last_count);
        let strict: Vec<_> = match mcap::MessageStream::new(&bytes) {
            Ok(stream) => stream.collect(),
            Err(e) => vec![Err(e)],
        };
        assert!(
            matches!(strict.last(), Some(Err(_))),
            "strict reader sees the cut"
        );
        assert_eq!(strict.iter().filter(|m| m.is_ok()).count(), last_count);

        // Cut at arbitrary offsets: every message of the chunks wholly before
        // the cut, and none of a chunk that is cut.
        let mut offsets: Vec<usize> = (0..bytes.len()).step_by(997).collect();
        offsets.extend(flushes.iter().map(|&(len, _)| len as usize));
        for cut in offsets {
            let (counts, _) = lenient_counts(&bytes[..cut]);
            let got = total(&counts);
            let Some(at) = flushes.iter().rposition(|&(len, _)| len as usize <= cut) else {
                assert_eq!(got, 0, "cut inside the header");
                continue;
            };
            let low = flushes[at].1;
            let high = flushes.get(at + 1).map_or(low, |f| f.1);
            assert!(
                got == low || (got == high && cut > flushes[at].0 as usize),
                "cut at {cut}: {got} messages, expected {low} (or {high} when only \
                 the message index of the next chunk is cut)"
            );
            if cut == flushes[at].0 as usize {
                assert_eq!(got, low, "cut exactly at a flush");
            }
        }

        // The same through the std::io reader with the end magic not required.
        let cut = bytes.len() * 2 / 3;
        let at = flushes
            .iter()
            .rposition(|&(len, _)| len as usize <= cut)
            .ok_or("cut before the header")?;
        let mut ok = 0;
        let mut error = None;
        let reader = mcap::io::MessageReader::new_with_options(
            std::io::Cursor::new(&bytes[..cut]),
            LinearReaderOptions::default().with_skip_end_magic(true),
        );
        for m in reader {
            match m {
                Ok(_) => ok += 1,
                Err(e) => error = Some(e),
            }
        }
        assert!(
            ok == flushes[at].1 || ok == flushes[at + 1].1,
            "{ok} messages"
        );
        assert!(error.is_some(), "the cut is reported after the messages");
        Ok(())
    }

    #[test]
    fn errors_are_values() -> Result<(), Box<dyn std::error::Error>> {
        let path = TestPath::new("errors");
        let mut log = McapLog::create(&path.0)?;
        assert!(matches!(
            log.channel("/x", "X", "{not json"),
            Err(LogError::BadSchema { .. })
        ));
        assert!(matches!(
            log.write(ChannelId(7), 0, b"{}"),
            Err(LogError::UnknownChannel(7))
        ));
        let missing = std::path::Path::new("/nonexistent-dir/x.mcap");
        let e = McapLog::create(missing)
            .map(|_| ())
            .err()
            .ok_or("created")?;
        assert!(e.to_string().contains("/nonexistent-dir/x.mcap"), "{e}");
        Ok(())
    }

    #[test]
    fn uncompressed_and_lz4_read_back() -> Result<(), Box<dyn std::error::Error>> {
        for compression in [Compression::None, Compression::Lz4] {
            let path = TestPath::new("compression");
            let options = LogOptions {
                compression,
                ..LogOptions::default()
            };
            let mut log = McapLog::create_with(&path.0, options)?;
            let a = log.channel("/a", "A", SCHEMA)?;
            for i in 0..500 {
                log.write(a, i * 1_000_000, b"{\"v\":2}")?;
            }
            drop(log);
            let bytes = std::fs::read(&path.0)?;
            assert_eq!(mcap::MessageStream::new(&bytes)?.count(), 500);
        }
        Ok(())
    }
}
