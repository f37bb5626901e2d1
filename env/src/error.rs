//! The one error type of colav-env. Every variant carries what was wrong, where, and what
//! was expected, so the message alone tells a user how to fix the input.

use thiserror::Error;

/// Errors raised while building a configuration, a scenario or an episode. The step loop
/// itself never fails: everything is validated once, at construction.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ConfigError {
    /// A parameter is NaN or infinite.
    #[error("{field} = {value} is not a finite number (expected {expected})")]
    NonFinite {
        /// Dotted path of the parameter, e.g. `waterjet.rpm_max`.
        field: String,
        /// The offending value.
        value: f64,
        /// The allowed range, in words.
        expected: String,
    },
    /// A parameter is finite but outside its allowed range.
    #[error("{field} = {value} is out of range (expected {expected})")]
    OutOfRange {
        /// Dotted path of the parameter.
        field: String,
        /// The offending value.
        value: f64,
        /// The allowed range, in words.
        expected: String,
    },
    /// A value that is not a number is wrong (a name, a type, a file).
    #[error("{field}: {message} (expected {expected})")]
    Invalid {
        /// Where: a field path, a file, or both.
        field: String,
        /// What was wrong.
        message: String,
        /// What is accepted.
        expected: String,
    },
    /// Two parameters contradict each other (e.g. a minimum above its maximum).
    #[error("{fields}: {reason}")]
    Inconsistent {
        /// The parameters involved.
        fields: String,
        /// Why they are inconsistent.
        reason: String,
    },
}

/// Result alias of colav-env.
pub type Result<T> = std::result::Result<T, ConfigError>;

/// Checks that `value` is finite and in `[lo, hi]`; the error names `field`.
pub fn check_range(field: &str, value: f64, lo: f64, hi: f64) -> Result<()> {
    let expected = || format!("a number in [{lo}, {hi}]");
    if !value.is_finite() {
        return Err(ConfigError::NonFinite {
            field: field.to_owned(),
            value,
            expected: expected(),
        });
    }
    if value < lo || value > hi {
        return Err(ConfigError::OutOfRange {
            field: field.to_owned(),
            value,
            expected: expected(),
        });
    }
    Ok(())
}

/// [`check_range`] with the field name built only on error, so validating in a loop that
/// must not allocate (an episode reset inside the step loop) costs no allocation.
#[inline]
pub fn check_range_with(
    field: impl FnOnce() -> String,
    value: f64,
    lo: f64,
    hi: f64,
) -> Result<()> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(())
    } else {
        check_range(&field(), value, lo, hi)
    }
}

/// Checks that `value` is finite and strictly positive (and at most `hi`).
pub fn check_positive(field: &str, value: f64, hi: f64) -> Result<()> {
    let expected = || format!("a number in (0, {hi}]");
    if !value.is_finite() {
        return Err(ConfigError::NonFinite {
            field: field.to_owned(),
            value,
            expected: expected(),
        });
    }
    if value <= 0.0 || value > hi {
        return Err(ConfigError::OutOfRange {
            field: field.to_owned(),
            value,
            expected: expected(),
        });
    }
    Ok(())
}

/// Checks `lo < hi` for a pair of parameters that bound an interval.
pub fn check_ordered(lo_field: &str, lo: f64, hi_field: &str, hi: f64) -> Result<()> {
    if lo < hi {
        Ok(())
    } else {
        Err(ConfigError::Inconsistent {
            fields: format!("{lo_field}, {hi_field}"),
            reason: format!("{lo_field} = {lo} must be below {hi_field} = {hi}"),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_name_field_value_and_range() {
        let e = check_range("waterjet.rpm_max", f64::NAN, 400.0, 3000.0).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("waterjet.rpm_max") && msg.contains("NaN") && msg.contains("[400, 3000]")
        );
        let e = check_positive("autopilot.k_f", -1.0, 10.0).unwrap_err();
        assert!(matches!(e, ConfigError::OutOfRange { .. }));
        assert!(e.to_string().contains("autopilot.k_f = -1"));
        assert!(check_ordered("a", 2.0, "b", 1.0).is_err());
        assert!(check_ordered("a", 1.0, "b", 2.0).is_ok());
    }
}
