//! Solution files (SPEC §4): CSV, JSON lines or NumPy `.npy`, chosen by extension,
//! or CSV / JSON lines on standard output.
//!
//! What a file holds is one [`Layout`]: the format, the joints, whether a pose may
//! have several rows (the `solution` column) and whether rows carry a trajectory's
//! `max_step`. Rows go to `OUT.partial` after every batch (flushed, so a full disk
//! fails at the first batch, not at the end) through an [`Output`], which creates
//! the partial exclusively, locks it and renames it to `OUT` only when the run
//! completes, so an interrupted or failed run keeps what it finished, never replaces
//! an older `OUT` and never leaves a file that looks complete. An `.npy` file is
//! written the same way: rows appended, the header's row count patched after every
//! batch, so a partial file always loads.
//!
//! [`SolutionWriter::resume`] continues a `.partial` left by an interrupted run after
//! checking it: the fingerprint recorded beside it must be this run's (the same
//! robot, joints, layout and options), and every row must parse as a row this
//! layout writes, with its joints inside the robot's limits; a last row cut short is
//! dropped, and with several solutions a pose the last pose's group (which may be
//! incomplete). Anything else is refused with the reason.

use crate::error::{Error, Result};
use crate::io::output::Output;
use crate::solve::{Outcome, Status};
use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Read, Seek, SeekFrom, Write};
use std::path::Path;

/// Solution file formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolutionFormat {
    /// CSV (SPEC §4).
    Csv,
    /// JSON lines.
    Jsonl,
    /// NumPy `.npy`, float64, one row a solution.
    Npy,
}

antik_core::named!(SolutionFormat, "format", {
    Csv => "csv": "CSV (SPEC §4)",
    Jsonl => "jsonl": "JSON lines",
    Npy => "npy": "NumPy .npy, float64, one row a solution (not to standard output)",
});

impl SolutionFormat {
    /// The format of `path` by its extension.
    pub fn of(path: &Path) -> Result<Self> {
        match crate::io::extension(path).as_str() {
            "csv" => Ok(SolutionFormat::Csv),
            "jsonl" | "ndjson" => Ok(SolutionFormat::Jsonl),
            "npy" => Ok(SolutionFormat::Npy),
            other => Err(Error::param(
                "out",
                path.display(),
                format!(
                    "unknown solution format `.{}` (expected .csv, .jsonl or .npy)",
                    crate::text::clip(other, 20)
                ),
            )),
        }
    }

    fn name(self) -> &'static str {
        match self {
            SolutionFormat::Csv => "csv",
            SolutionFormat::Jsonl => "jsonl",
            SolutionFormat::Npy => "npy",
        }
    }
}

/// What a solution file holds: its format and columns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    /// The format.
    pub format: SolutionFormat,
    /// Joints of the chain (the `q1..qn` columns).
    pub joints: usize,
    /// Several rows a pose: the `solution` column (0-based, best first).
    pub multi: bool,
    /// Trajectories: the `max_step` column (CSV and JSON lines only).
    pub steps: bool,
    /// Collision-aware IK: the `clearance` column (and in JSON lines the `closest`
    /// pair's names).
    pub clearance: bool,
    /// The branch search (`--solutions all`): the `branch` (label) and `sigma_min`
    /// columns.
    pub branches: bool,
}

impl Layout {
    /// A layout, checked: `steps` takes CSV or JSON lines.
    pub fn new(format: SolutionFormat, joints: usize, multi: bool, steps: bool) -> Result<Self> {
        if steps && format == SolutionFormat::Npy {
            return Err(Error::param(
                "out",
                "npy",
                "trajectory output takes .csv or .jsonl",
            ));
        }
        Ok(Layout {
            format,
            joints,
            multi,
            steps,
            clearance: false,
            branches: false,
        })
    }

    /// The same with the `branch` and `sigma_min` columns.
    pub fn with_branches(mut self, on: bool) -> Self {
        self.branches = on;
        self
    }

    /// The same with the `clearance` column.
    pub fn with_clearance(mut self, on: bool) -> Self {
        self.clearance = on;
        self
    }

    /// The CSV header.
    pub fn csv_header(&self) -> Vec<String> {
        let mut h: Vec<String> = vec!["id".into()];
        if self.multi {
            h.push("solution".into());
        }
        h.extend(["converged", "pos_err", "rot_err", "iterations", "status"].map(String::from));
        if self.steps {
            h.push("max_step".into());
        }
        if self.clearance {
            h.push("clearance".into());
        }
        if self.branches {
            h.extend(["branch", "sigma_min"].map(String::from));
        }
        h.extend((1..=self.joints).map(|i| format!("q{i}")));
        h
    }

