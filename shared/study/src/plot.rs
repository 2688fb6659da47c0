//! Charts: bar charts like the paper's Figs. 5–6 (one panel per metric, one bar per method
//! (mean) with a whisker over the 95 % interval of the mean, Student's t, and the sample count in
//! the caption) and scatter plots with reference lines; written as SVG and PNG.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::metrics::METRICS;
use crate::study::SummaryRow;
use crate::StudyError;

/// Font used by every figure (registered once from DejaVu Sans; `fonts-dejavu-core`).
pub const FONT_PATH: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

/// Registers the figure font; call once before drawing.
pub fn register_font() -> Result<(), StudyError> {
    let bytes = std::fs::read(FONT_PATH).map_err(|source| StudyError::Io {
        path: FONT_PATH.into(),
        source,
    })?;
    let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
    plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).map_err(|_| StudyError::Draw {
        path: FONT_PATH.into(),
        message: "not a usable TrueType font".into(),
    })
}

/// Student's t quantile 0.975 for `df` degrees of freedom (tabulated to 30, then the normal's
/// 1.96 plus the first-order correction 2.4 / df, within 0.5 % beyond 30).
pub fn t975(df: usize) -> f64 {
    const T: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145,
        2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048,
        2.045, 2.042,
    ];
    match df {
        0 => f64::INFINITY,
        1..=30 => T[df - 1],
        _ => 1.96 + 2.4 / df as f64,
    }
}

/// The 95 % interval of the mean of a row (mean ± t · std / √n).
fn interval(r: &SummaryRow) -> (f64, f64) {
    let half = if r.n >= 2 {
        t975(r.n - 1) * r.std / (r.n as f64).sqrt()
    } else {
        0.0
    };
    (r.mean - half, r.mean + half)
}

/// A figure drawn the same way into any backend (SVG and PNG).
pub(crate) trait Figure {
    /// Draws the whole figure into `root`.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

/// Writes `<stem>.svg` and `<stem>.png` of `figure` into `dir`, `size` in pixels.
pub(crate) fn write_figure(
    dir: &Path,
    stem: &str,
    size: (u32, u32),
    figure: &impl Figure,
) -> Result<(), StudyError> {
    let err = |p: &Path| {
        let path = p.display().to_string();
        move |message| StudyError::Draw { path, message }
    };
    let svg = dir.join(format!("{stem}.svg"));
    figure
        .draw(&SVGBackend::new(&svg, size).into_drawing_area())
        .map_err(err(&svg))?;
    let png = dir.join(format!("{stem}.png"));
    figure
        .draw(&BitMapBackend::new(&png, size).into_drawing_area())
        .map_err(err(&png))?;
    Ok(())
}

/// The legend's mark for a line series: a 20 px stroke of `colour`.
pub(crate) fn legend_line(colour: RGBColor) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
}

/// Draws the series' legend at `position` on a translucent white box with a black border.
pub(crate) fn draw_legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .draw()
        .map_err(|e| e.to_string())
}

const METHOD_COLOURS: [RGBColor; 4] = [
    RGBColor(150, 150, 150),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 158, 115),
];

/// A metric's name and the unit of its axis.
fn metric_label(metric: &str) -> (&'static str, &'static str) {
    match metric {
        "reba_minus_1" => ("REBA − 1", "REBA score − 1"),
        "static_effort_nm2" => ("static effort", "Σ τ² of the hand load, (N·m)²"),
        "spine_loading_nm2" => ("spine loading", "Σ τ² over the spine, (N·m)²"),
        "joint_limit_violation_rad" => ("joint-limit violation", "Σ beyond the ranges, rad"),
        _ => ("?", ""),
    }
}

