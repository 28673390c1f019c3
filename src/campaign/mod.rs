//! The campaign: the test protocol of a plan (variants x excitations x repeats, with rests and
//! the technician's confirmations), made run by run into a campaign folder with a journal, so
//! that a killed or stopped campaign resumes where it was.
//!
//! The map, in the order a campaign goes through it:
//!
//! 1. [`plan`]: the plan file's types and checks; [`plan_load`]: loading it with the rig config
//!    and suspension files into a [`Plan`].
//! 2. [`schedule`]: the plan's runs in campaign order ([`PlannedRun`]: id, recording path,
//!    noise seed).
//! 3. [`launch`]: the one assembly both front ends (`rigd campaign run|resume`, the daemon) use
//!    to make a campaign go: [`launch::Launch::go`] builds the runtime, opens the session, builds
//!    the runner over the bench, feeds the front end the events, returns the outcome.
//! 4. [`session`]: opens the campaign folder: start (create it, freeze the plan: [`folder`]) or
//!    resume (check it, read [`journal`], and work out what is left: [`resume`](mod@resume), a
//!    pure function).
//! 5. [`runner`]: the [`CampaignRunner`] makes the runs one after another (confirmations, rests,
//!    retries), journaling each step and reading the operator's requests ([`control`]); a rest
//!    that waits for the oil decides its steps with [`oil_rest`].
//! 6. [`executor`]: what the runner asks of the run engine, one [`RunAttempt`] at a time;
//!    [`bench`](mod@bench): that executor over `rigd::run`, on the simulated bench in-process or
//!    the real bench over SocketCAN.
//! 7. Back in [`launch`]: the report is due once every run is made.
//!
//! Beside them: [`clock`] (the campaign clock, wall or virtual time), [`utc`] (timestamps as
//! text), [`hooks`] (test-only crash points for the kill tests).

pub mod bench;
pub mod clock;
pub mod control;
pub mod executor;
pub mod folder;
pub mod hooks;
pub mod journal;
pub mod launch;
pub mod oil_rest;
pub mod plan;
pub mod plan_load;
pub mod resume;
pub mod runner;
pub mod schedule;
pub mod session;
pub mod utc;

pub use clock::CampaignClock;
pub use control::{
    CampaignControl, CampaignEvent, CampaignStatus, ControlError, Phase, StopRequest,
};
pub use executor::{FailureKind, RunAttempt, RunExecutor, RunFailed, RunState, RunSuccess};
pub use journal::{ClockKind, ConfirmedBy, Entry, Event, FailureAction, OperatorAction};
pub use plan::{FailurePolicy, PlanFile};
pub use plan_load::{Plan, PlanExcitation, PlanVariant, load_plan, load_plan_text};
pub use resume::{MoveAside, Resumption, RunFiles, resume};
pub use runner::{CampaignRunner, ConfirmMode, Outcome, RunnerError};
pub use schedule::{PlannedRun, noise_seed, planned_runs};
pub use session::{
    Inspection, Session, SessionError, abandon, inspect, resume_session, start, start_plan,
};
