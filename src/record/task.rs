//! The recorder's own thread: async tasks hand messages to a bounded queue and never wait on the
//! disk; one OS thread (not a tokio worker) owns the [`RunRecorder`] and does the file I/O.
//!
//! A full queue drops the message instead of stalling the control loop, and counts the drop. The
//! count is recorded: the writer stamps the current total into every `/diagnostics` message it
//! writes (`recorder_dropped`) and into the `recording_end` metadata at `finish`.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::thread::JoinHandle;

use tokio::sync::{mpsc, oneshot};

use super::messages::{
    ActuatorCommandMsg, ActuatorStatusMsg, CanFrameMsg, DiagnosticsMsg, EventMsg,
    OilTemperatureMsg, SensorSample,
};
use super::writer::{RunRecorder, WriteError};

/// One message for the recording, with its `log_time` (ns since the Unix epoch).
#[derive(Debug, Clone, PartialEq)]
pub enum RecordItem {
    /// A raw frame, for `/can/frames`.
    Frame(u64, CanFrameMsg),
    /// An assembled sample, for `/sensors`.
    Sensor(u64, SensorSample),
    /// A command sent, for `/actuator/command`.
    Command(u64, ActuatorCommandMsg),
    /// A status received, for `/actuator/status`.
    Status(u64, ActuatorStatusMsg),
    /// An event, for `/events`.
    Event(u64, EventMsg),
    /// A diagnostics report, for `/diagnostics`.
    Diagnostics(u64, DiagnosticsMsg),
    /// An oil-temperature reading, for `/oil_temperature`.
    Oil(u64, OilTemperatureMsg),
}

impl RecordItem {
    /// Writes the message on its channel.
    pub fn write_to(&self, recorder: &mut RunRecorder) -> Result<(), WriteError> {
        match self {
            RecordItem::Frame(t, m) => recorder.write_frame(*t, m),
            RecordItem::Sensor(t, m) => recorder.write_sensor(*t, m),
            RecordItem::Command(t, m) => recorder.write_command(*t, m),
            RecordItem::Status(t, m) => recorder.write_status(*t, m),
            RecordItem::Event(t, m) => recorder.write_event(*t, m),
            RecordItem::Diagnostics(t, m) => recorder.write_diagnostics(*t, m),
            RecordItem::Oil(t, m) => recorder.write_oil_temperature(*t, m),
        }
    }
}

enum Command {
    Record(RecordItem),
    Flush,
    Finish(oneshot::Sender<Result<PathBuf, WriteError>>),
}

/// The sending side, cheap to clone into every task that records.
#[derive(Clone)]
pub struct RecorderSender {
    tx: mpsc::Sender<Command>,
    dropped: Arc<AtomicU64>,
}

impl RecorderSender {
    /// Queues a message without waiting. Returns false, and counts a drop, if the queue is full
    /// or the writer has stopped.
    pub fn record(&self, item: RecordItem) -> bool {
        match self.tx.try_send(Command::Record(item)) {
            Ok(()) => true,
            Err(_) => {
                self.dropped.fetch_add(1, Ordering::Relaxed);
                false
            }
        }
    }

    /// Queues a message that must not be dropped (events), waiting for room. Returns false, and
    /// counts a drop, only if the writer has stopped.
    pub async fn record_reliably(&self, item: RecordItem) -> bool {
        match self.tx.send(Command::Record(item)).await {
            Ok(()) => true,
            Err(_) => {
                self.dropped.fetch_add(1, Ordering::Relaxed);
                false
            }
        }
    }

    /// Messages dropped so far.
    pub fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }
}

/// A [`RunRecorder`] running on its own thread. Dropping the handle without `finish` stops the
/// thread and leaves the `.partial` file, as a crash would (but with its summary written).
pub struct RecorderHandle {
    sender: RecorderSender,
    partial_path: PathBuf,
    thread: Option<JoinHandle<()>>,
}

