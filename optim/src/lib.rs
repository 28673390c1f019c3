//! Multi-objective optimizers for the suspension design of the paper (Zhang et al., sections
//! 2.2.1-2.2.2 and 4.1): the paper's improved MOPSO ([`improved_mopso`]), the standard MOPSO it
//! improves on ([`mopso`]) and NSGA-II ([`nsga2`]); the ZDT test problems with their analytic
//! fronts ([`zdt`]) and the IGD indicator ([`mod@igd`]) for the paper's Table 4 check.
//!
//! A pure library: a [`Problem`] in, a front out ([`Outcome`]); no I/O, no printing. Every run is
//! seeded (ChaCha8) and reproducible bit for bit on one machine: the random numbers are drawn on
//! the calling thread in a fixed order, and a population is evaluated (optionally in parallel with
//! rayon) into a vector consumed in index order, so the thread count changes nothing. A callback
//! sees each iteration ([`Progress`]) and can stop the run, which then returns the front so far.

#![deny(missing_docs)]

pub mod igd;
pub mod improved_mopso;
pub mod mopso;
pub mod nsga2;
pub mod pareto;
pub mod problem;
pub mod progress;
mod swarm;
pub mod zdt;

pub use igd::igd;
pub use improved_mopso::ImprovedMopsoSettings;
pub use mopso::MopsoSettings;
pub use nsga2::Nsga2Settings;
pub use problem::{Bounds, BoundsHandling, Evaluation, Problem, Solution};
pub use progress::{Control, Outcome, Progress, keep_going};
pub use swarm::SwarmSettings;
pub use zdt::{Zdt, ZdtFunction};
