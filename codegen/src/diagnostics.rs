//! The compiler's errors, as [`compile`](crate::compile::compile) returns them: a list of typed
//! [`Diagnostic`]s, each with its kind, its message, the file and byte span it is about (the
//! spec's or the URDF's) and the error it stands for ([`SpecError`] or [`UrdfError`], kept as
//! the stages made it, not flattened into a string).
//!
//! `Display` renders them one a line, `path:line:col: message` (see [`Diagnostics`]); a front
//! end that shows the offending line of the file reads [`Diagnostic::file`] and
//! [`Diagnostic::span`].

use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::spec::{SpecError, SpecErrorKind, SpecErrors, line_col};
use crate::urdf::UrdfError;

/// A file that diagnostics point into: its path, if the text came from one, and its text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SourceFile {
    /// The file, if the text was read from one.
    pub path: Option<PathBuf>,
    /// The text the spans refer to.
    pub text: String,
}

impl SourceFile {
    /// The file `path` (if any) holding `text`.
    pub fn new(path: Option<&Path>, text: impl Into<String>) -> SourceFile {
        SourceFile {
            path: path.map(Path::to_path_buf),
            text: text.into(),
        }
    }

    /// The name used for it in messages: its path, or `<spec>` for a spec not read from a file.
    pub fn name(&self) -> String {
        match &self.path {
            Some(p) => p.display().to_string(),
            None => "<spec>".to_string(),
        }
    }

    /// 1-based line and column (in characters) of a byte offset of the text.
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        line_col(&self.text, offset)
    }
}

/// What went wrong, by the stage that found it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum DiagnosticKind {
    /// A problem of the spec: its text, or its fit to the robot (the kind says which).
    Spec(SpecErrorKind),
    /// The spec's URDF could not be read.
    UrdfRead,
    /// The spec's URDF was refused; [`Diagnostic::urdf_error`] is the typed error.
    Urdf,
}

/// One problem found by the compiler.
#[derive(Debug, Clone)]
pub struct Diagnostic {
    /// What went wrong.
    pub kind: DiagnosticKind,
    /// What is wrong, in words, without location.
    pub message: String,
    /// The file the span is in (the spec, or the spec's URDF), if the problem has a place.
    pub file: Option<Arc<SourceFile>>,
    /// Where in [`Diagnostic::file`], in bytes; `None` for a problem of the whole file.
    pub span: Option<Range<usize>>,
    /// The error this diagnostic stands for: a [`SpecError`] or a [`UrdfError`].
    pub error: Arc<dyn std::error::Error + Send + Sync + 'static>,
}

impl Diagnostic {
    /// A diagnostic for a spec error of `spec` (the spec's file and text).
    pub fn spec(spec: &Arc<SourceFile>, error: SpecError) -> Diagnostic {
        Diagnostic {
            kind: DiagnosticKind::Spec(error.kind),
            message: error.message.clone(),
            file: Some(Arc::clone(spec)),
            span: error.loc.map(|l| l.start..l.end),
            error: Arc::new(error),
        }
    }

    /// A diagnostic for a URDF error; `file` is the URDF's text when it was read (the span is
    /// found in it), `None` when it could not be.
    pub fn urdf(file: Option<&Arc<SourceFile>>, error: UrdfError) -> Diagnostic {
        let kind = match error {
            UrdfError::Io { .. } => DiagnosticKind::UrdfRead,
            _ => DiagnosticKind::Urdf,
        };
        Diagnostic {
            kind,
            message: error.to_string(),
            span: file.and_then(|f| error.span_in(&f.text)),
            file: file.cloned(),
            error: Arc::new(error),
        }
    }

    /// The URDF error this diagnostic stands for, if it is one.
    pub fn urdf_error(&self) -> Option<&UrdfError> {
        self.error.downcast_ref()
    }

    /// The spec error this diagnostic stands for, if it is one.
    pub fn spec_error(&self) -> Option<&SpecError> {
        self.error.downcast_ref()
    }

