//! Several-target files (SPEC §3, "Several targets on one robot"): a CSV whose
//! header declares the targets, per target `<link>.x,<link>.y,<link>.z` and, for a
//! whole pose, `<link>.qw,<link>.qx,<link>.qy,<link>.qz` (`<link>@<ref>.…`: the pose
//! of `link` in the frame of `ref`; the field is what follows the last `.`, so link
//! names may hold dots), or JSON lines `{"id": …, "targets": {"<label>": [x, y, z,
//! qw, qx, qy, qz] or [x, y, z]}}`; and their solutions, CSV or JSON lines.

use crate::error::{Error, Result};
use crate::io::output::Output;
use crate::io::poses::{LineCap, Source};
use crate::text::clip;
use antik_core::math::Iso;
use std::io::{BufRead, Write};
use std::path::Path;

/// The fields of one target's columns, in the order of a pose row.
pub const TARGET_FIELDS: [&str; 7] = ["x", "y", "z", "qw", "qx", "qy", "qz"];

/// One target a file declares.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DeclaredTarget {
    /// `link` or `link@ref`, as the file writes it.
    pub label: String,
    /// The link.
    pub link: String,
    /// The reference link of a relative target.
    pub reference: Option<String>,
    /// A whole pose (seven fields) rather than a position (three).
    pub pose: bool,
}

impl DeclaredTarget {
    /// The target labelled `label` (`link` or `link@ref`); an error for an empty
    /// link or reference.
    pub fn of(label: &str, pose: bool) -> std::result::Result<DeclaredTarget, String> {
        let (link, reference) = match label.split_once('@') {
            Some((l, r)) => (l, Some(r)),
            None => (label, None),
        };
        if link.is_empty() || reference.is_some_and(|r| r.is_empty() || r.contains('@')) {
            return Err(format!(
                "target `{}`: need `link` or `link@reference`",
                clip(label, 80)
            ));
        }
        Ok(DeclaredTarget {
            label: label.to_string(),
            link: link.to_string(),
            reference: reference.map(str::to_string),
            pose,
        })
    }
}

/// A declared target and its columns (3 or 7, in [`TARGET_FIELDS`]' order).
pub type TargetColumns = (DeclaredTarget, Vec<usize>);

/// The targets of a CSV header, with each one's columns (`None` when the header
/// declares none: it is a one-pose file). A target with some but not all of its
/// fields (a half-written pose) is an error naming it and the columns it lacks.
pub fn targets_of_header(header: &[&str], file: &str) -> Result<Option<Vec<TargetColumns>>> {
    let mut found: Vec<(String, [Option<usize>; 7])> = Vec::new();
    for (i, h) in header.iter().enumerate() {
        let Some((label, field)) = h.rsplit_once('.') else {
            continue;
        };
        let Some(f) = TARGET_FIELDS.iter().position(|t| *t == field) else {
            continue;
        };
        if label.is_empty() {
            return Err(Error::file(
                file,
                format!("column `{}`: no link before the `.`", clip(h, 80)),
            ));
        }
        let k = match found.iter().position(|(l, _)| l == label) {
            Some(k) => k,
            None => {
                found.push((label.to_string(), [None; 7]));
                found.len() - 1
            }
        };
        if found[k].1[f].is_some() {
            return Err(Error::file(
                file,
                format!("column `{}` appears twice", clip(h, 80)),
            ));
        }
        found[k].1[f] = Some(i);
    }
    if found.is_empty() {
        return Ok(None);
    }
    let mut out = Vec::new();
    for (label, cols) in found {
        let pos = cols[..3].iter().all(Option::is_some);
        let rot = cols[3..].iter().all(Option::is_some);
        let any_rot = cols[3..].iter().any(Option::is_some);
        if !pos || (any_rot && !rot) {
            let missing: Vec<String> = TARGET_FIELDS
                .iter()
                .zip(&cols)
                .filter(|(f, c)| c.is_none() && (any_rot || ["x", "y", "z"].contains(f)))
                .map(|(f, _)| format!("{label}.{f}"))
                .collect();
            return Err(Error::file(
                file,
                format!(
                    "target `{}` is half written: missing column{} {}",
                    clip(&label, 80),
                    if missing.len() == 1 { "" } else { "s" },
                    clip(&missing.join(", "), 300)
                ),
            ));
        }
        let t = DeclaredTarget::of(&label, rot).map_err(|m| Error::file(file, m))?;
        let n = if rot { 7 } else { 3 };
        out.push((t, cols[..n].iter().map(|c| c.unwrap_or(0)).collect()));
    }
    Ok(Some(out))
}

