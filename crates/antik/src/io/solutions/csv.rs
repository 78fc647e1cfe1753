//! CSV solution rows: written, and read back by a resume.

use super::rows::{RowKey, check_q, check_status, is_label};
use super::sink::csv_write_err;
use super::{Layout, SolutionRow};
use crate::error::{Error, Result};
use std::io::Write;
use std::path::Path;

/// CSV rows: one record and one number formatter for the whole batch, no allocation
/// per field, floats in their shortest round-trip form.
pub(super) fn write_csv(
    w: &mut csv::Writer<Box<dyn Write>>,
    rows: &[SolutionRow<'_>],
    layout: Layout,
    name: &Path,
) -> Result<()> {
    let io = |e: std::io::Error| Error::write(name, e);
    // One record and one number formatter for the whole batch: no
    // allocation per field; floats in their shortest round-trip form.
    let mut rec = csv::ByteRecord::new();
    let mut fmt = ryu::Buffer::new();
    let mut int = itoa::Buffer::new();
    let mut status = String::new();
    for r in rows {
        rec.clear();
        rec.push_field(r.id.as_bytes());
        if layout.multi {
            rec.push_field(int.format(r.solution).as_bytes());
        }
        rec.push_field(if r.converged { b"true" } else { b"false" });
        for v in [r.pos_err, r.rot_err] {
            rec.push_field(if v.is_finite() {
                fmt.format_finite(v).as_bytes()
            } else {
                b""
            });
        }
        rec.push_field(int.format(r.iterations).as_bytes());
        status.clear();
        use std::fmt::Write as _;
        let _ = write!(status, "{}", r.status);
        rec.push_field(status.as_bytes());
        if layout.steps {
            rec.push_field(match r.step {
                Some(v) if v.is_finite() => fmt.format_finite(v).as_bytes(),
                _ => b"",
            });
        }
        if layout.clearance {
            rec.push_field(match r.clearance {
                Some(c) if c.distance.is_finite() => fmt.format_finite(c.distance).as_bytes(),
                _ => b"",
            });
        }
        if layout.branches {
            status.clear();
            if let Some(b) = r.branch {
                status.push_str(&b.label.text());
            }
            rec.push_field(status.as_bytes());
            rec.push_field(match r.branch {
                Some(b) if b.sigma_min.is_finite() => fmt.format_finite(b.sigma_min).as_bytes(),
                _ => b"",
            });
        }
        if r.q.is_empty() {
            for _ in 0..layout.joints {
                rec.push_field(b"");
            }
        } else {
            for &v in r.q {
                rec.push_field(if v.is_finite() {
                    fmt.format_finite(v).as_bytes()
                } else {
                    b""
                });
            }
        }
        w.write_byte_record(&rec)
            .map_err(|e| csv_write_err(name, e))?;
    }
    w.flush().map_err(io)?;
    Ok(())
}

pub(super) fn csv_row(
    layout: Layout,
    text: &str,
    header: &[String],
    limits: &[[f64; 2]],
) -> std::result::Result<RowKey, String> {
    let mut r = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(text.as_bytes());
    let mut rec = csv::StringRecord::new();
    match r.read_record(&mut rec) {
        Ok(true) => {}
        _ => return Err("not a CSV row".into()),
    }
    if rec.len() != header.len() {
        return Err(format!(
            "{} fields, the header has {}",
            rec.len(),
            header.len()
        ));
    }
    let mut f = rec.iter();
    let mut next = || f.next().unwrap_or("");
    let id = next().to_string();
    let solution = if layout.multi {
        let s = next();
        s.parse::<usize>()
            .map_err(|_| format!("solution `{}` is not an index", crate::text::clip(s, 20)))?
    } else {
        0
    };
    let converged = match next() {
        "true" => true,
        "false" => false,
        s => {
            return Err(format!(
                "converged `{}` is not true or false",
                crate::text::clip(s, 20)
            ));
        }
    };
    let err = |s: &str, what: &str| -> std::result::Result<(), String> {
        if s.is_empty() || s.parse::<f64>().is_ok_and(|v| v.is_finite() && v >= 0.0) {
            Ok(())
        } else {
            Err(format!(
                "{what} `{}` is not a number",
                crate::text::clip(s, 20)
            ))
        }
    };
    err(next(), "pos_err")?;
    err(next(), "rot_err")?;
    let it = next();
    it.parse::<usize>()
        .map_err(|_| format!("iterations `{}` is not a count", crate::text::clip(it, 20)))?;
    let status = next().to_string();
    if layout.steps {
        err(next(), "max_step")?;
    }
    if layout.clearance {
        let c = next();
        if !(c.is_empty() || c.parse::<f64>().is_ok_and(f64::is_finite)) {
            return Err(format!(
                "clearance `{}` is not a number",
                crate::text::clip(c, 20)
            ));
        }
    }
    if layout.branches {
        let b = next();
        if !is_label(b) {
            return Err(format!(
                "branch `{}` is not a label",
                crate::text::clip(b, 20)
            ));
        }
        err(next(), "sigma_min")?;
    }
    let fields: Vec<&str> = (0..layout.joints).map(|_| next()).collect();
    let has_q = !fields.iter().all(|s| s.is_empty());
    check_status(&status, converged, has_q)?;
    if has_q {
        let q: Vec<f64> = fields
            .iter()
            .map(|s| s.parse::<f64>().unwrap_or(f64::NAN))
            .collect();
        check_q(&q, limits)?;
    }
    Ok(RowKey {
        id: Some(id),
        solution,
    })
}
