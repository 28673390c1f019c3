//! The built excitation: one of the signal kinds behind one enum (static dispatch, no box, no
//! allocation per evaluation), with its fades applied.

use super::{Faded, Kinematics, Replay, Road, Signal, Sine, Step, Sweep};

/// One of the signal kinds.
#[derive(Debug, Clone, PartialEq)]
pub enum Waveform {
    /// A step ([`Step`]).
    Step(Step),
    /// A sine ([`Sine`]).
    Sine(Sine),
    /// A frequency sweep ([`Sweep`]).
    Sweep(Sweep),
    /// An ISO 8608 road profile ([`Road`]).
    Road(Road),
    /// A replayed drive file ([`Replay`]).
    Replay(Replay),
}

/// What [`super::ExcitationSpec::build`] returns: the waveform with its fades.
pub type Excitation = Faded<Waveform>;

impl Excitation {
    /// The seed that made it, for the recording's metadata (random signals only).
    pub fn seed(&self) -> Option<u64> {
        match self.inner() {
            Waveform::Road(r) => Some(r.seed()),
            _ => None,
        }
    }

    /// The road profile, if it is one (for fitting its class).
    pub fn road(&self) -> Option<&Road> {
        match self.inner() {
            Waveform::Road(r) => Some(r),
            _ => None,
        }
    }
}

macro_rules! dispatch {
    ($self:ident, $s:ident => $e:expr) => {
        match $self {
            Waveform::Step($s) => $e,
            Waveform::Sine($s) => $e,
            Waveform::Sweep($s) => $e,
            Waveform::Road($s) => $e,
            Waveform::Replay($s) => $e,
        }
    };
}

impl Signal for Waveform {
    fn displacement_m(&self, t_s: f64) -> f64 {
        dispatch!(self, s => s.displacement_m(t_s))
    }

    fn velocity_mps(&self, t_s: f64) -> f64 {
        dispatch!(self, s => s.velocity_mps(t_s))
    }

    fn acceleration_mps2(&self, t_s: f64) -> f64 {
        dispatch!(self, s => s.acceleration_mps2(t_s))
    }

    fn duration_s(&self) -> f64 {
        dispatch!(self, s => s.duration_s())
    }

    fn kinematics(&self, t_s: f64) -> Kinematics {
        dispatch!(self, s => s.kinematics(t_s))
    }
}
