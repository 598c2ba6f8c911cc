//! The plot itself: axes, the just-noticeable line, the Pareto staircase, markers, labels and legend.

use super::axes::{log_range, log_ticks, tick_label};
use super::canvas::{font, Canvas};
use super::placement::{least_crowded, Rect};
use super::{Panel, PlotPoint, JND_COLOUR, MARKER_RADIUS, OTHER_COLOUR, PARETO_COLOUR};
use plotters::coord::combinators::{LogCoord, WithKeyPoints};
use plotters::coord::Shift;
use plotters::prelude::*;

type DrawResult<T> = Result<T, String>;

type LogLog = Cartesian2d<WithKeyPoints<LogCoord<f64>>, WithKeyPoints<LogCoord<f64>>>;

// What labels and the legend should keep off, weighted: markers most, lines least.
const MARKER: i64 = 20;
const TEXT: i64 = 10;
const LINE: i64 = 3;

fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

pub(super) fn draw(panels: &[Panel], canvas: Canvas<'_>) -> DrawResult<()> {
    let root = canvas.into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    for (panel, area) in panels.iter().zip(root.split_evenly((panels.len(), 1))) {
        draw_panel(&root, &area, panel)?;
    }
    root.present().map_err(err)?;
    Ok(())
}

/// One panel, its chart on `area`; text goes on `root`, in the canvas's own pixels, which is what
/// the chart's coordinates map to.
fn draw_panel(
    root: &DrawingArea<Canvas<'_>, Shift>,
    area: &DrawingArea<Canvas<'_>, Shift>,
    panel: &Panel,
) -> DrawResult<()> {
    let points = &panel.points[..];
    let mut chart = log_log_chart(area, panel)?;
    let x_range = chart.x_range();

    let (px, py) = chart.plotting_area().get_pixel_range();
    let bounds = Rect { x0: px.start + 2, y0: py.start + 2, x1: px.end - 2, y1: py.end - 2 };
    let marker_px: Vec<(i32, i32)> = points.iter().map(|p| chart.backend_coord(&(p.x, p.y))).collect();
    let (_, jnd_y) = chart.backend_coord(&(x_range.start, 1.0));
    // What labels and the legend should keep off, weighted: markers most, lines least.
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

    // The Pareto front as a staircase.
    let (front, stairs) = pareto_staircase(points);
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
    let jnd_candidates = beside_the_line(&bounds, jnd_y, jnd_size);
    let jnd_box = least_crowded(&jnd_candidates, &taken, &bounds);
    root.draw(&Text::new(jnd_text, (jnd_box.x0, jnd_box.y0), jnd_style)).map_err(err)?;
    taken.push((jnd_box, TEXT));

    draw_markers(&mut chart, points, &front)?;

    // The legend goes in whichever corner of the plot is least crowded.
    let legend = legend_entries(points, front.len());
    let legend_style = font(14.0);
    let row_h = 22;
    let mut text_w = 0;
    for (text, _, _) in &legend {
        text_w = text_w.max(root.estimate_text_size(text, &legend_style).map_err(err)?.0 as i32);
    }
    let (lw, lh) = (text_w + 48, row_h * legend.len() as i32 + 10);
    let legend_box = least_crowded(&corners(&bounds, lw, lh), &taken, &bounds);
    if !legend.is_empty() {
        taken.push((legend_box, TEXT));
    }

    draw_labels(root, points, &marker_px, &mut taken, &bounds)?;

    if !legend.is_empty() {
        draw_legend(root, legend_box, &legend, &legend_style, row_h)?;
    }
    Ok(())
}

/// The Pareto points in order of time, and the staircase through them: from each point along to
/// the next one's time, then down to its error, outlining the region the front dominates.
fn pareto_staircase(points: &[PlotPoint]) -> (Vec<&PlotPoint>, Vec<(f64, f64)>) {
    let mut front: Vec<&PlotPoint> = points.iter().filter(|p| p.pareto).collect();
    front.sort_by(|a, b| a.x.total_cmp(&b.x));
    let mut stairs = Vec::new();
    for (i, p) in front.iter().enumerate() {
        if i > 0 {
            stairs.push((p.x, front[i - 1].y));
        }
        stairs.push((p.x, p.y));
    }
    (front, stairs)
}

/// Where the dE 1 line's label may go: at either end of the line, above it first.
fn beside_the_line(bounds: &Rect, line_y: i32, size: (u32, u32)) -> [Rect; 4] {
    let (w, h) = (size.0 as i32, size.1 as i32);
    [
        Rect::at(bounds.x1 - 6 - w, line_y - h - 3, size),
        Rect::at(bounds.x0 + 6, line_y - h - 3, size),
        Rect::at(bounds.x1 - 6 - w, line_y + 4, size),
        Rect::at(bounds.x0 + 6, line_y + 4, size),
    ]
}

