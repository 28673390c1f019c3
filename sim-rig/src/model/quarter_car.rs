//! The two-mass quarter car of Eq. 13 on the bench: the mass block m_s on the strut, the unsprung
//! plate m_u on the tire spring k_t, driven by the actuator displacement w(t). It owns the state,
//! the equations of motion in the two forms, the step-by-step API the emulated bench nodes drive
//! from their bus clock, and what the bench's sensors would read without noise.
//!
//! State: `[x_s, x_s', x_u, x_u']`, displacements in metres, positive up, measured from static
//! equilibrium with the actuator at home (w = 0). The strut compression is `x = x_u - x_s`.
//!
//! - [`Form::Paper`]: Eq. 13 as printed, no gravity. The strut pushes the body with
//!   `k_s(x) x + c_s(x') x'`, the state-dependent coefficients of Eqs. 11 and 12 evaluated at the
//!   compression (or at its negative, `paper_compression_sign = "as_printed"`). At rest the gas is
//!   at P0 and V0.
//! - [`Form::Physical`]: the full forces of Eqs. 7 and 10, with gravity, about the computed static
//!   equilibrium ([`super::equilibrium`]): the body gets `F_k(x_rest + x) + F_c(x') - m_s g`.
//!
//! Thermal model (the suspension file's `[thermal]` section enabled, [`super::thermal`]): the
//! state grows by the oil's and the gas's temperatures, `[.., T_oil, T_g]`; the damping follows
//! the oil's viscosity and density, the gas pressure the gas law. Off, the equations and their
//! arithmetic are the isothermal model's, bit for bit.
//!
//! Sensor zero: every displacement reads 0 at static equilibrium with the actuator at home, as the
//! bench's sensors are zeroed before a run; the accelerometer reads x_s'' (its gravity offset
//! removed by the same zeroing).

use nalgebra::SVector;
use serde::Serialize;

use super::equilibrium::{EquilibriumError, StaticEquilibrium, static_equilibrium};
use super::integrator::rk4_step;
use super::params::{CompressionSign, SuspensionParams};
use super::strut::Strut;
use super::thermal::{Temperatures, ThermalModel};
use rig_core::limits::OIL_TEMPERATURE_C;

/// Which equations the quarter car integrates (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Form {
    /// Eq. 13 as printed: no gravity, the strut's k_s(x) and c_s(x') about P0 and V0 at rest.
    Paper,
    /// The full forces of Eqs. 7 and 10 with gravity, about the computed static equilibrium.
    Physical,
}

/// The actuator's displacement and velocity at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct ActuatorInput {
    /// Actuator (road) displacement w from home, m, positive up.
    pub w_m: f64,
    /// Actuator velocity w', m/s, positive up.
    pub w_dot_mps: f64,
}

/// Positions and velocities of the two masses, from static equilibrium, positive up.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct QuarterCarState {
    /// x_s, the mass block's displacement from static equilibrium, m, positive up.
    pub sprung_displacement_m: f64,
    /// x_s', m/s, positive up.
    pub sprung_velocity_mps: f64,
    /// x_u, the unsprung plate's displacement from static equilibrium, m, positive up.
    pub unsprung_displacement_m: f64,
    /// x_u', m/s, positive up.
    pub unsprung_velocity_mps: f64,
}

/// What the bench's four sensors would read, without noise, plus the unsprung displacement
/// (not a bench sensor; the paper's Fig. 16 shows it).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SensorTruth {
    /// Sensor 1, frame to mass block: x_s.
    pub sprung_displacement_m: f64,
    /// Sensor 2, accelerometer on the mass block: x_s''.
    pub body_acceleration_mps2: f64,
    /// Sensor 3, across the cylinder: x_s - x_u (positive in rebound).
    pub suspension_deflection_m: f64,
    /// Sensor 4, across the tire spring: x_u - w (positive when the spring is longer than at rest).
    pub tire_deflection_m: f64,
    /// k_t (x_u - w): the tire dynamic load as the report computes it from sensor 4.
    pub tire_load_n: f64,
    /// x_u.
    pub unsprung_displacement_m: f64,
}

