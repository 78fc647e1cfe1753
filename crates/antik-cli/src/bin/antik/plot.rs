//! SVG figures: convergence curves (the paper's Figure 5) and the fuzzy Q surface.

use antik::{Error, Result};
use antik_cli::experiment::FuzzyQ;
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
    let mut svg = String::new();
    convergence_into(&mut svg, path, title, curves)?;
    whole(path, &svg)
}

/// An SVG written whole (a partial file renamed into place), never half a figure.
fn whole(path: &str, svg: &str) -> Result<()> {
    antik::io::output::write_whole(std::path::Path::new(path), svg.as_bytes())
}

fn convergence_into(svg: &mut String, path: &str, title: &str, curves: &[Vec<f64>]) -> Result<()> {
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
            antik_cli::experiment::median(
                &curves
                    .iter()
                    .filter_map(|c| c.get(i).cloned())
                    .collect::<Vec<_>>(),
            )
        })
        .collect();
    let root = SVGBackend::with_string(svg, (900, 560)).into_drawing_area();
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
    let mut svg = String::new();
    fuzzy_into(&mut svg, path, fuzzy)?;
    whole(path, &svg)
}

fn fuzzy_into(svg: &mut String, path: &str, fuzzy: &FuzzyQ) -> Result<()> {
    let (nx, ny) = (64usize, 64usize);
    let (xmax, ymax) = (fuzzy.max_iter(), fuzzy.f_max());
    let root = SVGBackend::with_string(svg, (820, 640)).into_drawing_area();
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
    colour_bar(&bar, path, "Q", (40, 52))?;
    root.present().map_err(|e| plot_err(path, e))?;
    Ok(())
}

/// A viridis colour bar from 0 to 1 in `area`, its axis named `label`, `margins`
/// (top, bottom) from the area's edges.
fn colour_bar(
    area: &DrawingArea<SVGBackend, plotters::coord::Shift>,
    path: &str,
    label: &str,
    margins: (u32, u32),
) -> Result<()> {
    let mut bar = ChartBuilder::on(area)
        .margin_top(margins.0)
        .margin_bottom(margins.1)
        .y_label_area_size(40)
        .build_cartesian_2d(0f64..1f64, 0f64..1f64)
        .map_err(|e| plot_err(path, e))?;
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(label)
        .draw()
        .map_err(|e| plot_err(path, e))?;
    bar.draw_series((0..100).map(|k| {
        let q = k as f64 / 100.0;
        Rectangle::new(
            [(0.0, q), (1.0, q + 0.01)],
            ViridisRGB::get_color(q).filled(),
        )
    }))
    .map_err(|e| plot_err(path, e))?;
    Ok(())
}

