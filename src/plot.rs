//! SVG line charts of simulation results (feature `plot`), as the model examples draw the
//! papers' figures, and Bode plots of frequency responses.

use crate::linear::FrequencyResponse;
use crate::Error;
use plotters::prelude::*;
use std::path::Path;

/// A named curve: its legend label and its `(x, y)` points.
pub type Curve<'a> = (&'a str, Vec<(f64, f64)>);

/// The Okabe–Ito palette (Okabe & Ito 2008, "Color Universal Design"), distinguishable with
/// every common colour-vision deficiency, in the order the curves take it: blue, vermillion,
/// bluish green, reddish purple, orange, sky blue, yellow. Black is kept for the paper's
/// values.
pub const PALETTE: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(240, 228, 66),
];

/// Font sizes in pixels, for figures read at a normal page width.
const TITLE_FONT: u32 = 26;
const LABEL_FONT: u32 = 22;
const TICK_FONT: u32 = 18;
const LEGEND_FONT: u32 = 18;

/// A value that a paper gives, drawn in black over the curves of
/// [`line_chart_with_references`] and named in the legend.
#[derive(Debug, Clone, PartialEq)]
pub enum Reference<'a> {
    /// Points the paper gives (a table's entries, a peak and its time), drawn as open circles,
    /// filled with the colour of curve `like` when they belong to that curve.
    Points {
        /// The legend label, e.g. "paper, Table 1".
        label: &'a str,
        /// The `(x, y)` points; non-finite ones are skipped.
        points: Vec<(f64, f64)>,
        /// The index in `curves` of the curve they belong to, if any.
        like: Option<usize>,
    },
    /// A level the paper gives (a plateau, a maximum, a mean), drawn as a dashed horizontal
    /// line over `x` (`None`: the whole axis).
    Level {
        /// The legend label, e.g. "paper: F_max = 9354.8 N".
        label: &'a str,
        /// The level.
        y: f64,
        /// Where it holds, `(from, to)`.
        x: Option<(f64, f64)>,
    },
}

/// How an axis shows its numbers: the label with a common scale in its unit (`F [kN]`, or
/// `q [1e-4 m³/s]` where the unit takes no SI prefix), and tick labels of the scaled values
/// with as many decimals as the tick spacing needs (never `1900000.0`).
#[derive(Debug, Clone, PartialEq)]
pub struct AxisFormat {
    /// The axis label, with the scale folded into its unit.
    pub label: String,
    /// The values are divided by this before they are printed.
    pub scale: f64,
    /// Decimals of the scaled tick labels (trailing zeros are dropped).
    pub decimals: usize,
}

/// The SI prefixes by power of ten.
const PREFIXES: [(i32, &str); 8] = [
    (-9, "n"),
    (-6, "µ"),
    (-3, "m"),
    (3, "k"),
    (6, "M"),
    (9, "G"),
    (12, "T"),
    (0, ""),
];

impl AxisFormat {
    /// The format of an axis labelled `label` (`name [unit]`) that spans `lo..hi` with about
    /// `ticks` tick marks. Values of magnitude in `[0.01, 10⁴)` keep their unit; larger or
    /// smaller ones are scaled by a power of ten: an SI prefix for units that take one (N, Pa,
    /// J, W, m, s, rad, Hz, and their products and quotients: `N·m`, `m/s²`) unless the unit's
    /// first symbol is raised to a power (`m³/s`), else `[1eE unit]`.
    ///
    /// ```
    /// use lagrangian::plot::AxisFormat;
    /// let f = AxisFormat::new("F [N]", 0.0, 1.9e6, 10);
    /// assert_eq!((f.label.as_str(), f.tick(1.9e6).as_str()), ("F [MN]", "1.9"));
    /// let q = AxisFormat::new("q [m³/s]", 0.0, 9e-4, 10);
    /// assert_eq!((q.label.as_str(), q.tick(9e-4).as_str()), ("q [1e-4 m³/s]", "9"));
    /// assert_eq!(AxisFormat::new("t [s]", 0.0, 45.0, 10).tick(22.5), "22.5");
    /// ```
    pub fn new(label: &str, lo: f64, hi: f64, ticks: usize) -> Self {
        let big = lo.abs().max(hi.abs());
        let exponent = if big.is_finite() && big > 0.0 && !(1e-2..1e4).contains(&big) {
            big.log10().floor() as i32
        } else {
            0
        };
        let (label, scale) = if exponent == 0 {
            (label.to_string(), 1.0)
        } else {
            Self::scaled_label(label, exponent)
        };
        let step = (hi - lo).abs() / scale / ticks.max(1) as f64;
        let decimals = if step.is_finite() && step > 0.0 {
            (1 - step.log10().floor() as i32).clamp(0, 12) as usize
        } else {
            2
        };
        AxisFormat {
            label,
            scale,
            decimals,
        }
    }

    fn scaled_label(label: &str, exponent: i32) -> (String, f64) {
        let (name, unit) = match (label.rfind('['), label.ends_with(']')) {
            (Some(i), true) => (label[..i].trim_end(), &label[i + 1..label.len() - 1]),
            _ => (label, ""),
        };
        let first: String = unit
            .chars()
            .take_while(|c| c.is_ascii_alphabetic())
            .collect();
        let raised = unit[first.len()..]
            .chars()
            .next()
            .is_some_and(|c| "²³^⁴".contains(c));
        let prefixable =
            ["N", "Pa", "J", "W", "m", "s", "rad", "Hz"].contains(&first.as_str()) && !raised;
        if prefixable {
            let e3 = 3 * exponent.div_euclid(3);
            if let Some((e, p)) = PREFIXES.iter().find(|(e, _)| *e == e3) {
                return (format!("{name} [{p}{unit}]"), 10f64.powi(*e));
            }
        }
        let scale = 10f64.powi(exponent);
        if unit.is_empty() {
            (format!("{label} [×1e{exponent}]"), scale)
        } else {
            (format!("{name} [1e{exponent} {unit}]"), scale)
        }
    }

    /// The tick label of `value`: scaled, rounded to [`decimals`](Self::decimals), trailing
    /// zeros dropped, `-0` as `0`.
    pub fn tick(&self, value: f64) -> String {
        let mut s = format!("{:.*}", self.decimals, value / self.scale);
        if s.contains('.') {
            s.truncate(s.trim_end_matches('0').trim_end_matches('.').len());
        }
        if s == "-0" {
            s = "0".into();
        }
        s
    }
}

