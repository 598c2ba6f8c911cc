//! The benchmark's report as a CSV table, markdown tables and the time-against-error plot.

use crate::methods::Row;
use crate::plot::{self, PlotPoint};
use crate::{BenchError, Report};
use std::path::Path;

/// Whether no other row is both cheaper per GPU evaluation and lower in max error.
fn on_pareto_front(r: &Row, rows: &[Row]) -> bool {
    !rows.iter().any(|o| o.gpu_ns < r.gpu_ns && o.error[2] < r.error[2])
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

fn cells(r: &Row, rows: &[Row]) -> [String; 9] {
    [
        r.method.clone(),
        format!("{:.1}", r.cpu_ns),
        format!("{:.2}", r.gpu_ns),
        format!("{:.0}", r.frame_ms[0]),
        format!("{:.0}", r.frame_ms[1]),
        format!("{:.3}", r.error[0]),
        format!("{:.3}", r.error[1]),
        format!("{:.3}", r.error[2]),
        if on_pareto_front(r, rows) { "yes" } else { "" }.to_string(),
    ]
}

/// The film methods' table as CSV.
pub fn csv(rows: &[Row]) -> String {
    let mut out = HEADER.join(",") + "\n";
    for r in rows {
        out += &(cells(r, rows).join(",") + "\n");
    }
    out
}

fn table(header: &[&str], rows: impl Iterator<Item = Vec<String>>) -> String {
    let mut out = format!("| {} |\n|{}\n", header.join(" | "), "---|".repeat(header.len()));
    for cells in rows {
        out += &format!("| {} |\n", cells.join(" | "));
    }
    out
}

/// The three tables as markdown.
pub fn markdown(report: &Report) -> String {
    let rows = &report.methods;
    let methods = table(&HEADER, rows.iter().map(|r| cells(r, rows).to_vec()));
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
    format!("{methods}\n{scaling}\n{skips}")
}

/// The plot of GPU time per evaluation against max error, one point per method and size.
pub fn plot(report: &Report, adapter: &str, path: &Path) -> Result<(), BenchError> {
    let rows = &report.methods;
    let points: Vec<PlotPoint> = rows
        .iter()
        .map(|r| PlotPoint {
            label: r.method.clone(),
            ns_per_eval: r.gpu_ns,
            max_de: r.error[2],
            pareto: on_pareto_front(r, rows),
        })
        .collect();
    plot::plot_png(&points, &format!("film methods on {adapter}: time against error"), path)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(gpu_ns: f64, max: f64) -> Row {
        Row { method: String::new(), cpu_ns: 0.0, gpu_ns, frame_ms: [0.0; 2], error: [0.0, 0.0, max] }
    }

    #[test]
    fn the_pareto_front_keeps_only_undominated_methods() {
        let rows = [row(10.0, 1.0), row(20.0, 0.5), row(30.0, 0.7), row(5.0, 3.0)];
        let front: Vec<bool> = rows.iter().map(|r| on_pareto_front(r, &rows)).collect();
        assert_eq!(front, [true, true, false, true]);
    }
}