/// One row of a several-target file.
#[derive(Clone, Debug, PartialEq)]
pub struct TargetRecord {
    /// Its id (the `id` column, else the 0-based row number).
    pub id: String,
    /// One pose per declared target, in their order (a position target's rotation
    /// is the identity); `Err` when the row is invalid, with why.
    pub poses: std::result::Result<Vec<Iso>, String>,
}

/// A pose from 7 or 3 values of `label`, checked as pose files are.
fn pose_of(label: &str, v: &[f64]) -> std::result::Result<Iso, String> {
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(format!(
            "column `{}.{}`: {} is not finite",
            clip(label, 80),
            TARGET_FIELDS[i],
            v[i]
        ));
    }
    if v.len() == 3 {
        return Ok(Iso::trans(v[0], v[1], v[2]));
    }
    let a: [f64; 7] = v.try_into().map_err(|_| "need 7 values".to_string())?;
    Iso::from_pose7(&a).map_err(|n| {
        format!(
            "target `{}`: quaternion (qw, qx, qy, qz) has norm {n:.6}, not 1",
            clip(label, 80)
        )
    })
}

enum Rows {
    Csv {
        rdr: Box<csv::Reader<LineCap<Source>>>,
        cols: Vec<Vec<usize>>,
        id: Option<usize>,
        record: csv::StringRecord,
    },
    Jsonl {
        lines: std::io::BufReader<Source>,
        pending: Option<String>,
        line: u64,
    },
}

/// Reads a several-target file batch by batch.
pub struct TargetReader {
    rows: Rows,
    /// The targets the file declares, in its order.
    pub targets: Vec<DeclaredTarget>,
    file: String,
    read: u64,
}

impl TargetReader {
    /// Opens `path` (`.csv` or `.jsonl`); `None` when it declares no targets (a
    /// one-pose file: its own reader reads it).
    pub fn open(path: &Path) -> Result<Option<TargetReader>> {
        let file = path.display().to_string();
        let src: Source = Box::new(std::fs::File::open(path).map_err(|e| Error::io(path, e))?);
        match crate::io::extension(path).as_str() {
            "csv" => Self::csv(src, &file),
            "jsonl" | "ndjson" => Self::jsonl(src, &file),
            _ => Ok(None),
        }
    }

    fn csv(src: Source, file: &str) -> Result<Option<TargetReader>> {
        let (rdr, header) = crate::io::poses::open_csv(src, file)?;
        let fields: Vec<&str> = header.iter().collect();
        let Some(found) = targets_of_header(&fields, file)? else {
            return Ok(None);
        };
        let id = fields.iter().position(|h| *h == "id");
        let (targets, cols) = found.into_iter().unzip();
        Ok(Some(TargetReader {
            rows: Rows::Csv {
                rdr: Box::new(rdr),
                cols,
                id,
                record: csv::StringRecord::new(),
            },
            targets,
            file: file.to_string(),
            read: 0,
        }))
    }

    fn jsonl(src: Source, file: &str) -> Result<Option<TargetReader>> {
        let mut lines = std::io::BufReader::new(src);
        let mut line = 0;
        // The first line with content declares the targets.
        let first = loop {
            let mut s = String::new();
            let n = lines
                .read_line(&mut s)
                .map_err(|e| Error::file(file, e.to_string()))?;
            if n == 0 {
                return Ok(None);
            }
            line += 1;
            if !s.trim().is_empty() {
                break s;
            }
        };
        let v: serde_json::Value = serde_json::from_str(&first).map_err(|e| {
            Error::file(
                file,
                format!("line {line}: not JSON: {}", clip(&e.to_string(), 200)),
            )
        })?;
        let Some(map) = v.get("targets").and_then(|t| t.as_object()) else {
            return Ok(None);
        };
        let mut targets = Vec::new();
        for (label, val) in map {
            let n = val.as_array().map_or(0, Vec::len);
            if n != 3 && n != 7 {
                return Err(Error::file(
                    file,
                    format!(
                        "line {line}: target `{}`: need [x, y, z] or [x, y, z, qw, qx, qy, qz]",
                        clip(label, 80)
                    ),
                ));
            }
            targets.push(DeclaredTarget::of(label, n == 7).map_err(|m| Error::file(file, m))?);
        }
        if targets.is_empty() {
            return Err(Error::file(
                file,
                format!("line {line}: `targets` is empty"),
            ));
        }
        Ok(Some(TargetReader {
            rows: Rows::Jsonl {
                lines,
                pending: Some(first),
                line: line - 1,
            },
            targets,
            file: file.to_string(),
            read: 0,
        }))
    }