/// The strut's internal state: what the paper's Figs. 7 and 15 plot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StrutState {
    /// x = x_u - x_s, from rest, m.
    pub compression_m: f64,
    /// x', m/s.
    pub compression_rate_mps: f64,
    /// The spring force the form applies to the body: `k_s(x) x` (paper) or Eq. 7 (physical), N.
    pub spring_force_n: f64,
    /// The damping force the form applies: `c_s(x') x'` (paper) or Eq. 10 (physical), N.
    pub damping_force_n: f64,
    /// Eq. 11 where the form evaluates it, N/m.
    pub stiffness_n_per_m: f64,
    /// Eq. 12 where the form evaluates it, N s/m.
    pub damping_coefficient_n_s_per_m: f64,
    /// Gas pressure, Pa.
    pub gas_pressure_pa: f64,
    /// Gas volume, m^3.
    pub gas_volume_m3: f64,
}

/// Why the quarter car could not be built or advanced. A failed step leaves the state untouched.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// The step asked for is not a positive finite time.
    #[error("time step {dt_s} s must be positive and finite")]
    InvalidStep {
        /// The step given, s.
        dt_s: f64,
    },
    /// The maximum RK4 substep is not a positive finite time.
    #[error("maximum integration step {max_step_s} s must be positive and finite")]
    InvalidMaxStep {
        /// The value given, s.
        max_step_s: f64,
    },
    /// The actuator input is not finite.
    #[error("actuator input at t = {t_s:.4} s is not finite: w = {w_m} m, w' = {w_dot_mps} m/s")]
    InvalidInput {
        /// Model time of the input, s.
        t_s: f64,
        /// The displacement given, m.
        w_m: f64,
        /// The velocity given, m/s.
        w_dot_mps: f64,
    },
    /// The strut compression left the cylinder's stroke: past full extension or full compression.
    #[error(
        "at t = {t_s:.4} s the strut travel {travel_mm:.1} mm from rest leaves its stroke \
         ({min_mm:.0} to {max_mm:.0} mm from rest, compression positive)"
    )]
    StrokeExceeded {
        /// Model time, s.
        t_s: f64,
        /// Compression from rest, mm (positive compressed).
        travel_mm: f64,
        /// Full-extension limit, mm from rest (negative).
        min_mm: f64,
        /// Full-compression limit, mm from rest.
        max_mm: f64,
    },
    /// Physical form: the gas expanded past the charge volume V0, so the accumulator would hold no
    /// oil; the model does not cover the strut topping out.
    #[error(
        "at t = {t_s:.4} s the accumulator emptied of oil: gas volume {gas_volume_l:.3} L above the \
         {charge_volume_l:.3} L charge volume, the strut tops out on the accumulator, outside the model"
    )]
    AccumulatorEmptied {
        /// Model time, s.
        t_s: f64,
        /// The gas volume reached, L.
        gas_volume_l: f64,
        /// The accumulator's charge volume V0, L.
        charge_volume_l: f64,
    },
    /// The gas volume reached zero or less: the gas spring is compressed solid.
    #[error(
        "at t = {t_s:.4} s the gas volume fell to {gas_volume_l:.4} L: the gas spring collapsed"
    )]
    GasCollapsed {
        /// Model time, s.
        t_s: f64,
        /// The gas volume reached, L.
        gas_volume_l: f64,
    },
    /// The state became NaN or infinite (the integration diverged).
    #[error("at t = {t_s:.4} s the state became non-finite: {state:?}")]
    NonFinite {
        /// Model time, s.
        t_s: f64,
        /// The state `[x_s, x_s', x_u, x_u']` at that time.
        state: [f64; 4],
    },
    /// The settings of a simulation are unusable (a duration or sample rate that is not positive...).
    #[error("run settings: {0}")]
    InvalidSettings(String),
    /// The physical form found no static equilibrium for the parameters.
    #[error(transparent)]
    Equilibrium(#[from] EquilibriumError),
    /// Thermal model: the oil's temperature left the range its viscosity law is used in.
    #[error(
        "at t = {t_s:.4} s the oil reached {oil_c:.1} C, outside the thermal model's {} to {} C",
        OIL_TEMPERATURE_C.min,
        OIL_TEMPERATURE_C.max
    )]
    OilTemperature {
        /// Model time, s.
        t_s: f64,
        /// The oil's temperature, C.
        oil_c: f64,
    },
}

type State = SVector<f64, 4>;
/// The state with the thermal model on: `[x_s, x_s', x_u, x_u', T_oil, T_g]` (K).
type ThermalState = SVector<f64, 6>;

/// The thermal part of the equations (an enabled `[thermal]` section).
#[derive(Debug, Clone)]
struct ThermalDynamics {
    model: ThermalModel,
    /// K = p V / T_g of the gas charge, set by the rest state at the initial temperature, J/K.
    gas_charge_j_per_k: f64,
}

