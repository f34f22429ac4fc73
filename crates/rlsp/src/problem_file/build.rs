//! From parsed maps to a compiled world: the layout (fixed objects), the two
//! states, and the size limits checked before anything is enumerated.

use super::error::{Located, Position};
use super::map::{Kind, Map};
use crate::envs::{
    Apples, ApplesSpec, ApplesState, Batteries, BatteriesSpec, BatteriesState, Cell, Grid, Room,
    RoomSpec, RoomState, Train, TrainSpec, TrainState, World,
};
use crate::problem::ProblemWorld;
use std::sync::Arc;

mod kinds;
use kinds::{build_apples, build_batteries, build_room, build_train};

/// Most combinations of state variables a problem file may ask for.
pub const MAX_FILE_STATES: u128 = 10_000_000;
/// Most feature plus transition entries of the compiled MDP.
pub const MAX_FILE_ENTRIES: u128 = 50_000_000;

/// The scalar settings, validated.
#[derive(Clone, Copy, Debug)]
pub struct Scalars {
    /// Basket capacity (apples).
    pub capacity: usize,
    /// Regrowth probability (apples).
    pub regrowth: f64,
    /// Train life a delivered battery gives (batteries).
    pub life: usize,
    /// The first track cell, and where `track_start` is written.
    pub track_start: Option<(Cell, Position)>,
    /// One `agent_at(x,y)` feature per cell (room).
    pub cell_features: bool,
}

/// A compiled world with the two states located in it.
pub struct Built {
    /// The world.
    pub world: Arc<dyn ProblemWorld>,
    /// s_{-T}, if the file gives a map for it.
    pub initial_state: Option<usize>,
    /// s_0.
    pub observed_state: usize,
}

/// The fixed layout read from a map.
struct Layout {
    grid: Grid,
    vases: Vec<Cell>,
    carpets: Vec<Cell>,
    goals: Vec<Cell>,
    track: Vec<Cell>,
    trees: Vec<Cell>,
    batteries: Vec<Cell>,
}

/// Checks that both maps agree on everything that cannot change.
fn check_fixed(initial: &Map, observed: &Map) -> Result<(), Located> {
    if (initial.width, initial.height) != (observed.width, observed.height) {
        return Err(Located::new(
            observed.start,
            format!(
                "the s_0 map is {} x {} but the s_-T map is {} x {}; both maps draw the same grid",
                observed.width, observed.height, initial.width, initial.height
            ),
        ));
    }
    for c in observed.cells() {
        let (a, b) = (initial.at(c).fixed(), observed.at(c).fixed());
        if a != b {
            let say = |v: &[String]| {
                if v.is_empty() {
                    "nothing".to_string()
                } else {
                    v.join(" and ")
                }
            };
            return Err(Located::new(
                observed.position(c),
                format!(
                    "the two maps disagree on fixed objects at {c}: s_-T has {}, s_0 has {}",
                    say(&a),
                    say(&b)
                ),
            ));
        }
    }
    Ok(())
}

fn goals(map: &Map) -> Result<Vec<Cell>, Located> {
    let mut found: Vec<(usize, Cell)> = Vec::new();
    for c in map.cells() {
        if let Some(g) = map.at(c).goal {
            if let Some(&(_, first)) = found.iter().find(|(h, _)| *h == g) {
                return Err(Located::new(
                    map.position(c),
                    format!("goal {g} appears twice, at {first} and {c}; number goals 0, 1, 2, ... once each"),
                ));
            }
            found.push((g, c));
        }
    }
    found.sort_unstable();
    for (i, &(g, c)) in found.iter().enumerate() {
        if g != i {
            return Err(Located::new(
                map.position(c),
                format!("goal {g} is numbered but goal {i} is missing; number goals 0, 1, 2, ... in feature order"),
            ));
        }
    }
    Ok(found.into_iter().map(|(_, c)| c).collect())
}