    /// Rows read so far.
    pub fn rows_read(&self) -> u64 {
        self.read
    }

    /// Up to `max` more rows into `out` (cleared); the count, 0 at the end. A row
    /// that cannot be read as CSV or JSON is an error; a row with a bad value is a
    /// record whose `poses` says why.
    pub fn next_batch(&mut self, max: usize, out: &mut Vec<TargetRecord>) -> Result<usize> {
        out.clear();
        while out.len() < max {
            let row = self.read + 1;
            let r = match &mut self.rows {
                Rows::Csv {
                    rdr,
                    cols,
                    id,
                    record,
                } => {
                    match rdr.read_record(record) {
                        Ok(false) => break,
                        Ok(true) => {}
                        Err(e) => {
                            return Err(Error::Pose {
                                file: self.file.clone(),
                                location: format!("row {row}: "),
                                message: clip(&e.to_string(), 200),
                            });
                        }
                    }
                    csv_row(record, cols, *id, &self.targets, row)
                }
                Rows::Jsonl {
                    lines,
                    pending,
                    line,
                } => {
                    let text = match pending.take() {
                        Some(t) => t,
                        None => {
                            let mut s = String::new();
                            let n = lines
                                .read_line(&mut s)
                                .map_err(|e| Error::file(&self.file, e.to_string()))?;
                            if n == 0 {
                                break;
                            }
                            s
                        }
                    };
                    *line += 1;
                    if text.trim().is_empty() {
                        continue;
                    }
                    json_row(&text, &self.targets, row).map_err(|m| Error::Pose {
                        file: self.file.clone(),
                        location: format!("line {line}: "),
                        message: m,
                    })?
                }
            };
            out.push(r);
            self.read += 1;
        }
        Ok(out.len())
    }
}

fn csv_row(
    record: &csv::StringRecord,
    cols: &[Vec<usize>],
    id: Option<usize>,
    targets: &[DeclaredTarget],
    row: u64,
) -> TargetRecord {
    let id = id
        .and_then(|i| record.get(i))
        .map_or_else(|| (row - 1).to_string(), str::to_string);
    let poses = (|| {
        let mut poses = Vec::with_capacity(cols.len());
        for (t, c) in targets.iter().zip(cols) {
            let mut v = [0.0; 7];
            for (k, &i) in c.iter().enumerate() {
                let s = record.get(i).unwrap_or("").trim();
                v[k] = s.parse::<f64>().map_err(|_| {
                    format!(
                        "row {row}, column `{}.{}`: `{}` is not a number",
                        clip(&t.label, 80),
                        TARGET_FIELDS[k],
                        clip(s, 40)
                    )
                })?;
            }
            poses.push(pose_of(&t.label, &v[..c.len()]).map_err(|m| format!("row {row}, {m}"))?);
        }
        Ok(poses)
    })();
    TargetRecord { id, poses }
}

fn json_row(
    text: &str,
    targets: &[DeclaredTarget],
    row: u64,
) -> std::result::Result<TargetRecord, String> {
    let v: serde_json::Value = serde_json::from_str(text)
        .map_err(|e| format!("not JSON: {}", clip(&e.to_string(), 200)))?;
    let id = match v.get("id") {
        Some(serde_json::Value::String(s)) => s.clone(),
        Some(serde_json::Value::Number(n)) => n.to_string(),
        _ => (row - 1).to_string(),
    };
    let Some(map) = v.get("targets").and_then(|t| t.as_object()) else {
        return Err("no `targets` object".into());
    };
    let poses = (|| {
        if let Some(k) = map.keys().find(|k| targets.iter().all(|t| &t.label != *k)) {
            return Err(format!(
                "target `{}` is not in the first line's targets",
                clip(k, 80)
            ));
        }
        let mut poses = Vec::with_capacity(targets.len());
        for t in targets {
            let Some(arr) = map.get(&t.label).and_then(|a| a.as_array()) else {
                return Err(format!("target `{}` is missing", clip(&t.label, 80)));
            };
            let want = if t.pose { 7 } else { 3 };
            let vals: Option<Vec<f64>> = arr.iter().map(|x| x.as_f64()).collect();
            match vals {
                Some(vals) if vals.len() == want => poses.push(pose_of(&t.label, &vals)?),
                _ => {
                    return Err(format!(
                        "target `{}`: need {want} numbers, as on the first line",
                        clip(&t.label, 80)
                    ));
                }
            }
        }
        Ok(poses)
    })();
    Ok(TargetRecord { id, poses })
}