/// A scene in three orthographic views (top x–y, front x–z, side y–z), one scale
/// for all: the obstacles as grey wireframes, the robot's spheres as discs coloured
/// by link (outlined red where they collide), and `title` above.
pub fn scene_svg(
    path: &str,
    title: &str,
    spheres: &[antik::PlacedSphere],
    obstacles: &[(String, Vec<[[f64; 3]; 2]>)],
) -> Result<Vec<u8>> {
    let Some((lo, hi)) = extent(spheres, obstacles) else {
        return Err(plot_err(path, "nothing to draw"));
    };
    let span = (0..3).map(|i| hi[i] - lo[i]).fold(1e-3, f64::max) * 1.05;
    let mid: [f64; 3] = std::array::from_fn(|i| 0.5 * (lo[i] + hi[i]));
    let (panel, top) = (420u32, 40u32);
    let scale = f64::from(panel - 20) / span;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (3 * panel, panel + top)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_err(path, e))?;
        root.draw_text(title, &("sans-serif", 16).into_text_style(&root), (10, 10))
            .map_err(|e| plot_err(path, e))?;
        let views = [
            ("top (x right, y up)", 0, 1),
            ("front (x right, z up)", 0, 2),
            ("side (y right, z up)", 1, 2),
        ];
        for (v, (name, a, b)) in views.iter().enumerate() {
            let x0 = v as i32 * panel as i32;
            let px = |p: [f64; 3]| {
                (
                    x0 + (f64::from(panel) / 2.0 + (p[*a] - mid[*a]) * scale) as i32,
                    top as i32 + (f64::from(panel) / 2.0 - (p[*b] - mid[*b]) * scale) as i32,
                )
            };
            root.draw(&Rectangle::new(
                [
                    (x0 + 2, top as i32),
                    (x0 + panel as i32 - 2, (top + panel) as i32 - 2),
                ],
                BLACK.mix(0.3).stroke_width(1),
            ))
            .map_err(|e| plot_err(path, e))?;
            root.draw_text(
                name,
                &("sans-serif", 13).into_text_style(&root),
                (x0 + 8, top as i32 + 6),
            )
            .map_err(|e| plot_err(path, e))?;
            for (_, edges) in obstacles {
                for e in edges {
                    root.draw(&PathElement::new(
                        vec![px(e[0]), px(e[1])],
                        RGBColor(90, 90, 90).stroke_width(1),
                    ))
                    .map_err(|e| plot_err(path, e))?;
                }
            }
            // Farthest first along the dropped axis, so that near spheres cover far ones.
            let depth = 3 - a - b;
            let mut order: Vec<usize> = (0..spheres.len()).collect();
            order.sort_by(|&i, &j| spheres[i].center[depth].total_cmp(&spheres[j].center[depth]));
            let mut links: Vec<&str> = spheres.iter().map(|s| s.link.as_str()).collect();
            links.dedup();
            for &i in &order {
                let s = &spheres[i];
                let k = links.iter().position(|l| *l == s.link).unwrap_or(0);
                let r = ((s.radius * scale) as i32).max(1);
                root.draw(&Circle::new(
                    px(s.center),
                    r,
                    Palette99::pick(k).mix(0.55).filled(),
                ))
                .map_err(|e| plot_err(path, e))?;
                let edge = if s.collides {
                    RED.stroke_width(2)
                } else {
                    BLACK.mix(0.5).stroke_width(1)
                };
                root.draw(&Circle::new(px(s.center), r, edge))
                    .map_err(|e| plot_err(path, e))?;
            }
        }
        root.present().map_err(|e| plot_err(path, e))?;
    }
    Ok(svg.into_bytes())
}

/// The box holding the spheres and the obstacles' (finite) edges, `None` when
/// there is nothing.
fn extent(
    spheres: &[antik::PlacedSphere],
    obstacles: &[(String, Vec<[[f64; 3]; 2]>)],
) -> Option<([f64; 3], [f64; 3])> {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let mut grow = |p: [f64; 3], r: f64| {
        for i in 0..3 {
            lo[i] = lo[i].min(p[i] - r);
            hi[i] = hi[i].max(p[i] + r);
        }
    };
    for s in spheres {
        grow(s.center, s.radius);
    }
    for (_, edges) in obstacles {
        for e in edges {
            grow(e[0], 0.0);
            grow(e[1], 0.0);
        }
    }
    lo[0].is_finite().then_some((lo, hi))
}

