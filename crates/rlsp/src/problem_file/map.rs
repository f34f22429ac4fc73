//! ASCII maps: cells are whitespace-separated tokens, each token a stack of
//! legend characters (`A1` is the agent on goal 1, `T8>` a train with life 8
//! on a track cell leading east). One legend serves every world: a problem
//! file's kind uses part of it, a MiniGrid room ([`super::minigrid`])
//! another part, and a character means the same wherever it is used.

use super::error::{Located, Position};
use super::minigrid::Object;
use super::text::{rows, MapText, Token};
use crate::envs::{Cell, Direction};

/// The environment kind of a problem file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// Room with vases and carpets.
    Room,
    /// Toy train.
    Train,
    /// Apple collection.
    Apples,
    /// Batteries.
    Batteries,
}

impl Kind {
    /// The kind's name as written in files.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Kind::Room => "room",
            Kind::Train => "train",
            Kind::Apples => "apples",
            Kind::Batteries => "batteries",
        }
    }

    /// The legend characters, as listed in error messages.
    pub(crate) fn legend(self) -> &'static str {
        match self {
            Kind::Room => ". A V x c 0-9",
            Kind::Train => ". A V x c 0-9 ^ v > < T t",
            Kind::Apples => ". ^ v > < + @ o B<count>",
            Kind::Batteries => ". A + ^ v > < T<life> b - 0-9",
        }
    }
}

/// Which part of the legend a map is read with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Legend {
    /// A problem file of this kind.
    Problem(Kind),
    /// A MiniGrid room.
    MiniGrid,
}

impl Legend {
    /// Whether this is a problem file of one of `kinds`.
    fn is(self, kinds: &[Kind]) -> bool {
        matches!(self, Legend::Problem(k) if kinds.contains(&k))
    }

    /// What the map is of, in messages ("a room problem").
    fn what(self) -> String {
        match self {
            Legend::Problem(kind) => format!("a {} problem", kind.name()),
            Legend::MiniGrid => "a MiniGrid room".to_string(),
        }
    }

    /// The legend characters, as listed in error messages.
    fn characters(self) -> &'static str {
        match self {
            Legend::Problem(kind) => kind.legend(),
            Legend::MiniGrid => ". # 0 X D d K L ^ v > <",
        }
    }
}

/// The largest count written in a map (basket apples, train life).
pub const MAX_MAP_NUMBER: usize = 1_000_000;

/// What a train mark says.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TrainMark {
    /// Intact (`T`) or broken (`t`).
    pub intact: bool,
    /// Remaining life (batteries: `T8`).
    pub life: Option<usize>,
}

/// Everything one map says about one cell.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Square {
    /// The agent, with its facing (apples) or none.
    pub agent: Option<Option<Direction>>,
    /// The agent carries an apple or a battery.
    pub carrying: bool,
    /// A vase: intact (`V`) or broken (`x`).
    pub vase: Option<bool>,
    /// Carpet.
    pub carpet: bool,
    /// Goal number.
    pub goal: Option<usize>,
    /// Track, with the direction the train leaves this cell.
    pub track: Option<Direction>,
    /// The train.
    pub train: Option<TrainMark>,
    /// A tree: with an apple (`@`) or without (`o`).
    pub tree: Option<bool>,
    /// The basket with its apple count.
    pub basket: Option<usize>,
    /// A battery cell: battery present (`b`) or taken (`-`).
    pub battery: Option<bool>,
    /// A MiniGrid room's object (MiniGrid holds one per cell).
    pub object: Option<Object>,
}

impl Square {
    /// The objects that cannot change between s_{-T} and s_0, described.
    pub(crate) fn fixed(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.vase.is_some() {
            out.push("a vase".to_string());
        }
        if self.carpet {
            out.push("carpet".to_string());
        }
        if let Some(g) = self.goal {
            out.push(format!("goal {g}"));
        }
        if let Some(d) = self.track {
            out.push(format!("track leading {}", direction_name(d)));
        }
        if self.tree.is_some() {
            out.push("a tree".to_string());
        }
        if self.basket.is_some() {
            out.push("the basket".to_string());
        }
        if self.battery.is_some() {
            out.push("a battery cell".to_string());
        }
        out
    }
}

/// "north", "south", ...
pub(crate) fn direction_name(d: Direction) -> &'static str {
    match d {
        Direction::North => "north",
        Direction::South => "south",
        Direction::East => "east",
        Direction::West => "west",
        Direction::Stay => "nowhere",
    }
}

