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
    /// A command-line flag's value was refused: `flag` names it (`--x`, `--fixed`),
    /// the message says what was wrong (and names the flag too).
    #[error("{message}")]
    Flag { flag: String, message: String },
    /// A name that is none of the known ones (an axis, a parameter): `kind` says
    /// which ("axis", "parameter"), `suggestion` is the nearest known name where
    /// one is close (the message's "did you mean").
    #[error("{message}")]
    UnknownName {
        kind: &'static str,
        name: String,
        suggestion: Option<String>,
        message: String,
    },
    /// A numerical step that did not meet its own accuracy check.
    #[error("numerical failure: {0}")]
    Numerical(String),
    /// Drawing a figure or encoding a picture failed. The text keeps the
    /// "numerical failure: " prefix these errors had when they were `Numerical`.
    #[error("numerical failure: {0}")]
    Render(String),
    /// An output did not come out whole (a field written with the wrong number of
    /// values). The text keeps the "numerical failure: " prefix it had as `Numerical`.
    #[error("numerical failure: {0}")]
    Output(String),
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
    /// The flag a [`Error::Flag`] names.
    pub fn flag(&self) -> Option<&str> {
        match self {
            Error::Flag { flag, .. } => Some(flag),
            _ => None,
        }
    }

    /// A refused flag value; `message` names the flag as the user reads it.
    pub fn flag_value(flag: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Flag {
            flag: flag.into(),
            message: message.into(),
        }
    }

    /// A drawing or picture-encoding failure ("drawing failed: ...").
    pub fn render(message: impl Into<String>) -> Self {
        Error::Render(message.into())
    }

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
