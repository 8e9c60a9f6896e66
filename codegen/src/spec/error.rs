//! Errors of a spec, located in its text, and their rendering as `path:line:col: message`.

use std::fmt;
use std::path::PathBuf;

use super::{Loc, line_col};

/// One problem of a spec, at a place of the spec file if it has one.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{message}")]
pub struct SpecError {
    /// What is wrong, without location.
    pub message: String,
    /// Where, in bytes of the spec text; `None` for problems of the whole file (a missing
    /// section, an unreadable file).
    pub loc: Option<Loc>,
}

impl SpecError {
    /// An error at `loc`.
    pub fn new(message: impl Into<String>, loc: Option<Loc>) -> SpecError {
        SpecError {
            message: message.into(),
            loc,
        }
    }

    /// An error at `loc`.
    pub fn at(loc: Loc, message: impl Into<String>) -> SpecError {
        SpecError::new(message, Some(loc))
    }

    /// An error of the whole file.
    pub fn whole(message: impl Into<String>) -> SpecError {
        SpecError::new(message, None)
    }
}

/// All problems found in one spec, with the text and path needed to render their locations.
///
/// `Display` prints one line an error: `path:line:col: message` (line and column 1-based, the
/// column counted in characters), or `path: message` for an error without location. A spec
/// that was not read from a file is named `<spec>`.
#[derive(Clone, PartialEq, Eq)]
pub struct SpecErrors {
    /// The errors, in the order they were found.
    pub errors: Vec<SpecError>,
    /// The spec text the locations refer to.
    pub source: String,
    /// The spec file, if the text came from one.
    pub path: Option<PathBuf>,
}

impl SpecErrors {
    /// Errors of the spec `source` (read from `path`, if any). Later stages of the compiler use
    /// this to report problems at spec locations, with [`crate::spec::Spec::source`] and
    /// [`crate::spec::Spec::path`].
    pub fn new(
        source: impl Into<String>,
        path: Option<PathBuf>,
        errors: Vec<SpecError>,
    ) -> SpecErrors {
        SpecErrors {
            errors,
            source: source.into(),
            path,
        }
    }

    /// Number of errors.
    pub fn len(&self) -> usize {
        self.errors.len()
    }

    /// Whether there is none.
    pub fn is_empty(&self) -> bool {
        self.errors.is_empty()
    }

    /// The errors.
    pub fn iter(&self) -> std::slice::Iter<'_, SpecError> {
        self.errors.iter()
    }

    /// The name used for the spec in rendered errors: its path, or `<spec>`.
    pub fn display_path(&self) -> String {
        match &self.path {
            Some(p) => p.display().to_string(),
            None => "<spec>".to_string(),
        }
    }

    /// 1-based line and column (in characters) of the start of a location.
    pub fn line_col(&self, loc: Loc) -> (usize, usize) {
        line_col(&self.source, loc.start)
    }

    /// One error as `path:line:col: message` (`path: message` without location).
    pub fn render(&self, error: &SpecError) -> String {
        let path = self.display_path();
        match error.loc {
            Some(loc) => {
                let (line, col) = self.line_col(loc);
                format!("{path}:{line}:{col}: {}", error.message)
            }
            None => format!("{path}: {}", error.message),
        }
    }

    /// Every error rendered, one a line.
    pub fn lines(&self) -> Vec<String> {
        self.errors.iter().map(|e| self.render(e)).collect()
    }
}

impl fmt::Display for SpecErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, line) in self.lines().iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{line}")?;
        }
        Ok(())
    }
}

/// Shows the rendered errors rather than the whole source text.
impl fmt::Debug for SpecErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("SpecErrors")
            .field("errors", &self.lines())
            .finish()
    }
}

impl std::error::Error for SpecErrors {}

impl<'a> IntoIterator for &'a SpecErrors {
    type Item = &'a SpecError;
    type IntoIter = std::slice::Iter<'a, SpecError>;

    fn into_iter(self) -> Self::IntoIter {
        self.errors.iter()
    }
}
