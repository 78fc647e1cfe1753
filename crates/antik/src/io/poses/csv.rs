//! CSV pose files (SPEC §3): columns found by name, in any order; `x,y,z,qw,qx,qy,qz`
//! or `m00..m23`, optional `id`, `seed1..seedn` and `path`.

use super::{LineCap, PoseRecord, Source, joint_fields, line_cap, target_from_row};
use super::{MAT, QUAT};
use crate::error::Result;
use crate::text::clip;

/// A CSV reader over `src` (lines capped) and its header, checked: not empty, no
/// column twice; `file` names it in messages.
pub(crate) fn open_csv(
    src: Source,
    file: &str,
) -> Result<(csv::Reader<LineCap<Source>>, csv::StringRecord)> {
    let mut rdr = csv::ReaderBuilder::new()
        .flexible(true)
        .trim(csv::Trim::Headers)
        .from_reader(line_cap(src));
    let header = rdr
        .headers()
        .map_err(|e| {
            crate::Error::file(
                file,
                format!("cannot read the header: {}", clip(&e.to_string(), 200)),
            )
        })?
        .clone();
    if header.is_empty() || (header.len() == 1 && header[0].is_empty()) {
        return Err(crate::Error::file(file, "empty file (no header)"));
    }
    no_repeated_column(&header, file)?;
    Ok((rdr, header))
}

/// A CSV pose stream after its header.
pub(super) struct CsvRows {
    rdr: Box<csv::Reader<LineCap<Source>>>,
    cols: Vec<usize>,
    names: &'static [&'static str],
    id_col: Option<usize>,
    pub(super) seed_cols: Vec<usize>,
    path_col: Option<usize>,
    header_len: usize,
    record: csv::StringRecord,
}

impl CsvRows {
    /// Reads the header of `src` (`file` names it in messages).
    pub(super) fn open(src: Source, file: &str) -> Result<CsvRows> {
        let (rdr, header) = open_csv(src, file)?;
        let find = |name: &str| header.iter().position(|h| h == name);
        let id_col = find("id");
        let path_col = find("path");
        // Seed columns: seed1, seed2, … as far as they go.
        let seed_cols: Vec<usize> = (1..).map_while(|k| find(&format!("seed{k}"))).collect();
        let quat: Option<Vec<usize>> = QUAT.iter().map(|c| find(c)).collect();
        let mat: Option<Vec<usize>> = MAT.iter().map(|c| find(c)).collect();
        let (cols, names): (Vec<usize>, &'static [&'static str]) = match (quat, mat) {
            (Some(q), _) => (q, &QUAT),
            (None, Some(m)) => (m, &MAT),
            (None, None) => {
                let missing: Vec<&str> =
                    QUAT.iter().copied().filter(|c| find(c).is_none()).collect();
                return Err(crate::Error::file(
                    file,
                    format!(
                        "no pose columns: need x,y,z,qw,qx,qy,qz (missing {}) or m00..m23",
                        missing.join(", ")
                    ),
                ));
            }
        };
        Ok(CsvRows {
            rdr: Box::new(rdr),
            cols,
            names,
            id_col,
            seed_cols,
            path_col,
            header_len: header.len(),
            record: csv::StringRecord::new(),
        })
    }

    /// The next row (`row`, 1-based, in messages), `None` after the last.
    pub(super) fn next(&mut self, row: u64, file: &str) -> Result<Option<PoseRecord>> {
        match self.rdr.read_record(&mut self.record) {
            Ok(false) => Ok(None),
            Ok(true) => {
                let mut r = csv_record(
                    &self.record,
                    &self.cols,
                    self.names,
                    self.id_col,
                    self.header_len,
                    row,
                );
                csv_extras(&mut r, &self.record, &self.seed_cols, self.path_col, row);
                Ok(Some(r))
            }
            Err(e) => match e.kind() {
                csv::ErrorKind::Io(io) => Err(crate::Error::file(file, io.to_string())),
                _ => Ok(Some(PoseRecord {
                    seed: None,
                    path: None,
                    id: (row - 1).to_string(),
                    pose: Err(format!("row {row}: {}", clip(&e.to_string(), 200))),
                })),
            },
        }
    }
}

/// Refuses a CSV header that names a column twice (which of the two would count is
/// ambiguous).
pub(crate) fn no_repeated_column(header: &csv::StringRecord, file: &str) -> Result<()> {
    for (i, h) in header.iter().enumerate() {
        if h.is_empty() {
            continue;
        }
        if let Some(j) = header.iter().skip(i + 1).position(|x| x == h) {
            return Err(crate::Error::file(
                file,
                format!(
                    "the header names column `{}` twice (columns {} and {})",
                    clip(h, 40),
                    i + 1,
                    i + j + 2
                ),
            ));
        }
    }
    Ok(())
}

fn csv_record(
    rec: &csv::StringRecord,
    cols: &[usize],
    names: &[&str],
    id_col: Option<usize>,
    header_len: usize,
    row: u64,
) -> PoseRecord {
    // Fields are trimmed here rather than by the reader (which would rebuild every
    // record).
    let field = |c: usize| rec.get(c).map(str::trim);
    let id = id_col
        .and_then(field)
        .filter(|s| !s.is_empty())
        .map(str::to_string)
        .unwrap_or_else(|| (row - 1).to_string());
    let mut vals = [0.0f64; 12];
    let mut bad = None;
    for (k, &c) in cols.iter().enumerate() {
        match field(c) {
            None => {
                bad = Some(format!(
                    "row {row}: has {} fields, the header has {header_len}; column `{}` is missing",
                    rec.len(),
                    names[k]
                ));
                break;
            }
            Some(s) => match s.parse::<f64>() {
                Ok(v) => vals[k] = v,
                Err(_) => {
                    bad = Some(format!(
                        "row {row}, column `{}`: `{}` is not a number",
                        names[k],
                        clip(s, 40)
                    ));
                    break;
                }
            },
        }
    }
    let pose = match bad {
        Some(m) => Err(m),
        None => target_from_row(&vals[..cols.len()]).map_err(|m| format!("row {row}: {m}")),
    };
    PoseRecord {
        id,
        pose,
        seed: None,
        path: None,
    }
}

/// The optional `seedK` and `path` fields of a CSV row: a seed whose fields are all
/// empty is none; a seed field that is not a finite number makes the row invalid.
fn csv_extras(
    r: &mut PoseRecord,
    rec: &csv::StringRecord,
    seed_cols: &[usize],
    path_col: Option<usize>,
    row: u64,
) {
    r.path = path_col
        .and_then(|c| rec.get(c))
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(str::to_string);
    if seed_cols.is_empty() || r.pose.is_err() {
        return;
    }
    let fields: Vec<&str> = seed_cols
        .iter()
        .map(|&c| rec.get(c).map_or("", str::trim))
        .collect();
    match joint_fields(&fields) {
        Ok(seed) => r.seed = seed,
        Err(k) => {
            r.pose = Err(format!(
                "row {row}, column `seed{}`: `{}` is not a finite number",
                k + 1,
                clip(fields[k], 40)
            ))
        }
    }
}
