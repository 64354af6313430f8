//! SVG line charts of simulation results (feature `plot`), as the model examples draw the
//! papers' figures, and Bode plots of frequency responses.

use crate::linear::FrequencyResponse;
use crate::Error;
use plotters::prelude::*;
use std::path::Path;

/// A named curve: its legend label and its `(x, y)` points.
pub type Curve<'a> = (&'a str, Vec<(f64, f64)>);

/// Writes an 900 × 500 SVG line chart of `curves` to `path`, with a legend when there is more
/// than one curve. Non-finite points are skipped; the axes span the finite data.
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
    let err = |e: &dyn std::fmt::Display| Error::OutputFile {
        path: path.display().to_string(),
        message: e.to_string(),
    };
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
        let points: usize = curves.iter().map(|c| c.1.len()).sum();
        return Err(Error::NothingToPlot {
            figure: title.to_string(),
            reason: format!(
                "none of the {points} points of its {} curve(s) has a finite x and y",
                curves.len()
            ),
        });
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
    let root = SVGBackend::new(path, (900, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .draw()
        .map_err(|e| err(&e))?;
    let colours = [BLUE, RED, GREEN, MAGENTA, BLACK];
    for (i, (name, data)) in curves.iter().enumerate() {
        let c = colours[i % colours.len()];
        chart
            .draw_series(LineSeries::new(
                data.iter().filter(finite).copied(),
                c.stroke_width(2),
            ))
            .map_err(|e| err(&e))?
            .label(*name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c));
    }
    if curves.len() > 1 {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))
}

/// Writes a 900 × 700 SVG Bode plot of `response` to `path`: the magnitude `20 log₁₀|H|` (dB)
/// above and the unwrapped phase (degrees) below, both against the frequency in Hz on a
/// logarithmic axis, one curve per output coordinate, labelled by `labels` in the order of
/// `response.outputs` (`q<i>` where a label is missing). Each frequency of `markers_hz` (e.g.
/// the modal frequencies) is drawn as a vertical dashed line in both panels. Grid points at
/// `ω = 0` and non-finite values are skipped.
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
    let err = |e: &dyn std::fmt::Display| Error::OutputFile {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let hz = response.frequency_hz();
    // (label, magnitude points, phase points) per output.
    type Points = Vec<(f64, f64)>;
    let mut curves: Vec<(String, Points, Points)> = Vec::new();
    for (j, &o) in response.outputs.iter().enumerate() {
        let name = labels
            .get(j)
            .map(|s| s.to_string())
            .unwrap_or_else(|| format!("q{o}"));
        let db = response.magnitude_db(o)?;
        let phase = response.phase(o)?;
        let keep = |k: &usize| hz[*k] > 0.0 && db[*k].is_finite() && phase[*k].is_finite();
        let idx: Vec<usize> = (0..hz.len()).filter(keep).collect();
        curves.push((
            name,
            idx.iter().map(|&k| (hz[k], db[k])).collect(),
            idx.iter()
                .map(|&k| (hz[k], phase[k].to_degrees()))
                .collect(),
        ));
    }
    let magnitudes: Vec<(f64, f64)> = curves.iter().flat_map(|c| c.1.iter().copied()).collect();
    let phases: Vec<(f64, f64)> = curves.iter().flat_map(|c| c.2.iter().copied()).collect();
    if magnitudes.is_empty() {
        return Err(Error::NothingToPlot {
            figure: title.to_string(),
            reason: format!(
                "none of the {} grid points has a positive frequency and a finite, non-zero \
                 receptance",
                hz.len()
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
    let root = SVGBackend::new(path, (900, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let root = root
        .titled(title, ("sans-serif", 20))
        .map_err(|e| err(&e))?;
    let (upper, lower) = root.split_vertically(350);
    let colours = [BLUE, RED, GREEN, MAGENTA, BLACK];
    let markers: Vec<f64> = markers_hz
        .iter()
        .copied()
        .filter(|f| f.is_finite() && *f >= f0 && *f <= f1)
        .collect();
    for (panel, area, (y0, y1), y_label) in [
        (0, &upper, (m0, m1), "|H| [dB]"),
        (1, &lower, (p0, p1), "phase [deg]"),
    ] {
        let mut chart = ChartBuilder::on(area)
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(80)
            .build_cartesian_2d((f0..f1).log_scale(), y0..y1)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("f [Hz]")
            .y_desc(y_label)
            .draw()
            .map_err(|e| err(&e))?;
        for &f in &markers {
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(f, y0), (f, y1)],
                    6,
                    4,
                    BLACK.mix(0.5).stroke_width(1),
                ))
                .map_err(|e| err(&e))?;
        }
        for (i, c) in curves.iter().enumerate() {
            let colour = colours[i % colours.len()];
            let data = if panel == 0 { &c.1 } else { &c.2 };
            chart
                .draw_series(LineSeries::new(
                    data.iter().copied(),
                    colour.stroke_width(2),
                ))
                .map_err(|e| err(&e))?
                .label(c.0.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
        }
        if panel == 0 && curves.len() > 1 {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()
                .map_err(|e| err(&e))?;
        }
    }
    root.present().map_err(|e| err(&e))
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
