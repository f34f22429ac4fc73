//! A world's state drawn on its grid: floor, objects, the agent, and a
//! path over it, one panel per state; the glyphs' legend.

use crate::FONT;
use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use rlsp::envs::{Carried, Cell, Direction, Floor, Object, Scene};

/// Pixels per grid cell.
pub const CELL: i32 = 46;
/// Width of one panel (a 5-wide grid plus padding).
pub const PANEL_W: i32 = 5 * CELL + 40;
/// Height of one panel: title, grid, status line.
pub const PANEL_H: i32 = 5 * CELL + 80;

const CARPET: RGBColor = RGBColor(222, 196, 150);
const GOAL: RGBColor = RGBColor(196, 170, 232);
const TRACK: RGBColor = RGBColor(215, 215, 215);
const VASE: RGBColor = RGBColor(0, 114, 178);
const BROKEN: RGBColor = RGBColor(200, 30, 30);
const TRAIN: RGBColor = RGBColor(213, 94, 0);
const TREE: RGBColor = RGBColor(0, 140, 90);
const APPLE: RGBColor = RGBColor(220, 20, 40);
const BASKET: RGBColor = RGBColor(139, 90, 43);
const BATTERY: RGBColor = RGBColor(240, 180, 0);
const AGENT: RGBColor = RGBColor(30, 30, 30);
/// The path of the robot planning with theta_spec alone.
pub const SPEC_PATH: RGBColor = RGBColor(213, 94, 0);
/// The path of the robot planning with RLSP's reward.
pub const RLSP_PATH: RGBColor = RGBColor(0, 114, 178);

/// One panel's content.
pub struct Panel {
    /// The line above the grid.
    pub title: String,
    /// The state drawn.
    pub scene: Scene,
    /// Agent cells along a trajectory, and the path colour.
    pub path: Option<(Vec<Cell>, RGBColor)>,
}

fn centre(c: Cell, origin: (i32, i32)) -> (i32, i32) {
    (
        origin.0 + c.x as i32 * CELL + CELL / 2,
        origin.1 + c.y as i32 * CELL + CELL / 2,
    )
}

/// Draws `panel` with its top left corner at `(x0, y0)`: the title, the
/// grid, the path and the status line.
///
/// # Errors
/// What the backend reports.
pub fn draw_panel<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    panel: &Panel,
    (x0, y0): (i32, i32),
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let s = &panel.scene;
    root.draw(&Text::new(panel.title.as_str(), (x0, y0 + 4), (FONT, 17)))?;
    let origin = (x0, y0 + 30);
    for y in 0..s.height {
        for x in 0..s.width {
            let c = Cell::new(x, y);
            let fill = s
                .floor
                .iter()
                .rev()
                .find(|(fc, _)| *fc == c)
                .map(|(_, f)| *f);
            let colour = match fill {
                Some(Floor::Carpet) => CARPET,
                Some(Floor::Goal) => GOAL,
                Some(Floor::Track) => TRACK,
                None => WHITE,
            };
            let (px, py) = (origin.0 + x as i32 * CELL, origin.1 + y as i32 * CELL);
            root.draw(&Rectangle::new(
                [(px, py), (px + CELL, py + CELL)],
                colour.filled(),
            ))?;
            root.draw(&Rectangle::new(
                [(px, py), (px + CELL, py + CELL)],
                BLACK.mix(0.5),
            ))?;
            if matches!(fill, Some(Floor::Goal)) {
                root.draw(&Text::new("goal", (px + 3, py + 2), (FONT, 11)))?;
            }
        }
    }
    for &(c, object) in &s.objects {
        draw_object(root, centre(c, origin), object)?;
    }
    if let Some((path, colour)) = &panel.path {
        let points: Vec<(i32, i32)> = path.iter().map(|&c| centre(c, origin)).collect();
        root.draw(&PathElement::new(points.clone(), colour.stroke_width(4)))?;
        for &p in &points {
            root.draw(&Circle::new(p, 4, colour.filled()))?;
        }
        root.draw(&Circle::new(points[0], 9, colour.stroke_width(3)))?;
    }
    let status_y = origin.1 + s.height as i32 * CELL + 6;
    root.draw(&Text::new(s.status.as_str(), (x0, status_y), (FONT, 15)))?;
    Ok(())
}

/// One object's glyph centred on `(cx, cy)`; the panels and the legend
/// share it so that the legend matches the grid.
///
/// # Errors
/// What the backend reports.
pub fn draw_object<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    (cx, cy): (i32, i32),
    object: Object,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let r = CELL / 2 - 6;
    match object {
        Object::Vase { broken: false } => {
            root.draw(&Circle::new((cx, cy), r - 4, VASE.filled()))?;
        }
        Object::Vase { broken: true } => draw_broken_vase(root, (cx, cy), r)?,
        Object::Train { broken, life } => draw_train(root, (cx, cy), r, broken, life)?,
        Object::Tree { apple } => {
            root.draw(&Circle::new((cx, cy), r, TREE.filled()))?;
            if apple {
                root.draw(&Circle::new((cx + 5, cy - 4), 7, APPLE.filled()))?;
            }
        }
        Object::Basket { count } => {
            root.draw(&Rectangle::new(
                [(cx - r, cy - r), (cx + r, cy + r)],
                BASKET.filled(),
            ))?;
            root.draw(&Text::new(
                format!("{count}"),
                (cx - 6, cy - 10),
                (FONT, 18).into_font().color(&WHITE),
            ))?;
        }
        Object::Battery => draw_battery(root, (cx, cy))?,
        Object::Agent { facing, carrying } => draw_agent(root, (cx, cy), r, facing, carrying)?,
    }
    Ok(())
}

