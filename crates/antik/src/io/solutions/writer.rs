//! The writer of a solution file: afresh, to standard output, or continuing an
//! interrupted run's partial.

use super::csv::write_csv;
use super::jsonl::write_jsonl;
use super::npy::{patch_npy, write_npy};
use super::resume::scan_partial;
use super::rows::ScanError;
use super::sink::{Sink, csv_write_err};
use super::{Layout, SolutionFormat, SolutionRow, fingerprint_difference, rows_of};
use crate::error::{Error, Result};
use crate::io::output::Output;
use crate::solve::Outcome;
use std::io::{BufWriter, Seek, SeekFrom, Write};
use std::path::Path;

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
    pub(super) sink: Sink,
    /// The partial file; `None` for standard output.
    pub(super) out: Option<OutSide>,
    pub(super) layout: Layout,
}

pub(super) struct OutSide {
    pub(super) output: Output,
    pub(super) name: std::path::PathBuf,
}

impl SolutionWriter {
    /// Starts `path` (format by the layout) afresh: rows go to `path.partial`
    /// (created exclusively and locked) until [`Self::finish`]; `fingerprint` (the
    /// run's robot and options, see [`super::fingerprint`]) is recorded beside it for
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
