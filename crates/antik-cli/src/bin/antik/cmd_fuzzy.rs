//! `antik fuzzy`.

use antik_cli::experiment::{ColonyParams, FuzzyQ};

/// `antik fuzzy`.
#[derive(clap::Args)]
pub struct Args {
    /// Write the Q(NC, F) surface as an SVG heat map.
    #[arg(long)]
    plot: Option<String>,
    /// Max_Iter (the NC universe's upper end).
    #[arg(long, default_value_t = 1000)]
    iterations: usize,
    /// Free variables n (the F universe is (0, n+1]).
    #[arg(long, default_value_t = 4)]
    vars: usize,
    /// σ of the NC terms as a fraction of Max_Iter.
    #[arg(long)]
    nc_sigma: Option<f64>,
    /// σ of the F terms as a fraction of n+1.
    #[arg(long)]
    f_sigma: Option<f64>,
    /// σ of the Q terms.
    #[arg(long)]
    q_sigma: Option<f64>,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    if let Some(p) = &a.plot {
        antik::io::output::check_outputs(&[("plot", std::path::Path::new(p))], &[])?;
    }
    let mut fp = ColonyParams::paper().fuzzy;
    if let Some(v) = a.nc_sigma {
        fp.nc_sigma = v;
    }
    if let Some(v) = a.f_sigma {
        fp.f_sigma = v;
    }
    if let Some(v) = a.q_sigma {
        fp.q_sigma = v;
    }
    if a.vars == 0 {
        usage_bail!("--vars must be at least 1");
    }
    let f_max = a.vars as f64 + 1.0;
    let fz = FuzzyQ::new(fp, a.iterations, f_max)?;
    outln!(
        "Q(NC, F): NC on [0, {}], F on (0, {}], σ = {}·range, {}·range, {} (Q); {} samples",
        a.iterations,
        f_max,
        fp.nc_sigma,
        fp.f_sigma,
        fp.q_sigma,
        fp.resolution
    );
    let fs: Vec<f64> = (0..=5).map(|k| f_max * k as f64 / 5.0).collect();
    out!("{:>8}", "NC \\ F");
    for f in &fs {
        out!("{f:>8.2}");
    }
    outln!();
    for k in 0..=4 {
        let nc = a.iterations as f64 * k as f64 / 4.0;
        out!("{nc:>8.0}");
        for f in &fs {
            out!("{:>8.4}", fz.q(nc, *f));
        }
        outln!();
    }
    if let Some(path) = a.plot {
        crate::plot::fuzzy_svg(&path, &fz)?;
        warn!("antik: wrote {path}");
    }
    Ok(())
}