/// The formats a several-target solution file is written in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TargetFormat {
    /// CSV with a header.
    Csv,
    /// JSON lines.
    Jsonl,
}

/// One solved row, for [`TargetWriter`].
#[derive(Clone, Debug)]
pub struct TargetRow<'a> {
    /// The row's id.
    pub id: &'a str,
    /// `ok`, `no_solution` or `invalid`.
    pub status: &'a str,
    /// Every target met inside every limit.
    pub converged: bool,
    /// The largest position and rotation errors (NaN when invalid).
    pub worst: (f64, f64),
    /// LM iterations.
    pub iterations: usize,
    /// The root's pose `x, y, z, qw, qx, qy, qz` (written with a floating base).
    pub base: [f64; 7],
    /// With a trajectory: the largest joint step from the previous row.
    pub step: Option<f64>,
    /// The variables.
    pub q: &'a [f64],
    /// Per target: position and rotation errors.
    pub errors: &'a [(f64, f64)],
}

/// Writes several-target solutions: `OUT.partial`, renamed when finished. CSV
/// columns: `id,converged,pos_err,rot_err,iterations,status` (and `max_step` for a
/// trajectory), then
/// `base.x,…,base.qz` with a floating base, the joints by name (the URDF's order),
/// and per target `<label>.pos_err,<label>.rot_err`.
pub struct TargetWriter {
    out: Option<Output>,
    w: std::io::BufWriter<Box<dyn Write>>,
    format: TargetFormat,
    joints: Vec<String>,
    labels: Vec<String>,
    floating: bool,
    steps: bool,
    name: String,
}

const BASE_COLS: [&str; 7] = [
    "base.x", "base.y", "base.z", "base.qw", "base.qx", "base.qy", "base.qz",
];

impl TargetWriter {
    /// Creates `path` (`-`: standard output in `format`), its format by extension
    /// otherwise (`.csv` or `.jsonl`).
    pub fn create(
        path: &Path,
        format: TargetFormat,
        joints: Vec<String>,
        labels: Vec<String>,
        floating: bool,
        steps: bool,
    ) -> Result<TargetWriter> {
        let name = path.display().to_string();
        let (out, sink, format): (Option<Output>, Box<dyn Write>, TargetFormat) =
            if path.as_os_str() == "-" {
                (None, Box::new(std::io::stdout()), format)
            } else {
                let format = match crate::io::extension(path).as_str() {
                    "csv" => TargetFormat::Csv,
                    "jsonl" | "ndjson" => TargetFormat::Jsonl,
                    other => {
                        return Err(Error::file(
                            &name,
                            format!(
                                "several-target solutions are written as .csv or .jsonl, not `.{}`",
                                clip(other, 20)
                            ),
                        ));
                    }
                };
                let mut o = Output::create(path)?;
                let f = o.file().try_clone().map_err(|e| Error::write(path, e))?;
                (Some(o), Box::new(f), format)
            };
        let mut tw = TargetWriter {
            out,
            w: std::io::BufWriter::with_capacity(1 << 16, sink),
            format,
            joints,
            labels,
            floating,
            steps,
            name,
        };
        if format == TargetFormat::Csv {
            let mut h: Vec<String> = [
                "id",
                "converged",
                "pos_err",
                "rot_err",
                "iterations",
                "status",
            ]
            .iter()
            .map(|s| s.to_string())
            .collect();
            if steps {
                h.push("max_step".into());
            }
            if floating {
                h.extend(BASE_COLS.iter().map(|s| s.to_string()));
            }
            h.extend(tw.joints.iter().map(|j| crate::io::csv_field(j)));
            for l in &tw.labels {
                h.push(crate::io::csv_field(&format!("{l}.pos_err")));
                h.push(crate::io::csv_field(&format!("{l}.rot_err")));
            }
            let line = h.join(",") + "\n";
            tw.put(line.as_bytes())?;
        }
        Ok(tw)
    }

    /// The file being written (the partial), for messages.
    fn written(&self) -> std::path::PathBuf {
        self.out.as_ref().map_or_else(
            || std::path::PathBuf::from(&self.name),
            |o| o.partial().to_path_buf(),
        )
    }

    fn put(&mut self, b: &[u8]) -> Result<()> {
        match self.w.write_all(b) {
            Ok(()) => Ok(()),
            Err(e) => Err(Error::write(self.written(), e)),
        }
    }

