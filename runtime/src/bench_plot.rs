//! The film-method benchmark's "run time against error" plot, as a PNG: GPU nanoseconds per film
//! evaluation (log x) against the worst CIEDE2000 difference from the 1 nm spectral reference (log y),
//! one labelled marker per configuration, the Pareto front as a staircase, and the "just noticeable"
//! line at dE 1.
//!
//! Text is drawn with DejaVu Sans embedded in the binary (`runtime/data/fonts/`), rasterised with
//! `ab_glyph`, so the plot comes out the same on every machine, with or without system fonts. plotters
//! draws everything else; its text calls go to `Canvas`, a bitmap backend whose `draw_text` lays the
//! glyphs out itself. (plotters' own `ab_glyph` text path drops each glyph's side bearing and rounds
//! the pen position per glyph, which spaces letters unevenly: "lut 1 60x48".)
//!
//! The image is rendered into memory, encoded, and written with
//! [`thinfilm_bake::atomic_file::write_atomically`]: a failed call leaves no file behind.

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use ab_glyph::{Font, FontRef, Glyph, PxScale, ScaleFont};
use plotters::prelude::*;
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{BackendColor, BackendCoord, BackendTextStyle, DrawingErrorKind, FontTransform};

/// Width and height of the PNG, in pixels.
pub const PLOT_SIZE: (u32, u32) = (1000, 650);

/// The colour of the Pareto front's markers and staircase.
pub const PARETO_COLOUR: RGBColor = RGBColor(214, 39, 40);
/// The colour of the markers of dominated configurations.
pub const OTHER_COLOUR: RGBColor = RGBColor(31, 119, 180);

const TEXT_COLOUR: RGBColor = RGBColor(20, 20, 20);
const JND_COLOUR: RGBColor = RGBColor(90, 90, 90);
const MARKER_RADIUS: i32 = 5;

/// Every text is set in the embedded font whatever family it names; this one is what we name.
const FONT_FAMILY: &str = "sans-serif";
static FONT_BYTES: &[u8] = include_bytes!("../data/fonts/DejaVuSans.ttf");

/// One benchmarked configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotPoint {
    /// Shown beside the marker, e.g. "lut 1024x256 half (default)" or "spectral:81".
    pub label: String,
    /// GPU time per film evaluation, in nanoseconds (x, log scale).
    pub ns_per_eval: f64,
    /// Worst CIEDE2000 difference from the 1 nm spectral reference (y, log scale).
    pub max_de: f64,
    /// Whether the point is on the Pareto front (no other point is both faster and more accurate).
    pub pareto: bool,
}

#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("cannot plot {path}: no points to plot")]
    NoPoints { path: PathBuf },
    #[error(
        "cannot plot {path}: point {index} ({label:?}) has {field} = {value}, which a log axis cannot \
         show (it must be finite and > 0)"
    )]
    InvalidPoint { path: PathBuf, index: usize, label: String, field: &'static str, value: f64 },
    #[error("cannot plot {path}: the embedded font could not be loaded")]
    Font { path: PathBuf },
    #[error("cannot plot {path}: drawing failed: {message}")]
    Draw { path: PathBuf, message: String },
    #[error("cannot encode the plot for {path} as PNG")]
    Encode {
        path: PathBuf,
        #[source]
        source: image::ImageError,
    },
    #[error("cannot write the plot to {path}")]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

/// Draws `points` as a run-time/error plot titled `title` and writes it to `path` as a PNG of
/// [`PLOT_SIZE`]. Points must have finite, positive `ns_per_eval` and `max_de` (both axes are
/// logarithmic); the first that does not is reported in the error, and nothing is written.
pub fn plot_png(points: &[PlotPoint], title: &str, path: &Path) -> Result<(), PlotError> {
    if points.is_empty() {
        return Err(PlotError::NoPoints { path: path.to_owned() });
    }
    for (index, p) in points.iter().enumerate() {
        for (field, value) in [("ns_per_eval", p.ns_per_eval), ("max_de", p.max_de)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(PlotError::InvalidPoint {
                    path: path.to_owned(),
                    index,
                    label: p.label.clone(),
                    field,
                    value,
                });
            }
        }
    }
    let font = embedded_font().ok_or_else(|| PlotError::Font { path: path.to_owned() })?;

    let (w, h) = PLOT_SIZE;
    let mut rgb = vec![0u8; w as usize * h as usize * 3];
    draw(points, title, Canvas { inner: BitMapBackend::with_buffer(&mut rgb, PLOT_SIZE), font })
        .map_err(|message| PlotError::Draw { path: path.to_owned(), message })?;

    let img = image::RgbImage::from_raw(w, h, rgb).expect("buffer is sized for the plot");
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|source| PlotError::Encode { path: path.to_owned(), source })?;
    thinfilm_bake::atomic_file::write_atomically(path, &png)
        .map_err(|source| PlotError::Write { path: path.to_owned(), source })
}

