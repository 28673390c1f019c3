//! Replay of a drive file: its spec (TOML `kind = "replay"`), the CSV reader, and the resampling
//! to the control rate.
//!
//! The file is CSV, `t_s,displacement_m`: an optional header naming the columns (other columns
//! are ignored, so a file written by `rigd signal` replays as is; without a header the first two
//! columns are time and displacement), `#` comments and blank lines skipped, times strictly
//! increasing from 0. Displacement is scaled the RPC way, `scale * value + offset_m` (a drive
//! file is replayed at a fraction of full level while its response is checked, then at full
//! level). It is replayed through a monotone piecewise cubic ([`super::pchip`]), which never
//! leaves the range of the samples it joins, so the actuator is never asked for more than the
//! file says; velocity and acceleration are its exact derivatives (continuous velocity, an
//! acceleration that jumps at the samples). A file whose interpolant would not be finite (a time
//! step too small for its displacement step, a scaled displacement that overflows) is refused,
//! naming the line. The replay lasts up to the last control tick inside the file. Content above
//! the control rate's Nyquist frequency is not filtered out: the feasibility check sees it as
//! velocity and acceleration.

use super::pchip::{NonFinite, Pchip};
use super::validation::{DriveFileError, ExcitationError, check_fade, check_finite};
use super::{At, Kinematics, Signal, at};
use crate::config::{Issue, Validate, join_path};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// `kind = "replay"`: a drive file, relative to the config file's directory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReplaySpec {
    /// The drive file (CSV `t_s,displacement_m`), relative to the directory of the config file
    /// that declares it.
    pub file: PathBuf,
    /// Multiplies every displacement before `offset_m` is added; default 1.
    #[serde(default = "default_scale")]
    pub scale: f64,
    /// Added to every scaled displacement, in m; default 0.
    #[serde(default)]
    pub offset_m: f64,
    /// Raised-cosine fade-in length in s; default 0.
    #[serde(default)]
    pub fade_in_s: f64,
    /// Raised-cosine fade-out length in s; default 0.
    #[serde(default)]
    pub fade_out_s: f64,
}

fn default_scale() -> f64 {
    1.0
}

impl ReplaySpec {
    /// A spec replaying `file` at full level (scale 1, offset 0), no fades.
    pub fn new(file: impl Into<PathBuf>) -> Self {
        Self {
            file: file.into(),
            scale: 1.0,
            offset_m: 0.0,
            fade_in_s: 0.0,
            fade_out_s: 0.0,
        }
    }

    /// Reads the file (relative paths against `base_dir`) and resamples it to `rate_hz`.
    pub fn build(&self, base_dir: &Path, rate_hz: f64) -> Result<Replay, ExcitationError> {
        ExcitationError::from_issues(self)?;
        let path = base_dir.join(&self.file);
        let max_bytes = crate::input_file::DRIVE_FILE_MAX_BYTES;
        let text = crate::input_file::read_to_string(&path, max_bytes).map_err(|source| {
            DriveFileError::Read {
                path: path.clone(),
                source,
            }
        })?;
        let mut drive = parse_drive_csv(&text, &path)?;
        for x in &mut drive.displacement_m {
            *x = self.scale * *x + self.offset_m;
        }
        let replay = Replay::resample(&drive, rate_hz, path)?;
        // The fades depend on the file's length, known only now.
        let mut issues = Vec::new();
        check_fade(
            "",
            self.fade_in_s,
            self.fade_out_s,
            replay.duration_s,
            &mut issues,
        );
        if !issues.is_empty() {
            return Err(ExcitationError::Invalid(issues));
        }
        Ok(replay)
    }
}

impl Validate for ReplaySpec {
    fn validate(&self, path: &str, issues: &mut Vec<Issue>) {
        if self.file.as_os_str().is_empty() {
            issues.push(Issue::new(
                join_path(path, "file"),
                "is empty: name a drive file",
            ));
        }
        check_finite(path, "scale", self.scale, issues);
        check_finite(path, "offset_m", self.offset_m, issues);
        check_fade(path, self.fade_in_s, self.fade_out_s, f64::INFINITY, issues);
    }
}