/// The reachability index of `map` as heat maps: up to 12 z-slices (evenly chosen)
/// in a grid, and the x–y projection of the maximum over z, one colour scale
/// (viridis, 0 to 1) with its bar, axes in robot units.
pub fn reach_svg(path: &str, map: &antik::reach::ReachMap, robot: &str) -> Result<()> {
    let g = &map.grid;
    let [nx, ny, nz] = g.dims;
    let slices: Vec<usize> = if nz <= 12 {
        (0..nz).collect()
    } else {
        (0..12).map(|k| k * (nz - 1) / 11).collect()
    };
    let (cols, panel) = (4usize, 260u32);
    let rows = slices.len().div_ceil(cols);
    let (big, bar, top) = (520u32, 90u32, 40u32);
    let width = (cols as u32 * panel).max(big) + bar;
    let height = top + big + rows as u32 * panel;
    let at = |ix: usize, iy: usize, iz: usize| map.index[g.voxel([ix, iy, iz])];
    let [x0, x1, y0, y1, _, _] = g.extent();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_err(path, e))?;
        let reached = map.reached_count();
        let title = format!(
            "{robot}: reachability index, {} voxels of {} × {} orientations, {:.1} % of queries reached",
            map.centers.len(),
            g.resolution,
            map.orientations.len(),
            100.0 * reached as f64 / map.queries().max(1) as f64
        );
        root.draw_text(&title, &("sans-serif", 16).into_text_style(&root), (10, 10))
            .map_err(|e| plot_err(path, e))?;
        let (upper, lower) = root.split_vertically(top + big);
        let (_, upper) = upper.split_vertically(top);
        let (main, legend) = upper.split_horizontally(width - bar);
        let heat = |area: &DrawingArea<SVGBackend, plotters::coord::Shift>,
                    caption: String,
                    value: &dyn Fn(usize, usize) -> f64,
                    small: bool|
         -> Result<()> {
            let mut chart = ChartBuilder::on(area)
                .caption(caption, ("sans-serif", if small { 12 } else { 15 }))
                .margin(6)
                .x_label_area_size(if small { 22 } else { 34 })
                .y_label_area_size(if small { 34 } else { 48 })
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|e| plot_err(path, e))?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_labels(if small { 3 } else { 6 })
                .y_labels(if small { 3 } else { 6 })
                .x_desc(if small { "" } else { "x" })
                .y_desc(if small { "" } else { "y" })
                .draw()
                .map_err(|e| plot_err(path, e))?;
            let r = g.resolution;
            let cells = (0..nx).flat_map(|i| (0..ny).map(move |j| (i, j)));
            chart
                .draw_series(cells.filter_map(|(i, j)| {
                    let v = value(i, j);
                    (v > 0.0).then(|| {
                        let (x, y) = (x0 + i as f64 * r, y0 + j as f64 * r);
                        Rectangle::new([(x, y), (x + r, y + r)], ViridisRGB::get_color(v).filled())
                    })
                }))
                .map_err(|e| plot_err(path, e))?;
            Ok(())
        };
        heat(
            &main,
            "x–y projection: the largest index over z (blank: none reached)".into(),
            &|i, j| (0..nz).map(|k| at(i, j, k)).fold(0.0, f64::max),
            false,
        )?;
        colour_bar(&legend, path, "index", (30, 40))?;
        let panels = lower.split_evenly((rows.max(1), cols));
        for (p, &k) in panels.iter().zip(&slices) {
            let z = g.min[2] + (k as f64 + 0.5) * g.resolution;
            heat(p, format!("z = {z:.3}"), &|i, j| at(i, j, k), true)?;
        }
        root.present().map_err(|e| plot_err(path, e))?;
    }
    whole(path, &svg)
}

