//! Figures, as SVG or PNG by the file extension. They consume result types only.
//!
//! Text is drawn with DejaVu Sans embedded in the binary (Bitstream Vera licence, see
//! `assets/DejaVuSans-LICENSE.txt`), so PNG labels render on a machine without any fonts.

mod bode;
mod flutter;
mod mac;
mod margins;
mod modes;
mod planform;
mod roots;
mod time;

pub use bode::bode;
pub use flutter::flutter_diagram;
pub use mac::{MacMatrix, mac_matrix};
pub use margins::{MarginsPlot, margins_plot};
pub use modes::{animated_mode, mode_shapes};
pub use planform::{Planform, planform};
pub use roots::root_locus;
pub use time::time_response;

use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::{Error, InputError};
use crate::io::write_atomic;

static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

pub(crate) const FONT_FAMILY: &str = "sans-serif";

fn register_font() {
    REGISTER.call_once(|| {
        let _ = plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, FONT);
        let _ = plotters::style::register_font(FONT_FAMILY, FontStyle::Bold, FONT);
    });
}

/// Something that can draw itself on any plotters backend.
pub trait Figure {
    /// Pixel size (width, height).
    fn size(&self) -> (u32, u32) {
        (1000, 700)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static;
}

/// Output format by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Svg,
    Png,
}

impl Format {
    /// [`Format::from_path`], the error naming `flag`.
    pub fn for_flag(path: &Path, flag: &str) -> Result<Format, Error> {
        Format::from_path(path).map_err(|e| match e {
            Error::Input(mut i) => {
                i.field = flag.to_string();
                Error::Input(i)
            }
            e => e,
        })
    }

    /// By extension; `-` (standard output) is SVG. The error names the path, not a flag (several
    /// flags take plots: see [`Format::for_flag`]).
    pub fn from_path(path: &Path) -> Result<Format, Error> {
        if crate::io::atomic::is_stdout(path) {
            return Ok(Format::Svg);
        }
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            .as_deref()
        {
            Some("svg") => Ok(Format::Svg),
            Some("png") => Ok(Format::Png),
            _ => Err(InputError::new(
                "",
                format!(
                    "'{}': a plot file must end in .svg or .png, or be - (SVG on standard output)",
                    path.display()
                ),
            )
            .into()),
        }
    }
}

/// Renders a figure to an SVG string.
pub fn to_svg(fig: &impl Figure) -> Result<String, String> {
    register_font();
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, fig.size()).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        fig.draw(&root)?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(s)
}

/// Renders a figure to PNG bytes: the SVG of [`to_svg`] rasterised by resvg, so the PNG is the
/// same picture as the SVG, anti-aliased, with text laid out by a real shaper (plotters' own
/// bitmap backend draws on whole pixels and set decimal points above the baseline). Drawn in
/// memory, so a write error is reported by the file writer, not as a drawing error.
pub fn to_png(fig: &impl Figure) -> Result<Vec<u8>, String> {
    svg_to_png(&to_svg(fig)?)
}

/// The one font of every figure, for resvg: whatever family the SVG asks for (plotters writes
/// `sans-serif`), the embedded DejaVu Sans; no fallback, so a glyph it lacks is left out rather
/// than taken from whatever fonts the machine happens to have.
struct EmbeddedFont;

impl resvg::usvg::FontResolver for EmbeddedFont {
    fn select_font(&self, _: &resvg::usvg::Font) -> Option<resvg::usvg::FontKey> {
        Some(resvg::usvg::FontKey(0))
    }
    fn select_fallback(
        &self,
        _: char,
        _: &resvg::usvg::Font,
        _: &[resvg::usvg::FontKey],
    ) -> Option<resvg::usvg::FontKey> {
        None
    }
    fn load(&self, _: resvg::usvg::FontKey) -> Option<resvg::usvg::FontData> {
        Some(resvg::usvg::FontData::new(FONT, 0))
    }
}

