//! Reading the recordings: each file's bytes, its sha256, the recording, the series, the run's
//! metrics and the actuator's tracking error, or the reason it cannot enter the report. Files are read on a few threads (the work is
//! decompression and JSON decoding, independent per file); the results keep the listing's order,
//! so the report does not depend on which thread finished first.

use std::sync::atomic::{AtomicUsize, Ordering};

use super::folder::{FileKind, FoundFile, repeat_from_file_name, run_id_from_path};
use super::model::{Excluded, RunId, UsedRun};
use super::tracking::tracking_error;
use crate::record::{Recording, Topic, Topics};
use crate::series::run_metrics_of;

/// What became of one file under `runs/`.
#[derive(Debug, Clone, PartialEq)]
pub enum Loaded {
    /// A recording whose metrics enter the figures.
    Used(Box<UsedRun>),
    /// A recording found that does not enter the figures, with why.
    Excluded(Excluded),
    /// Not a recording of the layout; the text says what it is.
    Ignored(String),
}

/// One file's outcome and anything odd noticed on the way.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedFile {
    /// What became of the file.
    pub outcome: Loaded,
    /// Anything odd noticed that did not exclude it.
    pub warnings: Vec<String>,
}

/// Loads every file, on up to `threads` threads (at least one), in the order given.
pub fn load_all(files: &[FoundFile], threads: usize) -> Vec<LoadedFile> {
    let threads = threads.clamp(1, files.len().max(1));
    let next = AtomicUsize::new(0);
    let mut results: Vec<(usize, LoadedFile)> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads)
            .map(|_| {
                scope.spawn(|| {
                    let mut done = Vec::new();
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        let Some(file) = files.get(i) else { break };
                        done.push((i, load_one(file)));
                    }
                    done
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|w| match w.join() {
                Ok(done) => done,
                // load_one does not panic on bad data; if it ever does, say so, don't hide it.
                Err(panic) => std::panic::resume_unwind(panic),
            })
            .collect()
    });
    results.sort_by_key(|(i, _)| *i);
    results.into_iter().map(|(_, r)| r).collect()
}

pub use rig_core::digest::sha256_hex;

/// One file: read it, check it, compute its metrics.
pub fn load_one(file: &FoundFile) -> LoadedFile {
    let mut warnings = Vec::new();
    let path_run = run_id_from_path(&file.rel_path);
    let left_out = |run: Option<RunId>, reason: String, damaged: bool| {
        Loaded::Excluded(Excluded {
            file: file.rel_path.clone(),
            run,
            reason,
            damaged,
        })
    };
    let set_aside = |run, reason| left_out(run, reason, false);
    let excluded = |run, reason| left_out(run, reason, true);
    let (Some(variant), Some(excitation)) = (&file.variant, &file.excitation) else {
        let outcome = Loaded::Ignored(format!(
            "{}: not in runs/<variant>/<excitation>/, ignored",
            file.rel_path
        ));
        return LoadedFile { outcome, warnings };
    };
    match file.kind {
        FileKind::Other => {
            let outcome = Loaded::Ignored(format!("{}: not a recording, ignored", file.rel_path));
            return LoadedFile { outcome, warnings };
        }
        FileKind::Interrupted => {
            let outcome = set_aside(
                path_run,
                "an interrupted attempt the campaign moved aside before redoing the run (not read)"
                    .to_string(),
            );
            return LoadedFile { outcome, warnings };
        }
        FileKind::Finished | FileKind::Partial => {}
    }

    let bytes =
        match rig_core::input_file::read(&file.path, rig_core::input_file::RECORDING_MAX_BYTES) {
            Ok(b) => b,
            Err(e) => {
                let outcome = excluded(path_run, format!("cannot be read: {e}"));
                return LoadedFile { outcome, warnings };
            }
        };
    let sha256 = sha256_hex(&bytes);
    // The metrics need only the samples and the metadata, the tracking error the actuator's
    // commands and status, the drift against temperature the oil's: the raw frames are not
    // decoded.
    let topics = Topics::only(&[
        Topic::Sensors,
        Topic::ActuatorCommand,
        Topic::ActuatorStatus,
        Topic::OilTemperature,
    ]);
    let recording = match Recording::from_bytes_topics(&bytes, &file.rel_path, topics) {
        Ok(r) => r,
        Err(e) => {
            let outcome = excluded(path_run, format!("unreadable recording: {e}"));
            return LoadedFile { outcome, warnings };
        }
    };
    drop(bytes);

    let meta = &recording.metadata;
    let run = RunId {
        variant: variant.clone(),
        excitation: excitation.clone(),
        repeat: meta.run.repeat_index,
    };
    if &meta.variant.name != variant {
        warnings.push(format!(
            "{}: the recording says variant `{}`, its folder `{variant}`; the folder's name is used",
            file.rel_path, meta.variant.name
        ));
    }
    let file_name = file.rel_path.rsplit('/').next().unwrap_or_default();
    if let Some(n) = repeat_from_file_name(file_name)
        && n != run.repeat
    {
        warnings.push(format!(
            "{}: the recording says repeat {}, its file name {n}; the recording's is used",
            file.rel_path, run.repeat
        ));
    }

    if file.kind == FileKind::Partial {
        let outcome = set_aside(
            Some(run),
            format!(
                "incomplete recording (.partial: the run did not end cleanly), {}",
                recording.end
            ),
        );
        return LoadedFile { outcome, warnings };
    }
    if !recording.is_complete() {
        let outcome = excluded(Some(run), format!("the recording is {}", recording.end));
        return LoadedFile { outcome, warnings };
    }

    let (params, series, metrics) = match run_metrics_of(&recording.sensors, meta) {
        Ok(x) => x,
        Err(e) => {
            let outcome = excluded(Some(run), e.to_string());
            return LoadedFile { outcome, warnings };
        }
    };
    if let Some(why) = &metrics.step_unavailable {
        warnings.push(format!(
            "{}: no step-response figures ({why}); its RMS figures are used",
            file.rel_path
        ));
    }
    let commands: Vec<(f64, f64)> = recording
        .commands
        .iter()
        .map(|c| (c.msg.t_s, c.msg.setpoint_m))
        .collect();
    let statuses: Vec<(f64, f64)> = recording
        .statuses
        .iter()
        .map(|s| (s.msg.t_s, s.msg.measured_m))
        .collect();
    let outcome = Loaded::Used(Box::new(UsedRun {
        id: run,
        file: file.rel_path.clone(),
        sha256,
        excitation_kind: meta.excitation.kind.clone(),
        params,
        metrics,
        series,
        tracking: tracking_error(&commands, &statuses, params.window),
        metadata: recording.metadata.clone(),
        oil_start_c: recording.oil_temperatures.iter().find_map(|o| {
            o.msg
                .oil_temperature_c
                .filter(|c| o.msg.oil_temperature_valid && c.is_finite())
        }),
    }));
    LoadedFile { outcome, warnings }
}
