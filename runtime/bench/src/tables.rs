//! The benchmark's report as a CSV table, markdown tables and the time-against-error plot.

use crate::image::{transport_name, ImageRow};
use crate::methods::Row;
use crate::plot::{self, Panel, PlotPoint};
use crate::{BenchError, Report};
use std::path::Path;
use thinfilm_render::image_scenes::image_scenes;

/// For each (cost, error), whether no other point is at most as costly and as far off, and less
/// in one of them: of configurations equal in error (the LUT sizes in the image), only the cheapest.
fn pareto_front(points: &[(f64, f64)]) -> Vec<bool> {
    let dominates = |(oc, oe): (f64, f64), (c, e): (f64, f64)| oc <= c && oe <= e && (oc < c || oe < e);
    points.iter().map(|&p| !points.iter().any(|&o| dominates(o, p))).collect()
}

/// The film methods' front: GPU ns per evaluation against max error.
fn methods_front(rows: &[Row]) -> Vec<bool> {
    pareto_front(&rows.iter().map(|r| (r.gpu_ns, r.error[2])).collect::<Vec<_>>())
}

/// The image-level front: GPU ms per frame against image p99.
fn image_front(rows: &[ImageRow]) -> Vec<bool> {
    pareto_front(&rows.iter().map(|r| (r.frame_ms, r.p99())).collect::<Vec<_>>())
}

const HEADER: [&str; 9] = [
    "method",
    "CPU ns/eval",
    "GPU ns/eval",
    "GPU ms/frame 1280x720",
    "GPU ms/frame 1920x1080",
    "dE2000 mean",
    "p99",
    "max",
    "Pareto front (GPU ns, max dE)",
];

fn cells(r: &Row, on_front: bool) -> [String; 9] {
    [
        r.method.clone(),
        format!("{:.1}", r.cpu_ns),
        format!("{:.2}", r.gpu_ns),
        format!("{:.0}", r.frame_ms[0]),
        format!("{:.0}", r.frame_ms[1]),
        format!("{:.3}", r.error[0]),
        format!("{:.3}", r.error[1]),
        format!("{:.3}", r.error[2]),
        yes(on_front),
    ]
}

fn yes(on_front: bool) -> String {
    if on_front { "yes" } else { "" }.to_string()
}

const IMAGE_CSV_HEADER: [&str; 8] = [
    "image interior dE2000 mean",
    "image interior p99",
    "image interior max",
    "image rim dE2000 mean",
    "image rim p99",
    "image rim max",
    "image luminance bias",
    "Pareto front (GPU ms/frame, image p99)",
];

/// Every configuration as CSV, one row each: the film methods' columns (empty for the transport
/// options, which only the frame and image columns measure), then the image error, worst over the
/// scenes.
pub fn csv(report: &Report) -> String {
    // The csv writer quotes the cells that hold commas ("s and p apart, 6 bounces").
    let mut out = csv::Writer::from_writer(Vec::new());
    let header =
        ["method", "transport"].into_iter().chain(HEADER[1..].iter().copied()).chain(IMAGE_CSV_HEADER);
    out.write_record(header).expect("writing to memory");
    let (methods, image) = (&report.methods, &report.image);
    let (methods_front, image_front) = (methods_front(methods), image_front(image));
    for (i, r) in image.iter().enumerate() {
        let mut row = vec![r.name.clone(), transport_name(r.transport)];
        match methods.get(i) {
            Some(m) => row.extend(cells(m, methods_front[i]).into_iter().skip(1)),
            None => {
                row.extend([String::new(), String::new(), format!("{:.0}", r.frame_ms)]);
                row.extend(std::iter::repeat_n(String::new(), HEADER.len() - 4));
            }
        }
        let w = r.worst();
        row.extend(w.interior.iter().chain(&w.rim).map(|v| format!("{v:.3}")));
        row.push(format!("{:.4}", w.luminance_bias));
        row.push(yes(image_front[i]));
        out.write_record(&row).expect("writing to memory");
    }
    String::from_utf8(out.into_inner().expect("writing to memory")).expect("the cells are UTF-8")
}

/// "mean / p99 / max".
fn three(v: [f64; 3]) -> String {
    format!("{:.3} / {:.3} / {:.3}", v[0], v[1], v[2])
}

fn bias(v: f64) -> String {
    format!("{:+.2}%", 100.0 * v)
}

/// The image error of every configuration, worst over the scenes, beside its frame time; then
/// each scene's.
fn image_tables(rows: &[ImageRow]) -> String {
    let front = image_front(rows);
    let worst = table(
        &[
            "configuration",
            "transport",
            "GPU ms/frame 1280x720",
            "interior dE2000 mean / p99 / max",
            "rim mean / p99 / max",
            "luminance bias",
            "Pareto front (GPU ms/frame, image p99)",
        ],
        rows.iter().zip(&front).map(|(r, &on_front)| {
            let w = r.worst();
            vec![
                r.name.clone(),
                transport_name(r.transport),
                format!("{:.0}", r.frame_ms),
                three(w.interior),
                three(w.rim),
                bias(w.luminance_bias),
                yes(on_front),
            ]
        }),
    );
    let scenes = image_scenes();
    let per_scene = table(
        &[
            "scene",
            "configuration",
            "interior dE2000 mean / p99 / max",
            "rim mean / p99 / max",
            "luminance bias",
        ],
        scenes.iter().enumerate().flat_map(|(k, scene)| {
            rows.iter().map(move |r| {
                let e = &r.scenes[k];
                vec![
                    scene.name.to_string(),
                    r.name.clone(),
                    three([e.interior.mean, e.interior.p99, e.interior.max]),
                    three([e.rim.mean, e.rim.p99, e.rim.max]),
                    bias(e.luminance_bias),
                ]
            })
        }),
    );
    format!("{worst}\n{per_scene}")
}