fn split(y: &ThermalState) -> (State, Temperatures) {
    (
        State::new(y[0], y[1], y[2], y[3]),
        Temperatures {
            oil_k: y[4],
            gas_k: y[5],
        },
    )
}

fn join(y: &State, t: Temperatures) -> ThermalState {
    ThermalState::new(y[0], y[1], y[2], y[3], t.oil_k, t.gas_k)
}

/// The constant part of the equations of motion.
#[derive(Debug, Clone)]
struct Dynamics {
    form: Form,
    strut: Strut,
    sprung_mass_kg: f64,
    unsprung_mass_kg: f64,
    tire_stiffness_n_per_m: f64,
    tire_damping_n_s_per_m: f64,
    /// g in the physical form, 0 in the paper form.
    gravity_mps2: f64,
    /// Paper form: +1 evaluates Eqs. 11/12 at the compression, -1 at its negative.
    coefficient_sign: f64,
    /// Strut compression at rest in the force laws' coordinate (0 in the paper form), m.
    rest_compression_m: f64,
    /// Tire spring compression at rest (0 in the paper form), m.
    tire_preload_m: f64,
    /// Allowed compression from rest: (full extension, full compression), m.
    travel_limits_m: (f64, f64),
    /// The thermal model, when the file enables it.
    thermal: Option<ThermalDynamics>,
}

impl Dynamics {
    /// Force of the strut on the body (up positive) at compression `x_m` and rate `x_dot_mps`.
    fn strut_force_n(&self, x_m: f64, x_dot_mps: f64) -> f64 {
        match self.form {
            Form::Paper => {
                let s = self.coefficient_sign;
                self.strut.stiffness_n_per_m(s * x_m) * x_m
                    + self.strut.damping_coefficient_n_s_per_m(s * x_dot_mps) * x_dot_mps
            }
            Form::Physical => {
                self.strut.elastic_force_n(self.rest_compression_m + x_m)
                    + self.strut.damping_force_n(x_dot_mps)
            }
        }
    }

    /// The coordinate the gas law is evaluated at for compression `x_m` from rest.
    fn gas_coordinate_m(&self, x_m: f64) -> f64 {
        match self.form {
            Form::Paper => self.coefficient_sign * x_m,
            Form::Physical => self.rest_compression_m + x_m,
        }
    }

    fn tire_force_n(&self, y: &State, u: &ActuatorInput) -> f64 {
        self.tire_stiffness_n_per_m * (self.tire_preload_m + u.w_m - y[2])
            + self.tire_damping_n_s_per_m * (u.w_dot_mps - y[3])
    }

    fn derivative(&self, y: &State, u: &ActuatorInput) -> State {
        self.motion(y, u, self.strut_force_n(y[2] - y[0], y[3] - y[1]))
    }

    /// The masses' equations of motion under the strut's force `strut` on the body (N).
    fn motion(&self, y: &State, u: &ActuatorInput, strut: f64) -> State {
        let tire = self.tire_force_n(y, u);
        State::new(
            y[1],
            strut / self.sprung_mass_kg - self.gravity_mps2,
            y[3],
            (tire - strut) / self.unsprung_mass_kg - self.gravity_mps2,
        )
    }

    /// The strut's forces, coefficients and gas state at compression `x_m` and rate `x_dot_mps`,
    /// with the damping of `strut` and the gas at `volume_m3` and `pressure_pa`.
    fn strut_state(
        &self,
        strut: &Strut,
        x_m: f64,
        x_dot_mps: f64,
        volume_m3: f64,
        pressure_pa: f64,
    ) -> StrutState {
        let stiffness_n_per_m = strut.stiffness_from_gas_n_per_m(volume_m3, pressure_pa);
        let (spring_force_n, rate_for_coefficient) = match self.form {
            Form::Paper => (stiffness_n_per_m * x_m, self.coefficient_sign * x_dot_mps),
            Form::Physical => (pressure_pa * strut.gas_area_m2(), x_dot_mps),
        };
        let damping_coefficient_n_s_per_m =
            strut.damping_coefficient_n_s_per_m(rate_for_coefficient);
        let damping_force_n = match self.form {
            Form::Paper => damping_coefficient_n_s_per_m * x_dot_mps,
            Form::Physical => strut.damping_force_n(x_dot_mps),
        };
        StrutState {
            compression_m: x_m,
            compression_rate_mps: x_dot_mps,
            spring_force_n,
            damping_force_n,
            stiffness_n_per_m,
            damping_coefficient_n_s_per_m,
            gas_pressure_pa: pressure_pa,
            gas_volume_m3: volume_m3,
        }
    }

