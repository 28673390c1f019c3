//! Run recordings in MCAP: one file per run, written crash-safe, read back for metrics and export.
//!
//! - [`messages`]: the message of each channel and the JSON form it is written in.
//! - [`log_event`]: `/events` as a `foxglove.Log`.
//! - [`schema`]: each channel's JSON Schema, generated from its messages' JSON form.
//! - [`legacy`]: the channels recording formats 1 and 2 wrote differently, read back.
//! - [`metadata`]: the run's metadata records (rig, variant, excitation, run, software).
//! - [`writer`]: [`RunRecorder`], which writes `<run>.mcap.partial` and renames it when finished.
//! - [`task`]: [`RecorderHandle`], a recorder on its own thread behind a bounded queue, for async
//!   callers.
//! - [`reader`]: [`Recording`], a finished or crashed file read back into typed messages.
//! - [`size`]: [`RecordingRate`], how large a run's recording will be, known before the run.
//!
//! The contract with the run engine and the report:
//! - Times in messages (`t_s`) are seconds on the run time base, zero at `RunInfo::t0_unix_ns`;
//!   sensor samples carry the DAQ's time `t0 + counter / f_s` on that base. The MCAP `log_time`
//!   is ns since the Unix epoch: the receive (or send) time for raw frames, the sample time for
//!   sensors, the time of the event otherwise.
//! - The metrics window is `ExcitationInfo::window_s()` on the run time base; the tire load is
//!   `RigInfo::tire_stiffness_n_per_m * tire_deflection_m`.
//! - From async code, record through a [`RecorderHandle`] (its own OS thread, bounded queue,
//!   counted drops), never call [`RunRecorder`] on a tokio worker: a chunk close compresses and
//!   fsyncs.
//! - A file is `<run>.mcap.partial` until `finish` renames it: a `.partial` is a run that did not
//!   end cleanly, and [`Recording::open`] reads it up to its last whole chunk.

pub mod legacy;
pub mod log_event;
pub mod messages;
pub mod metadata;
pub mod reader;
pub mod schema;
pub mod size;
pub mod task;
pub mod writer;

pub use messages::{
    ActuatorCommandMsg, ActuatorStatusMsg, CanData, CanFrameMsg, DiagnosticsMsg, Direction,
    EventKind, EventMsg, OilTemperatureMsg, RecordMessage, SensorSample, Severity, Topic,
};
pub use metadata::{
    ExcitationInfo, ImportInfo, MetadataError, RecordingEnd, RigInfo, RunInfo, RunMetadata,
    SoftwareInfo, VariantInfo,
};
pub use reader::{ReadEnd, ReadError, Recording, Stamped, Topics};
pub use size::RecordingRate;
pub use task::{RecordItem, RecorderHandle, RecorderSender};
pub use writer::{AttachmentFile, RecorderOptions, RunRecorder, WriteError, partial_path};
