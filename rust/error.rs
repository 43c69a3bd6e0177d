//! The core's one error type. The binding layer maps it to Python exceptions.

use thiserror::Error;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum CoreError {
    /// Input geometry or parameters that the core cannot work with (the message says which and why).
    #[error("invalid input: {0}")]
    InvalidInput(String),
    /// A job that ran and cannot succeed on its input (a path segment the pair cannot fly); the bindings make it
    /// a `CoreJobFailed`, the command's exit status 1.
    #[error("{0}")]
    Infeasible(String),
    /// Array shapes that do not fit together.
    #[error("shape mismatch: {0}")]
    Shape(String),
    /// A parameter name that the set does not have.
    #[error("unknown {what} {name:?} (known: {known})")]
    UnknownParameter { what: &'static str, name: String, known: String },
    /// A parameter value of the wrong type (a bool where a number belongs, a float for an integer).
    #[error("{what} {name} must be {expected}, not {got}")]
    ParameterType { what: &'static str, name: &'static str, expected: &'static str, got: String },
    /// A parameter value outside its documented range.
    #[error("{what} {name} = {value} is out of range: allowed {allowed}")]
    ParameterRange { what: &'static str, name: &'static str, value: String, allowed: String },
    /// A name that is none of a choice parameter's members.
    #[error("{what} {name} = {value} is not one of {choices}")]
    ParameterChoice { what: &'static str, name: &'static str, value: String, choices: String },
}
