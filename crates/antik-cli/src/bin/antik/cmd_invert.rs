//! `antik invert`: a reachability map's inverse, the arm's base in the tool's frame
//! for every reached query.

use antik::io::output::check_outputs;
use antik::reach::ReachMap;
use std::path::PathBuf;

/// `antik invert`.
#[derive(clap::Args)]
pub struct Args {
    /// A forward map (`antik reach`'s .npz).
    #[arg(long, value_name = "M.npz")]
    map: PathBuf,
    /// The inverse map (.npz: `base` (N, 7) the arm's base in the tool's frame,
    /// `voxel`, `orientation`, `manipulability` (N,), `meta`).
    #[arg(long)]
    out: PathBuf,
    /// No summary.
    #[arg(long)]
    quiet: bool,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    crate::common::no_stdout_npz(&a.out, "invert")?;
    check_outputs(&[("out", a.out.as_path())], &[a.map.as_path()])?;
    let t0 = std::time::Instant::now();
    let (map, meta) = ReachMap::read_npz(&a.map)?;
    let inv = map.inverse();
    inv.write_npz(&a.out, &meta)?;
    if !a.quiet {
        warn!(
            "{} reached queries of {} inverted in {:.2} s",
            inv.base.len(),
            map.queries(),
            t0.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
