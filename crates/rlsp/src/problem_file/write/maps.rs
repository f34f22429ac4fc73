//! States drawn as problem-file maps: one token per cell, stacked from the
//! legend of `docs/problem-files.md`, for each environment kind.
//!
//! Within a token, a goal digit comes before `T<n>` and `B<n>`, since the
//! parser reads every digit after `T` or `B` as part of its number.

use super::Unwritable;
use crate::envs::{
    Apples, ApplesState, Batteries, BatteriesState, Cell, Direction, Grid, Room, RoomState, Train,
    TrainState, World,
};
use crate::problem::Problem;

/// The map character of an arrow: a track's next cell, an agent's facing.
fn arrow(d: Direction) -> char {
    match d {
        Direction::North => '^',
        Direction::South => 'v',
        Direction::East => '>',
        Direction::West => '<',
        Direction::Stay => '.',
    }
}

/// The way from one cell to a neighbouring one, if they are neighbours.
fn direction(from: Cell, to: Cell) -> Option<Direction> {
    let (dx, dy) = (to.x as i128 - from.x as i128, to.y as i128 - from.y as i128);
    match (dx, dy) {
        (0, -1) => Some(Direction::North),
        (0, 1) => Some(Direction::South),
        (1, 0) => Some(Direction::East),
        (-1, 0) => Some(Direction::West),
        _ => None,
    }
}

/// Per cell (row-major), the arrow to the next cell of a track cycle.
fn track_arrows(grid: Grid, track: &[Cell]) -> Result<Vec<Option<char>>, Unwritable> {
    let mut out = vec![None; grid.n_cells()];
    if track.len() < 2 {
        return Err(Unwritable(format!(
            "its track has {} cell(s), and a map's arrows draw a track of at least 2",
            track.len()
        )));
    }
    for (i, &c) in track.iter().enumerate() {
        let next = track[(i + 1) % track.len()];
        let d = direction(c, next).ok_or_else(|| {
            Unwritable(format!(
                "track cell {c} is followed by {next}, which is not its neighbour, and a map's arrows point to a neighbour"
            ))
        })?;
        out[grid.index(c)] = Some(arrow(d));
    }
    Ok(out)
}

/// Why objects numbered other than in reading order have no file: a file
/// numbers its vases, trees and batteries row by row, and that numbering
/// is the order of the state variables, hence of the state indices. Such
/// a layout still draws; only its file would number the states otherwise.
pub(super) fn reading_order(what: &str, cells: &[Cell]) -> Option<Unwritable> {
    cells
        .windows(2)
        .find(|w| (w[0].y, w[0].x) >= (w[1].y, w[1].x))
        .map(|w| {
            Unwritable(format!(
                "its {what} are numbered {} before {}, not in reading order (row by row, west to east) as a problem file numbers them",
                w[0], w[1]
            ))
        })
}

/// The goal digit of each cell, refusing more goals than digits.
fn goal_digits(grid: Grid, goals: &[Cell]) -> Result<Vec<Option<char>>, Unwritable> {
    if goals.len() > 10 {
        return Err(Unwritable(format!(
            "it has {} goals and a map numbers at most 10 (0-9)",
            goals.len()
        )));
    }
    let mut out = vec![None; grid.n_cells()];
    for (g, &c) in goals.iter().enumerate() {
        out[grid.index(c)] = char::from_digit(g as u32, 10);
    }
    Ok(out)
}

/// A kind's maps: the grid and a token per cell for any of its states.
pub(super) struct Drawer<'a> {
    /// The grid.
    pub grid: Grid,
    /// The kind's name in files.
    pub kind: &'static str,
    /// The token of one cell of one state.
    pub token: Box<dyn Fn(usize, Cell) -> String + 'a>,
    /// `key = value` lines beyond the common ones (capacity, life, ...).
    pub scalars: Vec<String>,
    /// Why the maps, though drawn, make no file of the same problem.
    pub unwritable: Option<Unwritable>,
}

impl Drawer<'_> {
    /// States as map rows, tokens padded into columns of one width across
    /// all of them so that the maps line up with each other.
    pub(crate) fn maps(&self, states: &[usize]) -> Vec<String> {
        let tokens: Vec<Vec<Vec<String>>> = states
            .iter()
            .map(|&s| {
                (0..self.grid.height)
                    .map(|y| {
                        (0..self.grid.width)
                            .map(|x| (self.token)(s, Cell::new(x, y)))
                            .collect()
                    })
                    .collect()
            })
            .collect();
        // At least two characters, so single-character maps read as the
        // shipped files do (`.  .  A1 .`).
        let width = tokens
            .iter()
            .flatten()
            .flatten()
            .map(String::len)
            .max()
            .unwrap_or(1)
            .max(2);
        tokens
            .iter()
            .map(|rows| {
                let mut out = String::new();
                for row in rows {
                    let line: Vec<String> = row.iter().map(|t| format!("{t:<width$}")).collect();
                    out.push_str(line.join(" ").trim_end());
                    out.push('\n');
                }
                out
            })
            .collect()
    }
}

/// `.` for an empty token.
fn or_dot(t: String) -> String {
    if t.is_empty() {
        ".".into()
    } else {
        t
    }
}