    /// The isothermal strut's state for the masses' state `y`.
    fn isothermal_strut(&self, y: &State) -> StrutState {
        let (x_m, x_dot_mps) = (y[2] - y[0], y[3] - y[1]);
        let (volume_m3, pressure_pa) = self.strut.gas_state(self.gas_coordinate_m(x_m));
        self.strut_state(&self.strut, x_m, x_dot_mps, volume_m3, pressure_pa)
    }

    /// The strut's state with the thermal model: the damping of the oil at `t.oil_k`, the gas
    /// volume less the oil's expansion, the gas law at `t.gas_k`.
    fn thermal_strut(&self, th: &ThermalDynamics, y: &State, t: Temperatures) -> StrutState {
        let (x_m, x_dot_mps) = (y[2] - y[0], y[3] - y[1]);
        let oil = th.model.oil_at(t.oil_k);
        let hot = self
            .strut
            .with_oil(oil.density_kg_per_m3, oil.dynamic_viscosity_pa_s);
        let volume_m3 = self.strut.gas_volume_m3(self.gas_coordinate_m(x_m))
            - th.model.oil_expansion_m3(t.oil_k);
        let pressure_pa = th.gas_charge_j_per_k * t.gas_k / volume_m3;
        self.strut_state(&hot, x_m, x_dot_mps, volume_m3, pressure_pa)
    }

    /// The thermal model's derivative: the masses under the hot strut, the temperatures under
    /// the damper's power and the gas volume's rate.
    fn thermal_derivative(
        &self,
        th: &ThermalDynamics,
        y: &ThermalState,
        u: &ActuatorInput,
    ) -> ThermalState {
        let (masses, t) = split(y);
        let strut = self.thermal_strut(th, &masses, t);
        let motion = self.motion(&masses, u, strut.spring_force_n + strut.damping_force_n);
        // V = V0 - A c(x): the gas coordinate c moves with the compression (times the paper
        // form's sign).
        let coordinate_rate_mps = match self.form {
            Form::Paper => self.coefficient_sign * strut.compression_rate_mps,
            Form::Physical => strut.compression_rate_mps,
        };
        let rates = th.model.rates(
            t,
            strut.damping_force_n * strut.compression_rate_mps,
            strut.gas_volume_m3,
            -self.strut.gas_area_m2() * coordinate_rate_mps,
        );
        join(&motion, rates)
    }

    /// Checks that a state is inside the model's validity; `t_s` dates the error.
    fn check(&self, y: &State, t_s: f64) -> Result<(), ModelError> {
        self.check_motion(y, t_s, |x_m| {
            self.strut.gas_volume_m3(self.gas_coordinate_m(x_m))
        })
    }

    /// [`Self::check`] with the thermal model: the temperatures too, and the gas volume less the
    /// oil's expansion.
    fn check_thermal(
        &self,
        th: &ThermalDynamics,
        y: &ThermalState,
        t_s: f64,
    ) -> Result<(), ModelError> {
        let (masses, t) = split(y);
        if !(y[4].is_finite() && y[5].is_finite()) {
            return Err(ModelError::NonFinite {
                t_s,
                state: [y[0], y[1], y[2], y[3]],
            });
        }
        if !OIL_TEMPERATURE_C.contains(t.oil_c()) {
            return Err(ModelError::OilTemperature {
                t_s,
                oil_c: t.oil_c(),
            });
        }
        self.check_motion(&masses, t_s, |x_m| {
            self.strut.gas_volume_m3(self.gas_coordinate_m(x_m))
                - th.model.oil_expansion_m3(t.oil_k)
        })
    }