    /// Columns of an `.npy` row: solution, converged, pos_err, rot_err, iterations,
    /// [clearance,] [branch code, sigma_min,] then the joints.
    fn npy_cols(&self) -> usize {
        5 + self.extra() + self.joints
    }

    /// The `.npy` columns between the iterations and the joints.
    fn extra(&self) -> usize {
        usize::from(self.clearance) + 2 * usize::from(self.branches)
    }

    /// The layout's part of a fingerprint.
    pub fn describe(&self) -> String {
        format!(
            "{} joints={} multi={} steps={} clearance={}{}",
            self.format.name(),
            self.joints,
            self.multi,
            self.steps,
            self.clearance,
            if self.branches { " branches=true" } else { "" }
        )
    }
}

/// One output row: a pose's solution (or its invalid row), borrowed from its outcome.
#[derive(Clone, Copy, Debug)]
pub struct SolutionRow<'a> {
    /// Pose id.
    pub id: &'a str,
    /// 0-based solution index (best first).
    pub solution: usize,
    /// Whether it meets the tolerances with every joint inside its limits.
    pub converged: bool,
    /// Position error (NaN for an invalid row).
    pub pos_err: f64,
    /// Rotation error (NaN for an invalid row).
    pub rot_err: f64,
    /// Colony iterations used.
    pub iterations: usize,
    /// The row's status: `Converged` (written `ok`), `BranchChange`, `NoSolution`, `Collision`
    /// or `Invalid`.
    pub status: &'a Status,
    /// All joint values (empty for an invalid row).
    pub q: &'a [f64],
    /// With trajectories: the largest joint step from the path's last solution.
    pub step: Option<f64>,
    /// With a collision model: the clearance and its closest pair.
    pub clearance: Option<&'a crate::solve::Clearance>,
    /// From the branch search: the label and `sigma_min`.
    pub branch: Option<&'a crate::solve::BranchInfo>,
}

/// The rows of one pose's outcome: one per solution (the best attempt when none
/// converged), or one `invalid` row.
pub fn rows_of<'a>(id: &'a str, o: &'a Outcome) -> impl Iterator<Item = SolutionRow<'a>> + 'a {
    const NO: Status = Status::NoSolution;
    const OK: Status = Status::Converged;
    let invalid = matches!(o.status, Status::Invalid(_)).then_some(SolutionRow {
        id,
        solution: 0,
        converged: false,
        pos_err: f64::NAN,
        rot_err: f64::NAN,
        iterations: 0,
        status: &o.status,
        q: &[],
        step: None,
        clearance: None,
        branch: None,
    });
    let solved = invalid.is_none();
    invalid
        .into_iter()
        .chain(
            o.solutions
                .iter()
                .enumerate()
                .filter(move |_| solved)
                .map(move |(k, s)| SolutionRow {
                    id,
                    solution: k,
                    converged: s.converged,
                    pos_err: s.pos_err,
                    rot_err: s.rot_err,
                    iterations: o.iterations,
                    status: if k == 0 {
                        &o.status
                    } else if s.converged {
                        &OK
                    } else {
                        &NO
                    },
                    q: &s.q,
                    step: if k == 0 { o.step } else { None },
                    clearance: s.clearance.as_ref(),
                    branch: s.branch.as_ref(),
                }),
        )
}

/// Width of the row count in an `.npy` header, so it can be patched in place.
const NPY_COUNT_WIDTH: usize = 20;

fn npy_header(rows: u64, cols: usize) -> Vec<u8> {
    let mut header = format!(
        "{{'descr': '<f8', 'fortran_order': False, 'shape': ({rows:>NPY_COUNT_WIDTH$}, {cols}), }}"
    );
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend((header.len() as u16).to_le_bytes());
    out.extend(header.as_bytes());
    out
}

enum Sink {
    Csv(Box<csv::Writer<Box<dyn Write>>>),
    Jsonl(Box<dyn Write>),
    Npy { file: BufWriter<File>, rows: u64 },
}

/// The rows a resumed partial already holds.
#[derive(Clone, Debug, Default)]
pub struct Resumed {
    /// Poses (input rows) written.
    pub poses: u64,
    /// The id of each pose written, in order (CSV and JSON lines; empty for `.npy`,
    /// which has no ids), for the caller to check against its input.
    pub ids: Vec<String>,
}

/// Writes solution rows, to `OUT.partial` until [`SolutionWriter::finish`] (or
/// straight to standard output).
pub struct SolutionWriter {
    sink: Sink,
    /// The partial file; `None` for standard output.
    out: Option<OutSide>,
    layout: Layout,
}

struct OutSide {
    output: Output,
    name: std::path::PathBuf,
}