/// Follows the track arrows from the first cell; they must form one cycle.
fn track(map: &Map, start: Option<(Cell, Position)>) -> Result<Vec<Cell>, Located> {
    let cells: Vec<Cell> = map.cells().filter(|&c| map.at(c).track.is_some()).collect();
    let Some(&first) = cells.first() else {
        return Err(Located::new(
            map.start,
            "the map has no track: mark its cells with ^ v > < pointing to the next track cell",
        ));
    };
    let first = match start {
        Some((c, at)) if !(c.x < map.width && c.y < map.height && map.at(c).track.is_some()) => {
            return Err(Located::new(
                at,
                format!("track_start {c} is not a track cell"),
            ))
        }
        Some((c, _)) => c,
        None => first,
    };
    let grid = Grid {
        width: map.width,
        height: map.height,
    };
    let mut on_loop = vec![false; grid.n_cells()];
    on_loop[grid.index(first)] = true;
    let mut order = vec![first];
    let mut cur = first;
    loop {
        let dir = map.at(cur).track.expect("a track cell");
        let not_cycle = |why: String| {
            Err(Located::new(
                map.position(cur),
                format!("the track is not a cycle: {why}"),
            ))
        };
        let Some(next) = grid.neighbour(cur, dir) else {
            return not_cycle(format!("the arrow at {cur} leads off the map"));
        };
        if map.at(next).track.is_none() {
            return not_cycle(format!(
                "the arrow at {cur} leads to {next}, which is not a track cell"
            ));
        }
        if next == first {
            break;
        }
        if on_loop[grid.index(next)] {
            return not_cycle(format!(
                "the arrow at {cur} leads back to {next}, which the track already passed, not to its start {first}"
            ));
        }
        on_loop[grid.index(next)] = true;
        order.push(next);
        cur = next;
    }
    if let Some(&off) = cells.iter().find(|&&c| !on_loop[grid.index(c)]) {
        return Err(Located::new(
            map.position(off),
            format!(
                "the track is not a cycle: the loop from {first} has {} cells and misses the track cell {off}",
                order.len()
            ),
        ));
    }
    Ok(order)
}

fn layout(kind: Kind, map: &Map, scalars: &Scalars) -> Result<Layout, Located> {
    let pick = |f: fn(&super::map::Square) -> bool| -> Vec<Cell> {
        map.cells().filter(|&c| f(map.at(c))).collect()
    };
    let track = match kind {
        Kind::Train | Kind::Batteries => track(map, scalars.track_start)?,
        _ => Vec::new(),
    };
    Ok(Layout {
        grid: Grid {
            width: map.width,
            height: map.height,
        },
        vases: pick(|s| s.vase.is_some()),
        carpets: pick(|s| s.carpet),
        goals: goals(map)?,
        track,
        trees: pick(|s| s.tree.is_some()),
        batteries: pick(|s| s.battery.is_some()),
    })
}

fn pow2(k: usize) -> u128 {
    u32::try_from(k)
        .ok()
        .and_then(|k| 1u128.checked_shl(k))
        .unwrap_or(u128::MAX)
}

