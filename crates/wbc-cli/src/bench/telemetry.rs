//! Telemetry of `wbc bench --mcap`: the loop hands samples to a writer thread
//! through a pool of preallocated buffers, so the loop neither allocates nor
//! does I/O for logging. When the writer falls behind, samples are dropped
//! and counted, never waited for.

use std::path::Path;
use std::sync::mpsc::{self, Receiver, SyncSender, TrySendError};
use std::thread::JoinHandle;

use wbc_core::log::{LogError, TelemetryLog};

/// One step's telemetry.
pub struct Sample {
    pub t: f64,
    pub q: Vec<f64>,
    pub q_cmd: Vec<f64>,
    pub com_desired: [f64; 3],
    pub com: [f64; 3],
}

/// The loop's end of the pipe.
pub struct TelemetrySender {
    free: Receiver<Box<Sample>>,
    full: SyncSender<Box<Sample>>,
    dropped: u64,
}

/// Samples that can be in flight: 256 ms at 1 kHz.
const POOL: usize = 256;

impl TelemetrySender {
    /// Fills a free buffer with `fill` and hands it to the writer; drops the
    /// sample when no buffer is free. Allocates nothing.
    pub fn send(&mut self, fill: impl FnOnce(&mut Sample)) {
        match self.free.try_recv() {
            Ok(mut sample) => {
                fill(&mut sample);
                match self.full.try_send(sample) {
                    Ok(()) => {}
                    Err(TrySendError::Full(_) | TrySendError::Disconnected(_)) => {
                        self.dropped += 1;
                    }
                }
            }
            Err(_) => self.dropped += 1,
        }
    }

    /// Samples dropped so far.
    pub fn dropped(&self) -> u64 {
        self.dropped
    }
}

/// The writer thread; join it after dropping the sender.
pub struct TelemetryWriter {
    handle: JoinHandle<Result<(), LogError>>,
}

impl TelemetryWriter {
    /// Waits for the writer to drain and finish the file.
    pub fn join(self) -> Result<(), String> {
        match self.handle.join() {
            Ok(result) => result.map_err(|e| e.to_string()),
            Err(_) => Err("the telemetry writer thread panicked".to_string()),
        }
    }
}

/// Creates the MCAP file and starts its writer thread.
pub fn start(
    path: &Path,
    joint_names: &[String],
) -> Result<(TelemetrySender, TelemetryWriter), LogError> {
    let names: Vec<&str> = joint_names.iter().map(String::as_str).collect();
    let mut log = TelemetryLog::create(path, &names, &[])?;
    let nq = names.len();
    let (free_tx, free_rx) = mpsc::sync_channel::<Box<Sample>>(POOL);
    let (full_tx, full_rx) = mpsc::sync_channel::<Box<Sample>>(POOL);
    for _ in 0..POOL {
        let sample = Box::new(Sample {
            t: 0.0,
            q: vec![0.0; nq],
            q_cmd: vec![0.0; nq],
            com_desired: [0.0; 3],
            com: [0.0; 3],
        });
        // The channel has room for the whole pool.
        let _ = free_tx.try_send(sample);
    }
    let handle = std::thread::Builder::new()
        .name("wbc-log".into())
        .spawn(move || {
            let mut first_error = None;
            for sample in full_rx {
                if first_error.is_none() {
                    let result = log
                        .joint_state(sample.t, &sample.q, &sample.q_cmd)
                        .and_then(|()| log.com(sample.t, &sample.com_desired, &sample.com));
                    if let Err(e) = result {
                        first_error = Some(e);
                    }
                }
                let _ = free_tx.try_send(sample);
            }
            let finished = log.finish();
            match first_error {
                Some(e) => Err(e),
                None => finished,
            }
        })
        .map_err(|source| LogError::Io {
            path: path.to_path_buf(),
            source,
        })?;
    Ok((
        TelemetrySender {
            free: free_rx,
            full: full_tx,
            dropped: 0,
        },
        TelemetryWriter { handle },
    ))
}