    /// The masses' checks, with the gas volume at compression `x_m` from `gas_volume_m3`.
    fn check_motion(
        &self,
        y: &State,
        t_s: f64,
        gas_volume_m3: impl Fn(f64) -> f64,
    ) -> Result<(), ModelError> {
        if !y.iter().all(|v| v.is_finite()) {
            return Err(ModelError::NonFinite {
                t_s,
                state: [y[0], y[1], y[2], y[3]],
            });
        }
        let x_m = y[2] - y[0];
        let (min_m, max_m) = self.travel_limits_m;
        if !(min_m..=max_m).contains(&x_m) {
            return Err(ModelError::StrokeExceeded {
                t_s,
                travel_mm: x_m * 1e3,
                min_mm: min_m * 1e3,
                max_mm: max_m * 1e3,
            });
        }
        let volume_m3 = gas_volume_m3(x_m);
        if volume_m3 <= 0.0 {
            return Err(ModelError::GasCollapsed {
                t_s,
                gas_volume_l: volume_m3 * 1e3,
            });
        }
        // The paper form has no accumulator shell: its rest state is V0 and rebound expands past it.
        if self.form == Form::Physical && volume_m3 > self.strut.charge_volume_m3() {
            return Err(ModelError::AccumulatorEmptied {
                t_s,
                gas_volume_l: volume_m3 * 1e3,
                charge_volume_l: self.strut.charge_volume_m3() * 1e3,
            });
        }
        Ok(())
    }
}

/// The quarter car on the bench, advanced step by step.
#[derive(Debug, Clone)]
pub struct QuarterCar {
    dynamics: Dynamics,
    equilibrium: Option<StaticEquilibrium>,
    max_step_s: f64,
    t_s: f64,
    state: State,
    /// The oil's and the gas's temperatures: `Some` exactly when `dynamics.thermal` is.
    temperatures: Option<Temperatures>,
    input: ActuatorInput,
}

impl QuarterCar {
    /// The substep the tests show converged on every RMS metric (see `docs/model.md`).
    pub const DEFAULT_MAX_STEP_S: f64 = 1e-3;

    /// A quarter car at rest at t = 0 with the actuator at home. `max_step_s` bounds the RK4
    /// substep; every call to [`Self::step`] or [`Self::advance_to`] is split into equal substeps
    /// no longer than it. `params` must be validated (as [`SuspensionParams::load`] does).
    pub fn new(params: &SuspensionParams, form: Form, max_step_s: f64) -> Result<Self, ModelError> {
        if !(max_step_s.is_finite() && max_step_s > 0.0) {
            return Err(ModelError::InvalidMaxStep { max_step_s });
        }
        let file_strut = Strut::from_params(params);
        let (strut, equilibrium, gravity_mps2) = match form {
            Form::Paper => (file_strut, None, 0.0),
            Form::Physical => {
                let eq = static_equilibrium(params)?;
                (
                    file_strut.with_precharge(eq.precharge_pa),
                    Some(eq),
                    params.model.gravity_mps2,
                )
            }
        };
        let static_position_m = params.strut.static_position_mm * 1e-3;
        let mut dynamics = Dynamics {
            form,
            strut,
            sprung_mass_kg: params.masses.sprung_mass_kg,
            unsprung_mass_kg: params.masses.unsprung_mass_kg,
            tire_stiffness_n_per_m: params.tire.stiffness_n_per_m,
            tire_damping_n_s_per_m: params.tire.damping_n_s_per_m,
            gravity_mps2,
            coefficient_sign: match params.model.paper_compression_sign {
                CompressionSign::Physical => 1.0,
                CompressionSign::AsPrinted => -1.0,
            },
            rest_compression_m: equilibrium.map_or(0.0, |e| e.compression_m),
            tire_preload_m: equilibrium.map_or(0.0, |e| e.tire_compression_m),
            travel_limits_m: (
                -static_position_m,
                params.strut.stroke_mm * 1e-3 - static_position_m,
            ),
            thermal: None,
        };
        // The gas charge of the rest state the isothermal model has: at the initial temperature
        // the thermal model rests exactly where it does, and the sensors are zeroed there.
        let (rest_volume_m3, rest_pressure_pa) =
            dynamics.strut.gas_state(dynamics.gas_coordinate_m(0.0));
        dynamics.thermal = ThermalModel::from_params(params).map(|model| ThermalDynamics {
            gas_charge_j_per_k: model.gas_charge_j_per_k(rest_pressure_pa, rest_volume_m3),
            model,
        });
        let temperatures = dynamics.thermal.as_ref().map(|th| th.model.initial());
        Ok(Self {
            dynamics,
            equilibrium,
            max_step_s,
            t_s: 0.0,
            state: State::zeros(),
            temperatures,
            input: ActuatorInput::default(),
        })
    }

