//! Log-log charts as SVG (plotters' SVG backend, which writes text as SVG
//! `<text>` and needs no font library) with their data as CSV: what
//! `mcvar chart` and the figure panels write.
//!
//! A [`Chart`] is a title, axis labels and named series; [`write_svg`] lays
//! out one or more charts side by side in one file, [`write_csv`] writes the
//! same numbers as `chart,series,x,y` rows, so every plotted point can be
//! read back exactly. Both are made in memory and written whole by
//! [`crate::io::output::write_file`].

use crate::error::Result;
use crate::io::output::output_error;
use plotters::prelude::*;
use std::fmt::Write as _;
use std::path::Path;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// Markers joined by a line.
    LineMarkers,
    /// A line without markers (bounds, guides).
    Line,
    /// A dashed line (theory, iso-efficiency guides).
    Dashed,
}

/// One named curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// The legend entry.
    pub name: String,
    /// (x, y) points; non-positive or non-finite values are left out of the plot.
    pub points: Vec<(f64, f64)>,
    /// How it is drawn.
    pub style: Style,
    /// Some(k): drawn in the k-th colour of [`ACCENTS`] (cycling) instead of
    /// the next colour of the palette: the samplers `reproduce --with` adds,
    /// so that each keeps one colour, apart from the paper's samplers',
    /// whichever others run beside it.
    pub accent: Option<usize>,
}

/// A log-log chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// The caption.
    pub title: String,
    /// The x axis label.
    pub x_label: String,
    /// The y axis label.
    pub y_label: String,
    /// The curves.
    pub series: Vec<Series>,
}

/// A colour per series, cycling: a palette distinguishable in print.
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The colours of accented series ([`Series::accent`]), in order: black,
/// then dark shades none of [`PALETTE`] is near (in its order: the first
/// `--with` sampler black, the second dark teal, …).
pub const ACCENTS: [RGBColor; 6] = [
    RGBColor(0, 0, 0),
    RGBColor(0, 95, 95),
    RGBColor(128, 0, 64),
    RGBColor(85, 85, 0),
    RGBColor(40, 40, 120),
    RGBColor(150, 60, 0),
];

/// Tick labels for a log axis: plain numbers from 0.01 to 99999, else
/// mantissa-free powers of ten like `1e-8`.
pub fn tick_label(v: f64) -> String {
    if v <= 0.0 || !v.is_finite() {
        return String::new();
    }
    let e = v.log10();
    if (e - e.round()).abs() < 1e-9 {
        let e = e.round() as i32;
        if (-2..=4).contains(&e) {
            format!("{}", 10f64.powi(e))
        } else {
            format!("1e{e}")
        }
    } else if (0.01..1e5).contains(&v) {
        format!("{}", (v * 1000.0).round() / 1000.0)
    } else {
        format!("{v:.0e}")
    }
}

/// The smallest range of whole decades holding every positive finite value.
fn decades(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| *v > 0.0 && v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return None;
    }
    let lo = 10f64.powf(lo.log10().floor());
    let mut hi = 10f64.powf(hi.log10().ceil());
    if hi <= lo {
        hi = lo * 10.0;
    }
    Some((lo, hi))
}

/// Draws `charts` side by side (one row) into an SVG file of `width` ×
/// `height` pixels per chart.
pub fn write_svg(charts: &[Chart], path: &Path, width: u32, height: u32) -> Result<()> {
    write_svg_grid(charts, charts.len(), path, width, height)
}

/// Draws `charts` in rows of `cols` (row by row) into an SVG file of
/// `width` × `height` pixels per chart.
pub fn write_svg_grid(
    charts: &[Chart],
    cols: usize,
    path: &Path,
    width: u32,
    height: u32,
) -> Result<()> {
    write_grid(charts, cols, path, (width, height), Axes::LogLog)
}

/// Draws `charts` on `axes` and writes the SVG file.
fn write_grid(
    charts: &[Chart],
    cols: usize,
    path: &Path,
    size: (u32, u32),
    axes: Axes,
) -> Result<()> {
    let mut text = String::new();
    draw_grid(charts, cols, path, size, axes, &mut text)?;
    crate::io::output::write_file(path, text)
}

/// The SVG text of [`write_svg_grid`]; `path` names the file in errors.
pub fn svg_grid(
    charts: &[Chart],
    cols: usize,
    path: &Path,
    width: u32,
    height: u32,
) -> Result<String> {
    let mut text = String::new();
    draw_grid(charts, cols, path, (width, height), Axes::LogLog, &mut text)?;
    Ok(text)
}

