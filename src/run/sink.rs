//! Where a run's messages go: the recording, written either on the run task itself (virtual
//! time: lossless, and the clock cannot run on while a chunk is compressed) or through the
//! recorder thread's bounded queue (real time: the control loop never waits on the disk, drops
//! are counted).

use std::path::{Path, PathBuf};

use crate::record::{
    AttachmentFile, RecordItem, RecorderHandle, RecorderOptions, RunMetadata, RunRecorder,
    WriteError,
};

/// Queue length of the recorder thread: about 2 s of a stalled disk at the rig's message rate.
const QUEUE_CAPACITY: usize = 16384;

enum Inner {
    Inline {
        recorder: Box<RunRecorder>,
        /// The first write error; after it nothing more is written.
        failed: Option<WriteError>,
        dropped: u64,
    },
    Threaded(RecorderHandle),
}

/// The recording of one run, open.
pub struct Sink {
    inner: Inner,
    partial_path: PathBuf,
}

impl Sink {
    /// Creates `<out>.partial` with its metadata and attachments.
    pub fn create(
        out: &Path,
        meta: &RunMetadata,
        attachments: &[AttachmentFile],
        inline: bool,
    ) -> Result<Self, WriteError> {
        // Inline (virtual time): chunks still close every second of log time, so a killed
        // process leaves a readable file, but they are not fsync'd one by one: a simulated run
        // has no power to lose, and 17 fsyncs would cost more than the run. `finish` still
        // fsyncs the file and its directory.
        let options = RecorderOptions {
            fsync_chunks: !inline,
            ..RecorderOptions::default()
        };
        let mut recorder = RunRecorder::create_with(out, meta, &options)?;
        for a in attachments {
            recorder.attach(a)?;
        }
        let partial_path = recorder.partial_path().to_path_buf();
        let inner = if inline {
            Inner::Inline {
                recorder: Box::new(recorder),
                failed: None,
                dropped: 0,
            }
        } else {
            Inner::Threaded(RecorderHandle::spawn(recorder, QUEUE_CAPACITY)?)
        };
        Ok(Self {
            inner,
            partial_path,
        })
    }

    /// The `.partial` file being written.
    pub fn partial_path(&self) -> &Path {
        &self.partial_path
    }

    /// Records one message; a full queue drops it (counted).
    pub fn record(&mut self, item: RecordItem) {
        match &mut self.inner {
            Inner::Inline {
                recorder,
                failed,
                dropped,
            } => {
                if failed.is_some() {
                    *dropped += 1;
                    return;
                }
                if let Err(e) = item.write_to(recorder) {
                    *dropped += 1;
                    *failed = Some(e);
                }
            }
            Inner::Threaded(handle) => {
                handle.record(item);
            }
        }
    }

    /// Records a message that must not be dropped (events), waiting for room in the queue.
    pub async fn record_reliably(&mut self, item: RecordItem) {
        match &mut self.inner {
            Inner::Threaded(handle) => {
                handle.sender().record_reliably(item).await;
            }
            Inner::Inline { .. } => self.record(item),
        }
    }

    /// Messages dropped so far.
    pub fn dropped(&self) -> u64 {
        match &self.inner {
            Inner::Inline { dropped, .. } => *dropped,
            Inner::Threaded(handle) => handle.dropped(),
        }
    }

    /// Writes what is queued, the summary, and renames the file to its final name.
    pub async fn finish(self) -> Result<PathBuf, WriteError> {
        match self.inner {
            Inner::Inline {
                recorder,
                failed,
                dropped,
            } => match failed {
                Some(e) => Err(e),
                None => recorder.finish_with_drops(dropped),
            },
            Inner::Threaded(handle) => handle.finish().await,
        }
    }
}
