//! SVG figures: convergence curves (the paper's Figure 5) and the fuzzy Q surface.

use antik::experiment::FuzzyQ;
use antik::{Error, Result};
use plotters::prelude::*;

fn plot_err(path: &str, e: impl std::fmt::Display) -> Error {
    Error::Plot {
        path: path.into(),
        message: e.to_string(),
    }
}

/// Best-so-far error against iteration, one thin line per run and the median in bold,
/// on a log scale.
pub fn convergence_svg(path: &str, title: &str, curves: &[Vec<f64>]) -> Result<()> {
    let iters = curves.iter().map(Vec::len).max().unwrap_or(0);
    if iters == 0 {
        return Err(plot_err(path, "nothing to plot"));
    }
    let finite = curves
        .iter()
        .flatten()
        .cloned()
        .filter(|v| v.is_finite() && *v > 0.0);
    let (lo, hi) = finite.fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
    let (lo, hi) = if lo.is_finite() {
        (lo * 0.8, hi * 1.25)
    } else {
        (1e-3, 1.0)
    };
    let median: Vec<f64> = (0..iters)
        .map(|i| {
            antik::experiment::median(
                &curves
                    .iter()
                    .filter_map(|c| c.get(i).cloned())
                    .collect::<Vec<_>>(),
            )
        })
        .collect();
    let root = SVGBackend::new(path, (900, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| plot_err(path, e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(1f64..iters as f64, (lo..hi).log_scale())
        .map_err(|e| plot_err(path, e))?;
    chart
        .configure_mesh()
        .x_desc("iteration")
        .y_desc("best-so-far ||A - T||_1")
        .draw()
        .map_err(|e| plot_err(path, e))?;
    for (k, c) in curves.iter().enumerate() {
        let color = Palette99::pick(k).mix(0.45);
        chart
            .draw_series(LineSeries::new(
                c.iter()
                    .enumerate()
                    .filter(|(_, v)| v.is_finite())
                    .map(|(i, &v)| ((i + 1) as f64, v.max(lo))),
                color.stroke_width(1),
            ))
            .map_err(|e| plot_err(path, e))?;
    }
    chart
        .draw_series(LineSeries::new(
            median
                .iter()
                .enumerate()
                .filter(|(_, v)| v.is_finite())
                .map(|(i, &v)| ((i + 1) as f64, v.max(lo))),
            BLACK.stroke_width(3),
        ))
        .map_err(|e| plot_err(path, e))?
        .label("median over seeds")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(3)));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| plot_err(path, e))?;
    root.present().map_err(|e| plot_err(path, e))?;
    Ok(())
}

/// The Q(NC, F) surface of a controller as a heat map.
pub fn fuzzy_svg(path: &str, fuzzy: &FuzzyQ) -> Result<()> {
    let (nx, ny) = (64usize, 64usize);
    let (xmax, ymax) = (fuzzy.max_iter(), fuzzy.f_max());
    let root = SVGBackend::new(path, (820, 640)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| plot_err(path, e))?;
    let (main, bar) = root.split_horizontally(720);
    let mut chart = ChartBuilder::on(&main)
        .caption(
            "fuzzy Q(NC, F), Table 1 rules, Mamdani min/max, centroid",
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(0f64..xmax, 0f64..ymax)
        .map_err(|e| plot_err(path, e))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("NC (iteration)")
        .y_desc("F of the group's best ant")
        .draw()
        .map_err(|e| plot_err(path, e))?;
    let (dx, dy) = (xmax / nx as f64, ymax / ny as f64);
    let cells = (0..nx).flat_map(|i| (0..ny).map(move |j| (i, j)));
    chart
        .draw_series(cells.map(|(i, j)| {
            let (x, y) = (i as f64 * dx, j as f64 * dy);
            let q = fuzzy.q(x + 0.5 * dx, y + 0.5 * dy);
            Rectangle::new(
                [(x, y), (x + dx, y + dy)],
                ViridisRGB::get_color(q).filled(),
            )
        }))
        .map_err(|e| plot_err(path, e))?;
    let mut legend = ChartBuilder::on(&bar)
        .margin_top(40)
        .margin_bottom(52)
        .y_label_area_size(40)
        .build_cartesian_2d(0f64..1f64, 0f64..1f64)
        .map_err(|e| plot_err(path, e))?;
    legend
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc("Q")
        .draw()
        .map_err(|e| plot_err(path, e))?;
    legend
        .draw_series((0..100).map(|k| {
            let q = k as f64 / 100.0;
            Rectangle::new(
                [(0.0, q), (1.0, q + 0.01)],
                ViridisRGB::get_color(q).filled(),
            )
        }))
        .map_err(|e| plot_err(path, e))?;
    root.present().map_err(|e| plot_err(path, e))?;
    Ok(())
}