/// Where a marker's label may go: beside it, then at its corners, then above and below.
fn around_the_marker((x, y): (i32, i32), size: (u32, u32)) -> Vec<Rect> {
    let (w, h) = (size.0 as i32, size.1 as i32);
    let r = MARKER_RADIUS + 4;
    [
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
    .collect()
}

/// The plot's four inner corners, for a box of `w` x `h`.
fn corners(bounds: &Rect, w: i32, h: i32) -> [Rect; 4] {
    [
        Rect { x0: bounds.x1 - 8 - w, y0: bounds.y0 + 8, x1: bounds.x1 - 8, y1: bounds.y0 + 8 + h },
        Rect { x0: bounds.x0 + 8, y0: bounds.y1 - 8 - h, x1: bounds.x0 + 8 + w, y1: bounds.y1 - 8 },
        Rect { x0: bounds.x1 - 8 - w, y0: bounds.y1 - 8 - h, x1: bounds.x1 - 8, y1: bounds.y1 - 8 },
        Rect { x0: bounds.x0 + 8, y0: bounds.y0 + 8, x1: bounds.x0 + 8 + w, y1: bounds.y0 + 8 + h },
    ]
}

/// The legend's rows: (text, colour, whether it shows a line); only kinds of point the plot has.
fn legend_entries(points: &[PlotPoint], front_len: usize) -> Vec<(&'static str, RGBColor, bool)> {
    [
        (front_len > 1).then_some(("Pareto front", PARETO_COLOUR, true)),
        (front_len == 1).then_some(("Pareto optimal", PARETO_COLOUR, false)),
        points.iter().any(|p| !p.pareto).then_some(("dominated", OTHER_COLOUR, false)),
    ]
    .into_iter()
    .flatten()
    .collect()
}

fn draw_legend(
    root: &DrawingArea<Canvas<'_>, Shift>,
    b: Rect,
    legend: &[(&str, RGBColor, bool)],
    style: &TextStyle,
    row_h: i32,
) -> DrawResult<()> {
    root.draw(&Rectangle::new([(b.x0, b.y0), (b.x1, b.y1)], WHITE.mix(0.9).filled())).map_err(err)?;
    root.draw(&Rectangle::new([(b.x0, b.y0), (b.x1, b.y1)], RGBColor(160, 160, 160))).map_err(err)?;
    for (i, (text, colour, line)) in legend.iter().enumerate() {
        let cy = b.y0 + 5 + row_h * i as i32 + row_h / 2;
        if *line {
            root.draw(&PathElement::new([(b.x0 + 8, cy), (b.x0 + 34, cy)], colour.stroke_width(2)))
                .map_err(err)?;
        }
        root.draw(&Circle::new((b.x0 + 21, cy), MARKER_RADIUS, colour.filled())).map_err(err)?;
        let th = root.estimate_text_size(text, style).map_err(err)?.1 as i32;
        root.draw(&Text::new(*text, (b.x0 + 42, cy - th / 2), style.clone())).map_err(err)?;
    }
    Ok(())
}

/// Both axes logarithmic, padded around the data, with their grid and descriptions drawn.
fn log_log_chart<'a, 'b>(
    area: &'a DrawingArea<Canvas<'b>, Shift>,
    panel: &Panel,
) -> DrawResult<ChartContext<'a, Canvas<'b>, LogLog>> {
    let points = &panel.points;
    // The right-hand padding leaves room for labels of the slowest configurations.
    let xd = log_range(points.iter().map(|p| p.x), 0.15, 0.3, 1.0);
    // dE 1 is always on the axis: it is the line the rest of the plot is read against.
    let yd = log_range(points.iter().map(|p| p.y).chain([1.0]), 0.2, 0.2, 1.0);
    let (x_bold, x_light) = log_ticks(&xd);
    let (y_bold, y_light) = log_ticks(&yd);
    let x_range = 10f64.powf(xd.start)..10f64.powf(xd.end);
    let y_range = 10f64.powf(yd.start)..10f64.powf(yd.end);

    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, font(22.0))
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
        .x_desc(panel.x_desc.as_str())
        .y_desc(panel.y_desc.as_str())
        .draw()
        .map_err(err)?;
    Ok(chart)
}

/// Labels: the front first, each beside its marker wherever it overlaps least.
fn draw_labels(
    root: &DrawingArea<Canvas<'_>, Shift>,
    points: &[PlotPoint],
    marker_px: &[(i32, i32)],
    taken: &mut Vec<(Rect, i64)>,
    bounds: &Rect,
) -> DrawResult<()> {
    let label_style = font(13.0);
    let order = (0..points.len())
        .filter(|&i| points[i].pareto)
        .chain((0..points.len()).filter(|&i| !points[i].pareto));
    for i in order {
        let size = root.estimate_text_size(&points[i].label, &label_style).map_err(err)?;
        let place = least_crowded(&around_the_marker(marker_px[i], size), taken, bounds);
        root.draw(&Text::new(points[i].label.as_str(), (place.x0, place.y0), label_style.clone()))
            .map_err(err)?;
        taken.push((place, TEXT));
    }
    Ok(())
}

/// Markers: dominated points in blue, the front in the Pareto colour on top.
fn draw_markers(
    chart: &mut ChartContext<'_, Canvas<'_>, LogLog>,
    points: &[PlotPoint],
    front: &[&PlotPoint],
) -> DrawResult<()> {
    chart
        .draw_series(
            points
                .iter()
                .filter(|p| !p.pareto)
                .map(|p| Circle::new((p.x, p.y), MARKER_RADIUS, OTHER_COLOUR.filled().stroke_width(1))),
        )
        .map_err(err)?;
    chart
        .draw_series(front.iter().map(|p| Circle::new((p.x, p.y), MARKER_RADIUS, PARETO_COLOUR.filled())))
        .map_err(err)?;
    Ok(())
}