/// The axes of a drawing: log-log (every chart but the PCF panels) or linear.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Axes {
    LogLog,
    Linear,
}

/// [`write_svg_grid`] on linear axes (x from 0, y from 0 unless the data go
/// below): for curves such as a pair correlation g(r), which is 0 at small r.
pub fn write_svg_grid_linear(
    charts: &[Chart],
    cols: usize,
    path: &Path,
    width: u32,
    height: u32,
) -> Result<()> {
    write_grid(charts, cols, path, (width, height), Axes::Linear)
}

/// The range [min(0, lo), hi + 5%] of the finite values (None if none).
fn linear_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return None;
    }
    let lo = lo.min(0.0);
    let hi = if hi > lo {
        hi + 0.05 * (hi - lo)
    } else {
        lo + 1.0
    };
    Some((lo, hi))
}

/// Draws into `text` (plotters' string backend: the drawing is finished
/// when the backend is dropped, at the end of this function).
fn draw_grid(
    charts: &[Chart],
    cols: usize,
    path: &Path,
    (width, height): (u32, u32),
    axes: Axes,
    text: &mut String,
) -> Result<()> {
    let cols = cols.clamp(1, charts.len().max(1));
    let rows = charts.len().div_ceil(cols).max(1);
    let root = SVGBackend::with_string(text, (width * cols as u32, height * rows as u32))
        .into_drawing_area();
    root.fill(&WHITE).map_err(|e| output_error(path, e))?;
    let areas = root.split_evenly((rows, cols));
    for (chart, area) in charts.iter().zip(areas) {
        let pts = || chart.series.iter().flat_map(|s| s.points.iter());
        let range = |v: Vec<f64>| match axes {
            Axes::LogLog => decades(v.into_iter()),
            Axes::Linear => linear_range(v.into_iter()),
        };
        let Some((x0, x1)) = range(pts().map(|p| p.0).collect()) else {
            continue;
        };
        let Some((y0, y1)) = range(pts().map(|p| p.1).collect()) else {
            continue;
        };
        // The same drawing on either coordinate system (their types differ).
        macro_rules! draw {
            ($xs:expr, $ys:expr, $keep:expr) => {{
                let mut c = ChartBuilder::on(&area)
                    .caption(&chart.title, ("sans-serif", 18))
                    .margin(12)
                    .x_label_area_size(42)
                    .y_label_area_size(64)
                    .build_cartesian_2d($xs, $ys)
                    .map_err(|e| output_error(path, e))?;
                c.configure_mesh()
                    .x_desc(chart.x_label.as_str())
                    .y_desc(chart.y_label.as_str())
                    .x_label_formatter(&|v| tick_label(*v))
                    .y_label_formatter(&|v| tick_label(*v))
                    .label_style(("sans-serif", 13))
                    .draw()
                    .map_err(|e| output_error(path, e))?;
                let colours = series_colours(&chart.series);
                for (s, &(colour, derived)) in chart.series.iter().zip(&colours) {
                    let data: Vec<(f64, f64)> = s.points.iter().copied().filter($keep).collect();
                    let legend_style = colour.stroke_width(2);
                    let drawn = match s.style {
                        Style::LineMarkers => {
                            c.draw_series(data.iter().map(|&p| Circle::new(p, 3, colour.filled())))
                                .map_err(|e| output_error(path, e))?;
                            c.draw_series(LineSeries::new(data.clone(), colour.stroke_width(2)))
                        }
                        Style::Line => {
                            c.draw_series(LineSeries::new(data.clone(), colour.stroke_width(1)))
                        }
                        Style::Dashed => c.draw_series(DashedLineSeries::new(
                            data.clone(),
                            6,
                            4,
                            colour.stroke_width(1),
                        )),
                    }
                    .map_err(|e| output_error(path, e))?;
                    // A derived series shares its parent's colour and legend entry.
                    if !derived {
                        drawn.label(s.name.as_str()).legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 18, y)], legend_style)
                        });
                    }
                }
                c.configure_series_labels()
                    .position(match axes {
                        Axes::LogLog => SeriesLabelPosition::LowerLeft,
                        Axes::Linear => SeriesLabelPosition::LowerRight,
                    })
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .label_font(("sans-serif", 12))
                    .draw()
                    .map_err(|e| output_error(path, e))?;
            }};
        }
        match axes {
            Axes::LogLog => {
                draw!(
                    (x0..x1).log_scale(),
                    (y0..y1).log_scale(),
                    |(x, y): &(f64, f64)| *x > 0.0 && *y > 0.0 && x.is_finite() && y.is_finite()
                )
            }
            Axes::Linear => draw!(x0..x1, y0..y1, |(x, y): &(f64, f64)| x.is_finite()
                && y.is_finite()),
        }
    }
    root.present().map_err(|e| output_error(path, e))?;
    Ok(())
}

