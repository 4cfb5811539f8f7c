//! The value checks every `validate` of the crate shares, so a field gets the same message
//! wherever it lives.

use crate::{Result, SimError};

/// `Ok` when `value` is finite and positive; else [`SimError::InvalidInput`] naming `name`.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SimError::InvalidInput {
            name,
            reason: format!("must be finite and positive, got {value}"),
        })
    }
}

/// `Ok` when `value` is finite and at least 0; else [`SimError::InvalidInput`] naming `name`.
pub(crate) fn non_negative(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(SimError::InvalidInput {
            name,
            reason: format!("must be finite and non-negative, got {value}"),
        })
    }
}