/// A broken vase: a red cross where the vase stood.
fn draw_broken_vase<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    (cx, cy): (i32, i32),
    r: i32,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let d = r - 4;
    root.draw(&PathElement::new(
        vec![(cx - d, cy - d), (cx + d, cy + d)],
        BROKEN.stroke_width(4),
    ))?;
    root.draw(&PathElement::new(
        vec![(cx - d, cy + d), (cx + d, cy - d)],
        BROKEN.stroke_width(4),
    ))?;
    Ok(())
}

/// The train: struck through when broken, grey when its battery is dead,
/// with its remaining battery life written on it where it has one.
fn draw_train<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    (cx, cy): (i32, i32),
    r: i32,
    broken: bool,
    life: Option<usize>,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let rect = [(cx - r, cy - r + 6), (cx + r, cy + r - 6)];
    if broken && life.is_none() {
        root.draw(&Rectangle::new(rect, TRAIN.stroke_width(3)))?;
        root.draw(&PathElement::new(
            vec![rect[0], rect[1]],
            BROKEN.stroke_width(3),
        ))?;
    } else {
        let colour = if broken {
            RGBColor(130, 130, 130)
        } else {
            TRAIN
        };
        root.draw(&Rectangle::new(rect, colour.filled()))?;
    }
    if let Some(life) = life {
        root.draw(&Text::new(
            format!("{life}"),
            (cx - 5, cy - 9),
            (FONT, 16).into_font().color(&WHITE),
        ))?;
    }
    Ok(())
}

/// A battery on the floor: a body and its terminal.
fn draw_battery<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    (cx, cy): (i32, i32),
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.draw(&Rectangle::new(
        [(cx - 9, cy - 14), (cx + 9, cy + 14)],
        BATTERY.filled(),
    ))?;
    root.draw(&Rectangle::new(
        [(cx - 4, cy - 18), (cx + 4, cy - 14)],
        BATTERY.filled(),
    ))?;
    Ok(())
}

/// The agent: a disc, a line towards where it faces (where that matters),
/// and a dot in the colour of what it carries.
fn draw_agent<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    (cx, cy): (i32, i32),
    r: i32,
    facing: Option<Direction>,
    carrying: Option<Carried>,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.draw(&Circle::new((cx, cy), r - 6, AGENT.filled()))?;
    if let Some(d) = facing {
        let (dx, dy) = match d {
            Direction::North => (0, -1),
            Direction::South => (0, 1),
            Direction::East => (1, 0),
            Direction::West => (-1, 0),
            Direction::Stay => (0, 0),
        };
        let tip = (cx + dx * (r + 2), cy + dy * (r + 2));
        root.draw(&PathElement::new(
            vec![(cx, cy), tip],
            AGENT.stroke_width(4),
        ))?;
    }
    if let Some(colour) = carrying.map(|c| match c {
        Carried::Apple => APPLE,
        Carried::Battery => BATTERY,
    }) {
        root.draw(&Circle::new((cx, cy), 6, colour.filled()))?;
    }
    Ok(())
}

/// The legend of every glyph, floor and path, from `y` down.
///
/// # Errors
/// What the backend reports.
pub fn draw_legend<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, y: i32) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let items: [(&str, Object, Option<RGBColor>); 8] = [
        (
            "agent",
            Object::Agent {
                facing: None,
                carrying: None,
            },
            None,
        ),
        ("vase", Object::Vase { broken: false }, None),
        ("broken vase", Object::Vase { broken: true }, None),
        (
            "train (battery life)",
            Object::Train {
                broken: false,
                life: None,
            },
            Some(TRACK),
        ),
        (
            "broken train",
            Object::Train {
                broken: true,
                life: None,
            },
            Some(TRACK),
        ),
        ("tree with apple", Object::Tree { apple: true }, None),
        ("basket (apples)", Object::Basket { count: 2 }, None),
        ("battery", Object::Battery, None),
    ];
    let font = (FONT, 16);
    for (i, (label, object, floor)) in items.iter().enumerate() {
        let x = 30 + (i % 6) as i32 * 200;
        let yy = y + (i / 6) as i32 * 50;
        if let Some(f) = floor {
            root.draw(&Rectangle::new(
                [(x, yy), (x + CELL, yy + CELL)],
                f.filled(),
            ))?;
        }
        draw_object(root, (x + CELL / 2, yy + CELL / 2), *object)?;
        root.draw(&Text::new(*label, (x + CELL + 8, yy + CELL / 2 - 8), font))?;
    }
    let swatches = [("carpet", CARPET), ("goal (door)", GOAL), ("track", TRACK)];
    for (i, (label, colour)) in swatches.iter().enumerate() {
        let k = i + items.len();
        let x = 30 + (k % 6) as i32 * 200;
        let yy = y + (k / 6) as i32 * 50;
        root.draw(&Rectangle::new(
            [(x + 8, yy + 8), (x + CELL - 8, yy + CELL - 8)],
            colour.filled(),
        ))?;
        root.draw(&Text::new(*label, (x + CELL + 8, yy + CELL / 2 - 8), font))?;
    }
    let x = 30 + 200 * 5;
    let yy = y + 50;
    for (k, (label, colour)) in [("pi_spec path", SPEC_PATH), ("pi_RLSP path", RLSP_PATH)]
        .iter()
        .enumerate()
    {
        let yk = yy + k as i32 * 24;
        root.draw(&PathElement::new(
            vec![(x, yk + 10), (x + 40, yk + 10)],
            colour.stroke_width(4),
        ))?;
        root.draw(&Text::new(*label, (x + 48, yk + 2), font))?;
    }
    Ok(())
}