    /// Puts the car at rest at `t_s` on the actuator at `input.w_m`: both masses sit `w_m` above
    /// their home-position equilibrium, still, while the actuator moves on from there at
    /// `input.w_dot_mps` (0 for an actuator held still). The temperatures are kept (a strut does
    /// not cool when a run starts; see [`Self::set_temperatures`]).
    pub fn reset_at_rest(&mut self, t_s: f64, input: ActuatorInput) -> Result<(), ModelError> {
        if !(t_s.is_finite() && input.w_m.is_finite() && input.w_dot_mps.is_finite()) {
            return Err(ModelError::InvalidInput {
                t_s,
                w_m: input.w_m,
                w_dot_mps: input.w_dot_mps,
            });
        }
        self.t_s = t_s;
        self.state = State::new(input.w_m, 0.0, input.w_m, 0.0);
        self.input = input;
        Ok(())
    }

    /// Sets the masses' positions and velocities (from rest) without moving the clock or the
    /// actuator: initial conditions for free-vibration studies.
    pub fn set_state(&mut self, s: QuarterCarState) -> Result<(), ModelError> {
        let y = State::new(
            s.sprung_displacement_m,
            s.sprung_velocity_mps,
            s.unsprung_displacement_m,
            s.unsprung_velocity_mps,
        );
        self.check(&y, self.temperatures)?;
        self.state = y;
        Ok(())
    }

    /// Sets the oil's and the gas's temperatures (thermal model), e.g. a strut still warm from
    /// earlier runs. Refused without the thermal model, and for a state outside the model.
    pub fn set_temperatures(&mut self, t: Temperatures) -> Result<(), ModelError> {
        if self.temperatures.is_none() {
            return Err(ModelError::InvalidSettings(
                "the suspension file's thermal model is off: no temperatures to set".into(),
            ));
        }
        self.check(&self.state, Some(t))?;
        self.temperatures = Some(t);
        Ok(())
    }

    /// Lets the strut stand still for `duration_s` off the model's clock (the bench between two
    /// sessions): the temperatures cool as [`ThermalModel::at_rest`] says at the gas volume of
    /// the current state; the masses, the clock and the actuator are left as they are. Nothing
    /// happens without the thermal model (the isothermal strut has no temperature).
    pub fn stand(&mut self, duration_s: f64) -> Result<(), ModelError> {
        let (Some(th), Some(t)) = (&self.dynamics.thermal, self.temperatures) else {
            return Ok(());
        };
        let volume_m3 = self
            .dynamics
            .thermal_strut(th, &self.state, t)
            .gas_volume_m3;
        let cooled = th.model.at_rest(t, volume_m3, duration_s);
        self.set_temperatures(cooled)
    }

    /// The oil's and the gas's temperatures now; `None` without the thermal model.
    pub fn temperatures(&self) -> Option<Temperatures> {
        self.temperatures
    }

    /// The thermal model's constants; `None` without it.
    pub fn thermal_model(&self) -> Option<&ThermalModel> {
        self.dynamics.thermal.as_ref().map(|th| &th.model)
    }

    /// Checks the masses' state `y` with the temperatures `t` (given exactly with the thermal
    /// model) at the current time.
    fn check(&self, y: &State, t: Option<Temperatures>) -> Result<(), ModelError> {
        match (&self.dynamics.thermal, t) {
            (Some(th), Some(t)) => self.dynamics.check_thermal(th, &join(y, t), self.t_s),
            _ => self.dynamics.check(y, self.t_s),
        }
    }

    /// The equations this car integrates.
    pub fn form(&self) -> Form {
        self.dynamics.form
    }

    /// Model time, s.
    pub fn t_s(&self) -> f64 {
        self.t_s
    }

    /// The actuator input at the current time.
    pub fn input(&self) -> ActuatorInput {
        self.input
    }

    /// The largest RK4 substep, s.
    pub fn max_step_s(&self) -> f64 {
        self.max_step_s
    }

    /// The physical form's static equilibrium; `None` in the paper form.
    pub fn equilibrium(&self) -> Option<&StaticEquilibrium> {
        self.equilibrium.as_ref()
    }

    /// Positions and velocities of the two masses, from static equilibrium.
    pub fn state(&self) -> QuarterCarState {
        let y = &self.state;
        QuarterCarState {
            sprung_displacement_m: y[0],
            sprung_velocity_mps: y[1],
            unsprung_displacement_m: y[2],
            unsprung_velocity_mps: y[3],
        }
    }

