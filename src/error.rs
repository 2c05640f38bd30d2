//! One error type for the library; every variant names what was wrong and where.

use std::fmt;

/// Everything huntmap can refuse or fail at. User input never panics: it ends here.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A numeric field broke a rule: `vehicle file wagon.toml: field `k2`: must be > 0, got -3`.
    #[error("{context}: field `{field}`: {rule}, got {value}")]
    Invalid {
        context: String,
        field: String,
        value: String,
        rule: String,
    },
    /// A file that could not be parsed (syntax, structure, unknown fields).
    #[error("{context}: {message}")]
    Malformed { context: String, message: String },
    /// A request that makes no sense (bad range, unknown name, ...).
    #[error("{0}")]
    Request(String),
    /// A numerical step that did not meet its own accuracy check.
    #[error("numerical failure: {0}")]
    Numerical(String),
    /// SIGINT or SIGTERM arrived; the outputs in progress were removed.
    #[error("interrupted: no output file was left half-written")]
    Interrupted,
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
}

pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    pub fn invalid(
        context: impl Into<String>,
        field: impl Into<String>,
        value: impl fmt::Display,
        rule: impl Into<String>,
    ) -> Self {
        let mut value = value.to_string();
        // a float's Display never uses an exponent: 1e-300 would print 300 digits
        if value.len() > 20 {
            if let Ok(x) = value.parse::<f64>() {
                value = num(x);
            }
        }
        Error::Invalid {
            context: context.into(),
            field: field.into(),
            value,
            rule: rule.into(),
        }
    }
}

/// A number for a message: the shortest digits that read back as `x`, with an
/// exponent below 1e-5 and from 1e16 in magnitude (`{}` of 1e-300 would print
/// 300 digits).
pub fn num(x: f64) -> String {
    if x != 0.0 && x.is_finite() && (x.abs() < 1e-5 || x.abs() >= 1e16) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}
