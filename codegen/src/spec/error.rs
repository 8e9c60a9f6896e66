//! Errors of a spec, located in its text, and their rendering as `path:line:col: message`.

use std::fmt;
use std::path::PathBuf;

use super::{Loc, line_col};

/// What is wrong with a spec: the kind of a [`SpecError`], for callers that act on it (the
/// message says the same in words).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum SpecErrorKind {
    /// The spec file could not be read.
    Read,
    /// The text is not TOML.
    Syntax,
    /// A section, key or value that the spec format does not allow: missing, unknown, of the
    /// wrong type, empty or out of range.
    Format,
    /// An expression that does not parse, names nothing known or is not defined.
    Expression,
    /// A joint the URDF does not have.
    UnknownJoint,
    /// A link the URDF does not have.
    UnknownLink,
    /// A name of the spec that is already a name of the robot model.
    NameClash,
    /// A name that is not a parameter of the robot or the spec (the gait design, an override).
    UnknownParameter,
    /// A joint interlocked twice in one phase.
    DuplicateInterlock,
    /// A DOF joint with no interlock in a phase, or no entry in `[relabel]`.
    MissingJoint,
    /// A parameter override that cannot be applied (not finite, or not physical).
    BadOverride,
    /// A divisor of an interlock that vanishes on its phase's range.
    DivisionByZero,
    /// A phase whose reduction failed.
    Reduction,
    /// A contact point that cannot be placed on its link.
    Contact,
}

/// One problem of a spec, at a place of the spec file if it has one.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{message}")]
pub struct SpecError {
    /// What went wrong.
    pub kind: SpecErrorKind,
    /// What is wrong, in words, without location.
    pub message: String,
    /// Where, in bytes of the spec text; `None` for problems of the whole file (a missing
    /// section, an unreadable file).
    pub loc: Option<Loc>,
}

impl SpecError {
    /// An error of `kind` at `loc`, if any.
    pub fn new(kind: SpecErrorKind, message: impl Into<String>, loc: Option<Loc>) -> SpecError {
        SpecError {
            kind,
            message: message.into(),
            loc,
        }
    }

    /// An error of `kind` at `loc`.
    pub fn at(kind: SpecErrorKind, loc: Loc, message: impl Into<String>) -> SpecError {
        SpecError::new(kind, message, Some(loc))
    }

    /// An error of `kind` of the whole file.
    pub fn whole(kind: SpecErrorKind, message: impl Into<String>) -> SpecError {
        SpecError::new(kind, message, None)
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
