//! The engine's one error type.
use thiserror::Error;

/// Everything that can go wrong in the engine. Never a panic on user input.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum SphError {
    /// A configuration value is outside its allowed range.
    #[error("invalid configuration: {field} = {value}: {allowed}")]
    InvalidConfig {
        /// Dotted name of the field, e.g. `fluids[0].density`.
        field: String,
        /// The offending value, as text.
        value: String,
        /// What would have been accepted.
        allowed: String,
    },
    /// A field became NaN or infinite.
    #[error("non-finite {field} at particle {index} (step {step}, t = {time:.6e} s): {hint}")]
    NonFinite {
        /// Field name.
        field: &'static str,
        /// Particle index (original id).
        index: usize,
        /// Step number.
        step: u64,
        /// Simulated time.
        time: f64,
        /// Likely cause.
        hint: String,
    },
    /// The run became unstable (velocity or density out of bounds) before any NaN appeared.
    #[error("instability at step {step} (t = {time:.6e} s): {field} of particle {index} = {value:.4e} is past its bound {limit:.4e}; {hint}")]
    Unstable {
        /// Field name.
        field: &'static str,
        /// Particle index (original id).
        index: usize,
        /// Step number.
        step: u64,
        /// Simulated time.
        time: f64,
        /// Offending value.
        value: f64,
        /// The threshold it crossed.
        limit: f64,
        /// Likely cause.
        hint: String,
    },
    /// A particle left the domain on an axis that is not periodic (e.g. leaked through a wall).
    #[error("particle {index} left the domain at step {step} (t = {time:.6e} s): position {position:?} outside [{min:?}, {max:?}]; it leaked through a wall or the domain is too small")]
    OutOfDomain {
        /// Particle index (original id).
        index: usize,
        /// Step number.
        step: u64,
        /// Simulated time.
        time: f64,
        /// Its position.
        position: Vec<f64>,
        /// Domain lower corner.
        min: Vec<f64>,
        /// Domain upper corner.
        max: Vec<f64>,
    },
    /// A user-fixed time step exceeds a stability limit.
    #[error("time step {dt:.4e} s exceeds the {limit} limit {max:.4e} s; lower dt or set dt_override = true to run anyway")]
    StabilityLimit {
        /// Requested step.
        dt: f64,
        /// Name of the violated limit.
        limit: &'static str,
        /// The limit's value.
        max: f64,
    },
    /// The adaptive (or fixed) time step fell below the run's floor or is not finite, so
    /// simulated time would stop advancing while the loop goes on.
    #[error("time step collapsed at step {step} (t = {time:.6e} s): dt = {dt:.4e} s is below the floor {floor:.4e} s ({rule}); the {limit} limit collapsed: {inputs}")]
    TimeStepCollapsed {
        /// Step number.
        step: u64,
        /// Simulated time.
        time: f64,
        /// The step that would have been taken.
        dt: f64,
        /// The smallest step accepted.
        floor: f64,
        /// How the floor was made, with its numbers.
        rule: String,
        /// `Limits::binding` (or `fixed dt`).
        limit: &'static str,
        /// The inputs of that limit (e.g. max |a| and h for the force limit).
        inputs: String,
    },
}

/// Result with [`SphError`].
pub type Result<T> = std::result::Result<T, SphError>;

impl SphError {
    /// Shorthand for [`SphError::InvalidConfig`].
    pub fn config(field: impl Into<String>, value: impl std::fmt::Display, allowed: impl Into<String>) -> Self {
        SphError::InvalidConfig { field: field.into(), value: value.to_string(), allowed: allowed.into() }
    }
}
