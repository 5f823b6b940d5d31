//! Where a field is in the scene file, for messages: the line of a table
//! or of `field = ...` in it, and the typed errors naming file, line and field.

use crate::error::SimError;
use std::ops::Range;
use toml::Spanned;

/// Context for error messages: the file label and the source text (for lines).
pub(super) struct Ctx<'a> {
    pub(super) file: &'a str,
    pub(super) text: &'a str,
}

impl Ctx<'_> {
    /// Line (1-based) of a byte offset.
    pub(super) fn line_at(&self, offset: usize) -> usize {
        let start = offset.min(self.text.len());
        self.text.as_bytes()[..start]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1
    }

    /// Line of a table's header.
    pub(super) fn line<T>(&self, s: &Spanned<T>) -> usize {
        self.line_at(s.span().start)
    }

    /// Line of `field = ...` in the table that starts at `span` (searched
    /// up to the next table header), or the table's own line.
    pub(super) fn field_line(&self, span: &Range<usize>, field: &str) -> usize {
        let start = span.start.min(self.text.len());
        let mut offset = start;
        for (i, l) in self.text[start..].split_inclusive('\n').enumerate() {
            let t = l.trim_start();
            if i > 0 && t.starts_with('[') {
                break;
            }
            if let Some(rest) = t.strip_prefix(field) {
                if rest.trim_start().starts_with('=') {
                    return self.line_at(offset);
                }
            }
            offset += l.len();
        }
        self.line_at(start)
    }

    pub(super) fn invalid(
        &self,
        span: &Range<usize>,
        what: &str,
        field: &str,
        message: String,
    ) -> SimError {
        SimError::Invalid {
            file: self.file.to_string(),
            line: self.field_line(span, field),
            what: what.to_string(),
            field: field.to_string(),
            message,
        }
    }

    pub(super) fn finite(
        &self,
        span: &Range<usize>,
        what: &str,
        field: &str,
        vals: &[f64],
    ) -> Result<(), SimError> {
        for &v in vals {
            if !v.is_finite() {
                return Err(SimError::NotFinite {
                    file: self.file.to_string(),
                    line: self.field_line(span, field),
                    what: what.to_string(),
                    field: field.to_string(),
                    value: v,
                });
            }
        }
        Ok(())
    }

    pub(super) fn positive(
        &self,
        span: &Range<usize>,
        what: &str,
        field: &str,
        vals: &[f64],
    ) -> Result<(), SimError> {
        self.finite(span, what, field, vals)?;
        if vals.iter().any(|&v| v <= 0.0) {
            let shown = if vals.len() == 1 {
                format!("{}", vals[0])
            } else {
                format!("{vals:?}")
            };
            return Err(self.invalid(span, what, field, format!("must be positive, got {shown}")));
        }
        Ok(())
    }
}