fn embedded_font() -> Option<&'static FontRef<'static>> {
    static FONT: OnceLock<Option<FontRef<'static>>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(FONT_BYTES).ok()).as_ref()
}

/// plotters' bitmap backend with text set in the embedded font: glyphs placed at fractional pen
/// positions with kerning, anti-aliased, anchored and rotated as plotters asks.
struct Canvas<'a> {
    inner: BitMapBackend<'a>,
    font: &'static FontRef<'static>,
}

type CanvasResult = Result<(), DrawingErrorKind<<BitMapBackend<'static> as DrawingBackend>::ErrorType>>;

impl Canvas<'_> {
    /// The glyphs of `text` at `size` px, positioned in a box whose top left is (0, 0), and the
    /// box's size.
    fn layout(&self, text: &str, size: f64) -> (Vec<Glyph>, (u32, u32)) {
        let scale = PxScale::from(size as f32);
        let font = self.font.as_scaled(scale);
        let (mut pen, mut prev) = (0f32, None);
        let mut glyphs = Vec::with_capacity(text.len());
        for c in text.chars() {
            let id = font.glyph_id(c);
            if let Some(p) = prev {
                pen += font.kern(p, id);
            }
            glyphs.push(id.with_scale_and_position(scale, ab_glyph::point(pen, font.ascent())));
            pen += font.h_advance(id);
            prev = Some(id);
        }
        (glyphs, (pen.ceil() as u32, (font.ascent() - font.descent()).ceil() as u32))
    }
}