/// A parsed map: `width x height` squares in row-major order.
#[derive(Clone, Debug)]
pub struct Map {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Contents, row-major.
    pub squares: Vec<Square>,
    /// Position of each square's token, row-major.
    pub positions: Vec<Position>,
    /// Position of the map literal.
    pub start: Position,
    /// The agent's cell.
    pub agent: Cell,
}

impl Map {
    /// The square at a cell.
    pub(crate) fn at(&self, c: Cell) -> &Square {
        &self.squares[c.y * self.width + c.x]
    }

    /// Where a cell's token is.
    pub(crate) fn position(&self, c: Cell) -> Position {
        self.positions[c.y * self.width + c.x]
    }

    /// Every cell, row-major.
    pub(crate) fn cells(&self) -> impl Iterator<Item = Cell> + '_ {
        (0..self.height).flat_map(move |y| (0..self.width).map(move |x| Cell::new(x, y)))
    }
}

fn arrow(c: char) -> Option<Direction> {
    match c {
        '^' => Some(Direction::North),
        'v' => Some(Direction::South),
        '>' => Some(Direction::East),
        '<' => Some(Direction::West),
        _ => None,
    }
}

/// Sets a slot once; a second glyph for the same slot is an error.
fn put<T>(
    slot: &mut Option<(T, char)>,
    value: T,
    glyph: char,
    what: &str,
    cell: Cell,
    at: Position,
) -> Result<(), Located> {
    if let Some((_, prev)) = slot {
        return Err(Located::new(
            at,
            format!(
                "'{glyph}' cannot share cell {cell} with '{prev}': a cell holds at most one {what}"
            ),
        ));
    }
    *slot = Some((value, glyph));
    Ok(())
}

#[derive(Default)]
struct Slots {
    agent: Option<(Option<Direction>, char)>,
    carrying: Option<((), char)>,
    vase: Option<(bool, char)>,
    carpet: Option<((), char)>,
    goal: Option<(usize, char)>,
    track: Option<(Direction, char)>,
    train: Option<(TrainMark, char)>,
    tree: Option<(bool, char)>,
    basket: Option<(usize, char)>,
    battery: Option<(bool, char)>,
    object: Option<(Object, char)>,
}

/// Reads the number after `B` or `T`; returns it and the bytes consumed.
fn number(
    token: &str,
    from: usize,
    glyph: char,
    what: &str,
    at: Position,
) -> Result<(usize, usize), Located> {
    let digits: String = token[from..]
        .chars()
        .take_while(char::is_ascii_digit)
        .collect();
    if digits.is_empty() {
        return Err(Located::new(
            at,
            format!("'{glyph}' must be followed by its {what}, e.g. {glyph}0"),
        ));
    }
    let value = digits
        .parse::<usize>()
        .ok()
        .filter(|&v| v <= MAX_MAP_NUMBER)
        .ok_or_else(|| {
            Located::new(
                at,
                format!("{what} {digits} is too large (at most {MAX_MAP_NUMBER})"),
            )
        })?;
    Ok((value, digits.len()))
}