/// The samples of a drive file, as read.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DriveSamples {
    /// Times in s, strictly increasing from 0.
    pub t_s: Vec<f64>,
    /// Displacements in m, as in the file (not yet scaled).
    pub displacement_m: Vec<f64>,
    /// The 1-based line of the file each sample was read from (for errors found later).
    pub line: Vec<usize>,
}

/// Parses drive-file CSV text; `path` only names the file in errors.
pub fn parse_drive_csv(text: &str, path: &Path) -> Result<DriveSamples, DriveFileError> {
    let line_error = |line: usize, message: String| DriveFileError::Line {
        path: path.to_path_buf(),
        line,
        message,
    };
    let mut columns: Option<(usize, usize)> = None;
    let mut out = DriveSamples::default();
    for (index, raw) in text.lines().enumerate() {
        let line = index + 1;
        let content = raw.trim();
        if content.is_empty() || content.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = content.split(',').map(str::trim).collect();
        let (t_col, x_col) = match columns {
            Some(c) => c,
            None if fields[0].parse::<f64>().is_err() => {
                columns = Some(header_columns(&fields).map_err(|m| line_error(line, m))?);
                continue;
            }
            None => *columns.insert((0, 1)),
        };
        let field = |col: usize, name: &str| -> Result<f64, DriveFileError> {
            let text = fields.get(col).ok_or_else(|| {
                line_error(
                    line,
                    format!("{} fields, no `{name}` (column {})", fields.len(), col + 1),
                )
            })?;
            match text.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(line_error(
                    line,
                    format!(
                        "`{name}` (column {}): `{text}` is not a finite number",
                        col + 1
                    ),
                )),
            }
        };
        let t = field(t_col, "t_s")?;
        let x = field(x_col, "displacement_m")?;
        match out.t_s.last() {
            None if t.abs() > 1e-9 => {
                return Err(line_error(
                    line,
                    format!("first sample at t_s = {t}: a drive file starts at t_s = 0"),
                ));
            }
            Some(&prev) if t <= prev => {
                return Err(line_error(
                    line,
                    format!("t_s = {t} does not come after the previous sample's {prev}"),
                ));
            }
            _ => {}
        }
        out.t_s.push(if out.t_s.is_empty() { 0.0 } else { t });
        out.displacement_m.push(x);
        out.line.push(line);
    }
    if out.t_s.len() < 2 {
        return Err(DriveFileError::Content {
            path: path.to_path_buf(),
            message: format!("{} samples, at least 2 needed", out.t_s.len()),
        });
    }
    Ok(out)
}

/// Columns of `t_s` and `displacement_m` in a header line.
fn header_columns(fields: &[&str]) -> Result<(usize, usize), String> {
    let find = |name: &str| {
        fields.iter().position(|f| *f == name).ok_or_else(|| {
            format!(
                "header has no `{name}` column (found: {}); expected `t_s,displacement_m`",
                fields.join(", ")
            )
        })
    };
    Ok((find("t_s")?, find("displacement_m")?))
}

/// Most control ticks a replay is resampled to ([`crate::limits::REPLAY_TICKS`]), so a wrong
/// rate or time column cannot exhaust memory.
const MAX_TICKS: f64 = crate::limits::REPLAY_TICKS.max;

/// A drive file, to be commanded at the control rate.
#[derive(Debug, Clone, PartialEq)]
pub struct Replay {
    source: PathBuf,
    file_samples: usize,
    duration_s: f64,
    profile: Pchip,
}

