//! Pose files written (as `antik sample` writes them): CSV with the columns
//! `id,row,x,y,z,qw,qx,qy,qz`, and with the joints the poses came from, `q1..qN`.

use crate::sample::Sample;
use std::io::Write;

/// Writes a pose file of `samples` to `out`: a header, then a row a sample with the
/// id `sN` and the 0-based `row` N (so a dataset split over machines keys each
/// pose), and with `joints` (the arm's joint count) the sample's joints as well.
/// Returns the rows written; `out` is flushed.
pub fn write_samples(
    samples: impl Iterator<Item = Sample>,
    joints: Option<usize>,
    out: &mut dyn Write,
) -> std::io::Result<usize> {
    let mut header = String::from("id,row,x,y,z,qw,qx,qy,qz");
    for k in 1..=joints.unwrap_or(0) {
        header += &format!(",q{k}");
    }
    writeln!(out, "{header}")?;
    let mut written = 0;
    for (i, s) in samples.enumerate() {
        let p = s.pose;
        let mut line = format!(
            "s{i},{i},{},{},{},{},{},{},{}",
            p[0], p[1], p[2], p[3], p[4], p[5], p[6]
        );
        if joints.is_some() {
            for v in &s.q {
                line += &format!(",{v}");
            }
        }
        writeln!(out, "{line}")?;
        written += 1;
    }
    out.flush()?;
    Ok(written)
}
