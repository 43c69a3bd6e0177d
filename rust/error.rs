//! The core's one error type. The binding layer maps it to Python exceptions.

use thiserror::Error;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum CoreError {
    /// Input geometry or parameters that the core cannot work with (the message says which and why).
    #[error("invalid input: {0}")]
    InvalidInput(String),
    /// Array shapes that do not fit together.
    #[error("shape mismatch: {0}")]
    Shape(String),
}