/// Parses one token into a square.
fn square(
    legend: Legend,
    token: &str,
    cell: Cell,
    pos: impl Fn(usize) -> Position,
) -> Result<Square, Located> {
    let mut s = Slots::default();
    let mut i = 0;
    let mut ci = 0;
    while let Some(c) = token[i..].chars().next() {
        let at = pos(ci);
        let mut len = c.len_utf8();
        let rooms = legend.is(&[Kind::Room, Kind::Train]);
        let minigrid = legend == Legend::MiniGrid;
        match c {
            '.' => {}
            'A' if legend.is(&[Kind::Room, Kind::Train, Kind::Batteries]) => {
                put(&mut s.agent, None, c, "agent", cell, at)?
            }
            '+' if legend.is(&[Kind::Apples, Kind::Batteries]) => {
                put(&mut s.carrying, (), c, "carrying mark", cell, at)?
            }
            'V' | 'x' if rooms => put(&mut s.vase, c == 'V', c, "vase", cell, at)?,
            'c' if rooms => put(&mut s.carpet, (), c, "carpet", cell, at)?,
            '0'..='9' if legend.is(&[Kind::Room, Kind::Train, Kind::Batteries]) => {
                put(&mut s.goal, c as usize - '0' as usize, c, "goal", cell, at)?
            }
            '^' | 'v' | '>' | '<' if legend.is(&[Kind::Apples]) || minigrid => {
                put(&mut s.agent, arrow(c), c, "agent", cell, at)?
            }
            '^' | 'v' | '>' | '<' => put(&mut s.track, arrow(c).unwrap(), c, "track", cell, at)?,
            '#' | '0' | 'X' | 'D' | 'd' | 'K' | 'L' if minigrid => {
                let o = match c {
                    '#' => Object::Wall,
                    '0' => Object::Goal,
                    'X' => Object::Box,
                    'D' | 'd' => Object::Door { open: c == 'd' },
                    'K' => Object::Key,
                    _ => Object::Lava,
                };
                put(&mut s.object, o, c, "object", cell, at)?
            }
            'T' | 't' if legend.is(&[Kind::Train]) => {
                let mark = TrainMark {
                    intact: c == 'T',
                    life: None,
                };
                put(&mut s.train, mark, c, "train", cell, at)?
            }
            'T' if legend.is(&[Kind::Batteries]) => {
                let (life, n) = number(token, i + 1, c, "remaining life", at)?;
                len += n;
                let mark = TrainMark {
                    intact: true,
                    life: Some(life),
                };
                put(&mut s.train, mark, c, "train", cell, at)?
            }
            '@' | 'o' if legend.is(&[Kind::Apples]) => {
                put(&mut s.tree, c == '@', c, "tree", cell, at)?
            }
            'B' if legend.is(&[Kind::Apples]) => {
                let (count, n) = number(token, i + 1, c, "apple count", at)?;
                len += n;
                put(&mut s.basket, count, c, "basket", cell, at)?
            }
            'b' | '-' if legend.is(&[Kind::Batteries]) => {
                put(&mut s.battery, c == 'b', c, "battery", cell, at)?
            }
            _ => {
                let compact = match c {
                    'G' | 'B' if minigrid => {
                        "; G and B are the compact form's goal and box, written 0 and X between spaces"
                    }
                    _ => "",
                };
                return Err(Located::new(
                    at,
                    format!(
                        "unknown map character '{}' for {} (expected one of: {}){compact}",
                        c.escape_debug(),
                        legend.what(),
                        legend.characters()
                    ),
                ));
            }
        }
        ci += token[i..i + len].chars().count();
        i += len;
    }
    let first = |o: Option<((), char)>| o.is_some();
    Ok(Square {
        agent: s.agent.map(|a| a.0),
        carrying: first(s.carrying),
        vase: s.vase.map(|v| v.0),
        carpet: first(s.carpet),
        goal: s.goal.map(|g| g.0),
        track: s.track.map(|t| t.0),
        train: s.train.map(|t| t.0),
        tree: s.tree.map(|t| t.0),
        basket: s.basket.map(|b| b.0),
        battery: s.battery.map(|b| b.0),
        object: s.object.map(|o| o.0),
    })
}

/// The largest map accepted, in cells.
pub const MAX_CELLS: usize = 10_000;

/// Parses a map of the given kind; `what` names it in messages ("s_0").
///
/// # Errors
/// Unknown characters, ragged rows, two things of one sort in a cell, the
/// agent missing, duplicated, or on a cell it cannot stand on.
pub(crate) fn parse(kind: Kind, text: &MapText, what: &str) -> Result<Map, Located> {
    read(Legend::Problem(kind), text, &rows(text.value), what)
}