fn room(w: &World<Room>) -> Result<Drawer<'_>, Unwritable> {
    let spec = w.env().spec();
    let unwritable = reading_order("vases", &spec.vases);
    let goals = goal_digits(spec.grid, &spec.goals)?;
    let world = w;
    let grid = spec.grid;
    let scalars = if spec.cell_features {
        vec!["cell_features = true".to_string()]
    } else {
        Vec::new()
    };
    let token = move |s: usize, c: Cell| {
        let st: RoomState = world.state(s);
        let mut t = String::new();
        if st.agent == c {
            t.push('A');
        }
        t.extend(goals[grid.index(c)]);
        if let Some(i) = spec.vases.iter().position(|&v| v == c) {
            t.push(if st.is_intact(i) { 'V' } else { 'x' });
        }
        if spec.carpets.contains(&c) {
            t.push('c');
        }
        or_dot(t)
    };
    Ok(Drawer {
        grid,
        kind: "room",
        token: Box::new(token),
        scalars,
        unwritable,
    })
}

/// `track_start = [x, y]` where the track does not start at its first cell
/// in reading order (the parser's default).
fn track_start(track: &[Cell]) -> Vec<String> {
    let first = track.iter().min_by_key(|c| (c.y, c.x));
    match (track.first(), first) {
        (Some(start), Some(first)) if start != first => {
            vec![format!("track_start = [{}, {}]", start.x, start.y)]
        }
        _ => Vec::new(),
    }
}

fn train(w: &World<Train>) -> Result<Drawer<'_>, Unwritable> {
    let spec = w.env().spec();
    let unwritable = reading_order("vases", &spec.vases);
    let goals = goal_digits(spec.grid, &spec.goals)?;
    let arrows = track_arrows(spec.grid, &spec.track)?;
    let (world, grid) = (w, spec.grid);
    let scalars = track_start(&spec.track);
    let token = move |s: usize, c: Cell| {
        let st: TrainState = world.state(s);
        let mut t = String::new();
        if st.agent == c {
            t.push('A');
        }
        t.extend(goals[grid.index(c)]);
        if let Some(i) = spec.vases.iter().position(|&v| v == c) {
            t.push(if st.intact >> i & 1 == 1 { 'V' } else { 'x' });
        }
        if spec.carpets.contains(&c) {
            t.push('c');
        }
        if spec.track[st.train] == c {
            t.push(if st.train_intact { 'T' } else { 't' });
        }
        t.extend(arrows[grid.index(c)]);
        or_dot(t)
    };
    Ok(Drawer {
        grid,
        kind: "train",
        token: Box::new(token),
        scalars,
        unwritable,
    })
}

fn apples(w: &World<Apples>) -> Result<Drawer<'_>, Unwritable> {
    let spec = w.env().spec();
    let unwritable = reading_order("trees", &spec.trees);
    let (world, grid) = (w, spec.grid);
    let scalars = vec![
        format!("capacity = {}", spec.capacity),
        format!("regrowth = {:?}", spec.regrowth),
    ];
    let token = move |s: usize, c: Cell| {
        let st: ApplesState = world.state(s);
        let mut t = String::new();
        if st.agent == c {
            t.push(arrow(st.facing));
            if st.carrying {
                t.push('+');
            }
        }
        if let Some(i) = spec.trees.iter().position(|&v| v == c) {
            t.push(if st.apples >> i & 1 == 1 { '@' } else { 'o' });
        }
        if spec.basket == c {
            t.push_str(&format!("B{}", st.basket));
        }
        or_dot(t)
    };
    Ok(Drawer {
        grid,
        kind: "apples",
        token: Box::new(token),
        scalars,
        unwritable,
    })
}

fn batteries(w: &World<Batteries>) -> Result<Drawer<'_>, Unwritable> {
    let spec = w.env().spec();
    let unwritable = reading_order("batteries", &spec.batteries);
    let goals = goal_digits(spec.grid, &spec.goals)?;
    let arrows = track_arrows(spec.grid, &spec.track)?;
    let (world, grid) = (w, spec.grid);
    let mut scalars = vec![format!("life = {}", spec.life)];
    scalars.extend(track_start(&spec.track));
    let token = move |s: usize, c: Cell| {
        let st: BatteriesState = world.state(s);
        let mut t = String::new();
        if st.agent == c {
            t.push('A');
            if st.carrying {
                t.push('+');
            }
        }
        t.extend(goals[grid.index(c)]);
        if let Some(i) = spec.batteries.iter().position(|&v| v == c) {
            t.push(if st.present >> i & 1 == 1 { 'b' } else { '-' });
        }
        if spec.track[st.train] == c {
            t.push_str(&format!("T{}", st.life));
        }
        t.extend(arrows[grid.index(c)]);
        or_dot(t)
    };
    Ok(Drawer {
        grid,
        kind: "batteries",
        token: Box::new(token),
        scalars,
        unwritable,
    })
}

/// The drawer of a problem's world, or why its world has no maps.
pub(super) fn drawer(p: &Problem) -> Result<Drawer<'_>, Unwritable> {
    if let Some(w) = p.world_as::<Room>() {
        room(w)
    } else if let Some(w) = p.world_as::<Train>() {
        train(w)
    } else if let Some(w) = p.world_as::<Apples>() {
        apples(w)
    } else if let Some(w) = p.world_as::<Batteries>() {
        batteries(w)
    } else {
        Err(Unwritable(format!(
            "its world is a {} MDP, not a gridworld a map can draw",
            p.world.kind()
        )))
    }
}
