//! Excitation signals: what the actuator is asked to do, as pure functions of time.

/// A displacement signal for the actuator: deterministic, a pure function of time since the start
/// of the excitation. Times outside `0..=duration_s()` hold the end values.
pub trait Signal: Send + Sync {
    /// Actuator displacement in metres at `t_s` seconds.
    fn displacement_m(&self, t_s: f64) -> f64;
    /// Its first time derivative, m/s.
    fn velocity_mps(&self, t_s: f64) -> f64;
    /// Its second time derivative, m/s^2.
    fn acceleration_mps2(&self, t_s: f64) -> f64;
    /// Length of the excitation in seconds.
    fn duration_s(&self) -> f64;
}