/// A planned joint path: one panel a joint, its value over the waypoints, the range
/// inside its limits shaded, a gap where a waypoint has no solution, a red step
/// where the plan jumps, grey lines where a segment starts.
pub fn joint_path_svg(
    path: &str,
    title: &str,
    names: &[String],
    limits: &[[f64; 2]],
    rows: &[antik::io::plan::PlanRow],
) -> Result<Vec<u8>> {
    let n = names.len();
    let (width, panel) = (960u32, 150u32);
    let last = (rows.len().max(2) - 1) as f64;
    let mut svg = String::new();
    {
        let root =
            SVGBackend::with_string(&mut svg, (width, 40 + panel * n as u32)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_err(path, e))?;
        let root = root
            .titled(title, ("sans-serif", 16))
            .map_err(|e| plot_err(path, e))?;
        for (k, area) in root.split_evenly((n, 1)).iter().enumerate() {
            let [lo, hi] = limits[k];
            let values = rows.iter().filter_map(|r| r.q.as_ref().map(|q| q[k]));
            let (vlo, vhi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
            // The panel shows the limits where they are finite, and every value.
            let (ylo, yhi) = (
                if lo.is_finite() { lo.min(vlo) } else { vlo },
                if hi.is_finite() { hi.max(vhi) } else { vhi },
            );
            let (ylo, yhi) = if ylo.is_finite() && yhi.is_finite() {
                let pad = ((yhi - ylo) * 0.05).max(0.05);
                (ylo - pad, yhi + pad)
            } else {
                (-1.0, 1.0)
            };
            let mut chart = ChartBuilder::on(area)
                .margin(6)
                .x_label_area_size(if k + 1 == n { 28 } else { 6 })
                .y_label_area_size(60)
                .build_cartesian_2d(0f64..last, ylo..yhi)
                .map_err(|e| plot_err(path, e))?;
            chart
                .configure_mesh()
                .y_desc(names[k].as_str())
                .x_desc(if k + 1 == n { "waypoint" } else { "" })
                .x_labels(if k + 1 == n { 10 } else { 0 })
                .y_labels(4)
                .draw()
                .map_err(|e| plot_err(path, e))?;
            let band = [(0.0, lo.max(ylo)), (last, hi.min(yhi))];
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    band,
                    RGBColor(60, 160, 90).mix(0.12).filled(),
                )))
                .map_err(|e| plot_err(path, e))?;
            for t in 1..rows.len() {
                if rows[t].segment.is_some() && rows[t].segment != rows[t - 1].segment {
                    chart
                        .draw_series(LineSeries::new(
                            [(t as f64, ylo), (t as f64, yhi)],
                            BLACK.mix(0.25).stroke_width(1),
                        ))
                        .map_err(|e| plot_err(path, e))?;
                }
            }
            let colour = Palette99::pick(k);
            for run in runs(rows) {
                let points: Vec<(f64, f64)> = run
                    .clone()
                    .filter_map(|t| rows[t].q.as_ref().map(|q| (t as f64, q[k])))
                    .collect();
                if points.len() == 1 {
                    chart
                        .draw_series(std::iter::once(Circle::new(points[0], 2, colour.filled())))
                        .map_err(|e| plot_err(path, e))?;
                } else {
                    chart
                        .draw_series(LineSeries::new(points, colour.stroke_width(2)))
                        .map_err(|e| plot_err(path, e))?;
                }
            }
            for t in 1..rows.len() {
                if let (true, Some(a), Some(b)) = (rows[t].jump, &rows[t - 1].q, &rows[t].q) {
                    chart
                        .draw_series(LineSeries::new(
                            [((t - 1) as f64, a[k]), (t as f64, b[k])],
                            RED.stroke_width(1),
                        ))
                        .map_err(|e| plot_err(path, e))?;
                }
            }
        }
        root.present().map_err(|e| plot_err(path, e))?;
    }
    Ok(svg.into_bytes())
}

/// The stretches of waypoints drawn as one line: solved, and no jump between.
fn runs(rows: &[antik::io::plan::PlanRow]) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut start = None;
    for t in 0..=rows.len() {
        let breaks = t == rows.len() || rows[t].q.is_none() || rows[t].jump;
        if let Some(s) = start
            && breaks
        {
            out.push(s..t);
            start = None;
        }
        if t < rows.len() && rows[t].q.is_some() && start.is_none() {
            start = Some(t);
        }
    }
    out
}

