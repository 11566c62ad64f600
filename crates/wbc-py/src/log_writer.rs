//! The thread that writes a `wbc.McapLogger`'s file: the loop hands it each
//! step's values through a bounded queue and goes on, and it encodes, compresses
//! and writes them in the order they came, without the GIL.
//!
//! The first error (I/O, or a panic caught here) is kept: later jobs are
//! dropped, and every call of the logger from then on raises it.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use wbc_core::log::{ChannelId, Encoding, LogError, McapLog, TelemetryLog};
use wbc_core::Telemetry;

use crate::errors::guarded;
use crate::frames3d::{FrameInput, Frames3d};

/// Why the writer stopped: its message and whether it is an `OSError`.
#[derive(Clone, Debug)]
pub(crate) struct Failure {
    pub(crate) message: String,
    pub(crate) os: bool,
}

impl From<LogError> for Failure {
    fn from(e: LogError) -> Self {
        let os = matches!(e, LogError::Io { .. } | LogError::Mcap { .. });
        Failure {
            message: e.to_string(),
            os,
        }
    }
}

pub(crate) type Reply<T> = SyncSender<Result<T, Failure>>;

/// One controller step on the standard channels.
pub(crate) struct StepRecord {
    pub(crate) t: f64,
    pub(crate) q: Vec<f64>,
    pub(crate) command: Vec<f64>,
    pub(crate) tel: Telemetry,
}

/// What the writer thread is asked to do, in order.
pub(crate) enum Job {
    /// The standard channels, for these joints and tasks, at this time origin.
    Open(Vec<String>, Vec<String>, u64, Reply<()>),
    Step(Box<StepRecord>),
    /// Sets up the 3D messages.
    Frames3d(Box<Frames3d>, Reply<()>),
    Frame(Box<FrameInput>),
    Channel(ChannelSpec, Reply<u16>),
    Write(u16, u64, Vec<u8>, Reply<()>),
    Attach(String, String, Vec<u8>, u64, Reply<()>),
    Flush(Reply<()>),
    Finish(Reply<()>),
    /// Steps and frames queued together: one wake-up of the writer for many.
    Batch(Vec<Job>),
    /// A job that panics, to test that no panic escapes the writer.
    #[cfg(test)]
    Panic,
}

/// A channel of one's own.
pub(crate) struct ChannelSpec {
    pub(crate) topic: String,
    pub(crate) schema_name: String,
    pub(crate) schema_encoding: String,
    pub(crate) schema: Vec<u8>,
    pub(crate) message_encoding: String,
}

enum Log {
    Created(McapLog),
    Open(TelemetryLog),
    Finished,
}

impl Log {
    fn mcap(&mut self) -> Result<&mut McapLog, LogError> {
        match self {
            Log::Created(log) => Ok(log),
            Log::Open(log) => Ok(log.log_mut()),
            Log::Finished => Err(LogError::Finished),
        }
    }
}

/// The loop's end of the writer: the queue, the first failure, the thread.
pub(crate) struct Writer {
    tx: Option<SyncSender<Job>>,
    failed: Arc<AtomicBool>,
    failure: Arc<Mutex<Option<Failure>>>,
    thread: Option<JoinHandle<()>>,
}

impl Writer {
    /// Starts the thread that writes `log`, with a queue of `capacity` jobs.
    pub(crate) fn start(log: McapLog, capacity: usize) -> std::io::Result<Writer> {
        let (tx, rx) = sync_channel(capacity.max(1));
        let failed = Arc::new(AtomicBool::new(false));
        let failure = Arc::new(Mutex::new(None));
        let (f, fl) = (Arc::clone(&failed), Arc::clone(&failure));
        let thread = std::thread::Builder::new()
            .name("wbc-mcap-writer".into())
            .spawn(move || run(Log::Created(log), &rx, &f, &fl))?;
        Ok(Writer {
            tx: Some(tx),
            failed,
            failure,
            thread: Some(thread),
        })
    }