    /// 1-based line and column of the start of the span, if there is one.
    pub fn line_col(&self) -> Option<(usize, usize)> {
        Some(self.file.as_ref()?.line_col(self.span.as_ref()?.start))
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Diagnostic {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&*self.error)
    }
}

/// Every problem found in compiling one spec, in the order found.
///
/// `Display` prints one line a diagnostic: `spec:line:col: message` for a problem of the spec
/// (`spec: message` without location), `spec: in the spec's URDF: urdf: message` for a problem
/// of its URDF, where `spec` and `urdf` are the files' paths (`<spec>` for a spec not read from
/// a file).
#[derive(Debug, Clone)]
pub struct Diagnostics {
    /// The spec compiled.
    pub spec: Arc<SourceFile>,
    /// The problems, at least one.
    pub diagnostics: Vec<Diagnostic>,
}

impl Diagnostics {
    /// The diagnostics of a spec.
    pub fn new(spec: Arc<SourceFile>, diagnostics: Vec<Diagnostic>) -> Diagnostics {
        Diagnostics { spec, diagnostics }
    }

    /// Number of diagnostics.
    pub fn len(&self) -> usize {
        self.diagnostics.len()
    }

    /// Whether there is none.
    pub fn is_empty(&self) -> bool {
        self.diagnostics.is_empty()
    }

    /// The diagnostics.
    pub fn iter(&self) -> std::slice::Iter<'_, Diagnostic> {
        self.diagnostics.iter()
    }

    /// One diagnostic as a line (see [`Diagnostics`]).
    pub fn render(&self, d: &Diagnostic) -> String {
        let spec = self.spec.name();
        match d.kind {
            DiagnosticKind::Spec(_) => match d.line_col() {
                Some((line, col)) => format!("{spec}:{line}:{col}: {}", d.message),
                None => format!("{spec}: {}", d.message),
            },
            DiagnosticKind::UrdfRead | DiagnosticKind::Urdf => match &d.file {
                Some(urdf) => format!("{spec}: in the spec's URDF: {}: {}", urdf.name(), d.message),
                None => format!("{spec}: in the spec's URDF: {}", d.message),
            },
        }
    }

    /// Every diagnostic rendered, one a line.
    pub fn lines(&self) -> Vec<String> {
        self.iter().map(|d| self.render(d)).collect()
    }
}

impl From<SpecErrors> for Diagnostics {
    fn from(errors: SpecErrors) -> Diagnostics {
        let spec = Arc::new(SourceFile {
            path: errors.path,
            text: errors.source,
        });
        let diagnostics = errors
            .errors
            .into_iter()
            .map(|e| Diagnostic::spec(&spec, e))
            .collect();
        Diagnostics { spec, diagnostics }
    }
}

impl fmt::Display for Diagnostics {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, d) in self.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            f.write_str(&self.render(d))?;
        }
        Ok(())
    }
}

/// The source is the first diagnostic.
impl std::error::Error for Diagnostics {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.diagnostics
            .first()
            .map(|d| d as &(dyn std::error::Error + 'static))
    }
}

impl<'a> IntoIterator for &'a Diagnostics {
    type Item = &'a Diagnostic;
    type IntoIter = std::slice::Iter<'a, Diagnostic>;

    fn into_iter(self) -> Self::IntoIter {
        self.diagnostics.iter()
    }
}

/// The leaves of a URDF error: each error of a [`UrdfError::Many`], the error in a
/// [`UrdfError::InFile`], the error itself otherwise.
pub(crate) fn urdf_leaves(error: UrdfError, out: &mut Vec<UrdfError>) {
    match error {
        UrdfError::Many(errors) => {
            for e in errors {
                urdf_leaves(e, out);
            }
        }
        UrdfError::InFile { error, .. } => urdf_leaves(*error, out),
        e => out.push(e),
    }
}
