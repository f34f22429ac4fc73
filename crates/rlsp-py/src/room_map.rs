//! MiniGrid rooms' maps, read by the library's map tokenizer and legend
//! (`rlsp::problem_file::minigrid`) for `rlsp.simulators.minigrid.map_room`.

use crate::convert::invalid;
use pyo3::prelude::*;
use rlsp::envs::Direction;
use rlsp::problem_file::minigrid::{read_room, Object};

/// Each cell's object by name, row by row (None: floor), and the agent's
/// `(x, y, facing)`.
type RoomMap = (Vec<Vec<Option<&'static str>>>, (usize, usize, &'static str));

/// A MiniGrid room's map read in the problem files' map language (its
/// legend in docs/problem-files.md): ``(cells, agent)``, ``cells`` the rows
/// of each cell's object (``"wall"``, ``"goal"``, ``"box"``, ``"door"``,
/// ``"open_door"``, ``"key"``, ``"lava"``, or None for floor), ``agent``
/// ``(x, y, facing)`` with facing ``"east"``, ``"south"``, ``"west"`` or
/// ``"north"``. A bad map raises ``rlsp.InvalidInputError`` naming the row
/// and column.
#[pyfunction]
pub fn _room_map(text: &str) -> PyResult<RoomMap> {
    let map = read_room(text).map_err(|e| {
        invalid(format!(
            "room map row {}, column {}: {}",
            e.at.line, e.at.col, e.reason
        ))
    })?;
    let name = |o: Object| match o {
        Object::Wall => "wall",
        Object::Goal => "goal",
        Object::Box => "box",
        Object::Door { open: false } => "door",
        Object::Door { open: true } => "open_door",
        Object::Key => "key",
        Object::Lava => "lava",
    };
    let cells = map
        .squares
        .chunks(map.width)
        .map(|row| row.iter().map(|s| s.object.map(name)).collect())
        .collect();
    let a = map.agent;
    let facing = match map.squares[a.y * map.width + a.x].agent {
        Some(Some(Direction::East)) => "east",
        Some(Some(Direction::South)) => "south",
        Some(Some(Direction::West)) => "west",
        _ => "north",
    };
    Ok((cells, (a.x, a.y, facing)))
}