/// Rasterises an SVG document (as [`to_svg`] writes it) to PNG bytes at its own pixel size.
///
/// Two shortcuts, neither of which changes a pixel: plotters draws the opaque white background
/// as a rectangle over the whole canvas, which tiny-skia would fill span by span through its
/// anti-aliasing pipeline (a fifth of the rasterisation); the canvas is filled white directly
/// instead and that first rectangle dropped. And the opaque picture is written as 8-bit RGB
/// with fast deflate (fdeflate) instead of RGBA at the default level: a third less data, and
/// the compression that took a quarter of the figure's time (files about twice as large); a
/// picture with any transparent pixel keeps tiny-skia's RGBA encoder.
pub fn svg_to_png(svg: &str) -> Result<Vec<u8>, String> {
    use resvg::{tiny_skia, usvg};
    let resolvers = usvg::Resolvers {
        font: &EmbeddedFont,
        ..Default::default()
    };
    let (svg, white) = without_white_background(svg);
    let tree = usvg::Tree::from_str(&svg, &usvg::Options::default(), &resolvers)
        .map_err(|e| format!("rendering the SVG: {e}"))?;
    let size = tree.size().to_int_size();
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| format!("a {}×{} px figure", size.width(), size.height()))?;
    if white {
        pixmap.fill(tiny_skia::Color::WHITE);
    }
    resvg::render(&tree, tiny_skia::Transform::default(), &mut pixmap.as_mut());
    if pixmap.pixels().iter().any(|p| p.alpha() != 255) {
        return pixmap.encode_png().map_err(|e| e.to_string());
    }
    // Opaque: premultiplied and straight colour agree, so the RGB bytes are the pixels'.
    let rgb: Vec<u8> = pixmap
        .pixels()
        .iter()
        .flat_map(|p| [p.red(), p.green(), p.blue()])
        .collect();
    let mut out = Vec::with_capacity(rgb.len() / 8);
    {
        let mut enc = png::Encoder::new(&mut out, size.width(), size.height());
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Fast);
        let mut w = enc.write_header().map_err(|e| e.to_string())?;
        w.write_image_data(&rgb).map_err(|e| e.to_string())?;
        w.finish().map_err(|e| e.to_string())?;
    }
    Ok(out)
}

/// The SVG without plotters' background, `<rect x="0" y="0" width="W" height="H" opacity="1"
/// fill="#FFFFFF" stroke="none"/>` right after the `<svg width="W" height="H" …>` tag, and
/// whether it was there (then the caller fills the canvas white: the same pixels).
fn without_white_background(svg: &str) -> (std::borrow::Cow<'_, str>, bool) {
    let attr = |head: &str, name: &str| -> Option<String> {
        let at = head.find(&format!(" {name}=\""))? + name.len() + 3;
        let len = head[at..].find('"')?;
        Some(head[at..at + len].to_string())
    };
    let found = (|| {
        let start = svg.find("<svg")?;
        let end = start + svg[start..].find('>')? + 1;
        let head = &svg[start..end];
        let (w, h) = (attr(head, "width")?, attr(head, "height")?);
        let rect = format!(
            "<rect x=\"0\" y=\"0\" width=\"{w}\" height=\"{h}\" opacity=\"1\" fill=\"#FFFFFF\" stroke=\"none\"/>"
        );
        let rest = &svg[end..];
        let skip = rest.len() - rest.trim_start().len();
        rest[skip..]
            .starts_with(&rect)
            .then(|| format!("{}{}", &svg[..end], &rest[skip + rect.len()..]))
    })();
    match found {
        Some(s) => (std::borrow::Cow::Owned(s), true),
        None => (std::borrow::Cow::Borrowed(svg), false),
    }
}

