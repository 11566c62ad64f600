//! Telemetry of `wbc bench --mcap`: the loop hands samples to a writer thread
//! through a pool of preallocated buffers, so the loop neither allocates nor
//! does I/O for logging. When the writer falls behind, samples are dropped
//! and counted, never waited for.

use std::path::Path;
use std::sync::mpsc::{self, Receiver, SyncSender, TrySendError};
use std::thread::JoinHandle;

use wbc_core::log::{LogError, TelemetryLog};
use wbc_core::Telemetry;

/// One step's telemetry; positions in the plant's ground frame.
pub struct Sample {
    pub t: f64,
    pub q: Vec<f64>,
    pub q_cmd: Vec<f64>,
    pub com_desired: [f64; 3],
    pub com: [f64; 3],
    pub zmp_desired: [f64; 2],
    pub zmp_measured: [f64; 2],
    pub zmp_left: [f64; 2],
    pub zmp_right: [f64; 2],
    pub zmp_error: [f64; 2],
    pub stabilizer_u: [f64; 2],
    pub com_correction: [f64; 3],
    pub tilt: [f64; 3],
    pub stabilizer_enabled: bool,
    /// The controller's telemetry, for the task errors (by task index).
    pub tasks: Telemetry,
    /// Current and smallest margins (the controller's, section 2.2.3).
    pub margins: [f64; 4],
    /// Current and smallest support margins (`wbc_core::support_margin`).
    pub support_margins: [f64; 2],
}

impl Sample {
    fn new(nq: usize) -> Self {
        Self {
            t: 0.0,
            q: vec![0.0; nq],
            q_cmd: vec![0.0; nq],
            com_desired: [0.0; 3],
            com: [0.0; 3],
            zmp_desired: [0.0; 2],
            zmp_measured: [0.0; 2],
            zmp_left: [0.0; 2],
            zmp_right: [0.0; 2],
            zmp_error: [0.0; 2],
            stabilizer_u: [0.0; 2],
            com_correction: [0.0; 3],
            tilt: [0.0; 3],
            stabilizer_enabled: false,
            tasks: Telemetry::default(),
            margins: [0.0; 4],
            support_margins: [0.0; 2],
        }
    }

    /// Writes the sample on every standard channel.
    fn write(&self, log: &mut TelemetryLog) -> Result<(), LogError> {
        let t = self.t;
        log.joint_state(t, &self.q, &self.q_cmd)?;
        log.com(t, &self.com_desired, &self.com)?;
        log.zmp(
            t,
            &self.zmp_desired,
            &self.zmp_measured,
            &self.zmp_left,
            &self.zmp_right,
        )?;
        log.stabilizer(
            t,
            &self.zmp_error,
            &self.stabilizer_u,
            &self.com_correction,
            &self.tilt,
            self.stabilizer_enabled,
            (&self.tasks.foot_compliance, self.tasks.foot_height_offset),
        )?;
        log.stack_errors(t, &self.tasks)?;
        let robot = [self.tasks.mx_min_robot, self.tasks.my_min_robot];
        log.margins(t, self.margins, self.support_margins, robot)
    }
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
    task_names: &[&str],
) -> Result<(TelemetrySender, TelemetryWriter), LogError> {
    let names: Vec<&str> = joint_names.iter().map(String::as_str).collect();
    let mut log = TelemetryLog::create(path, &names, task_names)?;
    // Log times are the wall clock at the start plus the loop's time.
    log.set_time_origin_ns(wbc_core::log::unix_now_ns());
    let nq = names.len();
    let (free_tx, free_rx) = mpsc::sync_channel::<Box<Sample>>(POOL);
    let (full_tx, full_rx) = mpsc::sync_channel::<Box<Sample>>(POOL);
    for _ in 0..POOL {
        let sample = Box::new(Sample::new(nq));
        // The channel has room for the whole pool.
        let _ = free_tx.try_send(sample);
    }
    let handle = std::thread::Builder::new()
        .name("wbc-log".into())
        .spawn(move || {
            let mut first_error = None;
            for sample in full_rx {
                if first_error.is_none() {
                    if let Err(e) = sample.write(&mut log) {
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