impl DrawingBackend for Canvas<'_> {
    type ErrorType = <BitMapBackend<'static> as DrawingBackend>::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }
    fn ensure_prepared(&mut self) -> CanvasResult {
        self.inner.ensure_prepared()
    }
    fn present(&mut self) -> CanvasResult {
        self.inner.present()
    }
    fn draw_pixel(&mut self, point: BackendCoord, color: BackendColor) -> CanvasResult {
        self.inner.draw_pixel(point, color)
    }
    fn draw_line<S: plotters_backend::BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> CanvasResult {
        self.inner.draw_line(from, to, style)
    }
    fn draw_rect<S: plotters_backend::BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> CanvasResult {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }
    fn draw_path<S: plotters_backend::BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> CanvasResult {
        self.inner.draw_path(path, style)
    }
    fn draw_circle<S: plotters_backend::BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> CanvasResult {
        self.inner.draw_circle(center, radius, style, fill)
    }
    fn fill_polygon<S: plotters_backend::BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> CanvasResult {
        self.inner.fill_polygon(vert, style)
    }
    fn blit_bitmap(&mut self, pos: BackendCoord, size: (u32, u32), src: &[u8]) -> CanvasResult {
        self.inner.blit_bitmap(pos, size, src)
    }

    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        Ok(self.layout(text, style.size()).1)
    }

    fn draw_text<S: BackendTextStyle>(&mut self, text: &str, style: &S, pos: BackendCoord) -> CanvasResult {
        let colour = style.color();
        if colour.alpha == 0.0 {
            return Ok(());
        }
        let (glyphs, (w, h)) = self.layout(text, style.size());
        let (w, h) = (w as i32, h as i32);
        let dx = match style.anchor().h_pos {
            HPos::Left => 0,
            HPos::Center => -w / 2,
            HPos::Right => -w,
        };
        let dy = match style.anchor().v_pos {
            VPos::Top => 0,
            VPos::Center => -h / 2,
            VPos::Bottom => -h,
        };
        let transform: FontTransform = style.transform();
        let font = self.font;
        for glyph in glyphs {
            let mut result = Ok(());
            let Some(outline) = font.outline_glyph(glyph) else { continue };
            let min = outline.px_bounds().min;
            outline.draw(|x, y, coverage| {
                if result.is_err() || coverage <= 0.0 {
                    return;
                }
                let (tx, ty) =
                    transform.transform(min.x as i32 + x as i32 + dx, min.y as i32 + y as i32 + dy);
                let c = BackendColor { alpha: colour.alpha * f64::from(coverage.min(1.0)), rgb: colour.rgb };
                result = self.inner.draw_pixel((pos.0 + tx, pos.1 + ty), c);
            });
            result?;
        }
        Ok(())
    }
}

fn font(size: f64) -> TextStyle<'static> {
    (FONT_FAMILY, size).into_font().color(&TEXT_COLOUR)
}

/// A log axis range in decades, padded around the data, at least `min_span` decades wide.
fn log_range(values: impl Iterator<Item = f64>, pad_lo: f64, pad_hi: f64, min_span: f64) -> Range<f64> {
    let (mut lo, mut hi) =
        values.map(f64::log10).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    lo -= pad_lo;
    hi += pad_hi;
    if hi - lo < min_span {
        let grow = (min_span - (hi - lo)) / 2.0;
        lo -= grow;
        hi += grow;
    }
    lo..hi
}

/// Bold (labelled) and light tick values for a log axis over `decades` (log10 bounds): labels at
/// the decades, plus at 2 and 5 times them when the axis spans under two decades.
fn log_ticks(decades: &Range<f64>) -> (Vec<f64>, Vec<f64>) {
    let few = decades.end - decades.start < 2.0;
    let (lo, hi) = (10f64.powf(decades.start), 10f64.powf(decades.end));
    let (mut bold, mut light) = (Vec::new(), Vec::new());
    for k in decades.start.floor() as i32..=decades.end.ceil() as i32 {
        for m in 1..10 {
            let v = f64::from(m) * 10f64.powi(k);
            if v < lo || v > hi {
                continue;
            }
            if m == 1 || (few && (m == 2 || m == 5)) {
                bold.push(v);
            } else {
                light.push(v);
            }
        }
    }
    (bold, light)
}

/// "1000", "10", "1", "0.1", "0.02": as many decimals as the tick needs and no more.
fn tick_label(v: &f64) -> String {
    if *v >= 1.0 {
        format!("{v:.0}")
    } else {
        let decimals = (-v.log10() - 1e-9).ceil().max(0.0) as usize;
        format!("{v:.decimals$}")
    }
}

/// A pixel rectangle, for keeping labels off each other, the markers and the legend.
#[derive(Clone, Copy, Debug)]
struct Rect {
    x0: i32,
    y0: i32,
    x1: i32,
    y1: i32,
}