/// A failed write of `name`; a closed pipe keeps its kind (`BrokenPipe`).
fn csv_write_err(name: &Path, e: csv::Error) -> Error {
    match e.into_kind() {
        csv::ErrorKind::Io(io) => Error::write(name, io),
        other => Error::write(name, std::io::Error::other(format!("{other:?}"))),
    }
}

impl SolutionWriter {
    /// Starts `path` (format by the layout) afresh: rows go to `path.partial`
    /// (created exclusively and locked) until [`Self::finish`]; `fingerprint` (the
    /// run's robot and options, see [`fingerprint`]) is recorded beside it for
    /// [`Self::resume`].
    pub fn create(path: &Path, layout: Layout, fingerprint: &str) -> Result<Self> {
        let output = Output::create(path)?;
        output.write_meta(fingerprint)?;
        Self::over(output, layout, None)
    }

    /// Writes CSV or JSON lines to standard output (no partial file).
    pub fn stdout(layout: Layout) -> Result<Self> {
        let name = Path::new("<stdout>");
        let out: Box<dyn Write> = Box::new(BufWriter::new(std::io::stdout()));
        let sink = match layout.format {
            SolutionFormat::Csv => {
                let mut w = csv::Writer::from_writer(out);
                w.write_record(layout.csv_header())
                    .map_err(|e| csv_write_err(name, e))?;
                Sink::Csv(Box::new(w))
            }
            SolutionFormat::Jsonl => Sink::Jsonl(out),
            SolutionFormat::Npy => {
                return Err(Error::param(
                    "format",
                    "npy",
                    "standard output takes csv or jsonl",
                ));
            }
        };
        Ok(SolutionWriter {
            sink,
            out: None,
            layout,
        })
    }

    /// A writer over an open partial; `resumed` holds the rows it keeps (`None`: a
    /// new file, whose header is written now).
    fn over(mut output: Output, layout: Layout, resumed: Option<u64>) -> Result<Self> {
        let name = output.partial().to_path_buf();
        let io = |e: std::io::Error| Error::write(&name, e);
        let file = output.file().try_clone().map_err(io)?;
        let sink = match (layout.format, resumed) {
            (SolutionFormat::Csv, None) => {
                let mut w =
                    csv::Writer::from_writer(Box::new(BufWriter::new(file)) as Box<dyn Write>);
                w.write_record(layout.csv_header())
                    .map_err(|e| csv_write_err(&name, e))?;
                Sink::Csv(Box::new(w))
            }
            (SolutionFormat::Csv, Some(_)) => Sink::Csv(Box::new(
                csv::WriterBuilder::new()
                    .from_writer(Box::new(BufWriter::new(file)) as Box<dyn Write>),
            )),
            (SolutionFormat::Jsonl, _) => Sink::Jsonl(Box::new(BufWriter::new(file))),
            (SolutionFormat::Npy, rows) => {
                let mut sink = Sink::Npy {
                    file: BufWriter::new(file),
                    rows: rows.unwrap_or(0),
                };
                patch_npy(&mut sink, layout.npy_cols()).map_err(io)?;
                sink
            }
        };
        Ok(SolutionWriter {
            sink,
            out: Some(OutSide { output, name }),
            layout,
        })
    }

    /// Continues `path.partial`, left by an interrupted run of the same robot and
    /// options: checks the fingerprint recorded beside it, parses every row (the
    /// joints of each must lie within `limits`), drops a last row cut short (and, with
    /// several solutions a pose, the last pose's group), and returns the writer with
    /// what it keeps. Without a `.partial` it starts a new file.
    pub fn resume(
        path: &Path,
        layout: Layout,
        fingerprint: &str,
        limits: &[[f64; 2]],
    ) -> Result<(Self, Resumed)> {
        let Some(mut output) = Output::resume(path)? else {
            return Ok((Self::create(path, layout, fingerprint)?, Resumed::default()));
        };
        let partial = output.partial().to_path_buf();
        let refuse = |why: String| Error::Pose {
            file: partial.display().to_string(),
            location: String::new(),
            message: format!(
                "cannot resume: {why}; remove it (and its .meta) or run without --resume"
            ),
        };
        match Output::read_meta(path)? {
            None => {
                return Err(refuse(
                    "it has no fingerprint (.partial.meta) to check it against this run".into(),
                ));
            }
            Some(m) if m != fingerprint => {
                return Err(refuse(format!(
                    "it was written by another run ({})",
                    fingerprint_difference(&m, fingerprint)
                )));
            }
            Some(_) => {}
        }
        let scan = scan_partial(layout, output.file(), limits).map_err(|e| match e {
            ScanError::Io(e) => Error::write(&partial, e),
            ScanError::Bad(why) => refuse(why),
        })?;
        let io = |e: std::io::Error| Error::write(&partial, e);
        let file = output.file();
        file.set_len(scan.keep).map_err(io)?;
        file.seek(SeekFrom::End(0)).map_err(io)?;
        // A partial cut inside its header gets it again.
        let w = Self::over(output, layout, (scan.keep > 0).then_some(scan.rows))?;
        Ok((
            w,
            Resumed {
                poses: scan.ids.len() as u64,
                ids: scan.ids.into_iter().flatten().collect(),
            },
        ))
    }