    /// The writer's failure, if it failed (cheap when it did not).
    pub(crate) fn failure(&self) -> Option<Failure> {
        if !self.failed.load(Ordering::Acquire) {
            return None;
        }
        self.failure
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
    }

    /// Queues `job`, waiting for room; false when the writer is gone.
    pub(crate) fn send(&self, job: Job) -> bool {
        self.tx.as_ref().is_some_and(|tx| tx.send(job).is_ok())
    }

    /// Queues the job `make` builds around a reply channel and waits for the reply.
    pub(crate) fn call<T>(&self, make: impl FnOnce(Reply<T>) -> Job) -> Result<T, Failure> {
        let (reply, answer) = sync_channel(1);
        if !self.send(make(reply)) {
            return Err(self.gone());
        }
        answer.recv().unwrap_or_else(|_| Err(self.gone()))
    }

    fn gone(&self) -> Failure {
        self.failure().unwrap_or(Failure {
            message: "the log's writer has stopped".into(),
            os: false,
        })
    }

    /// Finishes the file after every queued job and ends the thread.
    pub(crate) fn finish(&mut self) -> Result<(), Failure> {
        let result = if self.tx.is_some() {
            self.call(Job::Finish)
        } else {
            Ok(())
        };
        self.tx = None;
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
        match self.failure() {
            Some(f) => Err(f),
            None => result,
        }
    }
}

impl Drop for Writer {
    fn drop(&mut self) {
        // Errors cannot be reported from drop; finish() reports them.
        let _ = self.finish();
    }
}

fn run(mut log: Log, rx: &Receiver<Job>, failed: &AtomicBool, failure: &Mutex<Option<Failure>>) {
    let mut frames: Option<Frames3d> = None;
    let fail = |f: Failure| {
        let mut slot = failure.lock().unwrap_or_else(|e| e.into_inner());
        if slot.is_none() {
            *slot = Some(f);
        }
        failed.store(true, Ordering::Release);
    };
    let mut finished = false;
    while let Ok(job) = rx.recv() {
        let jobs = match job {
            Job::Batch(jobs) => jobs,
            job => vec![job],
        };
        for job in jobs {
            finished = matches!(job, Job::Finish(_));
            if failed.load(Ordering::Acquire) {
                // Still answer, so that no caller waits forever.
                let f = failure.lock().unwrap_or_else(|e| e.into_inner()).clone();
                if let Some(f) = f {
                    reply_failure(job, f);
                }
                if finished {
                    let _ = log.mcap().map(McapLog::finish);
                }
            } else {
                match guarded(|| handle(&mut log, &mut frames, job)) {
                    Ok(Ok(())) => {}
                    Ok(Err(f)) => fail(f),
                    Err(panic) => fail(Failure {
                        message: panic,
                        os: false,
                    }),
                }
            }
            if finished {
                break;
            }
        }
        if finished {
            break;
        }
    }
    // The queue closed without a finish (the logger dropped): finish the file.
    if let Ok(log) = log.mcap() {
        let _ = log.finish();
    }
}

fn reply_failure(job: Job, f: Failure) {
    match job {
        Job::Open(.., r) | Job::Frames3d(_, r) | Job::Write(.., r) => drop(r.send(Err(f))),
        Job::Attach(.., r) | Job::Flush(r) | Job::Finish(r) => drop(r.send(Err(f))),
        Job::Channel(_, r) => drop(r.send(Err(f))),
        Job::Step(_) | Job::Frame(_) | Job::Batch(_) => {}
        #[cfg(test)]
        Job::Panic => {}
    }
}