impl Rect {
    fn at(x: i32, y: i32, (w, h): (u32, u32)) -> Self {
        Rect { x0: x, y0: y, x1: x + w as i32, y1: y + h as i32 }
    }
    fn around((x, y): (i32, i32), r: i32) -> Self {
        Rect { x0: x - r, y0: y - r, x1: x + r, y1: y + r }
    }
    fn overlap(&self, o: &Rect) -> i64 {
        let w = (self.x1.min(o.x1) - self.x0.max(o.x0)).max(0);
        let h = (self.y1.min(o.y1) - self.y0.max(o.y0)).max(0);
        i64::from(w) * i64::from(h)
    }
    fn inside(&self, o: &Rect) -> bool {
        self.x0 >= o.x0 && self.y0 >= o.y0 && self.x1 <= o.x1 && self.y1 <= o.y1
    }
}

/// Of `candidates`, the one overlapping `taken` least (by area times each obstacle's weight),
/// preferring those inside `bounds` and, among equals, the earlier.
fn least_crowded(candidates: &[Rect], taken: &[(Rect, i64)], bounds: &Rect) -> Rect {
    let cost = |c: &Rect| {
        let outside = if c.inside(bounds) { 0 } else { i64::MAX / 2 };
        outside + taken.iter().map(|(t, weight)| c.overlap(t) * weight).sum::<i64>()
    };
    *candidates.iter().min_by_key(|c| cost(c)).expect("at least one candidate")
}

type DrawResult<T> = Result<T, String>;

fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