/// One colour per series, in palette order, except that a series named
/// `NAME (…)` after a series `NAME` (its prediction) is derived: it takes
/// that series' colour (and no legend entry of its own), and that an
/// accented series takes its accent (and leaves the palette's order as it
/// was for the others).
fn series_colours(series: &[Series]) -> Vec<(RGBColor, bool)> {
    let mut next = 0;
    let mut out: Vec<(RGBColor, bool)> = Vec::with_capacity(series.len());
    for (k, s) in series.iter().enumerate() {
        let parent = series[..k]
            .iter()
            .position(|p| s.name.starts_with(&format!("{} (", p.name)));
        out.push(match (parent, s.accent) {
            (Some(j), _) => (out[j].0, true),
            (None, Some(a)) => (ACCENTS[a % ACCENTS.len()], false),
            (None, None) => {
                next += 1;
                (PALETTE[(next - 1) % PALETTE.len()], false)
            }
        });
    }
    out
}

/// The charts' data as CSV: `chart,series,x,y`, full precision.
pub fn csv(charts: &[Chart]) -> String {
    let mut out = String::from("chart,series,x,y\n");
    for c in charts {
        for s in &c.series {
            for (x, y) in &s.points {
                let _ = writeln!(out, "\"{}\",\"{}\",{x:e},{y:e}", c.title, s.name);
            }
        }
    }
    out
}

/// Writes [`csv`] to a file (whole, through [`crate::io::output`]).
pub fn write_csv(charts: &[Chart], path: &Path) -> Result<()> {
    crate::io::output::write_file(path, csv(charts))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_ticks_are_readable() {
        assert_eq!(tick_label(1e-8), "1e-8");
        assert_eq!(tick_label(100.0), "100");
        assert_eq!(tick_label(0.01), "0.01");
        assert_eq!(tick_label(1e5), "1e5");
        assert_eq!(tick_label(16.0), "16");
        assert_eq!(tick_label(0.0), "");
    }

    #[test]
    fn decades_enclose_the_data() {
        assert_eq!(decades([3.0, 250.0].into_iter()), Some((1.0, 1000.0)));
        assert_eq!(decades([10.0].into_iter()), Some((10.0, 100.0)));
        assert_eq!(decades([0.0, -1.0, f64::NAN].into_iter()), None);
    }

    #[test]
    fn accented_series_take_their_accent_and_leave_the_palette_order() {
        let s = |name: &str, accent: Option<usize>| Series {
            name: name.into(),
            points: vec![(1.0, 1.0)],
            style: Style::LineMarkers,
            accent,
        };
        let c = series_colours(&[
            s("white", None),
            s("mine", Some(0)),
            s("jittered", None),
            s("mine (prediction)", None),
            s("theirs", Some(7)),
        ]);
        // The registered samplers keep the palette's first two colours as
        // they would without the accented ones; the prediction its parent's.
        assert_eq!(c[0], (PALETTE[0], false));
        assert_eq!(c[2], (PALETTE[1], false));
        assert_eq!(c[1], (ACCENTS[0], false));
        assert_eq!(c[3], (ACCENTS[0], true));
        assert_eq!(c[4], (ACCENTS[7 % ACCENTS.len()], false));
        // No accent is a palette colour.
        assert!(ACCENTS.iter().all(|a| !PALETTE.contains(a)));
    }

    #[test]
    fn svg_and_csv_hold_every_series() {
        let chart = Chart {
            title: "t".into(),
            x_label: "N".into(),
            y_label: "variance".into(),
            series: vec![
                Series {
                    name: "white".into(),
                    points: vec![(16.0, 1.0 / 16.0), (256.0, 1.0 / 256.0)],
                    style: Style::LineMarkers,
                    accent: None,
                },
                Series {
                    name: "bound".into(),
                    points: vec![(16.0, 0.1), (256.0, 0.01)],
                    style: Style::Dashed,
                    accent: None,
                },
            ],
        };
        let dir = std::env::temp_dir().join(format!("mcvar-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let svg = dir.join("c.svg");
        write_svg(&[chart.clone(), chart.clone()], &svg, 400, 300).unwrap();
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(text.starts_with("<svg") && text.contains("white") && text.contains("bound"));
        let c = csv(&[chart]);
        assert_eq!(c.lines().count(), 5);
        assert!(c.contains("\"t\",\"white\",1.6e1,6.25e-2"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