/// Writes an 900 × 500 SVG line chart of `curves` to `path`, with a legend when there is more
/// than one curve. Non-finite points are skipped; the axes span the finite data. As
/// [`line_chart_with_references`] without references.
///
/// ```no_run
/// use lagrangian::plot::line_chart;
/// let t: Vec<f64> = (0..100).map(|i| i as f64 * 0.1).collect();
/// let curve = t.iter().map(|&t| (t, t.sin())).collect();
/// line_chart("sine.svg".as_ref(), "A sine", "t [s]", "y [-]", &[("sin t", curve)])?;
/// # Ok::<(), lagrangian::Error>(())
/// ```
///
/// # Errors
/// [`Error::NothingToPlot`] naming the figure if no point is finite (nothing is written);
/// [`Error::OutputFile`] naming `path` if the file cannot be written.
pub fn line_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    curves: &[Curve<'_>],
) -> Result<(), Error> {
    line_chart_with_references(path, title, x_label, y_label, curves, &[])
}

/// A tick label of a logarithmic axis, which spans decades: each value to 6 significant digits
/// in its shortest form (`0.001`, `0.15`, `30`), scientific beyond `[1e-4, 1e6)`.
fn log_tick(v: f64) -> String {
    let rounded: f64 = format!("{v:.5e}").parse().unwrap_or(v);
    if rounded == 0.0 || (1e-4..1e6).contains(&rounded.abs()) {
        format!("{rounded}")
    } else {
        format!("{rounded:e}")
    }
}

/// The line patterns of the paper's levels, in order: each a repeated sequence of `(on, off)`
/// lengths in pixels. Long dashes, dots and dash-dots read apart in black at a glance, also
/// when two levels lie close together (Fig. 20's model and measured `F_max`, 1.4 % apart).
const PATTERNS: [&[(f64, f64)]; 3] = [&[(16.0, 6.0)], &[(2.5, 4.5)], &[(12.0, 4.0), (2.5, 4.0)]];

/// The pieces `(from, to)` in pixels of a line `length` pixels long drawn in `pattern`.
fn pattern_pieces(pattern: &[(f64, f64)], length: f64) -> Vec<(f64, f64)> {
    let mut pieces = Vec::new();
    let mut at = 0.0;
    'outer: loop {
        for &(on, off) in pattern {
            if at >= length {
                break 'outer;
            }
            pieces.push((at, (at + on).min(length)));
            at += on + off;
        }
        if pattern.iter().all(|&(on, off)| on + off <= 0.0) {
            break;
        }
    }
    pieces
}

