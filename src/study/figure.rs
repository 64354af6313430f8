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

/// Viridis (matplotlib's default colour map) through 9 of its stops, as `[r, g, b]` in
/// `0..=255`: perceptually uniform and readable in grey and by colour-blind readers.
/// Continuous, every value its own colour (no palette of a few steps), and smooth: a
/// Catmull–Rom spline through the stops, whose slope does not jump at a stop as straight lines
/// between them would (the jumps show as bands, Mach bands, in a smooth ramp of colour).
fn viridis_rgb(u: f64) -> [f64; 3] {
    const STOPS: [[f64; 3]; 9] = [
        [68.0, 1.0, 84.0],
        [71.0, 44.0, 122.0],
        [59.0, 81.0, 139.0],
        [44.0, 113.0, 142.0],
        [33.0, 144.0, 141.0],
        [39.0, 173.0, 129.0],
        [92.0, 200.0, 99.0],
        [170.0, 220.0, 50.0],
        [253.0, 231.0, 37.0],
    ];
    let u = if u.is_finite() {
        u.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let last = STOPS.len() - 1;
    let s = u * last as f64;
    let i = (s.floor() as usize).min(last - 1);
    let w = s - i as f64;
    // The neighbours beyond the ends are reflected (p₋₁ = 2p₀ − p₁), so that the end pieces
    // keep the end slopes of the secants.
    let at = |k: isize| -> [f64; 3] {
        let (a, b) = if k < 0 {
            (STOPS[0], STOPS[1])
        } else if k as usize > last {
            (STOPS[last], STOPS[last - 1])
        } else {
            return STOPS[k as usize];
        };
        [2.0 * a[0] - b[0], 2.0 * a[1] - b[1], 2.0 * a[2] - b[2]]
    };
    let i = i as isize;
    let (p0, p1, p2, p3) = (at(i - 1), at(i), at(i + 1), at(i + 2));
    let (w2, w3) = (w * w, w * w * w);
    let mut c = [0.0; 3];
    for k in 0..3 {
        c[k] = 0.5
            * (2.0 * p1[k]
                + (p2[k] - p0[k]) * w
                + (2.0 * p0[k] - 5.0 * p1[k] + 4.0 * p2[k] - p3[k]) * w2
                + (3.0 * p1[k] - p0[k] - 3.0 * p2[k] + p3[k]) * w3);
        c[k] = c[k].clamp(0.0, 255.0);
    }
    c
}

/// [`viridis_rgb`] as a colour.
fn viridis(u: f64) -> RGBColor {
    let [r, g, b] = viridis_rgb(u);
    RGBColor(r.round() as u8, g.round() as u8, b.round() as u8)
}

/// Five significant digits, no trailing zeros: axis and legend labels.
fn short(v: f64) -> String {
    significant(v, 5)
}

/// `v` to `digits` significant digits, no trailing zeros.
fn significant(v: f64, digits: i32) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let decimals = (digits - 1 - v.abs().log10().floor() as i32).clamp(0, 12) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Readable names of the study keys and outputs of the two shipped machines
/// (`study::machines`, docs/studies/*.toml); [`axis_label`] falls back to the key's last part.
const KEY_NAMES: [(&str, &str); 14] = [
    ("scenario.hoist_ramp", "hoist-flow ramp at the start"),
    ("params.slew_brake_torque", "slewing-brake torque"),
    ("k_dyn_start", "dynamic coefficient k, start"),
    ("k_dyn_slew_brake", "dynamic coefficient k, brake"),
    ("rope_force_max_start", "rope-force peak, start"),
    ("rope_force_max_slew_brake", "rope-force peak, brake"),
    ("rope_force_mean_start", "rope-force mean, start"),
    ("scenario.flow_ramp_in", "flow ramp-in time"),
    ("load.mass", "load in the basket"),
    ("front_fy_max", "front-wheel reaction, peak"),
    ("front_fy_static", "front-wheel reaction, static"),
    ("front_fy_dynamic_factor", "front-wheel peak / static"),
    ("front_fy_start_amplitude", "front-wheel start-up amplitude"),
    ("rear_fy_max", "rear-wheel reaction, peak"),
];

/// The axis label of the study column `key` with `unit`: a readable name (from a table of the
/// shipped studies' keys and outputs, else the key's last `.`-part with spaces for
/// underscores) and the unit in brackets (none for a dimensionless `-` or empty unit).
///
/// ```
/// use lagrangian::study::figure::axis_label;
/// assert_eq!(axis_label("params.slew_brake_torque", "N·m"), "slewing-brake torque [N·m]");
/// assert_eq!(axis_label("k_dyn_start", "-"), "dynamic coefficient k, start");
/// assert_eq!(axis_label("params.rope_stiffness", "N/m"), "rope stiffness [N/m]");
/// ```
pub fn axis_label(key: &str, unit: &str) -> String {
    let name = readable_name(key);
    match unit.trim() {
        "" | "-" => name,
        u => format!("{name} [{u}]"),
    }
}

/// The readable name of [`axis_label`], without the unit.
fn readable_name(key: &str) -> String {
    KEY_NAMES.iter().find(|(k, _)| *k == key).map_or_else(
        || key.rsplit('.').next().unwrap_or(key).replace('_', " "),
        |(_, n)| n.to_string(),
    )
}

/// The grid values to label on an axis of `n` cells with room for `room` labels: every k-th
/// value from the first, `k` the smallest step that fits, each shown to four significant
/// digits (so that the label is the grid value, not a rounded tick between two cells).
fn grid_ticks(values: &[f64], room: usize) -> Vec<(usize, String)> {
    let n = values.len();
    let k = n.div_ceil(room.max(1)).max(1);
    (0..n)
        .step_by(k)
        .map(|i| (i, significant(values[i], 4)))
        .collect()
}

/// Writes a 900 × 640 SVG heat map of `c` to `path`: one cell per grid point, the cells equal
/// and in the order of the parameters' values (whatever their spacing), coloured by viridis
/// between the output's finite minimum and maximum (failed cases grey), with a colour bar of
/// one step a pixel. The axes' ticks sit at the cells' centres, labelled with the grid values
/// (every one, or every k-th where they would not fit).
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
    let (nx, ny) = (c.x.len(), c.y.len());
    // Cell i spans [i − ½, i + ½]: equal cells for any grid, the ticks at their centres.
    let (x_ticks, y_ticks) = (grid_ticks(&c.x, 8), grid_ticks(&c.y, 14));
    let root = SVGBackend::new(path, (900, 640)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (main, bar) = root.split_horizontally(720);
    let mut chart = ChartBuilder::on(&main)
        .caption(title, ("sans-serif", 24))
        .margin(12)
        .x_label_area_size(64)
        .y_label_area_size(90)
        .build_cartesian_2d(-0.5..nx as f64 - 0.5, -0.5..ny as f64 - 0.5)
        .map_err(|e| err(&e))?;
    // No ticks of plotters' own (round numbers between the cells): those at the grid values
    // are drawn below.
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(0)
        .y_labels(0)
        .x_desc(x_label)
        .y_desc(y_label)
        .axis_desc_style(("sans-serif", 20))
        .draw()
        .map_err(|e| err(&e))?;
    use plotters::style::text_anchor::{HPos, Pos, VPos};
    let tick_font = |h, v| {
        ("sans-serif", 16)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(h, v))
    };
    for (i, label) in &x_ticks {
        let (px, py) = chart.backend_coord(&(*i as f64, -0.5));
        root.draw(&PathElement::new(vec![(px, py), (px, py + 6)], BLACK))
            .map_err(|e| err(&e))?;
        root.draw(&Text::new(
            label.clone(),
            (px, py + 9),
            tick_font(HPos::Center, VPos::Top),
        ))
        .map_err(|e| err(&e))?;
    }
    for (i, label) in &y_ticks {
        let (px, py) = chart.backend_coord(&(-0.5, *i as f64));
        root.draw(&PathElement::new(vec![(px - 6, py), (px, py)], BLACK))
            .map_err(|e| err(&e))?;
        root.draw(&Text::new(
            label.clone(),
            (px - 9, py),
            tick_font(HPos::Right, VPos::Center),
        ))
        .map_err(|e| err(&e))?;
    }
    let grey = RGBColor(190, 190, 190);
    chart
        .draw_series(c.z.iter().enumerate().flat_map(|(iy, row)| {
            row.iter().enumerate().map(move |(ix, &v)| {
                let colour = if v.is_finite() {
                    viridis((v - z0) / (z1 - z0))
                } else {
                    grey
                };
                let (x, y) = (ix as f64, iy as f64);
                Rectangle::new([(x - 0.5, y - 0.5), (x + 0.5, y + 0.5)], colour.filled())
            })
        }))
        .map_err(|e| err(&e))?;
    let zf = crate::plot::AxisFormat::new(z_label, z0, z1, 8);
    let mut scale = ChartBuilder::on(&bar)
        .margin_top(52)
        .margin_bottom(76)
        .margin_right(12)
        .y_label_area_size(84)
        .build_cartesian_2d(0.0..1.0, z0..z1)
        .map_err(|e| err(&e))?;
    scale
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(zf.label.as_str())
        .axis_desc_style(("sans-serif", 18))
        .y_label_style(("sans-serif", 15))
        .y_label_formatter(&|v| zf.tick(*v))
        .draw()
        .map_err(|e| err(&e))?;
    // One step a pixel of the bar's height: a ramp as smooth as the screen shows.
    let steps = scale.plotting_area().get_pixel_range().1.len().max(2);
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
            .map_or_else(|| axis_label(name, ""), |c| axis_label(&c.name, &c.unit))
    };
    let title = fig.title.clone().unwrap_or_else(|| {
        let name = |key: &str| axis_label(key, "");
        format!(
            "{} against {} and {}",
            name(&fig.output),
            name(&fig.x),
            name(&fig.y)
        )
    });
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
                .map(|&i| {
                    // `hoist-flow ramp at the start = 0.02 s`: the value with its unit.
                    let unit = results
                        .params
                        .iter()
                        .find(|p| p.name == fig.y)
                        .map_or("", |p| p.unit.trim());
                    let unit = if unit == "-" { "" } else { unit };
                    format!("{} = {} {unit}", readable_name(&fig.y), short(c.y[i]))
                        .trim_end()
                        .to_string()
                })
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The 20 values of `count = 20` from `from` to `to`, as a grid study makes them.
    fn grid(from: f64, to: f64) -> Vec<f64> {
        (0..20)
            .map(|i| from + (to - from) * i as f64 / 19.0)
            .collect()
    }

    #[test]
    fn heat_map_ticks_are_the_grid_values() {
        let (x, y) = (grid(0.02, 1.0), grid(100.0, 1000.0));
        let xt = grid_ticks(&x, 8);
        // 20 values with room for 8: every third, from the first.
        assert_eq!(
            xt.iter().map(|t| t.0).collect::<Vec<_>>(),
            [0, 3, 6, 9, 12, 15, 18]
        );
        for (i, label) in &xt {
            let v: f64 = label.parse().unwrap();
            assert!(
                (v - x[*i]).abs() <= 5e-4 * x[*i].abs(),
                "{label} for {}",
                x[*i]
            );
        }
        assert_eq!(xt[1].1, "0.1747"); // 0.02 + 3·0.98/19 = 0.174737
        assert_eq!(grid_ticks(&[1.0, 2.0, 3.0], 8).len(), 3);
        // In the figure: every x and y tick label is one of those grid values (the output
        // spans 3 to 4, so that the colour bar's ticks are none of the numbers below).
        let z: Vec<Vec<f64>> = y
            .iter()
            .map(|&b| x.iter().map(|&a| 3.0 + a * b / 1000.0).collect())
            .collect();
        let path = std::env::temp_dir().join(format!("lagrangian_heat_{}.svg", std::process::id()));
        let cells = Cells {
            x: x.clone(),
            y: y.clone(),
            z,
        };
        heat_map(&path, "t", "ramp [s]", "torque [N·m]", "k", &cells).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        let _ = std::fs::remove_file(&path);
        for (_, label) in xt.iter().chain(&grid_ticks(&y, 14)) {
            assert!(svg.contains(&format!(">\n{label}\n<")), "{label}");
        }
        // No tick between two grid values (plotters' own round ticks: 0.1, 0.2, …, 200, …).
        for round in ["0.1", "0.2", "0.5", "200", "500"] {
            assert!(!svg.contains(&format!(">\n{round}\n<")), "{round}");
        }
    }

    #[test]
    fn axis_labels_are_names_and_units_not_raw_keys() {
        assert_eq!(
            axis_label("params.slew_brake_torque", "N·m"),
            "slewing-brake torque [N·m]"
        );
        assert_eq!(
            axis_label("scenario.flow_ramp_in", "s"),
            "flow ramp-in time [s]"
        );
        assert_eq!(axis_label("load.mass", "kg"), "load in the basket [kg]");
        assert_eq!(axis_label("params.some_new_key", ""), "some new key");
        // Every shipped study's keys and outputs: no dot, no underscore.
        for (key, _) in KEY_NAMES {
            let l = axis_label(key, "N");
            assert!(!l.contains('.') && !l.contains('_'), "{key}: {l}");
        }
        #[cfg(all(feature = "io", feature = "models"))]
        for column in super::super::machines::pile_press_outputs()
            .iter()
            .chain(&super::super::machines::boom_lift_outputs())
        {
            assert!(
                KEY_NAMES.iter().any(|(k, _)| *k == column.name),
                "{}: give it a readable name in KEY_NAMES",
                column.name
            );
        }
    }

    #[test]
    fn the_colour_map_is_smooth_and_its_lightness_rises() {
        let luminance = |u: f64| {
            let [r, g, b] = viridis_rgb(u);
            0.2126 * r + 0.7152 * g + 0.0722 * b
        };
        // It passes through its stops (the ends are matplotlib's first and last colour).
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(viridis(0.5), RGBColor(33, 144, 141));
        // Lighter with every step: the map reads in grey.
        let n = 1000;
        for i in 0..n {
            let (a, b) = (i as f64 / n as f64, (i + 1) as f64 / n as f64);
            assert!(luminance(b) > luminance(a), "at u = {a}");
        }
        // No kink at an interior stop: the slopes either side agree to 1 % of 8·255 a unit
        // of u (straight lines between the stops jump by up to 18 % of it: 376 a unit of u, in
        // the red channel at the stop 5/8).
        let h = 1e-6;
        for k in 1..8 {
            let u = k as f64 / 8.0;
            let (l, m, r) = (viridis_rgb(u - h), viridis_rgb(u), viridis_rgb(u + h));
            for c in 0..3 {
                let (left, right) = ((m[c] - l[c]) / h, (r[c] - m[c]) / h);
                assert!(
                    (left - right).abs() < 0.01 * 8.0 * 255.0,
                    "stop {k}, channel {c}"
                );
            }
        }
    }
}
