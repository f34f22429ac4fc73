//! Grid geometry shared by the gridworlds: cells, the five movement actions.

use std::fmt;

/// A grid cell; `x` grows east, `y` grows south.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Cell {
    /// Column, from the west edge.
    pub x: usize,
    /// Row, from the north edge.
    pub y: usize,
}

impl Cell {
    /// The cell at `(x, y)`.
    pub const fn new(x: usize, y: usize) -> Self {
        Self { x, y }
    }
}

impl fmt::Display for Cell {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({},{})", self.x, self.y)
    }
}

/// The movement actions, in index order (docs/model.md section 7).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// (0, -1)
    North = 0,
    /// (0, +1)
    South = 1,
    /// (+1, 0)
    East = 2,
    /// (-1, 0)
    West = 3,
    /// The no-op.
    Stay = 4,
}

impl Direction {
    /// All five, in index order.
    pub const ALL: [Direction; 5] = [
        Direction::North,
        Direction::South,
        Direction::East,
        Direction::West,
        Direction::Stay,
    ];

    /// The action with this index, if it is a movement action.
    pub(crate) fn from_index(a: usize) -> Option<Self> {
        Self::ALL.get(a).copied()
    }
}

/// A rectangular grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Grid {
    /// Number of columns.
    pub width: usize,
    /// Number of rows.
    pub height: usize,
}

impl Grid {
    /// Number of cells.
    pub(crate) fn n_cells(&self) -> usize {
        self.width * self.height
    }

    /// Whether the cell lies inside the grid.
    pub(crate) fn contains(&self, c: Cell) -> bool {
        c.x < self.width && c.y < self.height
    }

    /// Row-major index of a cell (`y * width + x`).
    pub(crate) fn index(&self, c: Cell) -> usize {
        c.y * self.width + c.x
    }

    /// The cell with row-major index `i`.
    pub(crate) fn cell(&self, i: usize) -> Cell {
        Cell::new(i % self.width, i / self.width)
    }

    /// The neighbour of `c` in direction `d`, or `None` if it is off the grid.
    pub(crate) fn neighbour(&self, c: Cell, d: Direction) -> Option<Cell> {
        let (x, y) = (c.x, c.y);
        let next = match d {
            Direction::North => Cell::new(x, y.checked_sub(1)?),
            Direction::South => Cell::new(x, y + 1),
            Direction::East => Cell::new(x + 1, y),
            Direction::West => Cell::new(x.checked_sub(1)?, y),
            Direction::Stay => c,
        };
        self.contains(next).then_some(next)
    }

    /// Where a move takes the agent: off-grid moves leave it in place.
    pub(crate) fn step(&self, c: Cell, d: Direction) -> Cell {
        self.neighbour(c, d).unwrap_or(c)
    }

    /// Draws the grid as text, one character per cell from `glyph`.
    pub(crate) fn draw(&self, mut glyph: impl FnMut(Cell) -> char) -> String {
        let mut out = String::with_capacity((self.width * 2 + 1) * self.height);
        for y in 0..self.height {
            for x in 0..self.width {
                if x > 0 {
                    out.push(' ');
                }
                out.push(glyph(Cell::new(x, y)));
            }
            out.push('\n');
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moves_off_the_grid_stay_put() {
        let g = Grid {
            width: 3,
            height: 2,
        };
        let corner = Cell::new(0, 0);
        assert_eq!(g.step(corner, Direction::North), corner);
        assert_eq!(g.step(corner, Direction::West), corner);
        assert_eq!(g.step(corner, Direction::East), Cell::new(1, 0));
        assert_eq!(g.step(corner, Direction::South), Cell::new(0, 1));
        assert_eq!(g.step(Cell::new(2, 1), Direction::South), Cell::new(2, 1));
        assert_eq!(g.step(Cell::new(2, 1), Direction::Stay), Cell::new(2, 1));
    }

    #[test]
    fn index_round_trips() {
        let g = Grid {
            width: 5,
            height: 3,
        };
        for i in 0..g.n_cells() {
            assert_eq!(g.index(g.cell(i)), i);
        }
    }
}
