//! Figures of a study (features `parallel` and `plot`): a heat map of one output over the grid
//! of two parameters, and the output against one parameter with a line for each value of the
//! other (through [`crate::plot::line_chart`]).

use super::spec::FigureSpec;
use super::StudyResults;
use crate::Error;
use plotters::prelude::*;
use std::path::Path;

/// The cells of an output over two parameters: the distinct values of `x` and `y` (sorted) and
/// `z[iy][ix]` (NaN where no row succeeded).
#[derive(Debug, Clone, PartialEq)]
pub struct Cells {
    /// Distinct values of the horizontal parameter.
    pub x: Vec<f64>,
    /// Distinct values of the vertical parameter.
    pub y: Vec<f64>,
    /// The output, `z[iy][ix]`.
    pub z: Vec<Vec<f64>>,
}

/// Collects an output over the values of two parameters (a grid study's rows; with more than
/// two parameters, the last row of each `(x, y)` pair wins).
///
/// # Errors
/// [`Error::ParameterFile`] if `x` or `y` is not a parameter or `output` not an output of the study.
pub fn cells(results: &StudyResults, x: &str, y: &str, output: &str) -> Result<Cells, Error> {
    let missing = |what: &str, name: &str| Error::ParameterFile {
        location: "figure".into(),
        message: format!(
            "`{name}` is not {what} of the study (parameters: {}; outputs: {})",
            results
                .params
                .iter()
                .map(|c| c.name.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            results
                .outputs
                .iter()
                .map(|c| c.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    let jx = match results.column_index(x) {
        Some((false, j)) => j,
        _ => return Err(missing("a parameter", x)),
    };
    let jy = match results.column_index(y) {
        Some((false, j)) => j,
        _ => return Err(missing("a parameter", y)),
    };
    let jz = match results.column_index(output) {
        Some((true, j)) => j,
        _ => return Err(missing("an output", output)),
    };
    let distinct = |j: usize| {
        let mut v: Vec<f64> = results.rows.iter().map(|r| r.params[j]).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let (xs, ys) = (distinct(jx), distinct(jy));
    let mut z = vec![vec![f64::NAN; xs.len()]; ys.len()];
    let find = |v: &[f64], a: f64| v.binary_search_by(|b| b.total_cmp(&a)).unwrap_or(0);
    for r in &results.rows {
        if let Ok(o) = &r.outcome {
            z[find(&ys, r.params[jy])][find(&xs, r.params[jx])] = o[jz];
        }
    }
    Ok(Cells { x: xs, y: ys, z })
}

/// Viridis (matplotlib's default colour map), interpolated between 9 of its stops: perceptually
/// uniform and readable in grey and by colour-blind readers.
fn viridis(u: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    let u = if u.is_finite() {
        u.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let s = u * (STOPS.len() - 1) as f64;
    let i = (s.floor() as usize).min(STOPS.len() - 2);
    let w = s - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + w * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Five significant digits, no trailing zeros: axis and legend labels.
fn short(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (4 - v.abs().log10().floor() as i32).clamp(0, 12) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Cell edges: midpoints between the values, the outer cells as wide as their neighbours.
fn edges(v: &[f64]) -> Vec<f64> {
    if v.len() == 1 {
        return vec![v[0] - 0.5, v[0] + 0.5];
    }
    let mut e = Vec::with_capacity(v.len() + 1);
    e.push(v[0] - 0.5 * (v[1] - v[0]));
    for w in v.windows(2) {
        e.push(0.5 * (w[0] + w[1]));
    }
    let n = v.len();
    e.push(v[n - 1] + 0.5 * (v[n - 1] - v[n - 2]));
    e
}

/// Writes a 900 × 600 SVG heat map of `c` to `path`, cells coloured by viridis between the
/// output's finite minimum and maximum (failed cases grey), with a colour bar.
///
/// # Errors
/// [`Error::OutputFile`] naming `path` if no value is finite or the file cannot be written.
pub fn heat_map(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    z_label: &str,
    c: &Cells,
) -> Result<(), Error> {
    let err = |e: &dyn std::fmt::Display| Error::OutputFile {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let (mut z0, mut z1) = (f64::INFINITY, f64::NEG_INFINITY);
    for &v in c.z.iter().flatten().filter(|v| v.is_finite()) {
        z0 = z0.min(v);
        z1 = z1.max(v);
    }
    if !z0.is_finite() {
        return Err(err(&"no finite value to draw"));
    }
    if z1 <= z0 {
        z1 = z0 + z0.abs().max(1e-12) * 1e-6;
    }
    let (ex, ey) = (edges(&c.x), edges(&c.y));
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (main, bar) = root.split_horizontally(740);
    let mut chart = ChartBuilder::on(&main)
        .caption(title, ("sans-serif", 20))
        .margin(10)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(ex[0]..ex[ex.len() - 1], ey[0]..ey[ey.len() - 1])
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .draw()
        .map_err(|e| err(&e))?;
    let grey = RGBColor(190, 190, 190);
    chart
        .draw_series(c.z.iter().enumerate().flat_map(|(iy, row)| {
            let (ex, ey) = (&ex, &ey);
            row.iter().enumerate().map(move |(ix, &v)| {
                let colour = if v.is_finite() {
                    viridis((v - z0) / (z1 - z0))
                } else {
                    grey
                };
                Rectangle::new(
                    [(ex[ix], ey[iy]), (ex[ix + 1], ey[iy + 1])],
                    colour.filled(),
                )
            })
        }))
        .map_err(|e| err(&e))?;
    let mut scale = ChartBuilder::on(&bar)
        .margin_top(40)
        .margin_bottom(55)
        .margin_right(10)
        .y_label_area_size(85)
        .caption(z_label, ("sans-serif", 14))
        .build_cartesian_2d(0.0..1.0, z0..z1)
        .map_err(|e| err(&e))?;
    scale
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_label_style(("sans-serif", 13))
        .y_label_formatter(&|v| short(*v))
        .draw()
        .map_err(|e| err(&e))?;
    let steps = 100;
    scale
        .draw_series((0..steps).map(|i| {
            let (a, b) = (i as f64 / steps as f64, (i + 1) as f64 / steps as f64);
            Rectangle::new(
                [(0.0, z0 + a * (z1 - z0)), (1.0, z0 + b * (z1 - z0))],
                viridis(0.5 * (a + b)).filled(),
            )
        }))
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))
}

/// Draws the figure `fig` of `results` to `path`: a [`heat_map`], or the output against `x` with
/// one line for each of up to six values of `y` spread over its range
/// ([`crate::plot::line_chart`]).
///
/// # Errors
/// As [`cells`] and the drawing; [`Error::ParameterFile`] for a `kind` other than `heat_map` or `lines`.
pub fn draw(results: &StudyResults, fig: &FigureSpec, path: &Path) -> Result<(), Error> {
    let c = cells(results, &fig.x, &fig.y, &fig.output)?;
    let label = |name: &str| {
        results
            .params
            .iter()
            .chain(&results.outputs)
            .find(|c| c.name == name)
            .map_or(name.to_string(), |c| c.header())
    };
    let title = fig
        .title
        .clone()
        .unwrap_or_else(|| format!("{} against {} and {}", fig.output, fig.x, fig.y));
    match fig.kind.as_str() {
        "heat_map" => heat_map(
            path,
            &title,
            &label(&fig.x),
            &label(&fig.y),
            &label(&fig.output),
            &c,
        ),
        "lines" => {
            let n = c.y.len();
            let picks: Vec<usize> = if n <= 6 {
                (0..n).collect()
            } else {
                let mut p: Vec<usize> = (0..6).map(|i| i * (n - 1) / 5).collect();
                p.dedup();
                p
            };
            let names: Vec<String> = picks
                .iter()
                .map(|&i| format!("{} = {}", label(&fig.y), short(c.y[i])))
                .collect();
            let curves: Vec<crate::plot::Curve<'_>> = picks
                .iter()
                .zip(&names)
                .map(|(&i, name)| {
                    (
                        name.as_str(),
                        c.x.iter().copied().zip(c.z[i].iter().copied()).collect(),
                    )
                })
                .collect();
            crate::plot::line_chart(path, &title, &label(&fig.x), &label(&fig.output), &curves)
        }
        other => Err(Error::ParameterFile {
            location: "figure".into(),
            message: format!("kind `{other}`: expected heat_map or lines"),
        }),
    }
}