fn draw(points: &[PlotPoint], title: &str, canvas: Canvas<'_>) -> DrawResult<()> {
    let root = canvas.into_drawing_area();
    root.fill(&WHITE).map_err(err)?;

    // The right-hand padding leaves room for labels of the slowest configurations.
    let xd = log_range(points.iter().map(|p| p.ns_per_eval), 0.15, 0.3, 1.0);
    // dE 1 is always on the axis: it is the line the rest of the plot is read against.
    let yd = log_range(points.iter().map(|p| p.max_de).chain([1.0]), 0.2, 0.2, 1.0);
    let (x_bold, x_light) = log_ticks(&xd);
    let (y_bold, y_light) = log_ticks(&yd);
    let x_range = 10f64.powf(xd.start)..10f64.powf(xd.end);
    let y_range = 10f64.powf(yd.start)..10f64.powf(yd.end);

    let mut chart = ChartBuilder::on(&root)
        .caption(title, font(22.0))
        .margin(18)
        .x_label_area_size(52)
        .y_label_area_size(78)
        .build_cartesian_2d(
            x_range.clone().log_scale().with_key_points(x_bold).with_light_points(x_light),
            y_range.clone().log_scale().with_key_points(y_bold).with_light_points(y_light),
        )
        .map_err(err)?;
    chart
        .configure_mesh()
        .bold_line_style(RGBColor(200, 200, 200))
        .light_line_style(RGBColor(238, 238, 238))
        .axis_style(RGBColor(60, 60, 60))
        .label_style(font(15.0))
        .axis_desc_style(font(17.0))
        .x_label_formatter(&tick_label)
        .y_label_formatter(&tick_label)
        .x_desc("GPU time per film evaluation (ns, log scale)")
        .y_desc("max ΔE2000 vs 1 nm spectral reference (log scale)")
        .draw()
        .map_err(err)?;

    let (px, py) = chart.plotting_area().get_pixel_range();
    let bounds = Rect { x0: px.start + 2, y0: py.start + 2, x1: px.end - 2, y1: py.end - 2 };
    let marker_px: Vec<(i32, i32)> =
        points.iter().map(|p| chart.backend_coord(&(p.ns_per_eval, p.max_de))).collect();
    let (_, jnd_y) = chart.backend_coord(&(x_range.start, 1.0));
    // What labels and the legend should keep off, weighted: markers most, lines least.
    const MARKER: i64 = 20;
    const TEXT: i64 = 10;
    const LINE: i64 = 3;
    let mut taken: Vec<(Rect, i64)> =
        marker_px.iter().map(|&c| (Rect::around(c, MARKER_RADIUS + 2), MARKER)).collect();
    taken.push((Rect { x0: px.start, y0: jnd_y - 1, x1: px.end, y1: jnd_y + 1 }, LINE));

    // The just-noticeable-difference line.
    chart
        .draw_series(DashedLineSeries::new(
            [(x_range.start, 1.0), (x_range.end, 1.0)],
            8,
            5,
            JND_COLOUR.stroke_width(1),
        ))
        .map_err(err)?;

    // The Pareto front as a staircase: from each point along to the next one's time, then down to
    // its error, outlining the region the front dominates.
    let mut front: Vec<&PlotPoint> = points.iter().filter(|p| p.pareto).collect();
    front.sort_by(|a, b| a.ns_per_eval.total_cmp(&b.ns_per_eval));
    let mut stairs = Vec::new();
    for (i, p) in front.iter().enumerate() {
        if i > 0 {
            stairs.push((p.ns_per_eval, front[i - 1].max_de));
        }
        stairs.push((p.ns_per_eval, p.max_de));
    }
    for pair in stairs.windows(2) {
        let (a, b) = (chart.backend_coord(&pair[0]), chart.backend_coord(&pair[1]));
        let r =
            Rect { x0: a.0.min(b.0) - 2, y0: a.1.min(b.1) - 2, x1: a.0.max(b.0) + 2, y1: a.1.max(b.1) + 2 };
        taken.push((r, LINE));
    }
    if stairs.len() > 1 {
        chart.draw_series(LineSeries::new(stairs, PARETO_COLOUR.stroke_width(2))).map_err(err)?;
    }

    // The dE 1 line's label, at whichever end of it is clearer, above the line if it can be.
    let jnd_text = "just noticeable (dE 1)";
    let jnd_style = font(13.0).color(&JND_COLOUR);
    let jnd_size = root.estimate_text_size(jnd_text, &jnd_style).map_err(err)?;
    let (jw, jh) = (jnd_size.0 as i32, jnd_size.1 as i32);
    let jnd_candidates = [
        Rect::at(bounds.x1 - 6 - jw, jnd_y - jh - 3, jnd_size),
        Rect::at(bounds.x0 + 6, jnd_y - jh - 3, jnd_size),
        Rect::at(bounds.x1 - 6 - jw, jnd_y + 4, jnd_size),
        Rect::at(bounds.x0 + 6, jnd_y + 4, jnd_size),
    ];
    let jnd_box = least_crowded(&jnd_candidates, &taken, &bounds);
    root.draw(&Text::new(jnd_text, (jnd_box.x0, jnd_box.y0), jnd_style)).map_err(err)?;
    taken.push((jnd_box, TEXT));

    // Markers: dominated points in blue, the front in the Pareto colour on top.
    chart
        .draw_series(points.iter().filter(|p| !p.pareto).map(|p| {
            Circle::new((p.ns_per_eval, p.max_de), MARKER_RADIUS, OTHER_COLOUR.filled().stroke_width(1))
        }))
        .map_err(err)?;
    chart
        .draw_series(
            front
                .iter()
                .map(|p| Circle::new((p.ns_per_eval, p.max_de), MARKER_RADIUS, PARETO_COLOUR.filled())),
        )
        .map_err(err)?;

    // The legend goes in whichever corner of the plot is least crowded.
    let legend: Vec<(&str, RGBColor, bool)> = [
        front.len().gt(&1).then_some(("Pareto front", PARETO_COLOUR, true)),
        front.len().eq(&1).then_some(("Pareto optimal", PARETO_COLOUR, false)),
        points.iter().any(|p| !p.pareto).then_some(("dominated", OTHER_COLOUR, false)),
    ]
    .into_iter()
    .flatten()
    .collect();
    let legend_style = font(14.0);
    let row_h = 22;
    let mut text_w = 0;
    for (text, _, _) in &legend {
        text_w = text_w.max(root.estimate_text_size(text, &legend_style).map_err(err)?.0 as i32);
    }
    let (lw, lh) = (text_w + 48, row_h * legend.len() as i32 + 10);
    let corners = [
        Rect { x0: bounds.x1 - 8 - lw, y0: bounds.y0 + 8, x1: bounds.x1 - 8, y1: bounds.y0 + 8 + lh },
        Rect { x0: bounds.x0 + 8, y0: bounds.y1 - 8 - lh, x1: bounds.x0 + 8 + lw, y1: bounds.y1 - 8 },
        Rect { x0: bounds.x1 - 8 - lw, y0: bounds.y1 - 8 - lh, x1: bounds.x1 - 8, y1: bounds.y1 - 8 },
        Rect { x0: bounds.x0 + 8, y0: bounds.y0 + 8, x1: bounds.x0 + 8 + lw, y1: bounds.y0 + 8 + lh },
    ];
    let legend_box = least_crowded(&corners, &taken, &bounds);
    if !legend.is_empty() {
        taken.push((legend_box, TEXT));
    }

    // Labels: the front first, each beside its marker wherever it overlaps least.
    let label_style = font(13.0);
    let order = (0..points.len())
        .filter(|&i| points[i].pareto)
        .chain((0..points.len()).filter(|&i| !points[i].pareto));
    for i in order {
        let (p, (x, y)) = (&points[i], marker_px[i]);
        let size = root.estimate_text_size(&p.label, &label_style).map_err(err)?;
        let (w, h) = (size.0 as i32, size.1 as i32);
        let r = MARKER_RADIUS + 4;
        let candidates: Vec<Rect> = [
            (x + r, y - h / 2),
            (x - r - w, y - h / 2),
            (x + r - 2, y - r - h),
            (x + r - 2, y + r - 2),
            (x - r - w + 2, y - r - h),
            (x - r - w + 2, y + r - 2),
            (x - w / 2, y - r - h - 2),
            (x - w / 2, y + r + 2),
        ]
        .into_iter()
        .map(|(cx, cy)| Rect::at(cx, cy, size))
        .collect();
        let place = least_crowded(&candidates, &taken, &bounds);
        root.draw(&Text::new(p.label.as_str(), (place.x0, place.y0), label_style.clone())).map_err(err)?;
        taken.push((place, TEXT));
    }

    if !legend.is_empty() {
        let b = legend_box;
        root.draw(&Rectangle::new([(b.x0, b.y0), (b.x1, b.y1)], WHITE.mix(0.9).filled())).map_err(err)?;
        root.draw(&Rectangle::new([(b.x0, b.y0), (b.x1, b.y1)], RGBColor(160, 160, 160))).map_err(err)?;
        for (i, (text, colour, line)) in legend.iter().enumerate() {
            let cy = b.y0 + 5 + row_h * i as i32 + row_h / 2;
            if *line {
                root.draw(&PathElement::new([(b.x0 + 8, cy), (b.x0 + 34, cy)], colour.stroke_width(2)))
                    .map_err(err)?;
            }
            root.draw(&Circle::new((b.x0 + 21, cy), MARKER_RADIUS, colour.filled())).map_err(err)?;
            let th = root.estimate_text_size(text, &legend_style).map_err(err)?.1 as i32;
            root.draw(&Text::new(*text, (b.x0 + 42, cy - th / 2), legend_style.clone())).map_err(err)?;
        }
    }

    root.present().map_err(err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::GenericImageView;

    fn sample() -> Vec<PlotPoint> {
        let p = |label: &str, ns: f64, de: f64, pareto: bool| PlotPoint {
            label: label.to_string(),
            ns_per_eval: ns,
            max_de: de,
            pareto,
        };
        vec![
            p("lut 160x48 half", 9.0, 3.2, true),
            p("lut 320x96 half", 11.0, 0.9, true),
            p("lut 640x192 half (default)", 14.0, 0.25, true),
            p("lut 640x192 f32", 19.0, 0.24, false),
            p("lut 1280x384 f32", 40.0, 0.06, true),
            p("spectral:16", 120.0, 2.1, false),
            p("spectral:31", 230.0, 0.4, false),
            p("spectral:81", 600.0, 0.012, true),
        ]
    }

    #[test]
    fn writes_a_png_of_the_requested_size_that_is_not_blank() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("plot.png");
        plot_png(&sample(), "film methods: GPU time against error", &path).unwrap();

        let img = image::open(&path).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), PLOT_SIZE);
        let dark = img.pixels().filter(|p| p.0.iter().all(|&c| c < 80)).count();
        let pareto = img
            .pixels()
            .filter(|p| {
                let [r, g, b] = p.0;
                let [pr, pg, pb] = [PARETO_COLOUR.0, PARETO_COLOUR.1, PARETO_COLOUR.2];
                r.abs_diff(pr) < 12 && g.abs_diff(pg) < 12 && b.abs_diff(pb) < 12
            })
            .count();
        let white = img.pixels().filter(|p| p.0 == [255, 255, 255]).count();
        assert!(dark > 2000, "only {dark} dark (text/axis) pixels");
        assert!(pareto > 300, "only {pareto} pixels of the Pareto colour");
        assert!(white > img.pixels().count() / 2, "background is not white");
        // Nothing but the plot in the directory: the temporary file was renamed, not left.
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn refuses_points_a_log_axis_cannot_show() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("plot.png");
        for (index, ns, de, field) in [
            (2, 0.0, 1.0, "ns_per_eval"),
            (5, -3.0, 1.0, "ns_per_eval"),
            (0, f64::NAN, 1.0, "ns_per_eval"),
            (7, f64::INFINITY, 1.0, "ns_per_eval"),
            (3, 10.0, 0.0, "max_de"),
            (4, 10.0, f64::NAN, "max_de"),
            (6, 10.0, -1.0, "max_de"),
        ] {
            let mut points = sample();
            points[index].ns_per_eval = ns;
            points[index].max_de = de;
            let e = plot_png(&points, "bad", &path).unwrap_err();
            match &e {
                PlotError::InvalidPoint { index: i, label, field: f, .. } => {
                    assert_eq!((*i, label.as_str(), *f), (index, points[index].label.as_str(), field));
                }
                other => panic!("unexpected error {other:?}"),
            }
            let msg = e.to_string();
            assert!(msg.contains(&points[index].label) && msg.contains("plot.png"), "{msg}");
            assert!(!path.exists());
        }
        assert!(matches!(plot_png(&[], "empty", &path), Err(PlotError::NoPoints { .. })));
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn a_missing_directory_is_an_error_and_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("no-such-dir").join("plot.png");
        let e = plot_png(&sample(), "t", &path).unwrap_err();
        assert!(matches!(e, PlotError::Write { .. }), "{e:?}");
        assert!(e.to_string().contains("no-such-dir"), "{e}");
        assert!(!path.exists() && !path.parent().unwrap().exists());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn single_points_and_single_decades_still_get_labelled_ticks() {
        let (bold, _) = log_ticks(&log_range([50.0].into_iter(), 0.15, 0.3, 1.0));
        assert!(!bold.is_empty());
        assert_eq!(tick_label(&1000.0), "1000");
        assert_eq!(tick_label(&1.0), "1");
        assert_eq!(tick_label(&0.1), "0.1");
        assert_eq!(tick_label(&0.01), "0.01");
        assert_eq!(tick_label(&0.02), "0.02");
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("one.png");
        let one = [PlotPoint { label: "only".into(), ns_per_eval: 50.0, max_de: 0.5, pareto: true }];
        plot_png(&one, "one point", &path).unwrap();
        assert_eq!(image::open(&path).unwrap().dimensions(), PLOT_SIZE);
    }
}