    /// Advances by `dt_s` to a new actuator sample: the actuator moves from its previous sample
    /// (position and velocity at the current time) to `(w_m, w_dot_mps)` at `t + dt_s` along the
    /// cubic Hermite curve through both, so a servo known only sample by sample drives the model
    /// with a motion continuous in position and velocity that passes exactly through every sample.
    pub fn step(&mut self, dt_s: f64, w_m: f64, w_dot_mps: f64) -> Result<(), ModelError> {
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return Err(ModelError::InvalidStep { dt_s });
        }
        let (t0, a) = (self.t_s, self.input);
        let b = ActuatorInput { w_m, w_dot_mps };
        self.advance_to(t0 + dt_s, |t| hermite(a, b, dt_s, t - t0))
    }

    /// Advances to `t_end_s` with the actuator following `input(t_s)` exactly (an analytic signal):
    /// it is sampled at the middle and end of every substep. The motion starts from the input at
    /// the current time (where the previous call ended, or as [`Self::reset_at_rest`] set it):
    /// an actuator does not jump.
    pub fn advance_to(
        &mut self,
        t_end_s: f64,
        mut input: impl FnMut(f64) -> ActuatorInput,
    ) -> Result<(), ModelError> {
        let span_s = t_end_s - self.t_s;
        if !(span_s.is_finite() && span_s > 0.0) {
            return Err(ModelError::InvalidStep { dt_s: span_s });
        }
        let substeps = (span_s / self.max_step_s - 1e-9).ceil().max(1.0) as usize;
        let h = span_s / substeps as f64;
        let sample = |t_s: f64| {
            let u = input(t_s);
            if u.w_m.is_finite() && u.w_dot_mps.is_finite() {
                Ok(u)
            } else {
                Err(ModelError::InvalidInput {
                    t_s,
                    w_m: u.w_m,
                    w_dot_mps: u.w_dot_mps,
                })
            }
        };
        let dynamics = &self.dynamics;
        let steps = Substeps {
            t0_s: self.t_s,
            t_end_s,
            count: substeps,
            h_s: h,
        };
        let u1 = match (&dynamics.thermal, self.temperatures) {
            (Some(th), Some(t)) => {
                let (y, u1) = steps.integrate(
                    join(&self.state, t),
                    self.input,
                    sample,
                    |y, u| dynamics.thermal_derivative(th, y, u),
                    |y, t_s| dynamics.check_thermal(th, y, t_s),
                )?;
                let (masses, t) = split(&y);
                self.state = masses;
                self.temperatures = Some(t);
                u1
            }
            _ => {
                let (y, u1) = steps.integrate(
                    self.state,
                    self.input,
                    sample,
                    |y, u| dynamics.derivative(y, u),
                    |y, t_s| dynamics.check(y, t_s),
                )?;
                self.state = y;
                u1
            }
        };
        self.input = u1;
        self.t_s = t_end_s;
        Ok(())
    }

    /// What the sensors read now.
    pub fn sensors(&self) -> SensorTruth {
        let y = &self.state;
        let tire_deflection_m = y[2] - self.input.w_m;
        SensorTruth {
            sprung_displacement_m: y[0],
            body_acceleration_mps2: match (&self.dynamics.thermal, self.temperatures) {
                (Some(th), Some(t)) => {
                    self.dynamics
                        .thermal_derivative(th, &join(y, t), &self.input)[1]
                }
                _ => self.dynamics.derivative(y, &self.input)[1],
            },
            suspension_deflection_m: y[0] - y[2],
            tire_deflection_m,
            tire_load_n: self.dynamics.tire_stiffness_n_per_m * tire_deflection_m,
            unsprung_displacement_m: y[2],
        }
    }

    /// The strut's forces, coefficients and gas state now.
    pub fn strut(&self) -> StrutState {
        match (&self.dynamics.thermal, self.temperatures) {
            (Some(th), Some(t)) => self.dynamics.thermal_strut(th, &self.state, t),
            _ => self.dynamics.isothermal_strut(&self.state),
        }
    }

    /// Mechanical energy with the actuator held at its current position w, J, zero at rest on it:
    /// kinetic + strut spring potential + tire spring + (physical form) gravity, heights taken
    /// from w. With the actuator still it can only fall; the strut and tire dampers dissipate it.
    /// The gas's potential is the isothermal model's polytropic one: with the thermal model on
    /// the gas also exchanges heat, which this does not count.
    pub fn energy_j(&self) -> f64 {
        let d = &self.dynamics;
        let y = &self.state;
        let kinetic = 0.5 * d.sprung_mass_kg * y[1] * y[1] + 0.5 * d.unsprung_mass_kg * y[3] * y[3];
        let x_m = y[2] - y[0];
        let tire_m = d.tire_preload_m + self.input.w_m - y[2];
        let tire = 0.5
            * d.tire_stiffness_n_per_m
            * (tire_m * tire_m - d.tire_preload_m * d.tire_preload_m);
        let potential = match d.form {
            Form::Paper => d.strut.paper_spring_energy_j(d.coefficient_sign * x_m),
            Form::Physical => {
                d.strut.elastic_energy_j(d.rest_compression_m + x_m)
                    - d.strut.elastic_energy_j(d.rest_compression_m)
                    + d.gravity_mps2
                        * (d.sprung_mass_kg * (y[0] - self.input.w_m)
                            + d.unsprung_mass_kg * (y[2] - self.input.w_m))
            }
        };
        kinetic + potential + tire
    }
}

