//! Run recordings in MCAP: one file per run, written crash-safe, read back for metrics and export.
//!
//! - [`messages`]: the message of each channel and its JSON Schema.
//! - [`metadata`]: the run's metadata records (rig, variant, excitation, run, software).
//! - [`writer`]: [`RunRecorder`], which writes `<run>.mcap.partial` and renames it when finished.
//! - [`task`]: [`RecorderHandle`], a recorder on its own thread behind a bounded queue, for async
//!   callers.
//! - [`reader`]: [`Recording`], a finished or crashed file read back into typed messages.

pub mod messages;
pub mod metadata;
pub mod reader;
pub mod task;
pub mod writer;

pub use messages::{
    ActuatorCommandMsg, ActuatorStatusMsg, CanData, CanFrameMsg, DiagnosticsMsg, Direction,
    EventKind, EventMsg, RecordMessage, SensorChannel, SensorSample, Severity, Topic,
};
pub use metadata::{
    ExcitationInfo, MetadataError, RecordingEnd, RigInfo, RunInfo, RunMetadata, SoftwareInfo,
    VariantInfo,
};
pub use reader::{ReadEnd, ReadError, Recording, Stamped};
pub use task::{RecordItem, RecorderHandle, RecorderSender};
pub use writer::{AttachmentFile, RecorderOptions, RunRecorder, WriteError, partial_path};
