//! The benchmark's "run time against error" plot, as a PNG of panels one above the other, each a
//! cost (log x: GPU nanoseconds per film evaluation, or GPU ms per frame) against a CIEDE2000
//! error (log y: the film's against the 1 nm spectral reference, or the image's against the ground
//! truth), one labelled marker per configuration, the Pareto front as a staircase, and the "just
//! noticeable" line at dE 1.
//!
//! Text is drawn with DejaVu Sans embedded in the binary (`runtime/bench/data/fonts/`), rasterised with
//! `ab_glyph`, so the plot comes out the same on every machine, with or without system fonts. plotters
//! draws everything else; its text calls go to `Canvas`, a bitmap backend whose `draw_text` lays the
//! glyphs out itself. (plotters' own `ab_glyph` text path drops each glyph's side bearing and rounds
//! the pen position per glyph, which spaces letters unevenly: "lut 1 60x48".)
//!
//! The image is rendered into memory, encoded, and written with
//! [`thinfilm_bake::atomic_file::write_atomically`]: a failed call leaves no file behind.

mod axes;
mod canvas;
mod draw;
mod placement;

use canvas::Canvas;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Width and height of one panel, in pixels: the PNG is as wide, and as high as its panels.
pub const PANEL_SIZE: (u32, u32) = (1000, 650);

/// The colour of the Pareto front's markers and staircase.
pub const PARETO_COLOUR: RGBColor = RGBColor(214, 39, 40);
/// The colour of the markers of dominated configurations.
pub const OTHER_COLOUR: RGBColor = RGBColor(31, 119, 180);

const TEXT_COLOUR: RGBColor = RGBColor(20, 20, 20);
const JND_COLOUR: RGBColor = RGBColor(90, 90, 90);
const MARKER_RADIUS: i32 = 5;

/// Every text is set in the embedded font whatever family it names; this one is what we name.
const FONT_FAMILY: &str = "sans-serif";

/// One benchmarked configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotPoint {
    /// Shown beside the marker, e.g. "lut 1024x256 half (default)" or "spectral:81".
    pub label: String,
    /// Its cost (log scale), e.g. GPU ns per film evaluation.
    pub x: f64,
    /// Its CIEDE2000 error (log scale), e.g. the worst difference from the 1 nm spectral reference.
    pub y: f64,
    /// Whether the point is on the Pareto front (no other point is both faster and more accurate).
    pub pareto: bool,
}

/// One chart of the plot: its title, what its axes show, and its points.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    pub title: String,
    pub x_desc: String,
    pub y_desc: String,
    pub points: Vec<PlotPoint>,
}

#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("cannot plot {path}: panel {panel:?} has no points to plot")]
    NoPoints { path: PathBuf, panel: String },
    #[error("cannot plot {path}: no panels to plot")]
    NoPanels { path: PathBuf },
    #[error(
        "cannot plot {path}: in panel {panel:?}, point {index} ({label:?}) has {field} = {value}, which \
         a log axis cannot show (it must be finite and > 0)"
    )]
    InvalidPoint {
        path: PathBuf,
        panel: String,
        index: usize,
        label: String,
        field: &'static str,
        value: f64,
    },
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

/// Draws `panels` one above the other and writes them to `path` as a PNG, each panel
/// [`PANEL_SIZE`]. Points must have finite, positive `x` and `y` (both axes are logarithmic); the
/// first that does not is reported in the error, and nothing is written.
pub fn plot_png(panels: &[Panel], path: &Path) -> Result<(), PlotError> {
    if panels.is_empty() {
        return Err(PlotError::NoPanels { path: path.to_owned() });
    }
    for panel in panels {
        if panel.points.is_empty() {
            return Err(PlotError::NoPoints { path: path.to_owned(), panel: panel.title.clone() });
        }
        for (index, p) in panel.points.iter().enumerate() {
            for (field, value) in [("x", p.x), ("y", p.y)] {
                if !(value.is_finite() && value > 0.0) {
                    return Err(PlotError::InvalidPoint {
                        path: path.to_owned(),
                        panel: panel.title.clone(),
                        index,
                        label: p.label.clone(),
                        field,
                        value,
                    });
                }
            }
        }
    }
    let font = canvas::embedded_font().ok_or_else(|| PlotError::Font { path: path.to_owned() })?;

    let (w, h) = (PANEL_SIZE.0, PANEL_SIZE.1 * panels.len() as u32);
    let mut rgb = vec![0u8; w as usize * h as usize * 3];
    draw::draw(panels, Canvas { inner: BitMapBackend::with_buffer(&mut rgb, (w, h)), font })
        .map_err(|message| PlotError::Draw { path: path.to_owned(), message })?;

    let img = image::RgbImage::from_raw(w, h, rgb).expect("buffer is sized for the plot");
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|source| PlotError::Encode { path: path.to_owned(), source })?;
    thinfilm_bake::atomic_file::write_atomically(path, &png)
        .map_err(|source| PlotError::Write { path: path.to_owned(), source })
}