/// The corner (or middle of a side) of the plot where the legend hides the fewest points: the
/// curves' points, the references' points and the levels' ends and middles, counted in a box of
/// the legend's estimated size (in fractions of the plot area of `area_px` pixels: 10 px a
/// character of the longest label plus 76 px for the line sample and the margins, and 24 px a
/// line).
fn legend_corner(
    curves: &[Curve<'_>],
    references: &[Reference<'_>],
    (x0, x1, y0, y1): (f64, f64, f64, f64),
    (area_w, area_h): (f64, f64),
) -> SeriesLabelPosition {
    let labels = curves
        .iter()
        .map(|c| c.0)
        .chain(references.iter().map(|r| match r {
            Reference::Points { label, .. } | Reference::Level { label, .. } => *label,
        }));
    let (mut longest, mut lines) = (0usize, 0usize);
    for l in labels {
        longest = longest.max(l.chars().count());
        lines += 1;
    }
    let w = ((longest * 10 + 76) as f64 / area_w).min(1.0);
    let h = ((lines * 24 + 16) as f64 / area_h).min(1.0);
    let mut points: Vec<(f64, f64)> = curves.iter().flat_map(|c| c.1.iter().copied()).collect();
    for r in references {
        match r {
            Reference::Points { points: p, .. } => points.extend(p.iter().copied()),
            Reference::Level { y, x, .. } => {
                let (a, b) = x.unwrap_or((x0, x1));
                points.extend((0..=8).map(|k| (a + (b - a) * k as f64 / 8.0, *y)));
            }
        }
    }
    let (sx, sy) = (x1 - x0, y1 - y0);
    // Where a box of size `size` starts along an axis: at the start (0), centred (1), at the
    // end (2).
    let start = |at: u8, size: f64| match at {
        0 => 0.0,
        1 => 0.5 - 0.5 * size,
        _ => 1.0 - size,
    };
    let hidden = |(across, up): (u8, u8)| {
        let (u0, v0) = (start(across, w), start(up, h));
        points
            .iter()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .filter(|(x, y)| {
                let (u, v) = ((x - x0) / sx, (y - y0) / sy);
                (u0..=u0 + w).contains(&u) && (v0..=v0 + h).contains(&v)
            })
            .count()
    };
    // Upper right first, the usual place; another only if it hides fewer points: the corners,
    // then the middles of the sides.
    let places = [
        ((2, 2), SeriesLabelPosition::UpperRight),
        ((0, 2), SeriesLabelPosition::UpperLeft),
        ((2, 0), SeriesLabelPosition::LowerRight),
        ((0, 0), SeriesLabelPosition::LowerLeft),
        ((2, 1), SeriesLabelPosition::MiddleRight),
        ((0, 1), SeriesLabelPosition::MiddleLeft),
        ((1, 2), SeriesLabelPosition::UpperMiddle),
        ((1, 0), SeriesLabelPosition::LowerMiddle),
    ];
    let mut best = (usize::MAX, SeriesLabelPosition::UpperRight);
    for (place, position) in places {
        let n = hidden(place);
        if n < best.0 {
            best = (n, position);
        }
    }
    best.1
}

/// The axes' spans `(x0, x1, y0, y1)`: the finite points of `curves`, widened by the
/// references (so that a paper's value outside our curves still shows) and padded by 5 % in y;
/// `None` if no point of `curves` is finite.
fn bounds(curves: &[Curve<'_>], references: &[Reference<'_>]) -> Option<(f64, f64, f64, f64)> {
    let finite = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in curves.iter().flat_map(|c| c.1.iter()).filter(finite) {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if !(x0.is_finite() && y0.is_finite()) {
        return None;
    }
    for r in references {
        match r {
            Reference::Points { points, .. } => {
                for &(x, y) in points.iter().filter(finite) {
                    x0 = x0.min(x);
                    x1 = x1.max(x);
                    y0 = y0.min(y);
                    y1 = y1.max(y);
                }
            }
            Reference::Level { y, .. } if y.is_finite() => {
                y0 = y0.min(*y);
                y1 = y1.max(*y);
            }
            Reference::Level { .. } => {}
        }
    }
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    // A flat curve still gets a visible band around it.
    let pad = if y1 > y0 {
        0.05 * (y1 - y0)
    } else {
        0.5 * y0.abs().max(1e-9)
    };
    Some((x0, x1, y0 - pad, y1 + pad))
}

/// Writes an 900 × 500 SVG line chart of `curves` to `path`, with the paper's values
/// `references` drawn over them in black (open circles for points, dashed lines for levels),
/// and a legend when there is more than one curve or any reference. Curves take the
/// [`PALETTE`]; axes are labelled as [`AxisFormat`] says. Non-finite points are skipped; the
/// axes span the finite data and the references.
///
/// ```no_run
/// use lagrangian::plot::{line_chart_with_references, Reference};
/// let curve: Vec<(f64, f64)> = (0..=100).map(|i| (i as f64 * 0.1, 9000.0 + 300.0 * (i as f64).sin())).collect();
/// line_chart_with_references(
///     "force.svg".as_ref(), "Rope force", "t [s]", "F [N]", &[("ours", curve)],
///     &[Reference::Level { label: "paper: F_max", y: 9354.8, x: Some((0.0, 10.0)) }],
/// )?;
/// # Ok::<(), lagrangian::Error>(())
/// ```
///
/// # Errors
/// [`Error::NothingToPlot`] naming the figure if no point of the curves is finite (nothing is
/// written); [`Error::OutputFile`] naming `path` if the file cannot be written.
pub fn line_chart_with_references(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    curves: &[Curve<'_>],
    references: &[Reference<'_>],
) -> Result<(), Error> {
    let root = SVGBackend::new(path, (900, 500)).into_drawing_area();
    let err = output_error(path);
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let panel = Panel {
        title,
        x_label,
        y_label,
        window: None,
        legend: true,
    };
    draw_line_panel(&root, &panel, curves, references, &err)?;
    root.present().map_err(|e| err(&e))
}

/// [`line_chart_with_references`] with a second panel below, 900 × 860 in all: the same curves
/// and references over `detail = (from, to)` only, its y axis fitted to the points there, with
/// no legend of its own (the lines are those of the upper panel's legend). For a
/// figure whose feature of interest is short against its span, such as the force peak in the
/// first 0.05 s of Fig. 20's 10 s, which the full panel squeezes against its axis.
///
/// ```no_run
/// use lagrangian::plot::{line_chart_with_detail, Reference};
/// let curve: Vec<(f64, f64)> = (0..=10_000)
///     .map(|i| i as f64 * 1e-3)
///     .map(|t| (t, 7848.0 + 1500.0 * (-t / 0.02).exp() * (100.0 * t).sin()))
///     .collect();
/// line_chart_with_detail(
///     "start.svg".as_ref(), "Rope force at the start", "t [s]", "F [N]", &[("ours", curve)],
///     &[Reference::Level { label: "paper: F_mean", y: 7848.0, x: None }],
///     (0.0, 0.1),
/// )?;
/// # Ok::<(), lagrangian::Error>(())
/// ```
///
/// # Errors
/// As [`line_chart_with_references`], and [`Error::NothingToPlot`] if no finite point lies in
/// `detail` or `detail` is not an interval `from < to` (nothing is written).
pub fn line_chart_with_detail(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    curves: &[Curve<'_>],
    references: &[Reference<'_>],
    detail: (f64, f64),
) -> Result<(), Error> {
    let (from, to) = detail;
    if !(from.is_finite() && to.is_finite() && from < to) {
        return Err(Error::NothingToPlot {
            figure: title.to_string(),
            reason: format!("the detail window ({from}, {to}) is not a finite interval from < to"),
        });
    }
    let in_window = |&(x, _): &(f64, f64)| x >= from && x <= to;
    if !curves
        .iter()
        .flat_map(|c| c.1.iter())
        .any(|p| in_window(p) && p.1.is_finite())
    {
        return Err(Error::NothingToPlot {
            figure: title.to_string(),
            reason: format!(
                "no finite point of its curves lies in the detail window [{from}, {to}]"
            ),
        });
    }
    // The whole run first: refused before anything is written if nothing is finite.
    if bounds(curves, references).is_none() {
        return line_chart_with_references(path, title, x_label, y_label, curves, references);
    }
    let root = SVGBackend::new(path, (900, 860)).into_drawing_area();
    let err = output_error(path);
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (upper, lower) = root.split_vertically(480);
    let whole = Panel {
        title,
        x_label,
        y_label,
        window: None,
        legend: true,
    };
    draw_line_panel(&upper, &whole, curves, references, &err)?;
    let detail_title = format!(
        "detail: {} from {} to {} (the lines of the legend above)",
        x_label.split('[').next().unwrap_or(x_label).trim(),
        log_tick(from),
        x_label.rfind('[').map_or(log_tick(to), |i| format!(
            "{} {}",
            log_tick(to),
            x_label[i + 1..].trim_end_matches(']')
        ))
    );
    let part = Panel {
        title: &detail_title,
        x_label,
        y_label,
        window: Some(detail),
        legend: false,
    };
    draw_line_panel(&lower, &part, curves, references, &err)?;
    root.present().map_err(|e| err(&e))
}

/// What one panel of a line chart shows: its caption, the axes' labels, and the x window it is
/// limited to (`None`: all the data).
struct Panel<'a> {
    title: &'a str,
    x_label: &'a str,
    y_label: &'a str,
    window: Option<(f64, f64)>,
    /// Whether it has a legend (a detail panel has none: the lines are the main panel's).
    legend: bool,
}

/// The [`Error::OutputFile`] of a drawing error writing `path`.
fn output_error(path: &Path) -> impl Fn(&dyn std::fmt::Display) -> Error + '_ {
    move |e| Error::OutputFile {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Draws one panel of [`line_chart_with_references`] on `area`.
fn draw_line_panel(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    panel: &Panel<'_>,
    curves: &[Curve<'_>],
    references: &[Reference<'_>],
    err: &dyn Fn(&dyn std::fmt::Display) -> Error,
) -> Result<(), Error> {
    let finite = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite();
    // A window keeps the points inside it (the axes fit them) and the levels, clipped to it.
    let windowed: Vec<Curve<'_>>;
    let windowed_refs: Vec<Reference<'_>>;
    let (curves, references) = match panel.window {
        None => (curves, references),
        Some((a, b)) => {
            let inside = |p: &(f64, f64)| p.0 >= a && p.0 <= b;
            windowed = curves
                .iter()
                .map(|(n, d)| (*n, d.iter().copied().filter(inside).collect()))
                .collect();
            windowed_refs = references
                .iter()
                .map(|r| match r {
                    Reference::Points {
                        label,
                        points,
                        like,
                    } => Reference::Points {
                        label,
                        points: points.iter().copied().filter(inside).collect(),
                        like: *like,
                    },
                    Reference::Level { label, y, x } => Reference::Level {
                        label,
                        y: *y,
                        x: Some(x.map_or((a, b), |(u, v)| (u.max(a), v.min(b)))),
                    },
                })
                .collect();
            (&windowed[..], &windowed_refs[..])
        }
    };
    let Some((mut x0, mut x1, y0, y1)) = bounds(curves, references) else {
        let points: usize = curves.iter().map(|c| c.1.len()).sum();
        return Err(Error::NothingToPlot {
            figure: panel.title.to_string(),
            reason: format!(
                "none of the {points} points of its {} curve(s) has a finite x and y",
                curves.len()
            ),
        });
    };
    if let Some((a, b)) = panel.window {
        (x0, x1) = (a, b);
    }
    let xf = AxisFormat::new(panel.x_label, x0, x1, 10);
    let yf = AxisFormat::new(panel.y_label, y0, y1, 10);
    let mut chart = ChartBuilder::on(area)
        .caption(panel.title, ("sans-serif", TITLE_FONT))
        .margin(12)
        .x_label_area_size(56)
        .y_label_area_size(96)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_labels(10)
        .y_labels(10)
        .x_desc(xf.label.as_str())
        .y_desc(yf.label.as_str())
        .x_label_formatter(&|v| xf.tick(*v))
        .y_label_formatter(&|v| yf.tick(*v))
        .axis_desc_style(("sans-serif", LABEL_FONT))
        .label_style(("sans-serif", TICK_FONT))
        .light_line_style(BLACK.mix(0.05))
        .bold_line_style(BLACK.mix(0.15))
        .draw()
        .map_err(|e| err(&e))?;
    let (px, py) = chart.plotting_area().get_pixel_range();
    let (width_px, height_px) = (
        f64::from((px.end - px.start).max(1)),
        f64::from((py.end - py.start).max(1)),
    );
    for (i, (name, data)) in curves.iter().enumerate() {
        let c = PALETTE[i % PALETTE.len()];
        chart
            .draw_series(LineSeries::new(
                data.iter().filter(finite).copied(),
                c.stroke_width(2),
            ))
            .map_err(|e| err(&e))?
            .label(*name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 36, y)], c.stroke_width(3)));
    }
    let mut levels = 0;
    for r in references {
        match r {
            Reference::Points {
                label,
                points,
                like,
            } => {
                let fill = like.map(|i| PALETTE[i % PALETTE.len()]);
                let marker = move |p: (f64, f64)| -> Vec<Circle<(f64, f64), u32>> {
                    let mut m = Vec::with_capacity(2);
                    if let Some(f) = fill {
                        m.push(Circle::new(p, 6, f.filled()));
                    }
                    m.push(Circle::new(p, 7, BLACK.stroke_width(2)));
                    m
                };
                chart
                    .draw_series(points.iter().filter(finite).flat_map(|&p| marker(p)))
                    .map_err(|e| err(&e))?
                    .label(*label)
                    .legend(move |(x, y)| {
                        EmptyElement::at((x + 18, y))
                            + Circle::new((0, 0), 6, fill.unwrap_or(WHITE).filled())
                            + Circle::new((0, 0), 7, BLACK.stroke_width(2))
                    });
            }
            Reference::Level { label, y, x } => {
                let (a, b) = x.unwrap_or((x0, x1));
                let (a, b) = (a.max(x0), b.min(x1));
                // Each level its own line pattern, so that several read apart in black.
                let pattern = PATTERNS[levels % PATTERNS.len()];
                levels += 1;
                let per_px = (x1 - x0) / width_px;
                let pieces = if b > a && y.is_finite() {
                    pattern_pieces(pattern, (b - a) / per_px)
                } else {
                    Vec::new()
                };
                let yv = *y;
                chart
                    .draw_series(pieces.into_iter().map(|(u, v)| {
                        PathElement::new(
                            vec![(a + u * per_px, yv), (a + v * per_px, yv)],
                            BLACK.stroke_width(2),
                        )
                    }))
                    .map_err(|e| err(&e))?
                    .label(*label)
                    .legend(move |(x, y)| {
                        // Six pieces is the most a pattern has in the 36-px sample; the rest
                        // are empty (zero length, drawn as nothing).
                        let pieces = pattern_pieces(pattern, 36.0);
                        let seg = |k: usize| {
                            let (u, v) = pieces.get(k).copied().unwrap_or((36.0, 36.0));
                            PathElement::new(
                                vec![(u.round() as i32, 0), (v.round() as i32, 0)],
                                BLACK.stroke_width(2),
                            )
                        };
                        EmptyElement::at((x, y))
                            + seg(0)
                            + seg(1)
                            + seg(2)
                            + seg(3)
                            + seg(4)
                            + seg(5)
                    });
            }
        }
    }
    if panel.legend && (curves.len() > 1 || !references.is_empty()) {
        chart
            .configure_series_labels()
            .label_font(("sans-serif", LEGEND_FONT))
            .legend_area_size(44)
            .position(legend_corner(
                curves,
                references,
                (x0, x1, y0, y1),
                (width_px, height_px),
            ))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| err(&e))?;
    }
    Ok(())
}

/// One output's curves of a Bode plot: its label, magnitude (dB) and phase (deg) points.
type BodeCurve = (String, Vec<(f64, f64)>, Vec<(f64, f64)>);

/// The curves of [`bode_plot`] and, for each output it does not draw, the note that says why:
/// an output whose receptance is exactly zero at every positive frequency of the grid (the
/// input does not reach it in the linearisation, e.g. by a symmetry) has no magnitude to draw
/// in dB, and an output with no finite value has none either. Neither takes a legend entry;
/// each gets two lines of note, its label and why.
fn bode_curves(
    response: &FrequencyResponse,
    labels: &[&str],
) -> Result<(Vec<BodeCurve>, Vec<String>), Error> {
    let hz = response.frequency_hz();
    let mut curves = Vec::new();
    let mut notes = Vec::new();
    for (j, &o) in response.outputs.iter().enumerate() {
        let name = labels
            .get(j)
            .map(|s| s.to_string())
            .unwrap_or_else(|| format!("q{o}"));
        let h = response.channel(o)?;
        let db = response.magnitude_db(o)?;
        let phase = response.phase(o)?;
        let positive: Vec<usize> = (0..hz.len()).filter(|&k| hz[k] > 0.0).collect();
        if !positive.is_empty() && positive.iter().all(|&k| h[k].norm() == 0.0) {
            // Two lines, so that a long label still fits the figure's width.
            notes.push(format!("not drawn: {name}"));
            notes.push(
                "    |H| = 0 at every frequency: the input does not reach it in the linearisation"
                    .to_string(),
            );
            continue;
        }
        let idx: Vec<usize> = positive
            .into_iter()
            .filter(|&k| db[k].is_finite() && phase[k].is_finite())
            .collect();
        if idx.is_empty() {
            notes.push(format!("not drawn: {name}"));
            notes.push("    no finite, non-zero |H| at a positive frequency".to_string());
            continue;
        }
        curves.push((
            name,
            idx.iter().map(|&k| (hz[k], db[k])).collect(),
            idx.iter()
                .map(|&k| (hz[k], phase[k].to_degrees()))
                .collect(),
        ));
    }
    Ok((curves, notes))
}

/// The label of the `k`-th marked frequency (1-based): `f1 = 0.523 Hz`, three significant
/// digits.
fn marker_label(k: usize, f_hz: f64) -> String {
    format!(
        "f{k} = {} Hz",
        log_tick(format!("{f_hz:.2e}").parse().unwrap_or(f_hz))
    )
}

/// Rows for labels that start at pixel `x` and are `width` pixels wide, in order of `x`: each
/// label takes the first row whose last label ends 8 px before it starts.
fn label_rows(labels: &[(f64, f64)]) -> Vec<usize> {
    let mut ends: Vec<f64> = Vec::new();
    labels
        .iter()
        .map(|&(x, width)| {
            let row = ends
                .iter()
                .position(|&end| end + 8.0 <= x)
                .unwrap_or(ends.len());
            if row == ends.len() {
                ends.push(x + width);
            } else {
                ends[row] = x + width;
            }
            row
        })
        .collect()
}

/// Writes an SVG Bode plot of `response` to `path`, 900 px wide: the magnitude `20 log₁₀|H|`
/// (dB) above and the unwrapped phase (degrees) below, both against the frequency in Hz on a
/// logarithmic axis, one curve per output coordinate, labelled by `labels` in the order of
/// `response.outputs` (`q<i>` where a label is missing). Each frequency of `markers_hz` (e.g.
/// the modal frequencies) is drawn as a vertical dashed line in both panels and labelled above
/// the magnitude panel, `f1 = …`, `f2 = …` in the order given. The legend is below the panels,
/// where it covers no curve. An output whose receptance is zero at every frequency (the input
/// does not reach it) is not drawn and has no legend entry: a note under the legend names it
/// and says why, as it does for an output with no finite value. Grid points at `ω = 0` and
/// non-finite values are skipped.
///
/// ```no_run
/// use lagrangian::linear::{log_space, Linearization};
/// use lagrangian::plot::bode_plot;
/// use nalgebra::{Matrix1, SMatrix, SVector};
/// let lin = Linearization::<1> {
///     t: 0.0, q: SVector::zeros(), qd: SVector::zeros(), qdd: SVector::zeros(),
///     mass: Matrix1::new(1.0), damping: Matrix1::new(0.5), stiffness: Matrix1::new(100.0),
/// };
/// let h = lin.frequency_response(0, &[0], &log_space(1.0, 100.0, 500)?)?;
/// let f_n = 10.0 / (2.0 * std::f64::consts::PI);
/// bode_plot("bode.svg".as_ref(), "Oscillator", &h, &["x"], &[f_n])?;
/// # Ok::<(), lagrangian::Error>(())
/// ```
///
/// # Errors
/// [`Error::NothingToPlot`] naming the figure if no grid point has a positive frequency and a
/// finite, non-zero receptance (nothing is written); [`Error::OutputFile`] naming `path` if the
/// file cannot be written.
pub fn bode_plot(
    path: &Path,
    title: &str,
    response: &FrequencyResponse,
    labels: &[&str],
    markers_hz: &[f64],
) -> Result<(), Error> {
    let err = output_error(path);
    let (curves, notes) = bode_curves(response, labels)?;
    let magnitudes: Vec<(f64, f64)> = curves.iter().flat_map(|c| c.1.iter().copied()).collect();
    let phases: Vec<(f64, f64)> = curves.iter().flat_map(|c| c.2.iter().copied()).collect();
    if magnitudes.is_empty() {
        return Err(Error::NothingToPlot {
            figure: title.to_string(),
            reason: format!(
                "none of the {} grid points has a positive frequency and a finite, non-zero \
                 receptance",
                response.omega.len()
            ),
        });
    }
    let span = |v: &mut dyn Iterator<Item = f64>| {
        v.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        })
    };
    let (f0, mut f1) = span(&mut magnitudes.iter().map(|p| p.0));
    if f1 <= f0 {
        f1 = 2.0 * f0;
    }
    // A flat curve still gets a visible band around it.
    let padded = |(lo, hi): (f64, f64)| {
        if hi > lo {
            (lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo))
        } else {
            (lo - 1.0, hi + 1.0)
        }
    };
    let (m0, m1) = padded(span(&mut magnitudes.iter().map(|p| p.1)));
    let (p0, p1) = padded(span(&mut phases.iter().map(|p| p.1)));
    let markers: Vec<(String, f64)> = markers_hz
        .iter()
        .enumerate()
        .filter(|(_, f)| f.is_finite() && **f >= f0 && **f <= f1)
        .map(|(k, &f)| (marker_label(k + 1, f), f))
        .collect();

    // The layout, top to bottom: title, the markers' labels, the two panels, the legend and the
    // notes. The plot area of both panels spans x from MARGIN + Y_AXIS to WIDTH − MARGIN.
    const WIDTH: u32 = 900;
    const MARGIN: u32 = 12;
    const Y_AXIS: u32 = 96;
    const TITLE: u32 = 40;
    const ROW: u32 = 22;
    let (left, right) = (f64::from(MARGIN + Y_AXIS), f64::from(WIDTH - MARGIN));
    let x_px = |f: f64| left + (right - left) * (f / f0).ln() / (f1 / f0).ln();
    let char_px = 0.55 * f64::from(TICK_FONT);
    // A label starts 3 px right of its line, or ends 3 px left of it where it would run off
    // the figure's right edge.
    let extents: Vec<(f64, f64, bool)> = markers
        .iter()
        .map(|(l, f)| {
            let (x, w) = (x_px(*f), char_px * l.chars().count() as f64);
            let flip = x + 3.0 + w > f64::from(WIDTH) - 4.0;
            (if flip { x - 3.0 - w } else { x + 3.0 }, w, flip)
        })
        .collect();
    let rows = label_rows(&extents.iter().map(|e| (e.0, e.1)).collect::<Vec<_>>());
    let band = if markers.is_empty() {
        0
    } else {
        ROW * (rows.iter().max().map_or(0, |r| r + 1) as u32) + 6
    };
    // Legend entries left to right, wrapped at the figure's width: a 36-px line and the label.
    let mut legend_at = Vec::with_capacity(curves.len());
    let (mut lx, mut lrow) = (left, 0u32);
    for c in &curves {
        let w = 44.0 + f64::from(LEGEND_FONT) * 0.55 * c.0.chars().count() as f64 + 24.0;
        if lx > left && lx + w > right {
            (lx, lrow) = (left, lrow + 1);
        }
        legend_at.push((lx, lrow));
        lx += w;
    }
    let legend_rows = legend_at.last().map_or(0, |l| l.1 + 1);
    let bottom = 8 + ROW * (legend_rows + notes.len() as u32) + 8;
    let (upper_h, lower_h) = (330, 300);
    let height = TITLE + band + upper_h + lower_h + bottom;

    let root = SVGBackend::new(path, (WIDTH, height)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (head, rest) = root.split_vertically(TITLE + band);
    let (panels, foot) = rest.split_vertically(upper_h + lower_h);
    let (upper, lower) = panels.split_vertically(upper_h);
    head.draw(&Text::new(
        title,
        (i32::try_from(WIDTH / 2).unwrap_or(450), 8),
        ("sans-serif", TITLE_FONT)
            .into_font()
            .style(FontStyle::Normal)
            .color(&BLACK)
            .pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Top,
            )),
    ))
    .map_err(|e| err(&e))?;
    let mut upper_top = None;
    for (panel, area, (y0, y1), y_label) in [
        (0, &upper, (m0, m1), "|H| [dB]"),
        (1, &lower, (p0, p1), "phase [deg]"),
    ] {
        let mut chart = ChartBuilder::on(area)
            .margin(MARGIN)
            .margin_top(if panel == 0 { 4 } else { MARGIN })
            .x_label_area_size(56)
            .y_label_area_size(Y_AXIS)
            .build_cartesian_2d((f0..f1).log_scale(), y0..y1)
            .map_err(|e| err(&e))?;
        let yf = AxisFormat::new(y_label, y0, y1, 10);
        chart
            .configure_mesh()
            .x_desc("f [Hz]")
            .y_desc(yf.label.as_str())
            .y_label_formatter(&|v| yf.tick(*v))
            .x_label_formatter(&|v| log_tick(*v))
            .axis_desc_style(("sans-serif", LABEL_FONT))
            .label_style(("sans-serif", TICK_FONT))
            .light_line_style(BLACK.mix(0.05))
            .bold_line_style(BLACK.mix(0.15))
            .draw()
            .map_err(|e| err(&e))?;
        for (_, f) in &markers {
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(*f, y0), (*f, y1)],
                    6,
                    4,
                    BLACK.mix(0.5).stroke_width(1),
                ))
                .map_err(|e| err(&e))?;
        }
        if panel == 0 {
            upper_top = Some(
                markers
                    .iter()
                    .map(|(_, f)| chart.backend_coord(&(*f, y1)))
                    .collect::<Vec<_>>(),
            );
        }
        for (i, c) in curves.iter().enumerate() {
            let colour = PALETTE[i % PALETTE.len()];
            let data = if panel == 0 { &c.1 } else { &c.2 };
            chart
                .draw_series(LineSeries::new(
                    data.iter().copied(),
                    colour.stroke_width(2),
                ))
                .map_err(|e| err(&e))?;
        }
    }
    // The markers' labels above the magnitude panel, each joined to its line by a thin rule.
    let tick_font = ("sans-serif", TICK_FONT).into_font().color(&BLACK);
    for ((((label, _), row), top), extent) in markers
        .iter()
        .zip(&rows)
        .zip(upper_top.unwrap_or_default())
        .zip(&extents)
    {
        let y_text = i32::try_from(TITLE + ROW * *row as u32).unwrap_or(0) + 2;
        let (x_text, h) = if extent.2 {
            (top.0 - 3, plotters::style::text_anchor::HPos::Right)
        } else {
            (top.0 + 3, plotters::style::text_anchor::HPos::Left)
        };
        let font = tick_font
            .clone()
            .pos(plotters::style::text_anchor::Pos::new(
                h,
                plotters::style::text_anchor::VPos::Top,
            ));
        root.draw(&Text::new(label.as_str(), (x_text, y_text), font))
            .map_err(|e| err(&e))?;
        root.draw(&PathElement::new(
            vec![(top.0, y_text), (top.0, top.1)],
            BLACK.mix(0.5).stroke_width(1),
        ))
        .map_err(|e| err(&e))?;
    }
    let legend_font = ("sans-serif", LEGEND_FONT).into_font().color(&BLACK);
    for ((c, (x, row)), i) in curves.iter().zip(&legend_at).zip(0..) {
        let colour = PALETTE[i % PALETTE.len()];
        let y = i32::try_from(8 + ROW * row).unwrap_or(0);
        let x = *x as i32;
        foot.draw(&PathElement::new(
            vec![(x, y + 10), (x + 36, y + 10)],
            colour.stroke_width(3),
        ))
        .map_err(|e| err(&e))?;
        foot.draw(&Text::new(c.0.as_str(), (x + 44, y), legend_font.clone()))
            .map_err(|e| err(&e))?;
    }
    for (k, note) in notes.iter().enumerate() {
        let y = i32::try_from(8 + ROW * (legend_rows + k as u32)).unwrap_or(0);
        // A continuation line (indented in the note) is indented in the figure, where SVG would
        // collapse the spaces.
        let indent = if note.starts_with(' ') { 32 } else { 0 };
        foot.draw(&Text::new(
            note.trim_start(),
            (MARGIN as i32 + 8 + indent, y),
            legend_font.clone(),
        ))
        .map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_show_si_prefixes_or_a_power_of_ten_not_long_numbers() {
        let f = |label: &str, lo: f64, hi: f64, v: f64| {
            let a = AxisFormat::new(label, lo, hi, 8);
            (a.label.clone(), a.tick(v))
        };
        let owned = |a: &str, b: &str| (a.to_string(), b.to_string());
        assert_eq!(f("F [N]", 0.0, 1.9e6, 1.9e6), owned("F [MN]", "1.9"));
        assert_eq!(f("F [N]", -1.4e5, 0.0, -1.32e5), owned("F [kN]", "-132"));
        assert_eq!(f("T [N·m]", 0.0, 7.7e4, 7.7e4), owned("T [kN·m]", "77"));
        assert_eq!(f("p [Pa]", 0.0, 8e6, 8e6), owned("p [MPa]", "8"));
        assert_eq!(f("s [m]", 0.0, 2.5e-3, 2.5e-3), owned("s [mm]", "2.5"));
        // Exactly 10⁴ is scaled, just below it is not.
        assert_eq!(f("F [N]", 0.0, 1e4, 1e4), owned("F [kN]", "10"));
        assert_eq!(f("F [N]", 0.0, 9354.8, 9354.8), owned("F [N]", "9355"));
        // A unit whose first symbol is raised to a power takes no prefix (µm³ ≠ µ(m³)).
        assert_eq!(f("q [m³/s]", 0.0, 9e-4, 9e-4), owned("q [1e-4 m³/s]", "9"));
        assert_eq!(f("k", 0.0, 2e5, 2e5), owned("k [×1e5]", "2"));
        // Small angles stay in rad, with the decimals the spacing needs and no trailing zeros.
        assert_eq!(f("q3 [rad]", 0.0, 0.06, 0.025), owned("q3 [rad]", "0.025"));
        assert_eq!(f("q3 [rad]", 0.0, 0.06, 0.05), owned("q3 [rad]", "0.05"));
        assert_eq!(f("q3 [rad]", -0.06, 0.06, -1e-12), owned("q3 [rad]", "0"));
        assert_eq!(f("t [s]", 0.0, 45.0, 20.0), owned("t [s]", "20"));
        // A logarithmic axis: each tick its own digits.
        let ticks: Vec<String> = [0.001, 0.15, 1.0, 30.0, 1e7, 0.1 + 0.2]
            .map(log_tick)
            .to_vec();
        assert_eq!(ticks, ["0.001", "0.15", "1", "30", "1e7", "0.3"]);
    }

    #[test]
    fn the_legend_goes_to_the_emptiest_corner() {
        let span = (0.0, 1.0, 0.0, 1.0);
        const AREA: (f64, f64) = (780.0, 380.0);
        let rising: Vec<(f64, f64)> = (0..=100)
            .map(|i| (i as f64 / 100.0, i as f64 / 100.0))
            .collect();
        let falling: Vec<(f64, f64)> = rising.iter().map(|&(x, y)| (x, 1.0 - y)).collect();
        let at = |p: SeriesLabelPosition| format!("{p:?}");
        // A rising curve crosses the upper-right and lower-left corners.
        assert_eq!(
            at(legend_corner(&[("a", rising.clone())], &[], span, AREA)),
            at(SeriesLabelPosition::UpperLeft)
        );
        // A falling one leaves the upper right free, the usual place.
        assert_eq!(
            at(legend_corner(&[("a", falling.clone())], &[], span, AREA)),
            at(SeriesLabelPosition::UpperRight)
        );
        // Both cross every corner; the middles of the sides are free, the right one first.
        let both = [("a", rising), ("b", falling)];
        assert_eq!(
            at(legend_corner(&both, &[], span, AREA)),
            at(SeriesLabelPosition::MiddleRight)
        );
        // A level across the right half at mid-height takes that place: the left one is free.
        let level = Reference::Level {
            label: "paper",
            y: 0.5,
            x: Some((0.5, 1.0)),
        };
        assert_eq!(
            at(legend_corner(&both, &[level], span, AREA)),
            at(SeriesLabelPosition::MiddleLeft)
        );
    }

    #[test]
    fn references_are_drawn_and_named_in_the_legend() {
        let path =
            std::env::temp_dir().join(format!("lagrangian_plot_ref_{}.svg", std::process::id()));
        let curve: Vec<(f64, f64)> = (0..50).map(|i| (i as f64, 7848.0 + i as f64)).collect();
        line_chart_with_references(
            &path,
            "Rope force",
            "t [s]",
            "F [N]",
            &[("ours", curve)],
            &[
                Reference::Level {
                    label: "paper F_max",
                    y: 9354.8,
                    x: Some((0.0, 10.0)),
                },
                Reference::Points {
                    label: "paper peak",
                    points: vec![(0.4, 9353.0), (f64::NAN, 1.0)],
                    like: Some(0),
                },
            ],
        )
        .unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        let _ = std::fs::remove_file(&path);
        assert!(svg.contains("paper F_max") && svg.contains("paper peak"));
        // The axes reach the paper's level above the curve and its point before the curve's
        // start (the NaN point is skipped), padded by 5 % of the y span.
        let level = |y| Reference::Level {
            label: "",
            y,
            x: None,
        };
        let c = [("", vec![(1.0, 0.0), (2.0, 10.0)])];
        let points = Reference::Points {
            label: "",
            points: vec![(0.5, 5.0), (f64::NAN, 1e9)],
            like: None,
        };
        assert_eq!(
            bounds(&c, &[level(20.0), points]),
            Some((0.5, 2.0, -1.0, 21.0))
        );
        assert_eq!(bounds(&c, &[level(f64::NAN)]), Some((1.0, 2.0, -0.5, 10.5)));
        assert_eq!(bounds(&[("", vec![(f64::NAN, 0.0)])], &[level(1.0)]), None);
        // The first curve's colour (Okabe–Ito blue) is used, not plotters' pure blue.
        assert!(svg.contains("#0072B2") && !svg.contains("#0000FF"));
    }

    #[test]
    fn writes_an_svg_with_the_title_and_refuses_empty_data() {
        let path = std::env::temp_dir().join(format!("lagrangian_plot_{}.svg", std::process::id()));
        let curve: Vec<(f64, f64)> = (0..50).map(|i| (i as f64, (i as f64).sqrt())).collect();
        line_chart(
            &path,
            "Root",
            "x",
            "y",
            &[("sqrt", curve), ("nan", vec![(1.0, f64::NAN)])],
        )
        .unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("Root") && svg.contains("sqrt"));
        let _ = std::fs::remove_file(&path);
        let e = line_chart(&path, "x", "x", "y", &[("nan", vec![(f64::NAN, 1.0)])]).unwrap_err();
        assert!(matches!(e, Error::NothingToPlot { .. }), "{e:?}");
        assert!(e.to_string().contains("none of the 1 points"), "{e}");
    }

    #[test]
    fn bode_plot_writes_both_panels_and_refuses_a_grid_without_positive_frequencies() {
        use crate::linear::{log_space, Linearization};
        use nalgebra::{matrix, SVector};
        let lin = Linearization::<2> {
            t: 0.0,
            q: SVector::zeros(),
            qd: SVector::zeros(),
            qdd: SVector::zeros(),
            mass: matrix![1.0, 0.0; 0.0, 1.0],
            damping: matrix![0.02, 0.0; 0.0, 0.02],
            stiffness: matrix![2.0, -1.0; -1.0, 2.0],
        };
        let path = std::env::temp_dir().join(format!("lagrangian_bode_{}.svg", std::process::id()));
        let h = lin
            .frequency_response(0, &[0, 1], &log_space(0.1, 10.0, 200).unwrap())
            .unwrap();
        bode_plot(&path, "Chain", &h, &["x1"], &[0.159, 0.276]).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("Chain"));
        // The missing second label falls back to the coordinate's name.
        assert!(svg.contains("x1") && svg.contains("q1"));
        assert!(svg.contains("phase [deg]") && svg.contains("|H| [dB]"));
        let _ = std::fs::remove_file(&path);
        let at_rest = lin.frequency_response(0, &[0], &[0.0]).unwrap();
        assert!(matches!(
            bode_plot(&path, "x", &at_rest, &[], &[]),
            Err(Error::NothingToPlot { .. })
        ));
    }

    #[test]
    fn a_bode_curve_that_is_zero_everywhere_has_a_note_and_no_legend_entry() {
        use crate::linear::{log_space, Linearization};
        use nalgebra::{matrix, SVector};
        // Two uncoupled oscillators: a force on the first does not reach the second, whose
        // receptance is exactly zero (H = K_dyn⁻¹ e₀ with a diagonal K_dyn).
        let lin = Linearization::<2> {
            t: 0.0,
            q: SVector::zeros(),
            qd: SVector::zeros(),
            qdd: SVector::zeros(),
            mass: matrix![1.0, 0.0; 0.0, 1.0],
            damping: matrix![0.02, 0.0; 0.0, 0.02],
            stiffness: matrix![1.0, 0.0; 0.0, 4.0],
        };
        let h = lin
            .frequency_response(0, &[0, 1], &log_space(0.1, 10.0, 200).unwrap())
            .unwrap();
        assert!(h.values[1].iter().all(|z| z.norm() == 0.0));
        let (curves, notes) = bode_curves(&h, &["driven", "uncoupled"]).unwrap();
        let names: Vec<&str> = curves.iter().map(|c| c.0.as_str()).collect();
        assert_eq!(names, ["driven"]);
        assert_eq!(notes[0], "not drawn: uncoupled");
        assert!(notes[1].contains("|H| = 0 at every frequency"), "{notes:?}");
        // In the figure the label appears once, in the note: no legend entry names it.
        let path =
            std::env::temp_dir().join(format!("lagrangian_bode_zero_{}.svg", std::process::id()));
        let f1 = 1.0 / (2.0 * std::f64::consts::PI);
        bode_plot(&path, "Uncoupled", &h, &["driven", "uncoupled"], &[f1]).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        let _ = std::fs::remove_file(&path);
        assert_eq!(svg.matches("uncoupled").count(), 1, "{svg}");
        assert_eq!(svg.matches(">\ndriven\n<").count(), 1, "{svg}");
        // The marked frequency is labelled with its value (f = 1/2π Hz, three digits).
        assert!(svg.contains("f1 = 0.159 Hz"), "{svg}");
    }

    #[test]
    fn marker_labels_that_would_overlap_take_rows_of_their_own() {
        assert_eq!(marker_label(2, 15.7), "f2 = 15.7 Hz");
        assert_eq!(marker_label(1, 0.52345), "f1 = 0.523 Hz");
        // Three labels 100 px wide: the second starts 50 px after the first (overlap), the
        // third 200 px after it (free in the first row again).
        let rows = label_rows(&[(100.0, 100.0), (150.0, 100.0), (300.0, 100.0)]);
        assert_eq!(rows, [0, 1, 0]);
        assert_eq!(label_rows(&[(0.0, 10.0), (17.0, 10.0)]), [0, 1]);
        assert_eq!(label_rows(&[(0.0, 10.0), (18.0, 10.0)]), [0, 0]);
    }

    #[test]
    fn the_level_patterns_read_apart() {
        // Each pattern differs from every other in the pieces per period or by 3× or more in
        // the length of its longest piece: long dashes, dots, dash-dots.
        let shape = |p: &[(f64, f64)]| (p.len(), p.iter().map(|q| q.0).fold(0.0, f64::max));
        for (i, a) in PATTERNS.iter().enumerate() {
            for b in &PATTERNS[i + 1..] {
                let ((na, la), (nb, lb)) = (shape(a), shape(b));
                assert!(na != nb || la.max(lb) >= 3.0 * la.min(lb), "{a:?} {b:?}");
            }
        }
        // The pieces of a line: the pattern repeated and the last piece cut at the end.
        assert_eq!(
            pattern_pieces(&[(16.0, 6.0)], 50.0),
            [(0.0, 16.0), (22.0, 38.0), (44.0, 50.0)]
        );
        assert_eq!(
            pattern_pieces(&[(12.0, 4.0), (2.5, 4.0)], 30.0),
            [(0.0, 12.0), (16.0, 18.5), (22.5, 30.0)]
        );
        assert!(pattern_pieces(&[(0.0, 0.0)], 10.0).len() == 1);
    }

    #[test]
    fn a_detail_panel_shows_the_window_and_refuses_an_empty_one() {
        let path =
            std::env::temp_dir().join(format!("lagrangian_detail_{}.svg", std::process::id()));
        let curve: Vec<(f64, f64)> = (0..=1000)
            .map(|i| i as f64 * 0.01)
            .map(|t| (t, t.sin()))
            .collect();
        let level = Reference::Level {
            label: "paper: mean",
            y: 0.0,
            x: None,
        };
        line_chart_with_detail(
            &path,
            "Sine",
            "t [s]",
            "y [m]",
            &[("ours", curve.clone())],
            std::slice::from_ref(&level),
            (0.0, 0.1),
        )
        .unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        assert!(svg.contains("detail: t from 0 to 0.1 s"), "{svg}");
        // The upper panel's legend names the level; the detail repeats no legend.
        assert_eq!(svg.matches("paper: mean").count(), 1);
        let _ = std::fs::remove_file(&path);
        for window in [(20.0, 30.0), (0.1, 0.0), (f64::NAN, 1.0)] {
            let e = line_chart_with_detail(
                &path,
                "Sine",
                "t [s]",
                "y",
                &[("ours", curve.clone())],
                &[],
                window,
            )
            .unwrap_err();
            assert!(matches!(e, Error::NothingToPlot { .. }), "{e:?}");
        }
        assert!(!path.exists());
    }
}