/// Runs one job; an error of a queued step or frame (no one waits for it) is
/// returned to become the writer's failure.
fn handle(log: &mut Log, frames: &mut Option<Frames3d>, job: Job) -> Result<(), Failure> {
    /// A call's error is the caller's to raise; the writer goes on.
    fn answer<T>(reply: Reply<T>, result: Result<T, Failure>) -> Result<(), Failure> {
        let _ = reply.send(result);
        Ok(())
    }
    match job {
        Job::Step(s) => match log {
            Log::Open(l) => Ok(l.controller_step(s.t, &s.q, &s.command, &s.tel)?),
            _ => Err(LogError::Finished.into()),
        },
        Job::Frame(x) => {
            let Some(f) = frames.as_mut() else {
                return Ok(());
            };
            let (tf, scene) = f.encode(&x).map_err(|e| Failure {
                message: format!("3D frames at t = {} s: {e}", x.t),
                os: false,
            })?;
            let mcap = log.mcap()?;
            mcap.write(f.tf, x.time_ns, &tf)?;
            mcap.write(f.scene, x.time_ns, &scene)?;
            Ok(())
        }
        Job::Open(joints, tasks, origin, reply) => {
            let result = open(log, &joints, &tasks, origin);
            answer(reply, result)
        }
        Job::Frames3d(builder, reply) => {
            let result = log.mcap().map_err(Failure::from).and_then(|l| {
                // An unknown channel is refused here, not at the first frame's write.
                match [builder.tf, builder.scene]
                    .into_iter()
                    .find(|&c| !l.has_channel(c))
                {
                    Some(c) => Err(Failure {
                        message: format!(
                            "add_3d: channel {} is not one of this log's (add_channel gives them)",
                            c.raw()
                        ),
                        os: false,
                    }),
                    None => Ok(()),
                }
            });
            if result.is_ok() {
                *frames = Some(*builder);
            }
            answer(reply, result)
        }
        Job::Channel(c, reply) => {
            let encoding = Encoding {
                schema_name: &c.schema_name,
                schema_encoding: &c.schema_encoding,
                schema: &c.schema,
                message_encoding: &c.message_encoding,
            };
            let result = log.mcap().and_then(|l| {
                l.encoded_channel(&c.topic, encoding, &Default::default())
                    .map(ChannelId::raw)
            });
            answer(reply, result.map_err(Failure::from))
        }
        Job::Write(channel, time, data, reply) => {
            let result = log
                .mcap()
                .and_then(|l| l.write(ChannelId::from_raw(channel), time, &data));
            answer(reply, result.map_err(Failure::from))
        }
        Job::Attach(name, media_type, data, time, reply) => {
            let result = log
                .mcap()
                .and_then(|l| l.attach(&name, &media_type, &data, time));
            answer(reply, result.map_err(Failure::from))
        }
        Job::Flush(reply) => {
            let result = log.mcap().and_then(McapLog::flush);
            answer(reply, result.map_err(Failure::from))
        }
        Job::Batch(jobs) => jobs
            .into_iter()
            .try_for_each(|job| handle(log, frames, job)),
        #[cfg(test)]
        Job::Panic => panic!("a test's panic"),
        Job::Finish(reply) => {
            let result = match std::mem::replace(log, Log::Finished) {
                Log::Created(mut l) => l.finish(),
                Log::Open(mut l) => l.finish(),
                Log::Finished => Ok(()),
            };
            answer(reply, result.map_err(Failure::from))
        }
    }
}