#[cfg(test)]
mod tests {
    use super::axes::{log_range, log_ticks, tick_label};
    use super::*;
    use image::GenericImageView;

    fn panel(title: &str, points: Vec<PlotPoint>) -> Panel {
        Panel { title: title.into(), x_desc: "cost".into(), y_desc: "error".into(), points }
    }

    fn sample() -> Vec<PlotPoint> {
        let p =
            |label: &str, x: f64, y: f64, pareto: bool| PlotPoint { label: label.to_string(), x, y, pareto };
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
        let frames: Vec<PlotPoint> =
            sample().into_iter().map(|p| PlotPoint { x: p.x * 10.0, y: p.y * 3.0, ..p }).collect();
        plot_png(&[panel("film methods", sample()), panel("images", frames)], &path).unwrap();

        let img = image::open(&path).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), (PANEL_SIZE.0, 2 * PANEL_SIZE.1));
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
        // Each panel is drawn in its own half: both have their markers and text.
        for half in 0..2 {
            let y0 = half * PANEL_SIZE.1;
            let view = img.view(0, y0, PANEL_SIZE.0, PANEL_SIZE.1);
            let dark = view.pixels().filter(|(_, _, p)| p.0.iter().all(|&c| c < 80)).count();
            assert!(dark > 1000, "panel {half}: only {dark} dark pixels");
        }
        // Nothing but the plot in the directory: the temporary file was renamed, not left.
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn refuses_points_a_log_axis_cannot_show() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("plot.png");
        for (index, x, y, field) in [
            (2, 0.0, 1.0, "x"),
            (5, -3.0, 1.0, "x"),
            (0, f64::NAN, 1.0, "x"),
            (7, f64::INFINITY, 1.0, "x"),
            (3, 10.0, 0.0, "y"),
            (4, 10.0, f64::NAN, "y"),
            (6, 10.0, -1.0, "y"),
        ] {
            let mut points = sample();
            points[index].x = x;
            points[index].y = y;
            let e = plot_png(&[panel("good", sample()), panel("bad", points.clone())], &path).unwrap_err();
            match &e {
                PlotError::InvalidPoint { panel, index: i, label, field: f, .. } => {
                    assert_eq!(
                        (panel.as_str(), *i, label.as_str(), *f),
                        ("bad", index, points[index].label.as_str(), field)
                    );
                }
                other => panic!("unexpected error {other:?}"),
            }
            let msg = e.to_string();
            assert!(msg.contains(&points[index].label) && msg.contains("plot.png"), "{msg}");
            assert!(!path.exists());
        }
        assert!(matches!(plot_png(&[], &path), Err(PlotError::NoPanels { .. })));
        let e = plot_png(&[panel("good", sample()), panel("empty", vec![])], &path).unwrap_err();
        assert!(matches!(&e, PlotError::NoPoints { panel, .. } if panel == "empty"), "{e:?}");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn a_missing_directory_is_an_error_and_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("no-such-dir").join("plot.png");
        let e = plot_png(&[panel("t", sample())], &path).unwrap_err();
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
        let one = vec![PlotPoint { label: "only".into(), x: 50.0, y: 0.5, pareto: true }];
        plot_png(&[panel("one point", one)], &path).unwrap();
        assert_eq!(image::open(&path).unwrap().dimensions(), PANEL_SIZE);
    }
}