impl Replay {
    /// The replay of `drive` (already scaled) at `rate_hz`: its interpolant, lasting to the
    /// last control tick `k / rate_hz` inside the file; `source` names the file in messages.
    pub fn resample(
        drive: &DriveSamples,
        rate_hz: f64,
        source: PathBuf,
    ) -> Result<Replay, DriveFileError> {
        let end_s = *drive.t_s.last().unwrap_or(&0.0);
        // As long as any excitation may be (two lines can span days).
        let length = crate::limits::EXCITATION_S;
        if end_s > length.max {
            return Err(DriveFileError::Content {
                path: source,
                message: format!("lasts {}", length.refusal(end_s)),
            });
        }
        // Ticks inside the file; the tolerance keeps a last sample at 9.999999999 s of a 10 s file.
        let ticks = (end_s * rate_hz + 1e-6).floor();
        if ticks > MAX_TICKS {
            return Err(DriveFileError::Content {
                path: source,
                message: format!(
                    "lasts {end_s} s: {ticks} control ticks at {rate_hz} Hz, more than the \
                     {MAX_TICKS} a replay holds"
                ),
            });
        }
        if ticks < 1.0 {
            return Err(DriveFileError::Content {
                path: source,
                message: format!(
                    "lasts {end_s} s, shorter than one period of the {rate_hz} Hz control rate"
                ),
            });
        }
        let profile = match Pchip::new(drive.t_s.clone(), drive.displacement_m.clone()) {
            Ok(p) => p,
            Err(e) => return Err(not_finite(drive, e, source)),
        };
        Ok(Replay {
            source,
            file_samples: drive.t_s.len(),
            duration_s: ticks / rate_hz,
            profile,
        })
    }

    /// The drive file it was read from.
    pub fn source(&self) -> &Path {
        &self.source
    }

    /// Samples in the file.
    pub fn file_samples(&self) -> usize {
        self.file_samples
    }
}

/// Why the interpolant of `drive` is not finite, at the line of the sample that ends the interval
/// (or of the sample itself).
fn not_finite(drive: &DriveSamples, e: NonFinite, path: PathBuf) -> DriveFileError {
    let sample = |i: usize| {
        let line = drive
            .line
            .get(i)
            .map_or(String::new(), |l| format!("line {l}, "));
        format!(
            "{line}t_s = {}, displacement_m = {}",
            drive.t_s[i], drive.displacement_m[i]
        )
    };
    let (at, message) = if e.quantity == "displacement" {
        (
            e.start,
            "the scaled displacement is not a finite number (scale and offset_m overflow it)"
                .to_string(),
        )
    } else {
        let (a, b) = (e.start, e.start + 1);
        (
            b,
            format!(
                "from the previous sample ({}) the replay's {} is not finite: a {:e} s step is \
                 too short for a {} m move",
                sample(a),
                e.quantity,
                drive.t_s[b] - drive.t_s[a],
                drive.displacement_m[b] - drive.displacement_m[a]
            ),
        )
    };
    match drive.line.get(at) {
        Some(&line) => DriveFileError::Line {
            path,
            line,
            message,
        },
        None => DriveFileError::Content {
            path,
            message: format!("{}: {message}", sample(at)),
        },
    }
}

impl Signal for Replay {
    fn displacement_m(&self, t_s: f64) -> f64 {
        let (At::Inside(t) | At::Held(t)) = at(t_s, self.duration_s);
        self.profile.displacement_m(t)
    }

    fn velocity_mps(&self, t_s: f64) -> f64 {
        match at(t_s, self.duration_s) {
            At::Inside(t) => self.profile.kinematics(t).velocity_mps,
            At::Held(_) => 0.0,
        }
    }

    fn acceleration_mps2(&self, t_s: f64) -> f64 {
        match at(t_s, self.duration_s) {
            At::Inside(t) => self.profile.kinematics(t).acceleration_mps2,
            At::Held(_) => 0.0,
        }
    }

    fn duration_s(&self) -> f64 {
        self.duration_s
    }

    fn kinematics(&self, t_s: f64) -> Kinematics {
        match at(t_s, self.duration_s) {
            At::Inside(t) => self.profile.kinematics(t),
            At::Held(t) => Kinematics {
                displacement_m: self.profile.displacement_m(t),
                ..Kinematics::default()
            },
        }
    }
}
