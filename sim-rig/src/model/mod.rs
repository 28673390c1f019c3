//! The paper's nonlinear hydro-pneumatic quarter car (section 2.1.2, Eqs. 6-13), with no
//! dependency on the bus: parameters from a suspension file, the strut's force laws, the physical
//! form's static equilibrium, the two-mass model in the paper's and the physical form, the RK4
//! integrator, and offline runs. `docs/model.md` gives the equations and every decision.
//!
//! - [`params`]: the suspension file's type, defined in `rig_core::config::suspension` (rigd reads
//!   the same file without the model), re-exported here under the model's name for it.
//! - [`strut`]: Eqs. 7, 10, 11, 12 in SI units.
//! - [`equilibrium`]: where the physical form rests, and whether it can.
//! - [`quarter_car`]: Eq. 13, the state, the step-by-step API and the sensor truth.
//! - [`thermal`]: the oil's and the gas's temperatures (the `[thermal]` section), as pure laws.
//! - [`integrator`]: fixed-step RK4.
//! - [`simulate`](mod@simulate): one offline run and its RMS/peak figures.

pub mod equilibrium;
pub mod integrator;
pub mod quarter_car;
pub mod simulate;
pub mod strut;
pub mod thermal;

pub use rig_core::config::suspension as params;

pub use equilibrium::{EquilibriumError, StaticEquilibrium, static_equilibrium};
pub use quarter_car::{
    ActuatorInput, Form, ModelError, QuarterCar, QuarterCarState, SensorTruth, StrutState,
};
pub use rig_core::config::ConfigError;
pub use rig_core::config::SuspensionParams;
pub use simulate::{Figure, Run, RunMetrics, RunSettings, RunTemperatures, Trace, simulate};
pub use strut::Strut;
pub use thermal::{Temperatures, ThermalModel};
