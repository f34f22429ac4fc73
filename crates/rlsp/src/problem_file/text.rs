//! Map strings: where each decoded character lies in the file, and the split
//! into rows of whitespace-separated tokens. Positions are computed once per
//! map and then by counting along, so a large map costs linear time.

use super::error::Position;

/// A map string and where its characters lie in the file.
#[derive(Clone, Copy, Debug)]
pub struct MapText<'a> {
    /// The decoded string.
    pub value: &'a str,
    /// Position in the file of `value`'s first character, when the string
    /// has no escapes (so decoded characters map one to one onto the file).
    pub value_start: Option<Position>,
    /// Position of the string literal in the file.
    pub start: Position,
}

impl<'a> MapText<'a> {
    /// Locates a decoded TOML string whose literal spans `span` in `file_text`.
    pub(crate) fn new(file_text: &str, span: std::ops::Range<usize>, value: &'a str) -> Self {
        let start = Position::of_offset(file_text, span.start);
        let raw = file_text.get(span.clone()).unwrap_or("");
        let quotes = if raw.starts_with("\"\"\"") || raw.starts_with("'''") {
            3
        } else {
            1
        };
        let mut prefix = quotes.min(raw.len());
        if quotes == 3 {
            if raw[prefix..].starts_with("\r\n") {
                prefix += 2;
            } else if raw[prefix..].starts_with('\n') {
                prefix += 1;
            }
        }
        let exact = raw
            .get(prefix..prefix + value.len())
            .is_some_and(|inner| inner == value);
        Self {
            value,
            value_start: exact.then(|| Position::of_offset(file_text, span.start + prefix)),
            start,
        }
    }

    /// Position of character `ci` of line `k` of the value (the literal's
    /// start if the string had escapes).
    pub(crate) fn position(&self, k: usize, ci: usize) -> Position {
        match self.value_start {
            Some(v) if k == 0 => Position {
                line: v.line,
                col: v.col + ci,
            },
            Some(v) => Position {
                line: v.line + k,
                col: 1 + ci,
            },
            None => self.start,
        }
    }
}

/// A token of a map: one cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Token<'a> {
    /// The token's characters.
    pub text: &'a str,
    /// Line of the value it is on, from 0.
    pub line: usize,
    /// Character index of its first character in that line.
    pub char_index: usize,
}

/// Splits a map into rows of tokens, dropping blank lines before the first
/// row and after the last; each row carries its line of the value.
pub(crate) fn rows(value: &str) -> Vec<(usize, Vec<Token<'_>>)> {
    let mut out = Vec::new();
    for (k, line) in value.split('\n').enumerate() {
        let mut tokens = Vec::new();
        let mut start = None;
        let chars = line
            .char_indices()
            .chain(std::iter::once((line.len(), ' ')));
        for (ci, (i, c)) in chars.enumerate() {
            match (c.is_whitespace(), start) {
                (true, Some((s, sci))) => {
                    tokens.push(Token {
                        text: &line[s..i],
                        line: k,
                        char_index: sci,
                    });
                    start = None;
                }
                (false, None) => start = Some((i, ci)),
                _ => {}
            }
        }
        out.push((k, tokens));
    }
    while out.last().is_some_and(|r| r.1.is_empty()) {
        out.pop();
    }
    let leading = out.iter().take_while(|r| r.1.is_empty()).count();
    out.drain(..leading);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_know_their_line_and_column() {
        let r = rows("\n  a bc\n\n d\n\n");
        let lines: Vec<usize> = r.iter().map(|row| row.0).collect();
        assert_eq!(lines, [1, 2, 3]);
        assert_eq!(
            r[0].1,
            [
                Token {
                    text: "a",
                    line: 1,
                    char_index: 2
                },
                Token {
                    text: "bc",
                    line: 1,
                    char_index: 4
                }
            ]
        );
        assert!(r[1].1.is_empty());
        let file = "m = \"\"\"\nab\n\"\"\"";
        let t = MapText::new(file, 4..file.len(), "ab\n");
        assert_eq!(t.position(0, 1), Position { line: 2, col: 2 });
        let t = MapText::new("m = \"a\\tb\"", 4..10, "a\tb");
        assert_eq!(t.position(0, 2), Position { line: 1, col: 5 });
    }
}
