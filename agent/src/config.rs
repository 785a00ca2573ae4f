//! Parsing of TOML configuration text into typed parameters.
//!
//! The agent does no I/O: callers read the file and pass its text and name.
//! Errors say which file, line, column and field went wrong.

use serde::de::DeserializeOwned;

/// A configuration that could not be read, with where it went wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{source_name}:{line}:{column}: {message}")]
pub struct ConfigError {
    pub source_name: String,
    /// 1-based; 0 when the parser gave no location.
    pub line: usize,
    pub column: usize,
    pub message: String,
}

/// Parses `text` (named `source_name` in errors) as TOML into `T`.
pub fn parse_toml<T: DeserializeOwned>(text: &str, source_name: &str) -> Result<T, ConfigError> {
    toml::from_str(text).map_err(|e| {
        let (line, column) = e.span().map(|s| line_column(text, s.start)).unwrap_or((0, 0));
        ConfigError { source_name: source_name.to_string(), line, column, message: e.message().trim().to_string() }
    })
}

/// A semantic check that failed after parsing, reported like a parse error.
pub fn invalid(source_name: &str, message: impl Into<String>) -> ConfigError {
    ConfigError { source_name: source_name.to_string(), line: 0, column: 0, message: message.into() }
}

fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Sample {
        length: f64,
    }

    #[test]
    fn error_names_file_line_column_and_field() {
        let err = parse_toml::<Sample>("\nlength = \"long\"\n", "x.toml").unwrap_err();
        assert_eq!(err.source_name, "x.toml");
        assert_eq!(err.line, 2);
        assert!(err.column >= 1);
        let shown = err.to_string();
        assert!(shown.starts_with("x.toml:2:"), "{shown}");
    }

    #[test]
    fn unknown_field_is_named() {
        let err = parse_toml::<Sample>("length = 1.0\nwidht = 2.0\n", "x.toml").unwrap_err();
        assert!(err.message.contains("widht"), "{}", err.message);
        assert_eq!(err.line, 2);
    }
}
