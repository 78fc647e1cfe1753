//! `antik paper`: the paper's experiment.

use crate::common::{ColonyArgs, make_device};
use antik_cli::experiment::{PAPER_TABLE3, PAPER_TABLE4, Walk, run_paper};

/// `antik paper`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    colony: ColonyArgs,
    /// Number of seeds.
    #[arg(long, default_value_t = 10)]
    seeds: usize,
    /// First seed (runs use seed, seed+1, …).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Backend for synchronous presets.
    #[arg(long, value_parser = crate::common::named::<antik::Backend>(), default_value = "cpu")]
    backend: antik::Backend,
    /// Print the report as JSON (SPEC §5).
    #[arg(long)]
    json: bool,
    /// Write the convergence curves (Figure 5) as SVG.
    #[arg(long)]
    plot: Option<String>,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    if let Some(p) = &a.plot {
        antik::io::output::check_outputs(&[("plot", std::path::Path::new(p))], &[])?;
    }
    let params = a.colony.params("paper")?;
    if params.walk == Walk::Sequential && a.backend == antik::Backend::Gpu {
        usage_bail!(
            "preset `{}` walks sequentially (each ant sees the previous ants' local updates), which is CPU-only by nature; \
             use --backend cpu, or a synchronous preset (paper-sync, tuned) on the GPU",
            params.preset
        );
    }
    let choice = if params.walk == Walk::Sequential {
        antik::Backend::Cpu
    } else {
        a.backend
    };
    let mut device = make_device(choice, a.json)?;
    let report = run_paper(&params, a.seeds, a.seed, &mut device)?;
    if let Some(path) = &a.plot {
        let title = format!("antik paper --preset {}: {} seeds", params.preset, a.seeds);
        crate::plot::convergence_svg(path, &title, &report.curves)?;
        if !a.json {
            warn!("antik: wrote {path}");
        }
    }
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    outln!(
        "preset {} ({} walks), {} seeds, {} iterations x {} ants, {}",
        params.preset,
        report.walk,
        a.seeds,
        params.max_iter,
        params.ants,
        report.backend
    );
    outln!();
    outln!("Table 3: best solution over seeds");
    outln!(
        "{:>10} {:>10} {:>10} {:>10} {:>10} {:>10}",
        "",
        "||A-T||_1",
        "theta2",
        "theta3",
        "theta4",
        "theta5"
    );
    let b = &report.best;
    out!("{:>10} {:>10.4}", "antik", b.error);
    for t in &b.theta {
        out!(" {t:>10.4}");
    }
    outln!("   (seed {})", b.seed);
    out!("{:>10} {:>10.4}", "paper", PAPER_TABLE3.1);
    for t in PAPER_TABLE3.0 {
        out!(" {t:>10.4}");
    }
    outln!();
    outln!();
    outln!("Table 4: best-so-far ||A-T||_1 over seeds, and time");
    outln!(
        "{:>9} {:>10} {:>10} {:>10} {:>10} | {:>10} {:>8}",
        "iteration",
        "median",
        "min",
        "max",
        "seconds",
        "paper",
        "paper s"
    );
    for c in &report.checkpoints {
        let paper = PAPER_TABLE4.iter().find(|p| p.0 == c.iteration);
        let (pe, ps) = paper
            .map(|p| (format!("{:.4}", p.2), format!("{:.2}", p.1)))
            .unwrap_or_default();
        outln!(
            "{:>9} {:>10.4} {:>10.4} {:>10.4} {:>10.4} | {:>10} {:>8}",
            c.iteration,
            c.median,
            c.min,
            c.max,
            c.seconds,
            pe,
            ps
        );
    }
    Ok(())
}
