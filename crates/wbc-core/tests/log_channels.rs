//! Channels of any encoding, attachments and wall-clock log times, read back
//! with the `mcap` crate.

use std::collections::BTreeMap;

use wbc_core::log::{unix_now_ns, Encoding, McapLog, TelemetryLog};

type TestResult = Result<(), Box<dyn std::error::Error>>;

fn temp_path(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("wbc-{}-{name}.mcap", std::process::id()))
}

#[test]
fn protobuf_channel_and_attachment() -> TestResult {
    let path = temp_path("encoded");
    let mut log = McapLog::create(&path)?;
    let encoding = Encoding {
        schema_name: "foxglove.FrameTransforms",
        schema_encoding: "protobuf",
        schema: b"\x0a\x00",
        message_encoding: "protobuf",
    };
    let ch = log.encoded_channel("/tf", encoding, &BTreeMap::new())?;
    assert_eq!(log.encoded_channel("/tf", encoding, &BTreeMap::new())?, ch);
    log.write(ch, 7, b"\x01\x02")?;
    log.attach("robot.urdf", "application/xml", b"<robot/>", 5)?;
    log.write(ch, 9, b"\x03")?;
    log.finish()?;

    let bytes = std::fs::read(&path)?;
    std::fs::remove_file(&path)?;
    let messages: Vec<_> = mcap::MessageStream::new(&bytes)?.collect::<Result<_, _>>()?;
    assert_eq!(messages.len(), 2);
    let m = &messages[0];
    assert_eq!(m.channel.topic, "/tf");
    assert_eq!(m.channel.message_encoding, "protobuf");
    let schema = m.channel.schema.as_ref().ok_or("no schema")?;
    assert_eq!(
        (schema.name.as_str(), schema.encoding.as_str()),
        ("foxglove.FrameTransforms", "protobuf")
    );
    assert_eq!(&*schema.data, b"\x0a\x00");
    assert_eq!((m.log_time, &*m.data), (7, &b"\x01\x02"[..]));
    assert_eq!(
        (messages[1].log_time, &*messages[1].data),
        (9, &b"\x03"[..])
    );

    let summary = mcap::Summary::read(&bytes)?.ok_or("no summary")?;
    let (index,) = match summary.attachment_indexes.as_slice() {
        [i] => (i,),
        other => return Err(format!("{} attachments", other.len()).into()),
    };
    let attachment = mcap::read::attachment(&bytes, index)?;
    assert_eq!(attachment.name, "robot.urdf");
    assert_eq!(attachment.media_type, "application/xml");
    assert_eq!(attachment.log_time, 5);
    assert_eq!(&*attachment.data, b"<robot/>");
    Ok(())
}

#[test]
fn telemetry_log_times_start_at_the_origin() -> TestResult {
    let path = temp_path("origin");
    let mut log = TelemetryLog::create(&path, &["j"], &["t"])?;
    let origin = unix_now_ns();
    // Some time after 2020 and before 2100.
    assert!((1_577_836_800_000_000_000..4_102_444_800_000_000_000).contains(&origin));
    log.set_time_origin_ns(origin);
    assert_eq!(log.log_time_ns("/com", 0.5)?, origin + 500_000_000);
    assert!(log.log_time_ns("/com", -1.0).is_err());
    log.com(0.25, &[0.0; 3], &[0.0; 3])?;
    log.finish()?;
    let bytes = std::fs::read(&path)?;
    std::fs::remove_file(&path)?;
    let messages: Vec<_> = mcap::MessageStream::new(&bytes)?.collect::<Result<_, _>>()?;
    let [m] = messages.as_slice() else {
        return Err(format!("{} messages", messages.len()).into());
    };
    assert_eq!(m.log_time, origin + 250_000_000);
    Ok(())
}