/// A base placement over x–y at the best candidate's yaw and height: the vote's
/// estimate of the share of tasks reached (viridis, 0 to 1; grey where the base
/// is blocked by the world), the tasks' positions (red crosses), the best base
/// (a ring, its yaw a line) and the other confirmed candidates (small rings).
pub fn place_svg(
    path: &str,
    p: &antik::place::Placement,
    tasks: &[glam::DAffine3],
    robot: &str,
) -> Result<()> {
    let g = &p.vote.grid;
    let [nx, ny, nw, nz] = g.shape();
    let best = p.candidates.first();
    let [_, _, kw, kz] = best.map_or([0; 4], |c| g.cell(c.index));
    let step = |v: &[f64]| if v.len() > 1 { v[1] - v[0] } else { 0.1 };
    let (sx, sy) = (step(&g.x), step(&g.y));
    let (mut x0, mut x1) = (g.x[0] - 0.5 * sx, g.x[nx - 1] + 0.5 * sx);
    let (mut y0, mut y1) = (g.y[0] - 0.5 * sy, g.y[ny - 1] + 0.5 * sy);
    for t in tasks {
        x0 = x0.min(t.translation.x - 0.05);
        x1 = x1.max(t.translation.x + 0.05);
        y0 = y0.min(t.translation.y - 0.05);
        y1 = y1.max(t.translation.y + 0.05);
    }
    let at = |i: usize, j: usize| ((i * ny + j) * nw + kw) * nz + kz;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (760, 640)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_err(path, e))?;
        let title = match best {
            Some(c) => format!(
                "{robot}: base placement for {} tasks at yaw {:.0}°, z {:.3}; best {:.0} % confirmed",
                tasks.len(),
                c.base[2].to_degrees(),
                c.base[3],
                100.0 * c.confirmed
            ),
            None => format!("{robot}: base placement for {} tasks", tasks.len()),
        };
        let root = root
            .titled(&title, ("sans-serif", 15))
            .map_err(|e| plot_err(path, e))?;
        let (main, legend) = root.split_horizontally(660);
        let mut chart = ChartBuilder::on(&main)
            .margin(10)
            .x_label_area_size(34)
            .y_label_area_size(48)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| plot_err(path, e))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x")
            .y_desc("y")
            .draw()
            .map_err(|e| plot_err(path, e))?;
        let cells = (0..nx).flat_map(|i| (0..ny).map(move |j| (i, j)));
        chart
            .draw_series(cells.map(|(i, j)| {
                let (x, y) = (g.x[i], g.y[j]);
                let k = at(i, j);
                let colour = if p.vote.blocked[k] {
                    RGBColor(190, 190, 190)
                } else {
                    ViridisRGB::get_color(p.vote.estimate[k].clamp(0.0, 1.0))
                };
                Rectangle::new(
                    [(x - 0.5 * sx, y - 0.5 * sy), (x + 0.5 * sx, y + 0.5 * sy)],
                    colour.filled(),
                )
            }))
            .map_err(|e| plot_err(path, e))?;
        let d = 0.01 * (x1 - x0).max(y1 - y0);
        for t in tasks {
            let (x, y) = (t.translation.x, t.translation.y);
            chart
                .draw_series([
                    PathElement::new(vec![(x - d, y - d), (x + d, y + d)], RED.stroke_width(2)),
                    PathElement::new(vec![(x - d, y + d), (x + d, y - d)], RED.stroke_width(2)),
                ])
                .map_err(|e| plot_err(path, e))?;
        }
        for (k, c) in p.candidates.iter().enumerate() {
            let (x, y) = (c.base[0], c.base[1]);
            let size = if k == 0 { 9 } else { 4 };
            chart
                .draw_series([Circle::new((x, y), size, WHITE.stroke_width(2))])
                .map_err(|e| plot_err(path, e))?;
            if k == 0 {
                let l = 4.0 * d;
                let tip = (x + l * c.base[2].cos(), y + l * c.base[2].sin());
                chart
                    .draw_series([PathElement::new(vec![(x, y), tip], WHITE.stroke_width(3))])
                    .map_err(|e| plot_err(path, e))?;
            }
        }
        colour_bar(&legend, path, "share of tasks (vote)", (30, 40))?;
        root.present().map_err(|e| plot_err(path, e))?;
    }
    whole(path, &svg)
}
