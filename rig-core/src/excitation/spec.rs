//! The excitation as declared in a campaign plan or rig config (TOML), its validation, and the
//! build step that turns it into an evaluable [`Excitation`].
//!
//! ```toml
//! [excitations."step-0.05m"]   # quoted: a bare key's dot would nest tables
//! kind = "step"
//! height_m = 0.05
//!
//! [excitations.road-class-d]
//! kind = "road"
//! class = "D"
//! speed_mps = 3.0
//! fade_in_s = 0.5
//! fade_out_s = 0.5
//! ```
//!
//! Every kind takes `fade_in_s` and `fade_out_s` (default 0). Each kind's own keys live with its
//! signal: [`StepSpec`], [`SineSpec`], [`RoadSpec`], [`SweepSpec`], [`ReplaySpec`]. Unknown keys
//! are refused when parsing; values are checked by [`Validate`] (every problem, by field path) and
//! again by [`ExcitationSpec::build`], which also checks what depends on the control rate.

use super::replay::ReplaySpec;
use super::road::RoadSpec;
use super::sine::SineSpec;
use super::step::StepSpec;
use super::sweep::SweepSpec;
use super::validation::ExcitationError;
use super::waveform::{Excitation, Waveform};
use super::{Fade, Faded};
use crate::config::{Issue, Validate};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// One excitation, tagged by `kind`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum ExcitationSpec {
    /// `kind = "step"`: a smoothed step to a height.
    Step(StepSpec),
    /// `kind = "sine"`: a sine at one frequency.
    Sine(SineSpec),
    /// `kind = "road"`: an ISO 8608 road profile driven at a speed.
    Road(RoadSpec),
    /// `kind = "sweep"`: a sine whose frequency moves from a start to an end frequency.
    Sweep(SweepSpec),
    /// `kind = "replay"`: a drive file, replayed through its samples.
    Replay(ReplaySpec),
}

/// What building an excitation needs from its surroundings.
#[derive(Debug, Clone, PartialEq)]
pub struct BuildContext {
    /// Seed for random signals whose spec does not fix one (the run's seed).
    pub seed: u64,
    /// The control rate the signal will be commanded at, Hz: a drive file lasts to its last tick
    /// inside the file, and content at or above its Nyquist frequency is refused.
    pub rate_hz: f64,
    /// Directory relative paths in the spec (drive files) are resolved against: the directory of
    /// the config file that declared it.
    pub base_dir: PathBuf,
}

impl ExcitationSpec {
    /// The kind's name as written in TOML.
    pub fn kind(&self) -> &'static str {
        match self {
            ExcitationSpec::Step(_) => "step",
            ExcitationSpec::Sine(_) => "sine",
            ExcitationSpec::Road(_) => "road",
            ExcitationSpec::Sweep(_) => "sweep",
            ExcitationSpec::Replay(_) => "replay",
        }
    }

    /// The fade-in and fade-out lengths the spec gives (0 s each by default).
    pub fn fade(&self) -> Fade {
        match self {
            ExcitationSpec::Step(s) => s.fade(),
            ExcitationSpec::Sine(s) => s.fade(),
            ExcitationSpec::Road(s) => s.fade(),
            ExcitationSpec::Sweep(s) => s.fade(),
            ExcitationSpec::Replay(s) => Fade::new(s.fade_in_s, s.fade_out_s),
        }
    }

    /// Validates, then builds the signal: synthesises a road, reads a drive file.
    pub fn build(&self, ctx: &BuildContext) -> Result<Excitation, ExcitationError> {
        if !(ctx.rate_hz.is_finite() && ctx.rate_hz > 0.0) {
            return Err(ExcitationError::ControlRate {
                rate_hz: ctx.rate_hz,
            });
        }
        ExcitationError::from_issues(self)?;
        let (what, frequency_hz) = match self {
            ExcitationSpec::Sine(s) => ("the sine".to_string(), s.frequency_hz),
            ExcitationSpec::Sweep(s) => (
                "the sweep".to_string(),
                s.start_frequency_hz.max(s.end_frequency_hz),
            ),
            ExcitationSpec::Road(s) => (
                format!(
                    "the road ({} cycles/m at {} m/s)",
                    s.band_max_cycles_per_m, s.speed_mps
                ),
                s.max_frequency_hz(),
            ),
            ExcitationSpec::Step(_) | ExcitationSpec::Replay(_) => (String::new(), 0.0),
        };
        if frequency_hz >= ctx.rate_hz / 2.0 {
            return Err(ExcitationError::AboveNyquist {
                what,
                frequency_hz,
                rate_hz: ctx.rate_hz,
            });
        }
        let waveform = match self {
            ExcitationSpec::Step(s) => Waveform::Step(s.signal()),
            ExcitationSpec::Sine(s) => Waveform::Sine(s.signal()),
            ExcitationSpec::Sweep(s) => Waveform::Sweep(s.signal()),
            ExcitationSpec::Road(s) => Waveform::Road(s.build(ctx.seed)?),
            ExcitationSpec::Replay(s) => Waveform::Replay(s.build(&ctx.base_dir, ctx.rate_hz)?),
        };
        Ok(Faded::new(waveform, self.fade()))
    }
}

impl Validate for ExcitationSpec {
    fn validate(&self, path: &str, issues: &mut Vec<Issue>) {
        match self {
            ExcitationSpec::Step(s) => s.validate(path, issues),
            ExcitationSpec::Sine(s) => s.validate(path, issues),
            ExcitationSpec::Road(s) => s.validate(path, issues),
            ExcitationSpec::Sweep(s) => s.validate(path, issues),
            ExcitationSpec::Replay(s) => s.validate(path, issues),
        }
    }
}