/// The equal RK4 substeps of one call to [`QuarterCar::advance_to`].
struct Substeps {
    t0_s: f64,
    t_end_s: f64,
    count: usize,
    h_s: f64,
}

impl Substeps {
    /// Integrates `y' = f(y, u)` from `y` with the input starting at `u0` and sampled by
    /// `sample`, checking every substep's state with `check`; returns the state and the input at
    /// the end.
    fn integrate<const N: usize>(
        &self,
        mut y: SVector<f64, N>,
        mut u0: ActuatorInput,
        mut sample: impl FnMut(f64) -> Result<ActuatorInput, ModelError>,
        f: impl Fn(&SVector<f64, N>, &ActuatorInput) -> SVector<f64, N>,
        check: impl Fn(&SVector<f64, N>, f64) -> Result<(), ModelError>,
    ) -> Result<(SVector<f64, N>, ActuatorInput), ModelError> {
        let h = self.h_s;
        for i in 0..self.count {
            let t0 = self.t0_s + i as f64 * h;
            let t1 = if i + 1 == self.count {
                self.t_end_s
            } else {
                t0 + h
            };
            let u_mid = sample(t0 + h / 2.0)?;
            let u1 = sample(t1)?;
            y = rk4_step(&y, h, &u0, &u_mid, &u1, &f);
            check(&y, t1)?;
            u0 = u1;
        }
        Ok((y, u0))
    }
}

/// The cubic Hermite curve from `a` (at 0) to `b` (at `dt_s`), evaluated at `tau_s`.
fn hermite(a: ActuatorInput, b: ActuatorInput, dt_s: f64, tau_s: f64) -> ActuatorInput {
    let s = tau_s / dt_s;
    let (s2, s3) = (s * s, s * s * s);
    let w_m = (2.0 * s3 - 3.0 * s2 + 1.0) * a.w_m
        + (s3 - 2.0 * s2 + s) * dt_s * a.w_dot_mps
        + (-2.0 * s3 + 3.0 * s2) * b.w_m
        + (s3 - s2) * dt_s * b.w_dot_mps;
    let w_dot_mps = ((6.0 * s2 - 6.0 * s) * a.w_m + (-6.0 * s2 + 6.0 * s) * b.w_m) / dt_s
        + (3.0 * s2 - 4.0 * s + 1.0) * a.w_dot_mps
        + (3.0 * s2 - 2.0 * s) * b.w_dot_mps;
    ActuatorInput { w_m, w_dot_mps }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite_passes_through_both_samples_with_their_slopes() {
        let a = ActuatorInput {
            w_m: 0.01,
            w_dot_mps: -0.2,
        };
        let b = ActuatorInput {
            w_m: 0.03,
            w_dot_mps: 0.5,
        };
        let dt = 1e-3;
        let start = hermite(a, b, dt, 0.0);
        let end = hermite(a, b, dt, dt);
        assert!((start.w_m - a.w_m).abs() < 1e-15 && (start.w_dot_mps - a.w_dot_mps).abs() < 1e-12);
        assert!((end.w_m - b.w_m).abs() < 1e-15 && (end.w_dot_mps - b.w_dot_mps).abs() < 1e-12);
        // The velocity is the derivative of the position.
        let tau = 0.37e-3;
        let h = 1e-9;
        let numeric = (hermite(a, b, dt, tau + h).w_m - hermite(a, b, dt, tau - h).w_m) / (2.0 * h);
        assert!((numeric - hermite(a, b, dt, tau).w_dot_mps).abs() < 1e-5);
    }
}
