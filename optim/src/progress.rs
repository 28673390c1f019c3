//! What every algorithm reports after each iteration (so a caller can draw a progress bar, record
//! an IGD history, or stop early) and what a run returns. A stopped run still returns the front
//! it had: that is how a CLI keeps the front found so far on Ctrl-C.

use std::ops::ControlFlow;

use crate::problem::Solution;

/// The state after one iteration, handed to the run's callback.
#[derive(Debug, Clone, Copy)]
pub struct Progress<'a> {
    /// Iterations (generations) completed: 0 right after the initial population was evaluated,
    /// then 1 to `iterations`.
    pub iteration: usize,
    /// Iterations the run was asked for.
    pub iterations: usize,
    /// Problem evaluations so far (the initial population included).
    pub evaluations: usize,
    /// The current approximation of the front: the swarm's archive, or NSGA-II's first front.
    pub front: &'a [Solution],
}

/// The callback's answer: go on, or stop now and return the front as it is.
pub type Control = ControlFlow<()>;

/// A callback that never stops the run.
pub fn keep_going(_: &Progress<'_>) -> Control {
    ControlFlow::Continue(())
}

/// What a run returns.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The non-dominated solutions found (the archive, or NSGA-II's first front).
    pub front: Vec<Solution>,
    /// Iterations completed.
    pub iterations: usize,
    /// Problem evaluations made.
    pub evaluations: usize,
    /// Whether the callback stopped the run before its last iteration.
    pub stopped_early: bool,
}