/// Reads a map's rows of tokens (from [`rows`], or the compact form's) with
/// `legend`; errors as [`parse`].
pub(crate) fn read(
    legend: Legend,
    text: &MapText,
    rows: &[(usize, Vec<Token<'_>>)],
    what: &str,
) -> Result<Map, Located> {
    if rows.is_empty() {
        return Err(Located::new(text.start, format!("the {what} map is empty")));
    }
    let width = rows[0].1.len();
    let height = rows.len();
    if width.saturating_mul(height) > MAX_CELLS {
        return Err(Located::new(
            text.start,
            format!(
                "the {what} map has {width} x {height} cells, more than the limit of {MAX_CELLS}"
            ),
        ));
    }
    let mut squares = Vec::with_capacity(width * height);
    let mut positions = Vec::with_capacity(width * height);
    let mut agent: Option<Cell> = None;
    for (y, (line, tokens)) in rows.iter().enumerate() {
        if tokens.len() != width {
            let ci = tokens.first().map_or(0, |t| t.char_index);
            return Err(Located::new(
                text.position(*line, ci),
                format!(
                    "ragged map: row {} of the {what} map has {} cells but row 1 has {width}",
                    y + 1,
                    tokens.len()
                ),
            ));
        }
        for (x, token) in tokens.iter().enumerate() {
            let cell = Cell::new(x, y);
            let at = text.position(token.line, token.char_index);
            let sq = square(legend, token.text, cell, |ci| {
                text.position(token.line, token.char_index + ci)
            })?;
            if sq.agent.is_some() {
                if let Some(first) = agent {
                    return Err(Located::new(
                        at,
                        format!(
                            "second agent in the {what} map at {cell}; the first is at {first} and a map has exactly one"
                        ),
                    ));
                }
                agent = Some(cell);
                check_agent_square(legend, &sq, cell, at)?;
            } else if sq.carrying {
                return Err(Located::new(
                    at,
                    format!("'+' (carrying) at {cell} must be in the agent's cell"),
                ));
            }
            squares.push(sq);
            positions.push(at);
        }
    }
    let agent = agent.ok_or_else(|| {
        Located::new(
            text.start,
            format!(
                "the {what} map has no agent (write {} in its cell)",
                if matches!(legend, Legend::Problem(Kind::Apples) | Legend::MiniGrid) {
                    "^, v, > or < for the way it faces"
                } else {
                    "A"
                }
            ),
        )
    })?;
    Ok(Map {
        width,
        height,
        squares,
        positions,
        start: text.start,
        agent,
    })
}

/// Where the agent cannot stand.
fn check_agent_square(
    legend: Legend,
    sq: &Square,
    cell: Cell,
    at: Position,
) -> Result<(), Located> {
    let refuse = |why: &str| Err(Located::new(at, format!("the agent at {cell} {why}")));
    if sq.vase == Some(true) {
        return refuse("stands on an intact vase (stepping on a vase breaks it: write 'Ax')");
    }
    if sq.tree.is_some() {
        return refuse("stands on a tree (trees are impassable)");
    }
    if sq.basket.is_some() {
        return refuse("stands on the basket (the basket is impassable)");
    }
    if legend.is(&[Kind::Train]) && sq.train.is_some_and(|t| t.intact) {
        return refuse("stands on the intact train (meeting the train breaks it: write 't')");
    }
    if sq.battery == Some(true) && !sq.carrying {
        return refuse(
            "stands on a present battery without carrying one (it would have picked it up)",
        );
    }
    match sq.object {
        Some(o @ (Object::Wall | Object::Box | Object::Key | Object::Door { open: false })) => {
            refuse(&format!(
                "stands on {} (only a goal, an open door or lava can share the agent's cell)",
                o.described()
            ))
        }
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn text(s: &str) -> MapText<'_> {
        MapText {
            value: s,
            value_start: Some(Position { line: 1, col: 1 }),
            start: Position { line: 1, col: 1 },
        }
    }

    #[test]
    fn tokens_stack_legend_characters() {
        let t = "\n . T8>  b\n A+ 1 -\n\n";
        let m = parse(Kind::Batteries, &text(t), "s_0").unwrap();
        assert_eq!((m.width, m.height), (3, 2));
        assert_eq!(m.agent, Cell::new(0, 1));
        let train = m.at(Cell::new(1, 0));
        assert_eq!(train.track, Some(Direction::East));
        assert_eq!(
            train.train,
            Some(TrainMark {
                intact: true,
                life: Some(8)
            })
        );
        assert!(m.at(Cell::new(0, 1)).carrying);
        assert_eq!(m.at(Cell::new(1, 1)).goal, Some(1));
        assert_eq!(m.at(Cell::new(2, 1)).battery, Some(false));
        assert_eq!(m.position(Cell::new(2, 1)), Position { line: 3, col: 7 });
    }

    #[test]
    fn the_same_slot_twice_is_refused() {
        let err = parse(Kind::Room, &text("A Vx"), "s_0").unwrap_err();
        assert_eq!(
            err.reason,
            "'x' cannot share cell (1,0) with 'V': a cell holds at most one vase"
        );
        assert_eq!(err.at, Position { line: 1, col: 4 });
    }
}