    fn name(&self) -> &Path {
        self.out
            .as_ref()
            .map_or(Path::new("<stdout>"), |o| o.name.as_path())
    }

    /// Appends the rows of poses `(id, outcome)` and flushes them to disk.
    pub fn write_outcomes<'a>(
        &mut self,
        poses: impl IntoIterator<Item = (&'a str, &'a Outcome)>,
    ) -> Result<()> {
        let rows: Vec<SolutionRow<'a>> = poses
            .into_iter()
            .flat_map(|(id, o)| rows_of(id, o))
            .collect();
        self.write(&rows)
    }

    /// Appends rows and flushes them to disk.
    pub fn write(&mut self, rows: &[SolutionRow<'_>]) -> Result<()> {
        let name = self.name().to_path_buf();
        let io = |e: std::io::Error| Error::write(&name, e);
        let layout = self.layout;
        match &mut self.sink {
            Sink::Csv(w) => write_csv(w, rows, layout, &name),
            Sink::Jsonl(w) => write_jsonl(w, rows, layout).map_err(io),
            Sink::Npy { file, rows: n } => {
                write_npy(file, rows, layout).map_err(io)?;
                *n += rows.len() as u64;
                patch_npy(&mut self.sink, layout.npy_cols()).map_err(io)
            }
        }
    }

    /// Completes the file and gives it its final name.
    pub fn finish(mut self) -> Result<()> {
        let name = self.name().to_path_buf();
        let io = |e: std::io::Error| Error::write(&name, e);
        match &mut self.sink {
            Sink::Csv(w) => w.flush().map_err(io)?,
            Sink::Jsonl(w) => w.flush().map_err(io)?,
            Sink::Npy { file, .. } => file.flush().map_err(io)?,
        }
        // Dropping the sink closes its handle; the partial's own handle holds the lock
        // until the rename.
        let SolutionWriter { sink, out, layout } = self;
        drop(sink);
        match out {
            // An `.npy` file's header was rewritten in place: forced to disk before
            // the rename, so the named file's header and rows agree.
            Some(o) => o.output.finish_synced(layout.format == SolutionFormat::Npy),
            None => Ok(()),
        }
    }
}

