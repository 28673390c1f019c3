//! The campaign: the test protocol of a plan (variants x excitations x repeats, with rests and
//! the technician's confirmations), made run by run into a campaign folder with a journal, so
//! that a killed or stopped campaign resumes where it was.
//!
//! - [`plan`]: the plan file's types and checks; [`plan_load`]: loading it with the rig config
//!   and suspension files into a [`Plan`]; [`runs`]: the runs in order, ids, files, seeds.
//! - [`folder`]: the campaign folder (frozen plan, inputs, recordings), moving files aside.
//! - [`journal`]: `journal.jsonl`, append-only and fsync'd, torn last lines detected.
//! - [`resume`](mod@resume): plan + journal + disk -> what to do next, a pure function.
//! - [`session`]: start (create and freeze) and resume (check and read) a campaign folder.
//! - [`runner`]: executes the steps with a [`RunExecutor`] ([`executor`]), journals them;
//!   [`bench`](mod@bench): the executor over `rigd::run` (simulated bench in-process, or SocketCAN).
//! - [`control`]: events out, operator requests in (confirm, pause, resume, stop, abort).
//! - [`clock`]: the campaign clock (wall or virtual time); [`utc`]: timestamps as text.
//! - [`launch`]: what `rigd campaign run` and the daemon share to make a campaign go: the
//!   runtime, the confirmation mode, the runner over the bench, the report at the end.
//! - [`hooks`]: test-only crash points for the kill tests.

pub mod bench;
pub mod clock;
pub mod control;
pub mod executor;
pub mod folder;
pub mod hooks;
pub mod journal;
pub mod launch;
pub mod plan;
pub mod plan_load;
pub mod resume;
pub mod runner;
pub mod runs;
pub mod session;
pub mod utc;

pub use clock::CampaignClock;
pub use control::{
    CampaignControl, CampaignEvent, CampaignStatus, ControlError, Phase, StopRequest,
};
pub use executor::{FailureKind, RunExecutor, RunFailed, RunJob, RunState, RunSuccess};
pub use journal::{ClockKind, ConfirmedBy, Entry, Event, FailureAction, OperatorAction};
pub use plan::{FailurePolicy, PlanFile};
pub use plan_load::{Plan, PlanExcitation, PlanVariant, load_plan, load_plan_text};
pub use resume::{MoveAside, Resumption, RunFiles, resume};
pub use runner::{ConfirmMode, Outcome, Runner, RunnerError};
pub use runs::{PlannedRun, noise_seed, planned_runs};
pub use session::{
    Inspection, Session, SessionError, abandon, inspect, resume_session, start, start_plan,
};