/// Writes a figure to `path` (.svg or .png; `-`: SVG on standard output) atomically.
pub fn save(fig: &impl Figure, path: &Path, force: bool) -> Result<(), Error> {
    let format = Format::from_path(path)?;
    let bytes = match format {
        Format::Svg => to_svg(fig).map(String::into_bytes),
        Format::Png => to_png(fig),
    }
    .map_err(|message| Error::Write {
        path: path.to_path_buf(),
        message,
    })?;
    write_atomic(path, &bytes, force)
}

/// A qualitative palette (Tableau 10), one colour per curve.
pub fn colour(i: usize) -> RGBColor {
    const P: [(u8, u8, u8); 10] = [
        (31, 119, 180),
        (255, 127, 14),
        (44, 160, 44),
        (214, 39, 40),
        (148, 103, 189),
        (140, 86, 75),
        (227, 119, 194),
        (127, 127, 127),
        (188, 189, 34),
        (23, 190, 207),
    ];
    let (r, g, b) = P[i % P.len()];
    RGBColor(r, g, b)
}

/// The house style of every chart's mesh: the embedded font and a faint grid.
pub(crate) fn house_mesh<'m, 'a, 'b, X, Y, DB>(
    mesh: &'m mut plotters::chart::MeshStyle<'a, 'b, X, Y, DB>,
) -> &'m mut plotters::chart::MeshStyle<'a, 'b, X, Y, DB>
where
    X: plotters::coord::ranged1d::Ranged,
    Y: plotters::coord::ranged1d::Ranged,
    DB: DrawingBackend,
{
    mesh.label_style((FONT_FAMILY, 13))
        .axis_desc_style((FONT_FAMILY, 14))
        .light_line_style(BLACK.mix(0.04))
        .bold_line_style(BLACK.mix(0.15))
}

/// A tick label: the value to 6 significant digits in its shortest form, so a log axis reads
/// 10, 100, 1000 (not 10.0, 100.0, 1000.0), a linear one −20, 0.5, 2.5e-5, and round-off
/// below 1e-12 of a unit is 0.
pub(crate) fn tick(v: &f64) -> String {
    if v.abs() < 1e-12 {
        return "0".into();
    }
    let r: f64 = format!("{v:.5e}").parse().unwrap_or(*v);
    if (1e-4..1e7).contains(&r.abs()) {
        format!("{r}")
    } else {
        // Scientific without trailing zeros: 2.5e-5, 1e8.
        let e = format!("{r:e}");
        e
    }
}

/// One legend entry: the curve's label, colour and line style.
pub(crate) struct Entry {
    pub label: String,
    pub colour: RGBColor,
    pub dashed: bool,
}

impl Entry {
    pub fn solid(label: impl Into<String>, colour: RGBColor) -> Entry {
        Entry {
            label: label.into(),
            colour,
            dashed: false,
        }
    }
}

/// Pixels a legend row takes, and a character of its 13 px label (DejaVu Sans averages
/// ~0.55 em).
const LEGEND_ROW_PX: i32 = 18;
const LEGEND_CHAR_PX: f64 = 7.2;

/// The width of a legend column for `entries`: the longest label and its sample line, at most
/// 40 % of `width`; 0 when there is nothing to list.
pub(crate) fn legend_width(entries: &[Entry], width: u32) -> u32 {
    let chars = entries
        .iter()
        .map(|e| e.label.chars().count())
        .max()
        .unwrap_or(0);
    if chars == 0 {
        return 0;
    }
    ((LEGEND_CHAR_PX * chars as f64) as u32 + 44).min(width * 2 / 5)
}

/// Splits `area` into the plot (left) and a legend column `legend_px` wide (right), so a legend
/// never covers data: legends live beside the plot, not on it.
pub(crate) fn split_for_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    legend_px: u32,
) -> (DrawingArea<DB, Shift>, DrawingArea<DB, Shift>) {
    let w = area.dim_in_pixel().0;
    area.split_horizontally(w.saturating_sub(legend_px) as i32)
}