fn draw_bars<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    scenario: &str,
    rows: &[SummaryRow],
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (top, body) = root.split_vertically(40);
    top.titled(title, ("sans-serif", 22)).map_err(|e| e.to_string())?;
    let panels = body.split_evenly((1, METRICS.len()));
    let methods = ["none", "first", "average", "coupled"];
    for (panel, metric) in panels.iter().zip(METRICS) {
        let of: Vec<&SummaryRow> = methods
            .iter()
            .filter_map(|m| {
                rows.iter()
                    .find(|r| r.scenario == scenario && r.method == *m && r.metric == metric)
            })
            .collect();
        let ymax = of.iter().map(|r| interval(r).1).fold(1e-9, f64::max) * 1.15;
        let n = of.first().map_or(0, |r| r.n);
        let (name, unit) = metric_label(metric);
        let caption = format!("{name} (n = {n}; mean, 95 % interval)");
        let mut chart = ChartBuilder::on(panel)
            .caption(caption, ("sans-serif", 14))
            .margin(8)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(-0.5f64..(methods.len() as f64 - 0.5), 0.0..ymax)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(methods.len())
            .x_label_formatter(&|x| {
                let i = x.round();
                if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < methods.len() {
                    methods[i as usize].to_owned()
                } else {
                    String::new()
                }
            })
            .label_style(("sans-serif", 12))
            .x_desc("method")
            .y_desc(unit)
            .axis_desc_style(("sans-serif", 13))
            .draw()
            .map_err(|e| e.to_string())?;
        for (i, r) in of.iter().enumerate() {
            let x = i as f64;
            let colour = METHOD_COLOURS[i];
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x - 0.35, 0.0), (x + 0.35, r.mean)],
                    colour.filled(),
                )))
                .map_err(|e| e.to_string())?;
            let (lo, hi) = interval(r);
            let lo = lo.max(0.0);
            // The whisker with its caps.
            let whisker = [
                vec![(x, lo), (x, hi)],
                vec![(x - 0.1, lo), (x + 0.1, lo)],
                vec![(x - 0.1, hi), (x + 0.1, hi)],
            ];
            chart
                .draw_series(
                    whisker
                        .into_iter()
                        .map(|p| PathElement::new(p, BLACK.stroke_width(2))),
                )
                .map_err(|e| e.to_string())?;
        }
    }
    root.present().map_err(|e| e.to_string())
}

/// One scenario's bars, drawn by [`draw_bars`].
struct Bars<'a> {
    title: &'a str,
    scenario: &'a str,
    rows: &'a [SummaryRow],
}

impl Figure for Bars<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        draw_bars(root, self.title, self.scenario, self.rows)
    }
}

/// Writes `<stem>.svg` and `<stem>.png` for one scenario's rows.
pub fn bar_chart(
    dir: &Path,
    stem: &str,
    title: &str,
    scenario: &str,
    rows: &[SummaryRow],
) -> Result<(), StudyError> {
    let bars = Bars {
        title,
        scenario,
        rows,
    };
    write_figure(dir, stem, (1400, 420), &bars)
}

/// A scatter plot of `points` (x, y) with its axis labels and, if given, dashed horizontal lines
/// at `targets` (y value, label); written as `<stem>.svg` and `<stem>.png`.
pub struct Scatter<'a> {
    /// Title above the plot.
    pub title: &'a str,
    /// Label of the x axis, with its unit.
    pub x_label: &'a str,
    /// Label of the y axis, with its unit.
    pub y_label: &'a str,
    /// The points.
    pub points: &'a [(f64, f64)],
    /// Horizontal reference lines: y value and label.
    pub targets: &'a [(f64, &'a str)],
}

fn draw_scatter<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, s: &Scatter) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let xmax = s.points.iter().map(|p| p.0).fold(1e-9, f64::max);
    let ymax = s
        .points
        .iter()
        .map(|p| p.1)
        .chain(s.targets.iter().map(|t| t.0))
        .fold(1e-9, f64::max)
        * 1.1;
    let mut chart = ChartBuilder::on(root)
        .caption(s.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..xmax, 0.0..ymax)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(s.x_label)
        .y_desc(s.y_label)
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|e| e.to_string())?;
    chart
        .draw_series(
            s.points
                .iter()
                .map(|&p| Circle::new(p, 2, METHOD_COLOURS[2].filled())),
        )
        .map_err(|e| e.to_string())?;
    for (i, &(y, label)) in s.targets.iter().enumerate() {
        let colour = METHOD_COLOURS[1 + (i % 3)];
        chart
            .draw_series(DashedLineSeries::new(
                [(0.0, y), (xmax, y)],
                6,
                4,
                colour.stroke_width(2),
            ))
            .map_err(|e| e.to_string())?
            .label(label)
            .legend(legend_line(colour));
    }
    if !s.targets.is_empty() {
        draw_legend(&mut chart, SeriesLabelPosition::MiddleRight)?;
    }
    root.present().map_err(|e| e.to_string())
}

impl Figure for Scatter<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        draw_scatter(root, self)
    }
}

/// Writes `<stem>.svg` and `<stem>.png` of scatter plot `s` into `dir`.
pub fn scatter_chart(dir: &Path, stem: &str, s: &Scatter) -> Result<(), StudyError> {
    write_figure(dir, stem, (1000, 420), s)
}

#[cfg(test)]
mod tests {
    /// The tabulated quantiles and the large-df approximation agree with the known values.
    #[test]
    fn t_quantiles() {
        assert_eq!(super::t975(9), 2.262);
        assert!((super::t975(49) - 2.0096).abs() < 0.005);
        assert!((super::t975(1000) - 1.962).abs() < 0.002);
    }
}