fn open(log: &mut Log, joints: &[String], tasks: &[String], origin: u64) -> Result<(), Failure> {
    match std::mem::replace(log, Log::Finished) {
        Log::Created(mcap) => {
            let joints: Vec<&str> = joints.iter().map(String::as_str).collect();
            let tasks: Vec<&str> = tasks.iter().map(String::as_str).collect();
            let mut open = TelemetryLog::open(mcap, &joints, &tasks)?;
            open.set_time_origin_ns(origin);
            *log = Log::Open(open);
            Ok(())
        }
        other => {
            *log = other;
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Tmp(std::path::PathBuf);

    impl Tmp {
        fn new(name: &str) -> Self {
            let file = format!("wbc-writer-{}-{name}.mcap", std::process::id());
            Tmp(std::env::temp_dir().join(file))
        }
    }

    impl Drop for Tmp {
        fn drop(&mut self) {
            let _ = std::fs::remove_file(&self.0);
            let _ = std::fs::remove_file(self.0.with_extension("recovered.mcap"));
        }
    }

    fn messages(path: &std::path::Path) -> u64 {
        let out = path.with_extension("recovered.mcap");
        let found = wbc_core::log::recover(path, &out).expect("readable");
        assert!(found.cut.is_none(), "{:?}", found.cut);
        found.messages
    }

    fn step(i: usize) -> Job {
        Job::Step(Box::new(StepRecord {
            t: i as f64 * 1e-3,
            q: vec![0.1, 0.2],
            command: vec![0.3, 0.4],
            tel: Telemetry::default(),
        }))
    }

    #[test]
    fn a_queue_of_one_job_loses_nothing_and_keeps_the_order() {
        let path = Tmp::new("order");
        let log = McapLog::create(&path.0).expect("created");
        let mut w = Writer::start(log, 1).expect("started");
        let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        w.call(|r| Job::Open(names(&["a", "b"]), names(&["com"]), 0, r))
            .expect("opened");
        for i in 0..3000 {
            assert!(w.send(step(i)), "queued");
        }
        w.call(Job::Flush).expect("flushed");
        w.finish().expect("finished");
        assert!(!w.send(step(0)), "nothing is queued after finish");
        // Six standard channels a step.
        assert_eq!(messages(&path.0), 6 * 3000);
    }

    #[test]
    fn an_error_of_a_queued_step_is_kept_and_raised_by_every_later_call() {
        let path = Tmp::new("failure");
        let log = McapLog::create(&path.0).expect("created");
        let mut w = Writer::start(log, 4).expect("started");
        // A step before the channels are open cannot be written.
        assert!(w.send(step(0)));
        let f = w.call(Job::Flush).expect_err("the step's failure");
        assert!(f.message.contains("finished"), "{}", f.message);
        assert!(w.failure().is_some());
        assert!(w.send(step(1)), "still queued, then dropped");
        assert!(w.finish().is_err(), "close raises it too");
    }

    #[test]
    fn a_refused_3d_frame_becomes_the_writers_failure() {
        let path = Tmp::new("panic");
        let log = McapLog::create(&path.0).expect("created");
        let mut w = Writer::start(log, 4).expect("started");
        let names = vec!["a".to_string()];
        w.call(|r| Job::Open(names.clone(), vec![], 0, r))
            .expect("opened");
        // A 3D job with a joint vector of the wrong length is refused by the
        // kinematics: the writer reports it.
        let model = Arc::new(
            wbc_core::Model::from_urdf_str(
                r#"<robot name="r"><link name="a"/><link name="b"/>
                <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
                <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#,
            )
            .expect("model"),
        );
        let names3d = crate::frames3d::FrameNames {
            world: "world".into(),
            root: "a".into(),
            right: "a".into(),
            left: "b".into(),
            joints: vec![("a".into(), "b".into())],
        };
        let ids = (ChannelId::from_raw(0), ChannelId::from_raw(0));
        let f3 = Frames3d::new(model, names3d, (0.1, 0.05), ids).expect("frames");
        w.call(|r| Job::Frames3d(Box::new(f3), r)).expect("set up");
        let input = FrameInput {
            t: 0.0,
            time_ns: 0,
            stamp_ns: 0,
            q: vec![0.0; 5],
            root: ([0.0; 3], [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]),
            tel: Telemetry::default(),
        };
        assert!(w.send(Job::Frame(Box::new(input))));
        let f = w.call(Job::Flush).expect_err("the frame's failure");
        assert!(!f.os, "{}", f.message);
        assert!(w.finish().is_err());
    }

    #[test]
    fn a_panic_of_the_writer_becomes_its_failure_and_the_file_is_still_finished() {
        let path = Tmp::new("panic");
        let log = McapLog::create(&path.0).expect("created");
        let mut w = Writer::start(log, 4).expect("started");
        assert!(w.send(Job::Panic));
        let f = w.call(Job::Flush).expect_err("the panic's failure");
        assert!(f.message.contains("a test's panic"), "{}", f.message);
        assert!(f.message.starts_with("internal error"), "{}", f.message);
        assert!(w.finish().is_err());
        assert_eq!(messages(&path.0), 0, "a complete, empty file");
    }
}