impl RecorderHandle {
    /// Moves the recorder onto a new thread with a queue of `capacity` messages. At 1 kHz on
    /// five channels plus ~4000 frames/s, 16384 holds about 2 s of a stalled disk.
    pub fn spawn(recorder: RunRecorder, capacity: usize) -> Result<Self, WriteError> {
        let (tx, rx) = mpsc::channel(capacity.max(1));
        let dropped = Arc::new(AtomicU64::new(0));
        let partial_path = recorder.partial_path().to_path_buf();
        let thread_dropped = dropped.clone();
        let thread = std::thread::Builder::new()
            .name("rigd-recorder".into())
            .spawn(move || writer_loop(recorder, rx, thread_dropped))
            .map_err(|source| WriteError::Io {
                path: partial_path.clone(),
                action: "start the recorder thread",
                source,
            })?;
        Ok(Self {
            sender: RecorderSender { tx, dropped },
            partial_path,
            thread: Some(thread),
        })
    }

    /// A sender for a task that records.
    pub fn sender(&self) -> RecorderSender {
        self.sender.clone()
    }

    /// See [`RecorderSender::record`].
    pub fn record(&self, item: RecordItem) -> bool {
        self.sender.record(item)
    }

    /// Messages dropped so far because the queue was full (see [`RecorderSender::dropped`]).
    pub fn dropped(&self) -> u64 {
        self.sender.dropped()
    }

    /// Asks the writer to close its open chunk now (e.g. before a long pause in the data).
    pub async fn flush(&self) {
        // An error here means the writer stopped; `finish` reports why.
        let _ = self.sender.tx.send(Command::Flush).await;
    }

    /// Writes every queued message, then finishes the file (summary, fsync, rename) and returns
    /// its final path. Messages queued after this call are dropped and counted.
    pub async fn finish(mut self) -> Result<PathBuf, WriteError> {
        let (done_tx, done_rx) = oneshot::channel();
        let gone = || WriteError::WriterGone {
            path: self.partial_path.clone(),
        };
        self.sender
            .tx
            .send(Command::Finish(done_tx))
            .await
            .map_err(|_| gone())?;
        let result = done_rx.await.map_err(|_| gone())?;
        if let Some(thread) = self.thread.take() {
            // The thread has sent its result and is about to return; joining is immediate.
            let _ = thread.join();
        }
        result
    }
}

fn writer_loop(
    mut recorder: RunRecorder,
    mut rx: mpsc::Receiver<Command>,
    dropped: Arc<AtomicU64>,
) {
    // After a write error nothing more is written: later messages count as dropped, and
    // `finish` returns the first error.
    let mut failed: Option<WriteError> = None;
    while let Some(command) = rx.blocking_recv() {
        match command {
            Command::Record(mut item) => {
                if failed.is_some() {
                    dropped.fetch_add(1, Ordering::Relaxed);
                    continue;
                }
                // The queue's drops are counted here, not where the message was made.
                if let RecordItem::Diagnostics(_, m) = &mut item {
                    m.recorder_dropped = dropped.load(Ordering::Relaxed);
                }
                if let Err(e) = item.write_to(&mut recorder) {
                    dropped.fetch_add(1, Ordering::Relaxed);
                    failed = Some(e);
                }
            }
            Command::Flush => {
                if failed.is_none()
                    && let Err(e) = recorder.flush()
                {
                    failed = Some(e);
                }
            }
            Command::Finish(done) => {
                // Close the queue first, so that what the senders still push is refused and
                // counted before the count is written.
                rx.close();
                while let Ok(late) = rx.try_recv() {
                    if let Command::Record(_) = late {
                        dropped.fetch_add(1, Ordering::Relaxed);
                    }
                }
                let result = match failed {
                    Some(e) => Err(e),
                    None => recorder.finish_with_drops(dropped.load(Ordering::Relaxed)),
                };
                let _ = done.send(result);
                return;
            }
        }
    }
}