/// Refuses state spaces too large to enumerate, before enumerating them.
fn check_size(kind: Kind, l: &Layout, s: &Scalars, at: Position) -> Result<(), Located> {
    let cells = l.grid.n_cells() as u128;
    let track = l.track.len() as u128;
    let goals = l.goals.len() as u128;
    let free = cells.saturating_sub(l.trees.len() as u128 + 1);
    let (radices, what, features, outcomes): (Vec<u128>, String, u128, u128) = match kind {
        Kind::Room => (
            vec![cells, pow2(l.vases.len())],
            format!("{cells} cells x 2^{} vase states", l.vases.len()),
            2 + goals + if s.cell_features { cells } else { 0 },
            1,
        ),
        Kind::Train => (
            vec![cells, track, 2, pow2(l.vases.len())],
            format!(
                "{cells} cells x {track} train cells x 2 x 2^{} vase states",
                l.vases.len()
            ),
            3 + track + goals,
            1,
        ),
        Kind::Apples => (
            vec![4, free, pow2(l.trees.len()), s.capacity as u128 + 1, 2],
            format!(
                "4 facings x {free} free cells x 2^{} tree states x {} basket counts x 2",
                l.trees.len(),
                s.capacity as u128 + 1
            ),
            3 + free,
            pow2(l.trees.len()),
        ),
        Kind::Batteries => (
            vec![cells, track, s.life as u128, pow2(l.batteries.len()), 2],
            format!(
                "{cells} cells x {track} train cells x {} lives x 2^{} battery states x 2",
                s.life,
                l.batteries.len()
            ),
            2 + track + goals,
            1,
        ),
    };
    let states = radices.iter().fold(1u128, |a, &r| a.saturating_mul(r));
    if states > MAX_FILE_STATES {
        return Err(Located::new(
            at,
            format!(
                "the state space is too large to enumerate: {states} combinations of state variables ({what}), limit {MAX_FILE_STATES}"
            ),
        ));
    }
    let actions = if kind == Kind::Apples { 6 } else { 5 };
    let entries = states.saturating_mul(features.saturating_add(outcomes.saturating_mul(actions)));
    if entries > MAX_FILE_ENTRIES {
        return Err(Located::new(
            at,
            format!(
                "the MDP is too large to build: {states} states with {features} features and up to {} outcomes per action make about {entries} entries, limit {MAX_FILE_ENTRIES}",
                outcomes
            ),
        ));
    }
    Ok(())
}

fn bits(cells: &[Cell], mut on: impl FnMut(Cell) -> bool) -> u64 {
    cells
        .iter()
        .enumerate()
        .filter(|(_, &c)| on(c))
        .fold(0, |acc, (i, _)| acc | 1 << i)
}

/// The one train of a map: its track position and mark.
fn train(map: &Map, track: &[Cell], what: &str) -> Result<(usize, super::map::TrainMark), Located> {
    let mut found = None;
    for c in map.cells() {
        if let Some(mark) = map.at(c).train {
            if let Some((first, _)) = found {
                return Err(Located::new(
                    map.position(c),
                    format!("second train in the {what} map at {c}; the first is at {first} and a map has exactly one"),
                ));
            }
            found = Some((c, mark));
        }
    }
    let (c, mark) = found.ok_or_else(|| {
        Located::new(
            map.start,
            format!("the {what} map has no train (write T on a track cell)"),
        )
    })?;
    let pos = track.iter().position(|&t| t == c).ok_or_else(|| {
        Located::new(
            map.position(c),
            format!("the train at {c} is not on the track"),
        )
    })?;
    Ok((pos, mark))
}

fn lib_error(at: Position, err: crate::RlspError) -> Located {
    Located::new(at, err.to_string())
}

fn locate<S: std::fmt::Debug>(
    index: Option<usize>,
    map: &Map,
    what: &str,
    s: &S,
) -> Result<usize, Located> {
    index.ok_or_else(|| {
        Located::new(
            map.start,
            format!("the {what} map is not a valid state: {s:?}"),
        )
    })
}

/// Builds the world and locates both states.
///
/// # Errors
/// Maps that disagree on fixed objects, goal numbering, a track that is not a
/// cycle, missing or extra trains and baskets, out-of-range counts, a state
/// space over the limits, and anything the environment itself refuses.
pub(crate) fn build(
    kind: Kind,
    initial: Option<&Map>,
    observed: &Map,
    s: &Scalars,
) -> Result<Built, Located> {
    if let Some(init) = initial {
        check_fixed(init, observed)?;
    }
    let l = layout(kind, observed, s)?;
    check_size(kind, &l, s, observed.start)?;
    let maps: Vec<(&Map, &str)> = initial
        .map(|m| (m, "s_-T"))
        .into_iter()
        .chain(std::iter::once((observed, "s_0")))
        .collect();
    let build_kind = match kind {
        Kind::Room => build_room,
        Kind::Train => build_train,
        Kind::Apples => build_apples,
        Kind::Batteries => build_batteries,
    };
    let (world, states) = build_kind(l, &maps, observed, s)?;
    let observed_state = *states.last().expect("s_0 is always located");
    Ok(Built {
        world,
        initial_state: initial.map(|_| states[0]),
        observed_state,
    })
}
