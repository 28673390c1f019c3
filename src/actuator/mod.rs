//! The actuator session: what rigd commands the servo actuator, tick by tick, from enabling it
//! to disabling it. Plain structs and pure functions of time; the run loop sends what they say.
//!
//! - [`plan`]: the run's motion schedule and its setpoint as a function of elapsed time
//!   (ramp to start, pre-roll, excitation, post-roll, ramp home), fixed before the run starts.
//! - [`stop`]: a stop-run's setpoints: brake to rest at the rated acceleration, then ramp home.
//! - [`session`]: the state machine (preflight, enable, motion, stop, disable) and the command
//!   of each control tick.
//! - [`timing`]: control-tick jitter and late ticks.

pub mod plan;
pub mod session;
pub mod stop;
pub mod timing;

pub use plan::{MotionPlan, PhaseDurations, PlanTimes, RunPhase, raised_cosine_ramp};
pub use session::{ActuatorSession, Command, SessionOutcome, StopKind};
pub use stop::StopTrajectory;
pub use timing::{TickFigures, TickStats};
