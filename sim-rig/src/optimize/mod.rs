//! The paper's design method on the model (issue 14, parts 3-4): the suspension's structural
//! parameters as a multi-objective problem for `rig-optim` ([`problem`]), and the screening of
//! the resulting front down to one manufacturable design ([`choose`]), and the bench's limits a
//! design to be bench-tested must keep ([`bench_limits`]).

pub mod bench_limits;
pub mod choose;
pub mod plot;
pub mod problem;

pub use bench_limits::BenchLimits;
pub use choose::{Choice, ChoiceError, RoundingSteps, choose_design};
pub use problem::{Assessment, Design, SuspensionProblem, paper_protocol_road};