/// Draws `entries` down the legend column `area` from `top_px`; entries that do not fit end in
/// a "… and k more" row (never drawn over each other).
pub(crate) fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    top_px: i32,
) -> Result<(), String> {
    let height = area.dim_in_pixel().1 as i32;
    let fit = ((height - top_px - 8) / LEGEND_ROW_PX).max(1) as usize;
    let shown = if entries.len() > fit {
        fit - 1
    } else {
        entries.len()
    };
    let font = (FONT_FAMILY, 13).into_font().color(&BLACK);
    for (k, e) in entries.iter().take(shown).enumerate() {
        let y = top_px + LEGEND_ROW_PX * k as i32 + LEGEND_ROW_PX / 2;
        let style = e.colour.stroke_width(2);
        if e.dashed {
            for x in [4, 15] {
                area.draw(&PathElement::new(vec![(x, y), (x + 7, y)], style))
                    .map_err(err)?;
            }
        } else {
            area.draw(&PathElement::new(vec![(4, y), (26, y)], style))
                .map_err(err)?;
        }
        area.draw(&Text::new(e.label.clone(), (32, y - 7), font.clone()))
            .map_err(err)?;
    }
    if shown < entries.len() {
        let y = top_px + LEGEND_ROW_PX * shown as i32 + 2;
        let more = format!("… and {} more", entries.len() - shown);
        area.draw(&Text::new(more, (32, y), font)).map_err(err)?;
    }
    Ok(())
}

pub(crate) fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// Axis range with a small margin; never empty.
pub(crate) fn padded(lo: f64, hi: f64) -> std::ops::Range<f64> {
    let (lo, hi) = if lo.is_finite() && hi.is_finite() {
        (lo, hi)
    } else {
        (0.0, 1.0)
    };
    let span = (hi - lo).abs().max(1e-12 * lo.abs().max(1.0));
    (lo - 0.05 * span)..(hi + 0.05 * span)
}

#[cfg(test)]
mod png_tests {
    use super::*;

    /// The shortcuts change no pixel: a figure rasterised with the background pre-filled and
    /// written as RGB decodes to the RGBA of the plain resvg rendering of the full SVG.
    #[test]
    fn fast_png_has_the_pixels_of_the_plain_rendering() {
        use resvg::{tiny_skia, usvg};
        let svg = concat!(
            "<svg width=\"64\" height=\"40\" viewBox=\"0 0 64 40\" xmlns=\"http://www.w3.org/2000/svg\">\n",
            "<rect x=\"0\" y=\"0\" width=\"64\" height=\"40\" opacity=\"1\" fill=\"#FFFFFF\" stroke=\"none\"/>\n",
            "<polyline fill=\"none\" opacity=\"1\" stroke=\"#1F77B4\" stroke-width=\"2\" points=\"3.5,30 20.25,5.5 61,37\"/>\n",
            "<circle cx=\"30.3\" cy=\"20.7\" r=\"6.2\" opacity=\"0.5\" fill=\"#FF7F0E\"/>\n",
            "</svg>"
        );
        assert!(without_white_background(svg).1);
        let fast = svg_to_png(svg).unwrap();
        let resolvers = usvg::Resolvers {
            font: &EmbeddedFont,
            ..Default::default()
        };
        let tree = usvg::Tree::from_str(svg, &usvg::Options::default(), &resolvers).unwrap();
        let mut plain = tiny_skia::Pixmap::new(64, 40).unwrap();
        resvg::render(&tree, tiny_skia::Transform::default(), &mut plain.as_mut());
        let decoder = png::Decoder::new(std::io::Cursor::new(fast));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!(
            (info.width, info.height, info.color_type),
            (64, 40, png::ColorType::Rgb)
        );
        for (px, rgb) in plain.pixels().iter().zip(buf.chunks_exact(3)) {
            assert_eq!(px.alpha(), 255);
            assert_eq!([px.red(), px.green(), px.blue()], [rgb[0], rgb[1], rgb[2]]);
        }
    }
}
