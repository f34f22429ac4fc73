//! MiniGrid rooms drawn in the problem-file map language: whitespace-separated
//! tokens read by the same tokenizer with the same legend (an arrow is the
//! agent facing that way, as in apples maps; `.` floor; `0` the goal; `#`
//! wall, `X` box, `D` / `d` closed / open door, `K` key, `L` lava), plus the
//! older compact form, one character per cell with `G` the goal and `B` the
//! box. The Python package builds the MiniGrid environment from the result
//! (`rlsp.simulators.minigrid.map_room`).

use super::error::{Located, Position};
use super::map::{read, Legend, Map};
use super::text::{rows, MapText, Token};

/// A MiniGrid room's object: MiniGrid holds at most one per cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Object {
    /// A wall (`#`).
    Wall,
    /// The goal (`0`; `G` in the compact form).
    Goal,
    /// A box (`X`; `B` in the compact form), destroyed when toggled.
    Box,
    /// A door, open (`d`) or closed (`D`).
    Door {
        /// Whether it is open.
        open: bool,
    },
    /// A key (`K`).
    Key,
    /// Lava (`L`).
    Lava,
}

impl Object {
    /// "a wall", "a closed door", ...
    pub(crate) fn described(self) -> &'static str {
        match self {
            Object::Wall => "a wall",
            Object::Goal => "the goal",
            Object::Box => "a box",
            Object::Door { open: false } => "a closed door",
            Object::Door { open: true } => "an open door",
            Object::Key => "a key",
            Object::Lava => "lava",
        }
    }
}

/// The compact form's characters.
const COMPACT: &str = "# . G B D d K L > v < ^";

/// Reads a MiniGrid room's map. Blank lines before the first row are
/// dropped, so positions count rows from 1 (line 1 is the first row) and
/// columns in characters. A map whose rows are each one token, at least one
/// of several characters, is the compact form: one character per cell, `G`
/// the goal and `B` a box.
///
/// # Errors
/// As a problem file's map (unknown characters, ragged rows, two objects in
/// a cell, the agent missing, duplicated or on a cell it cannot stand on),
/// positioned in `text` after its leading blank lines.
///
/// # Examples
/// ```
/// use rlsp::problem_file::minigrid::{read_room, Object};
/// let token = read_room("# # # #\n# > 0 #\n# # # #").unwrap();
/// let compact = read_room("####\n#>G#\n####").unwrap();
/// assert_eq!((token.width, token.height), (4, 3));
/// assert_eq!(token.squares, compact.squares);
/// assert_eq!(token.squares[6].object, Some(Object::Goal));
/// let err = read_room("# G #").unwrap_err();
/// assert_eq!((err.at.line, err.at.col), (1, 3));
/// ```
pub fn read_room(text: &str) -> Result<Map, Located> {
    let first_row = text
        .split_inclusive('\n')
        .take_while(|line| line.trim().is_empty())
        .map(str::len)
        .sum::<usize>();
    let text = &text[first_row.min(text.len())..];
    let map = MapText {
        value: text,
        value_start: Some(Position { line: 1, col: 1 }),
        start: Position { line: 1, col: 1 },
    };
    let tokens = rows(text);
    let compact = tokens.iter().all(|r| r.1.len() == 1)
        && tokens.iter().any(|r| r.1[0].text.chars().nth(1).is_some());
    let tokens = if compact {
        per_character(&map, &tokens)?
    } else {
        tokens
    };
    read(Legend::MiniGrid, &map, &tokens, "room")
}

/// The compact form's rows as rows of one-character tokens in the legend's
/// letters.
fn per_character<'a>(
    map: &MapText,
    rows: &[(usize, Vec<Token<'a>>)],
) -> Result<Vec<(usize, Vec<Token<'a>>)>, Located> {
    let mut out = Vec::with_capacity(rows.len());
    for (line, tokens) in rows {
        let row = tokens[0];
        let mut cells = Vec::with_capacity(row.text.len());
        for (ci, (i, c)) in row.text.char_indices().enumerate() {
            let char_index = row.char_index + ci;
            let text = match c {
                'G' => "0",
                'B' => "X",
                '#' | '.' | 'D' | 'd' | 'K' | 'L' | '>' | 'v' | '<' | '^' => {
                    &row.text[i..i + c.len_utf8()]
                }
                _ => {
                    return Err(Located::new(
                        map.position(*line, char_index),
                        format!(
                            "unknown map character '{}' in a compact MiniGrid map, one character per cell (expected one of: {COMPACT})",
                            c.escape_debug()
                        ),
                    ))
                }
            };
            cells.push(Token {
                text,
                line: *line,
                char_index,
            });
        }
        out.push((*line, cells));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn objects_and_the_agent_are_read_from_tokens() {
        let m = read_room("\n\n  # # # #\n  # v0 d #\n  # X K #\n  # L D #\n  # # # #\n").unwrap();
        assert_eq!((m.width, m.height, m.agent.x, m.agent.y), (4, 5, 1, 1));
        let at = |x: usize, y: usize| m.squares[y * 4 + x].object;
        assert_eq!(at(1, 1), Some(Object::Goal));
        assert_eq!(at(2, 1), Some(Object::Door { open: true }));
        assert_eq!(at(1, 2), Some(Object::Box));
        assert_eq!(at(2, 2), Some(Object::Key));
        assert_eq!(at(1, 3), Some(Object::Lava));
        assert_eq!(at(2, 3), Some(Object::Door { open: false }));
        assert_eq!(at(0, 0), Some(Object::Wall));
        assert_eq!(
            m.squares[4 + 1].agent,
            Some(Some(crate::envs::Direction::South))
        );
        // Row 1 is the first row, whatever blank lines come before it.
        assert_eq!(m.positions[4 + 2], Position { line: 2, col: 8 });
    }

    #[test]
    fn the_compact_form_reads_one_character_per_cell() {
        let compact = read_room("#####\n#>GB#\n#dDKL").unwrap().squares;
        let tokens = read_room("# # # # #\n# > 0 X #\n# d D K L").unwrap();
        assert_eq!(compact, tokens.squares);
    }

    #[test]
    fn bad_maps_name_the_row_and_column() {
        let err = |t: &str| {
            let e = read_room(t).unwrap_err();
            (e.at.line, e.at.col, e.reason)
        };
        let (line, col, reason) = err("# # #\n# > B\n# # #");
        assert_eq!((line, col), (2, 5));
        assert!(reason.starts_with("unknown map character 'B' for a MiniGrid room (expected one of: . # 0 X D d K L ^ v > <)"), "{reason}");
        let (line, col, reason) = err("\n###\n#>Z\n###");
        assert_eq!((line, col), (2, 3));
        assert!(reason.contains("compact"), "{reason}");
        assert_eq!(
            err("# # #\n# >K #").2,
            "the agent at (1,1) stands on a key (only a goal, an open door or lava can share the agent's cell)"
        );
        assert_eq!(
            err("# #\n# # #").2,
            "ragged map: row 2 of the room map has 3 cells but row 1 has 2"
        );
        assert_eq!(
            err("# > #\n# < #").2,
            "second agent in the room map at (1,1); the first is at (1,0) and a map has exactly one"
        );
        assert_eq!(
            err("# 0# #").2,
            "'#' cannot share cell (1,0) with '0': a cell holds at most one object"
        );
    }
}
