//! Figures of rlsp's worlds and results, drawn with `plotters` to SVG and
//! PNG: the drawing kit every chart shares ([`save`], [`Draw`], the font
//! and the palette), a world's state with a path over it ([`world`]), an
//! explanation ([`explain`]) and a conflict report ([`conflicts`]).

pub mod atomic;
pub mod conflicts;
pub mod explain;
pub mod world;

use anyhow::{bail, Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Where the DejaVu fonts live on Debian; `RLSP_FONT` overrides.
const FONT_PATHS: [&str; 3] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
];

/// Font family every chart uses.
pub const FONT: &str = "sans-serif";

/// Registers a TrueType font for plotters' text (the `ab_glyph` backend has
/// no system font lookup): `$RLSP_FONT` if set, else DejaVu Sans.
///
/// # Errors
/// When no font file is found or it does not parse.
pub fn register_fonts() -> Result<()> {
    let candidates: Vec<String> = std::env::var("RLSP_FONT")
        .into_iter()
        .chain(FONT_PATHS.iter().map(|p| p.to_string()))
        .collect();
    let Some(path) = candidates.iter().find(|p| Path::new(p).is_file()) else {
        bail!(
            "no font for the figures: install fonts-dejavu-core (apt-get install fonts-dejavu-core) or set RLSP_FONT to a .ttf file; looked in {}",
            candidates.join(", ")
        );
    };
    let bytes = std::fs::read(path).with_context(|| format!("reading the font {path}"))?;
    // plotters keeps fonts for the life of the program.
    let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
    for style in [FontStyle::Normal, FontStyle::Bold] {
        plotters::style::register_font(FONT, style, bytes)
            .map_err(|_| anyhow::anyhow!("the font {path} is not a valid TrueType font"))?;
    }
    Ok(())
}

/// A figure written as `<stem>.svg` and `<stem>.png`.
#[derive(Clone, Debug)]
pub struct Figure {
    /// What it shows.
    pub title: String,
    /// File name of the PNG (beside the report).
    pub png: String,
    /// File name of the SVG.
    pub svg: String,
}

/// Something drawable on any plotters backend.
pub trait Draw {
    /// Draws onto `root` (already sized).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static;
}

/// An 8-bit RGB image as PNG bytes.
fn encode_png(rgb: &[u8], w: u32, h: u32) -> std::result::Result<Vec<u8>, ::png::EncodingError> {
    let mut bytes = Vec::new();
    let mut encoder = ::png::Encoder::new(&mut bytes, w, h);
    encoder.set_color(::png::ColorType::Rgb);
    encoder.set_depth(::png::BitDepth::Eight);
    let mut writer = encoder.write_header()?;
    writer.write_image_data(rgb)?;
    writer.finish()?;
    Ok(bytes)
}

/// Draws `figure` twice, to SVG and to PNG.
pub fn save(
    dir: &Path,
    stem: &str,
    title: &str,
    size: (u32, u32),
    figure: &impl Draw,
) -> Result<Figure> {
    let svg = format!("{stem}.svg");
    let png = format!("{stem}.png");
    crate::atomic::write_with(&dir.join(&svg), |path| {
        let root = SVGBackend::new(path, size).into_drawing_area();
        root.fill(&WHITE)?;
        figure.draw(&root)?;
        root.present().with_context(|| format!("writing {svg}"))
    })?;
    // Drawn into memory and encoded by the `png` crate: plotters' own
    // encoder would bring the whole `image` crate (JPEG decoder and all)
    // into the build for one format.
    let (w, h) = size;
    let mut rgb = vec![0u8; 3 * w as usize * h as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        root.fill(&WHITE)?;
        figure.draw(&root)?;
        root.present().with_context(|| format!("drawing {png}"))?;
    }
    let encoded = encode_png(&rgb, w, h).with_context(|| format!("encoding {png}"))?;
    crate::atomic::write(&dir.join(&png), encoded)?;
    Ok(Figure {
        title: title.to_string(),
        png,
        svg,
    })
}

/// The `i`-th colour of the charts' colour-blind-safe palette (Okabe-Ito).
pub fn color(i: usize) -> RGBColor {
    // Colour-blind-safe (Okabe-Ito).
    const C: [RGBColor; 7] = [
        RGBColor(0, 114, 178),
        RGBColor(213, 94, 0),
        RGBColor(0, 158, 115),
        RGBColor(204, 121, 167),
        RGBColor(230, 159, 0),
        RGBColor(86, 180, 233),
        RGBColor(0, 0, 0),
    ];
    C[i % C.len()]
}

/// The bold caption of a chart.
pub fn caption_font() -> TextStyle<'static> {
    (FONT, 26).into_font().style(FontStyle::Bold).into()
}

/// The legend every chart draws: at `position`, on a light box with a
/// black border, labels at `size` points.
pub fn legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
    size: u32,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font((FONT, size))
        .draw()?;
    Ok(())
}