fn table(header: &[&str], rows: impl Iterator<Item = Vec<String>>) -> String {
    let mut out = format!("| {} |\n|{}\n", header.join(" | "), "---|".repeat(header.len()));
    for cells in rows {
        out += &format!("| {} |\n", cells.join(" | "));
    }
    out
}

/// The tables as markdown: the film methods, the image error (worst, then per scene), the
/// scaling and the skips.
pub fn markdown(report: &Report) -> String {
    let rows = &report.methods;
    let front = methods_front(rows);
    let methods = table(&HEADER, rows.iter().zip(front).map(|(r, on_front)| cells(r, on_front).to_vec()));
    let image = image_tables(&report.image);
    let scaling = table(
        &[
            "bubbles",
            "pixels meeting a film",
            "pixels in covered tiles",
            "GPU ms/frame 1920x1080",
            "ms per megapixel of film",
        ],
        report.scaling.iter().map(|s| {
            vec![
                s.bubbles.to_string(),
                format!("{:.1}%", s.film * 100.0),
                format!("{:.1}%", s.covered * 100.0),
                format!("{:.0}", s.frame_ms),
                format!("{:.0}", s.frame_ms / (s.film * 1920.0 * 1080.0 / 1e6)),
            ]
        }),
    );
    let skips = table(
        &["skip", "case", "without", "with", "gain"],
        report.skips.iter().map(|s| {
            vec![
                s.skip.to_string(),
                s.case.clone(),
                format!("{:.0} {}", s.without, s.unit),
                format!("{:.0} {}", s.with, s.unit),
                format!("{:.1}x", s.without / s.with),
            ]
        }),
    );
    format!("{methods}\n{image}\n{scaling}\n{skips}")
}

/// The plot: GPU time per evaluation against the film's max error, one point per method and
/// size; below it, GPU time per frame against the image's p99, one point per configuration.
pub fn plot(report: &Report, adapter: &str, path: &Path) -> Result<(), BenchError> {
    let points = |labels_costs_errors: Vec<(String, f64, f64)>| -> Vec<PlotPoint> {
        let front = pareto_front(&labels_costs_errors.iter().map(|&(_, x, y)| (x, y)).collect::<Vec<_>>());
        labels_costs_errors
            .into_iter()
            .zip(front)
            .map(|((label, x, y), pareto)| PlotPoint { label, x, y, pareto })
            .collect()
    };
    let films = Panel {
        title: format!("film methods on {adapter}: time against error"),
        x_desc: "GPU time per film evaluation (ns, log scale)".into(),
        y_desc: "max ΔE2000 vs 1 nm spectral reference (log scale)".into(),
        points: points(report.methods.iter().map(|r| (r.method.clone(), r.gpu_ns, r.error[2])).collect()),
    };
    let images = Panel {
        title: format!("the image against the ground truth, on {adapter}"),
        x_desc: "GPU ms per frame, 1280x720, 1 sample (log scale)".into(),
        y_desc: "image p99 ΔE2000, worst scene, interior or rim (log scale)".into(),
        points: points(report.image.iter().map(|r| (r.name.clone(), r.frame_ms, r.p99())).collect()),
    };
    plot::plot_png(&[films, images], path)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pareto_front_keeps_only_undominated_points() {
        let front = pareto_front(&[(10.0, 1.0), (20.0, 0.5), (30.0, 0.7), (5.0, 3.0)]);
        assert_eq!(front, [true, true, false, true]);
        // A tie in error goes to the cheaper, a tie in cost to the more accurate; equals both stay.
        let front = pareto_front(&[(10.0, 1.0), (12.0, 1.0), (10.0, 2.0), (10.0, 1.0)]);
        assert_eq!(front, [true, false, false, true]);
    }

    #[test]
    fn the_csv_has_one_field_per_column_though_cells_hold_commas() {
        use thinfilm_render::image_error::{ImageError, RegionError};
        use thinfilm_render::trace::Transport;
        let region = RegionError { pixels: 4, mean: 0.5, p99: 1.0, max: 2.0 };
        let error = ImageError { interior: region, rim: region, luminance_bias: 0.01 };
        let image_row = |name: &str, transport| ImageRow {
            name: name.into(),
            transport,
            frame_ms: 100.0,
            scenes: vec![error],
        };
        let report = Report {
            methods: vec![Row {
                method: "lut".into(),
                cpu_ns: 1.0,
                gpu_ns: 2.0,
                frame_ms: [100.0, 200.0],
                error: [0.1, 0.2, 0.3],
            }],
            image: vec![image_row("lut", Transport::DEFAULT), image_row("lut, simple", Transport::SIMPLE)],
            scaling: Vec::new(),
            skips: Vec::new(),
        };
        let text = csv(&report);
        let mut reader = csv::Reader::from_reader(text.as_bytes());
        let columns = reader.headers().unwrap().len();
        let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
        assert_eq!(rows.len(), 2);
        assert!(rows.iter().all(|r| r.len() == columns), "{text}");
        assert_eq!(&rows[1][0], "lut, simple");
        assert_eq!(&rows[1][1], transport_name(Transport::SIMPLE));
    }
}
