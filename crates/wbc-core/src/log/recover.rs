//! Rewrites a log cut short (a killed process, a full disk) into a complete,
//! indexed MCAP file holding every message of its complete chunks, and the
//! attachments (the robot's URDF) and metadata records before the cut.

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use super::LogError;

/// What a recovery found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Recovered {
    /// Messages copied to the output.
    pub messages: u64,
    /// Attachments and metadata records copied to the output.
    pub attachments: u64,
    pub metadata: u64,
    /// Why reading stopped before the end of the input, if it did (the cut).
    pub cut: Option<String>,
}

/// Copies every readable message of `input` to a new, finished `output`.
pub fn recover(input: &Path, output: &Path) -> Result<Recovered, LogError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| LogError::Io { path, source }
    };
    let mcap = |path: &Path| {
        let path = path.to_path_buf();
        move |source| LogError::Mcap { path, source }
    };
    let bytes = std::fs::read(input).map_err(io(input))?;
    if !bytes.starts_with(mcap::MAGIC) {
        return Err(LogError::NotMcap {
            path: input.to_path_buf(),
        });
    }
    let stream =
        mcap::MessageStream::new_with_options(&bytes, mcap::read::Options::IgnoreEndMagic.into())
            .map_err(mcap(input))?;
    let file = File::create(output).map_err(io(output))?;
    let mut writer = mcap::WriteOptions::new()
        .library(concat!(
            "wbc-core/",
            env!("CARGO_PKG_VERSION"),
            " (recovered)"
        ))
        .create(BufWriter::new(file))
        .map_err(mcap(output))?;
    let mut found = Recovered {
        messages: 0,
        attachments: 0,
        metadata: 0,
        cut: None,
    };
    for message in stream {
        match message {
            Ok(m) => {
                writer.write(&m).map_err(mcap(output))?;
                found.messages += 1;
            }
            Err(e) => {
                found.cut = Some(e.to_string());
                break;
            }
        }
    }
    // Attachments and metadata are records of their own, outside the chunks:
    // each one read whole before the cut is kept.
    let records = mcap::read::LinearReader::new_with_options(
        &bytes,
        mcap::read::Options::IgnoreEndMagic.into(),
    )
    .map_err(mcap(input))?;
    for record in records.map_while(Result::ok) {
        match record {
            mcap::records::Record::Attachment { header, data, .. } => {
                let attachment = mcap::Attachment {
                    log_time: header.log_time,
                    create_time: header.create_time,
                    name: header.name,
                    media_type: header.media_type,
                    data,
                };
                writer.attach(&attachment).map_err(mcap(output))?;
                found.attachments += 1;
            }
            mcap::records::Record::Metadata(m) => {
                writer.write_metadata(&m).map_err(mcap(output))?;
                found.metadata += 1;
            }
            _ => {}
        }
    }
    // A writer that was killed between two records leaves a file that reads to
    // its end without an error, but without the footer and closing magic of a
    // finished one: that is a cut too.
    if found.cut.is_none() && !bytes.ends_with(mcap::MAGIC) {
        found.cut = Some("no footer after the last complete record".to_owned());
    }
    writer.finish().map_err(mcap(output))?;
    Ok(found)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::McapLog;

    #[test]
    fn a_cut_log_is_rewritten_complete() {
        let dir = std::env::temp_dir().join(format!("wbc-recover-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let (whole, cut, out) = (dir.join("a.mcap"), dir.join("b.mcap"), dir.join("c.mcap"));
        let mut log = McapLog::create(&whole).expect("log");
        let ch = log
            .channel("/x", "x", r#"{"type": "object"}"#)
            .expect("channel");
        log.attach("robot.urdf", "application/xml", b"<robot name=\"r\"/>", 0)
            .expect("attach");
        for k in 0..5000u64 {
            log.write(ch, k * 1_000_000, br#"{"v": 1}"#).expect("write");
        }
        log.flush().expect("flush");
        drop(log);
        // Cut inside the summary: every chunk stays, the index is gone.
        let bytes = std::fs::read(&whole).expect("read");
        std::fs::write(&cut, &bytes[..bytes.len() - 200]).expect("cut");
        let found = recover(&cut, &out).expect("recover");
        assert_eq!(found.messages, 5000);
        let out_bytes = std::fs::read(&out).expect("output");
        let summary = mcap::Summary::read(&out_bytes)
            .expect("indexed")
            .expect("summary");
        let stats = summary.stats.expect("stats");
        assert_eq!((stats.message_count, stats.attachment_count), (5000, 1));
        assert_eq!((found.attachments, found.metadata), (1, 0));
        let attachment = mcap::read::attachment(&out_bytes, &summary.attachment_indexes[0])
            .expect("the attachment");
        assert_eq!(
            (attachment.name.as_str(), &attachment.data[..]),
            ("robot.urdf", &b"<robot name=\"r\"/>"[..])
        );
        assert_eq!(
            mcap::MessageStream::new(&out_bytes)
                .expect("strict")
                .count(),
            5000
        );
        // Cut after the last chunk, as a killed writer leaves it: every message,
        // and the cut is reported (the input is not complete).
        let whole_bytes = std::fs::read(&whole).expect("read");
        let index = mcap::Summary::read(&whole_bytes)
            .expect("indexed")
            .expect("summary");
        let last = index.chunk_indexes.last().expect("a chunk");
        let end = last.chunk_start_offset + last.chunk_length + last.message_index_length;
        std::fs::write(&cut, &whole_bytes[..end as usize]).expect("cut");
        let found = recover(&cut, &out).expect("recover");
        assert_eq!(found.messages, 5000);
        assert!(found.cut.is_some(), "{found:?}");
        // The whole file is complete.
        let found = recover(&whole, &out).expect("recover");
        assert_eq!(
            (found.messages, found.attachments, found.cut),
            (5000, 1, None)
        );
        // Not an MCAP file at all: a clear error naming it.
        std::fs::write(&cut, b"not a log").expect("write");
        let e = recover(&cut, &out).expect_err("refused");
        assert!(e.to_string().contains("b.mcap"), "{e}");
        std::fs::remove_dir_all(&dir).expect("clean");
    }
}
