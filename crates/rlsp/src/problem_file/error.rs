//! Errors of problem files: each names the file, the line and column, what
//! was expected and what was found.

use std::fmt;
use thiserror::Error;

/// A place in a problem file (1-based line and column, columns in characters).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Position {
    /// Line, from 1.
    pub line: usize,
    /// Column, from 1, counted in characters.
    pub col: usize,
}

impl Position {
    /// The position of byte `offset` in `text` (clamped to the text).
    pub(crate) fn of_offset(text: &str, offset: usize) -> Self {
        let mut offset = offset.min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let before = &text[..offset];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let col = text[line_start..offset].chars().count() + 1;
        Self { line, col }
    }
}

impl fmt::Display for Position {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.line, self.col)
    }
}

/// Why a problem file cannot be loaded.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ProblemFileError {
    /// The file could not be read.
    #[error("cannot read problem file {file}")]
    Read {
        /// The path as given.
        file: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is read but describes no valid problem.
    #[error("{file}:{at}: {reason}")]
    Invalid {
        /// The path as given.
        file: String,
        /// Where the problem lies.
        at: Position,
        /// What was expected and what was found.
        reason: String,
    },
}

/// An error found while building, before the file name is attached.
#[derive(Clone, Debug, PartialEq)]
pub struct Located {
    /// Where.
    pub at: Position,
    /// What.
    pub reason: String,
}

impl Located {
    /// An error at `at`.
    pub(crate) fn new(at: Position, reason: impl Into<String>) -> Self {
        Self {
            at,
            reason: reason.into(),
        }
    }

    /// The same error with `prefix` before its reason ("observation 1: ").
    pub(crate) fn prefixed(self, prefix: &str) -> Self {
        Self {
            reason: format!("{prefix}{}", self.reason),
            ..self
        }
    }

    /// Attaches the file name; newlines in the reason become spaces so the
    /// error stays one line.
    pub(crate) fn in_file(self, file: &str) -> ProblemFileError {
        ProblemFileError::Invalid {
            file: file.to_string(),
            at: self.at,
            reason: self.reason.replace(['\n', '\r'], " "),
        }
    }
}

/// Levenshtein edit distance between two short strings (in characters).
pub(crate) fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let substitute = diagonal + usize::from(ca != cb);
            diagonal = row[j + 1];
            row[j + 1] = substitute.min(row[j] + 1).min(row[j + 1] + 1);
        }
    }
    row[b.len()]
}

/// The valid name nearest to `name` (ties: the first listed).
pub(crate) fn nearest<'a>(name: &str, valid: &'a [String]) -> Option<&'a str> {
    valid
        .iter()
        .min_by_key(|v| edit_distance(name, v))
        .map(String::as_str)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_count_lines_and_characters() {
        let text = "ab\ncdé\nf";
        assert_eq!(Position::of_offset(text, 0), Position { line: 1, col: 1 });
        assert_eq!(Position::of_offset(text, 3), Position { line: 2, col: 1 });
        // 'é' is two bytes; 'f' follows on line 3.
        assert_eq!(Position::of_offset(text, 8), Position { line: 3, col: 1 });
        assert_eq!(Position::of_offset(text, 7), Position { line: 2, col: 4 });
        assert_eq!(Position::of_offset(text, 99), Position { line: 3, col: 2 });
    }

    #[test]
    fn edit_distances() {
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("same", "same"), 0);
        let valid = vec!["broken_vases".to_string(), "on_carpet".to_string()];
        assert_eq!(nearest("brokn_vases", &valid), Some("broken_vases"));
    }
}