    /// Writes one row.
    pub fn write(&mut self, r: &TargetRow) -> Result<()> {
        let mut s = String::with_capacity(64 + 24 * (r.q.len() + 2 * r.errors.len()));
        use std::fmt::Write as _;
        match self.format {
            TargetFormat::Csv => {
                let _ = write!(
                    s,
                    "{},{},{},{},{},{}",
                    crate::io::csv_field(r.id),
                    r.converged,
                    r.worst.0,
                    r.worst.1,
                    r.iterations,
                    r.status
                );
                if self.steps {
                    match r.step {
                        Some(v) => {
                            let _ = write!(s, ",{v}");
                        }
                        None => s.push(','),
                    }
                }
                if self.floating {
                    for v in r.base {
                        let _ = write!(s, ",{v}");
                    }
                }
                for v in r.q {
                    let _ = write!(s, ",{v}");
                }
                for (p, q) in r.errors {
                    let _ = write!(s, ",{p},{q}");
                }
                s.push('\n');
            }
            TargetFormat::Jsonl => {
                let num = crate::io::json_number;
                let q: serde_json::Map<String, serde_json::Value> = self
                    .joints
                    .iter()
                    .zip(r.q)
                    .map(|(j, v)| (j.clone(), num(*v)))
                    .collect();
                let errors: serde_json::Map<String, serde_json::Value> = self
                    .labels
                    .iter()
                    .zip(r.errors)
                    .map(|(l, (p, e))| (l.clone(), serde_json::json!([num(*p), num(*e)])))
                    .collect();
                let mut o = serde_json::json!({
                    "id": r.id,
                    "converged": r.converged,
                    "status": r.status,
                    "pos_err": num(r.worst.0),
                    "rot_err": num(r.worst.1),
                    "iterations": r.iterations,
                    "q": q,
                    "errors": errors,
                });
                if self.floating {
                    o["base"] = serde_json::json!(r.base.map(num));
                }
                if self.steps {
                    o["max_step"] = r.step.map_or(serde_json::Value::Null, num);
                }
                s = o.to_string();
                s.push('\n');
            }
        }
        self.put(s.as_bytes())
    }

    /// Flushes and gives the file its name.
    pub fn finish(mut self) -> Result<()> {
        if let Err(e) = self.w.flush() {
            return Err(Error::write(self.written(), e));
        }
        drop(self.w);
        match self.out {
            Some(o) => o.finish(),
            None => Ok(()),
        }
    }
}

/// Writes sampled rows of several targets as a target file (CSV): `id`, then per
/// target `<label>.x,…` (three columns for a position target, seven for a pose),
/// and with `joints` the free joints by name (and `base.x,…,base.qz` with a
/// floating base). Returns the rows written; `out` is flushed.
pub fn write_target_samples(
    samples: &[crate::TargetSample],
    labels: &[String],
    whole: &[bool],
    joints: Option<(&[String], bool)>,
    out: &mut dyn Write,
) -> std::io::Result<usize> {
    let mut h = vec!["id".to_string()];
    for (l, &w) in labels.iter().zip(whole) {
        let n = if w { 7 } else { 3 };
        h.extend(
            TARGET_FIELDS[..n]
                .iter()
                .map(|f| crate::io::csv_field(&format!("{l}.{f}"))),
        );
    }
    if let Some((names, floating)) = joints {
        if floating {
            h.extend(BASE_COLS.iter().map(|s| s.to_string()));
        }
        h.extend(names.iter().map(|n| crate::io::csv_field(n)));
    }
    writeln!(out, "{}", h.join(","))?;
    use std::fmt::Write as _;
    for (i, s) in samples.iter().enumerate() {
        let mut line = format!("s{i}");
        for (p, &w) in s.poses.iter().zip(whole) {
            let n = if w { 7 } else { 3 };
            for v in &p[..n] {
                let _ = write!(line, ",{v}");
            }
        }
        if let Some((_, floating)) = joints {
            if floating {
                let q = glam::DQuat::from_mat3(&s.base.matrix3).normalize();
                let t = s.base.translation;
                for v in [t.x, t.y, t.z, q.w, q.x, q.y, q.z] {
                    let _ = write!(line, ",{v}");
                }
            }
            for v in &s.q {
                let _ = write!(line, ",{v}");
            }
        }
        writeln!(out, "{line}")?;
    }
    out.flush()?;
    Ok(samples.len())
}