/// CSV rows: one record and one number formatter for the whole batch, no allocation
/// per field, floats in their shortest round-trip form.
fn write_csv(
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

/// JSON-lines rows (a non-finite number is `null`).
fn write_jsonl(
    w: &mut Box<dyn Write>,
    rows: &[SolutionRow<'_>],
    layout: Layout,
) -> std::io::Result<()> {
    let num = |v: f64| {
        if v.is_finite() {
            serde_json::json!(v)
        } else {
            serde_json::Value::Null
        }
    };
    for r in rows {
        let mut o = serde_json::json!({
            "id": r.id, "converged": r.converged,
            "pos_err": num(r.pos_err), "rot_err": num(r.rot_err),
            "iterations": r.iterations, "status": r.status.to_string(), "q": r.q,
        });
        if layout.multi {
            o["solution"] = serde_json::json!(r.solution);
        }
        if layout.steps {
            o["max_step"] = r.step.map_or(serde_json::Value::Null, num);
        }
        if layout.clearance {
            o["clearance"] = r
                .clearance
                .map_or(serde_json::Value::Null, |c| num(c.distance));
            o["closest"] = r.clearance.map_or(serde_json::Value::Null, |c| {
                serde_json::json!([c.link, c.other])
            });
        }
        if layout.branches {
            o["branch"] = r
                .branch
                .map_or(serde_json::Value::Null, |b| b.label.text().into());
            o["sigma_min"] = r
                .branch
                .map_or(serde_json::Value::Null, |b| num(b.sigma_min));
        }
        writeln!(w, "{o}")?;
    }
    w.flush()
}

/// `.npy` rows, float64: solution, converged, pos_err, rot_err, iterations, the
/// joints (NaN for an invalid row).
fn write_npy(
    file: &mut BufWriter<File>,
    rows: &[SolutionRow<'_>],
    layout: Layout,
) -> std::io::Result<()> {
    for r in rows {
        let head = [
            r.solution as f64,
            r.converged as u8 as f64,
            r.pos_err,
            r.rot_err,
            r.iterations as f64,
        ];
        for v in head {
            file.write_all(&v.to_le_bytes())?;
        }
        if layout.clearance {
            let c = r.clearance.map_or(f64::NAN, |c| c.distance);
            file.write_all(&c.to_le_bytes())?;
        }
        if layout.branches {
            let code = r
                .branch
                .and_then(|b| b.label.code())
                .map_or(f64::NAN, f64::from);
            let sigma = r.branch.map_or(f64::NAN, |b| b.sigma_min);
            file.write_all(&code.to_le_bytes())?;
            file.write_all(&sigma.to_le_bytes())?;
        }
        if r.q.is_empty() {
            for _ in 0..layout.joints {
                file.write_all(&f64::NAN.to_le_bytes())?;
            }
        } else {
            for v in r.q {
                file.write_all(&v.to_le_bytes())?;
            }
        }
    }
    Ok(())
}

/// Rewrites an `.npy` sink's header with its current row count, then returns to the end.
fn patch_npy(sink: &mut Sink, cols: usize) -> std::io::Result<()> {
    if let Sink::Npy { file, rows } = sink {
        file.flush()?;
        let f = file.get_mut();
        f.seek(SeekFrom::Start(0))?;
        f.write_all(&npy_header(*rows, cols))?;
        f.seek(SeekFrom::End(0))?;
    }
    Ok(())
}

/// A run's fingerprint, recorded beside its partial file: antik's version, the
/// robot's name and joints, the layout, and a hash of `answers`: the caller's text
/// of everything else that changes answers (the reduced chain, the options, the
/// seeds; [`crate::Solver::answers_key`]). One line of JSON.
pub fn fingerprint(robot: &str, joints: usize, layout: Layout, answers: &str) -> String {
    serde_json::json!({
        "antik": env!("CARGO_PKG_VERSION"),
        "robot": robot,
        "joints": joints,
        "layout": layout.describe(),
        "options": format!("{:016x}", crate::io::output::fnv1a(answers)),
    })
    .to_string()
}

/// What differs between two fingerprints, for the refusal's message.
fn fingerprint_difference(old: &str, new: &str) -> String {
    let (Ok(a), Ok(b)) = (
        serde_json::from_str::<serde_json::Value>(old),
        serde_json::from_str::<serde_json::Value>(new),
    ) else {
        return "its fingerprint is unreadable".into();
    };
    let show = |v: Option<&serde_json::Value>| {
        crate::text::clip(&v.map_or("none".into(), |v| v.to_string()), 60)
    };
    let mut diffs = Vec::new();
    for key in ["antik", "robot", "joints", "layout", "options"] {
        let (x, y) = (a.get(key), b.get(key));
        if x != y {
            diffs.push(match key {
                "antik" => format!("antik {} there, {} here", show(x), show(y)),
                "options" => "the robot's model or the options that change answers differ".into(),
                k => format!("{k}: {} there, {} here", show(x), show(y)),
            });
        }
    }
    if diffs.is_empty() {
        "its fingerprint differs".into()
    } else {
        diffs.join("; ")
    }
}

enum ScanError {
    Io(std::io::Error),
    Bad(String),
}

impl From<std::io::Error> for ScanError {
    fn from(e: std::io::Error) -> Self {
        ScanError::Io(e)
    }
}

/// What a checked partial keeps.
struct Scan {
    /// Bytes to keep.
    keep: u64,
    /// Rows kept.
    rows: u64,
    /// The id of each pose kept (`None` for `.npy`).
    ids: Vec<Option<String>>,
}

/// One parsed row of a partial: its pose's id (`None` in `.npy`) and solution index.
#[derive(Debug)]
struct RowKey {
    id: Option<String>,
    solution: usize,
}

/// Groups rows into poses: a pose's rows carry solution 0, 1, … in order, under one
/// id. Returns whether `r` starts a new pose.
fn starts_pose(
    layout: Layout,
    r: &RowKey,
    last: Option<&RowKey>,
    line: u64,
) -> std::result::Result<bool, String> {
    if !layout.multi || r.solution == 0 {
        return Ok(true);
    }
    match last {
        Some(l) if l.solution + 1 == r.solution && l.id == r.id => Ok(false),
        _ => Err(format!(
            "row {line}: solution {} does not follow the pose's row before it",
            r.solution
        )),
    }
}

/// Rows of a partial as scanned: per row its end offset, whether it starts a pose,
/// and its pose's id; the grouping of a pose's rows is checked as they come.
struct Rows {
    layout: Layout,
    rows: Vec<(u64, bool, Option<String>)>,
    last: Option<RowKey>,
}

impl Rows {
    fn push(&mut self, key: RowKey, end: u64, line: u64) -> std::result::Result<(), ScanError> {
        let starts =
            starts_pose(self.layout, &key, self.last.as_ref(), line).map_err(ScanError::Bad)?;
        self.rows.push((end, starts, key.id.clone()));
        self.last = Some(key);
        Ok(())
    }

    /// What is kept: with several solutions a pose the last pose's group is dropped
    /// (it may lack solutions).
    fn kept(mut self, header_end: u64) -> Scan {
        if self.layout.multi {
            let last = self.rows.iter().rposition(|r| r.1).unwrap_or(0);
            self.rows.truncate(last);
        }
        let keep = self.rows.last().map_or(header_end, |r| r.0);
        let ids = self
            .rows
            .iter()
            .filter(|r| r.1)
            .map(|r| r.2.clone())
            .collect();
        Scan {
            keep,
            rows: self.rows.len() as u64,
            ids,
        }
    }
}

/// Nothing to keep: the partial was cut inside its header.
const EMPTY: Scan = Scan {
    keep: 0,
    rows: 0,
    ids: Vec::new(),
};

/// Scans and checks a partial (see [`SolutionWriter::resume`]).
fn scan_partial(
    layout: Layout,
    file: &mut File,
    limits: &[[f64; 2]],
) -> std::result::Result<Scan, ScanError> {
    file.seek(SeekFrom::Start(0))?;
    let len = file.metadata()?.len();
    let rows = Rows {
        layout,
        rows: Vec::new(),
        last: None,
    };
    match layout.format {
        SolutionFormat::Npy => scan_npy(rows, file, len, limits),
        SolutionFormat::Csv | SolutionFormat::Jsonl => scan_lines(rows, file, len, limits),
    }
}

/// An `.npy` partial: the header this layout writes (but for its row count), then
/// whole rows.
fn scan_npy(
    mut rows: Rows,
    file: &mut File,
    len: u64,
    limits: &[[f64; 2]],
) -> std::result::Result<Scan, ScanError> {
    let cols = rows.layout.npy_cols();
    let expect = npy_header(0, cols);
    let h = expect.len() as u64;
    let mut f = BufReader::new(file);
    let mut head = vec![0u8; h as usize];
    if len < h || f.read_exact(&mut head).is_err() {
        return Ok(EMPTY);
    }
    let shape = b"'shape': (";
    let at = expect
        .windows(shape.len())
        .position(|w| w == shape)
        .map_or(0, |i| i + shape.len());
    let counted = at + NPY_COUNT_WIDTH;
    if head[..at] != expect[..at] || head[counted..] != expect[counted..] {
        return Err(ScanError::Bad(
            "its .npy header is not this run's (other columns)".into(),
        ));
    }
    let mut buf = vec![0u8; cols * 8];
    let n = (len - h) / buf.len() as u64;
    for r in 0..n {
        f.read_exact(&mut buf)?;
        let v: Vec<f64> = buf
            .chunks(8)
            .map(|b| f64::from_le_bytes(b.try_into().expect("8")))
            .collect();
        let key = npy_row(&v, limits, rows.layout.extra())
            .map_err(|why| ScanError::Bad(format!("row {}: {why}", r + 1)))?;
        rows.push(key, h + (r + 1) * buf.len() as u64, r + 1)?;
    }
    Ok(rows.kept(h))
}

/// A CSV or JSON-lines partial: (CSV) the header this layout writes, then whole
/// lines; a last line without its newline was cut short and is dropped.
fn scan_lines(
    mut rows: Rows,
    file: &mut File,
    len: u64,
    limits: &[[f64; 2]],
) -> std::result::Result<Scan, ScanError> {
    let layout = rows.layout;
    let mut f = BufReader::new(file).take(len);
    let (mut line, mut pos, mut number) = (Vec::new(), 0u64, 0u64);
    let header = layout.csv_header();
    let mut need_header = layout.format == SolutionFormat::Csv;
    let mut head_end = 0;
    let cap = crate::io::poses::MAX_LINE as u64;
    loop {
        line.clear();
        let got = (&mut f).take(cap + 1).read_until(b'\n', &mut line)? as u64;
        if got == 0 {
            break;
        }
        if line.last() != Some(&b'\n') {
            if got > cap {
                return Err(ScanError::Bad(format!(
                    "line {} is longer than {cap} bytes",
                    number + 1
                )));
            }
            break;
        }
        number += 1;
        let text = std::str::from_utf8(&line[..line.len() - 1])
            .map_err(|_| ScanError::Bad(format!("line {number} is not UTF-8 text")))?;
        pos += got;
        if need_header {
            need_header = false;
            if text != header.join(",") {
                return Err(ScanError::Bad(format!(
                    "its CSV header is not this run's (`{}`)",
                    crate::io::clip(text, 80)
                )));
            }
            head_end = pos;
            continue;
        }
        let key = match layout.format {
            SolutionFormat::Csv => csv_row(layout, text, &header, limits),
            _ => jsonl_row(layout, text, limits),
        }
        .map_err(|why| ScanError::Bad(format!("line {number}: {why}")))?;
        rows.push(key, pos, number)?;
    }
    if need_header {
        return Ok(EMPTY);
    }
    Ok(rows.kept(head_end))
}

const STATUSES: [&str; 4] = ["ok", "branch-change", "no-solution", "collision"];

/// Checks a row's status against its `converged` flag and whether it has joints.
fn check_status(status: &str, converged: bool, has_q: bool) -> std::result::Result<(), String> {
    let invalid = status.starts_with("invalid: ");
    if !(invalid || STATUSES.contains(&status)) {
        return Err(format!(
            "unknown status `{}`",
            crate::text::clip(status, 40)
        ));
    }
    let should = status == "ok" || status == "branch-change";
    if converged != should {
        return Err(format!("status `{status}` with converged = {converged}"));
    }
    if invalid == has_q {
        return Err(if invalid {
            "an invalid row with joint values".into()
        } else {
            "a solved row without joint values".into()
        });
    }
    Ok(())
}

/// Checks joint values against the robot's limits.
fn check_q(q: &[f64], limits: &[[f64; 2]]) -> std::result::Result<(), String> {
    if q.len() != limits.len() {
        return Err(format!(
            "{} joint values, the robot has {} joints",
            q.len(),
            limits.len()
        ));
    }
    for (k, (v, [lo, hi])) in q.iter().zip(limits).enumerate() {
        if !(v.is_finite() && v >= lo && v <= hi) {
            return Err(format!(
                "joint {} = {} is outside its limits [{lo}, {hi}] (another robot's file?)",
                k + 1,
                crate::io::num(*v)
            ));
        }
    }
    Ok(())
}

fn csv_row(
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

fn jsonl_row(
    layout: Layout,
    text: &str,
    limits: &[[f64; 2]],
) -> std::result::Result<RowKey, String> {
    let v: serde_json::Map<String, serde_json::Value> =
        serde_json::from_str(text).map_err(|_| "not a JSON object".to_string())?;
    let mut keys = vec![
        "id",
        "converged",
        "pos_err",
        "rot_err",
        "iterations",
        "status",
        "q",
    ];
    if layout.multi {
        keys.push("solution");
    }
    if layout.steps {
        keys.push("max_step");
    }
    if layout.clearance {
        keys.extend(["clearance", "closest"]);
    }
    if layout.branches {
        keys.extend(["branch", "sigma_min"]);
    }
    if v.len() != keys.len() || keys.iter().any(|k| !v.contains_key(*k)) {
        let mut have: Vec<&str> = v.keys().map(String::as_str).collect();
        have.sort_unstable();
        return Err(format!(
            "keys {} are not this run's ({})",
            crate::text::clip(&have.join(", "), 80),
            keys.join(", ")
        ));
    }
    let id = v["id"].as_str().ok_or("id is not a string")?.to_string();
    let solution = if layout.multi {
        v["solution"].as_u64().ok_or("solution is not an index")? as usize
    } else {
        0
    };
    let converged = v["converged"]
        .as_bool()
        .ok_or("converged is not a boolean")?;
    for k in ["pos_err", "rot_err"]
        .iter()
        .chain(layout.steps.then_some(&"max_step"))
    {
        if !(v[*k].is_null() || v[*k].as_f64().is_some_and(|x| x >= 0.0)) {
            return Err(format!("{k} is not a number"));
        }
    }
    v["iterations"]
        .as_u64()
        .ok_or("iterations is not a count")?;
    let status = v["status"].as_str().ok_or("status is not a string")?;
    if layout.branches {
        if !(v["branch"].is_null() || v["branch"].as_str().is_some_and(is_label)) {
            return Err("branch is not a label".into());
        }
        if !(v["sigma_min"].is_null() || v["sigma_min"].as_f64().is_some_and(|x| x >= 0.0)) {
            return Err("sigma_min is not a number".into());
        }
    }
    let q: Vec<f64> = v["q"]
        .as_array()
        .ok_or("q is not an array")?
        .iter()
        .map(|x| x.as_f64().ok_or("q holds a value that is not a number"))
        .collect::<std::result::Result<_, _>>()?;
    check_status(status, converged, !q.is_empty())?;
    if !q.is_empty() {
        check_q(&q, limits)?;
    }
    Ok(RowKey {
        id: Some(id),
        solution,
    })
}

/// Whether `s` is a branch label's text (`s+e-w+`, parts left out, or empty).
fn is_label(s: &str) -> bool {
    let b = s.as_bytes();
    b.len().is_multiple_of(2)
        && b.chunks(2)
            .all(|c| matches!(c[0], b's' | b'e' | b'w') && matches!(c[1], b'+' | b'-'))
}

fn npy_row(v: &[f64], limits: &[[f64; 2]], extra: usize) -> std::result::Result<RowKey, String> {
    let index = |x: f64| x >= 0.0 && x.fract() == 0.0 && x < 1e15;
    if !index(v[0]) {
        return Err(format!("solution {} is not an index", crate::io::num(v[0])));
    }
    if v[1] != 0.0 && v[1] != 1.0 {
        return Err(format!("converged {} is not 0 or 1", crate::io::num(v[1])));
    }
    if !index(v[4]) {
        return Err(format!(
            "iterations {} is not a count",
            crate::io::num(v[4])
        ));
    }
    let q = &v[5 + extra..];
    if !q.iter().all(|x| x.is_nan()) {
        check_q(q, limits)?;
    } else if v[1] == 1.0 {
        return Err("a converged row without joint values".into());
    }
    Ok(RowKey {
        id: None,
        solution: v[0] as usize,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::Solution;

    fn layout(multi: bool) -> Layout {
        Layout::new(SolutionFormat::Csv, 2, multi, false).unwrap()
    }

    #[test]
    fn a_pose_writes_one_row_a_solution_with_its_status() {
        let sol = |converged| Solution {
            q: vec![0.5, -0.25],
            pos_err: 1e-9,
            rot_err: 0.0,
            converged,
            clearance: None,
            branch: None,
        };
        let o = Outcome {
            status: Status::BranchChange,
            solutions: vec![sol(true), sol(true), sol(false)],
            iterations: 2,
            step: Some(0.7),
        };
        let rows: Vec<SolutionRow> = rows_of("p", &o).collect();
        let statuses: Vec<String> = rows.iter().map(|r| r.status.to_string()).collect();
        assert_eq!(statuses, ["branch-change", "ok", "no-solution"]);
        assert_eq!((rows[0].step, rows[1].step), (Some(0.7), None));
        let bad = Outcome::invalid("row 3: NaN");
        let rows: Vec<SolutionRow> = rows_of("q", &bad).collect();
        assert_eq!(rows.len(), 1);
        assert!(rows[0].q.is_empty() && !rows[0].converged);
    }

    #[test]
    fn resume_reads_back_what_is_written_and_refuses_the_rest() {
        let limits = [[-1.0, 1.0]; 2];
        let header = layout(true).csv_header();
        let ok = csv_row(
            layout(true),
            "p,0,true,1e-9,,3,ok,0.5,-0.25",
            &header,
            &limits,
        )
        .unwrap();
        assert_eq!((ok.id.as_deref(), ok.solution), (Some("p"), 0));
        for (line, why) in [
            ("p,0,true,1e-9,,3,no-solution,0.5,-0.25", "converged = true"),
            ("p,0,true,1e-9,,3,ok,0.5,2", "outside its limits"),
            ("p,x,true,1e-9,,3,ok,0.5,0", "not an index"),
            ("p,0,true,1e-9,,3,ok,0.5", "fields"),
            (
                "p,0,false,,,0,invalid: bad,0.5,0",
                "invalid row with joint values",
            ),
        ] {
            let e = csv_row(layout(true), line, &header, &limits).unwrap_err();
            assert!(e.contains(why), "{line}: {e}");
        }
        let j = jsonl_row(
            layout(false),
            r#"{"id":"p","converged":true,"pos_err":null,"rot_err":0.0,"iterations":1,"status":"ok","q":[0.5,0.0]}"#,
            &limits,
        );
        assert!(j.is_ok(), "{j:?}");
        let j = jsonl_row(
            layout(false),
            r#"{"id":"p","converged":true,"pos_err":0,"rot_err":0,"iterations":1,"status":"ok","q":[0.5,0.0],"extra":1}"#,
            &limits,
        );
        assert!(j.unwrap_err().contains("not this run's"));
    }

    #[test]
    fn fingerprints_say_what_differs() {
        let a = fingerprint("puma560", 6, layout(false), "x");
        assert_eq!(a, fingerprint("puma560", 6, layout(false), "x"));
        let b = fingerprint("kr5", 6, layout(true), "y");
        let why = fingerprint_difference(&a, &b);
        assert!(
            why.contains("robot: \"puma560\" there, \"kr5\" here"),
            "{why}"
        );
        assert!(why.contains("layout") && why.contains("options"), "{why}");
    }
}
