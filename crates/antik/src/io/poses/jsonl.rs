//! JSON-lines pose files: one object a line with the CSV's keys (`x … qz` or
//! `m00 … m23`, optional `id`, `seed`, `path`) or a `matrix` of 3 or 4 rows of 4; a
//! line that repeats a key fails its row.

use super::{LineCap, MAT, PoseRecord, QUAT, Source, line_cap, target_from_row};
use crate::error::Result;
use crate::text::clip;
use serde::de::{Deserialize, Deserializer, Error as _, MapAccess, Visitor};
use serde_json::value::RawValue;
use std::io::{BufRead, BufReader};

/// A JSON-lines pose stream.
pub(super) struct JsonlRows {
    rdr: BufReader<LineCap<Source>>,
    line: u64,
    buf: Vec<u8>,
}

impl JsonlRows {
    pub(super) fn open(src: Source) -> JsonlRows {
        JsonlRows {
            rdr: BufReader::new(line_cap(src)),
            line: 0,
            buf: Vec::new(),
        }
    }

    /// Whether nothing but blank lines is left (decides an empty file).
    pub(super) fn is_empty(&mut self, file: &str) -> Result<bool> {
        loop {
            let b = self
                .rdr
                .fill_buf()
                .map_err(|e| crate::Error::file(file, e.to_string()))?;
            if b.is_empty() {
                return Ok(true);
            }
            if b.iter().any(|c| !matches!(c, b' ' | b'\t' | b'\r' | b'\n')) {
                return Ok(false);
            }
            let l = b.len();
            self.rdr.consume(l);
        }
    }

    /// The next non-blank line's record (`row`, 1-based, its row), `None` at the end.
    pub(super) fn next(&mut self, row: u64, file: &str) -> Result<Option<PoseRecord>> {
        loop {
            self.buf.clear();
            let got = self
                .rdr
                .read_until(b'\n', &mut self.buf)
                .map_err(|e| crate::Error::file(file, e.to_string()))?;
            if got == 0 {
                return Ok(None);
            }
            self.line += 1;
            let line = self.line;
            let mut bytes: &[u8] = &self.buf;
            if line == 1 {
                bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
            }
            let Ok(text) = std::str::from_utf8(bytes) else {
                return Ok(Some(PoseRecord {
                    seed: None,
                    path: None,
                    id: (row - 1).to_string(),
                    pose: Err(format!("line {line}: not UTF-8 text")),
                }));
            };
            if !text.trim().is_empty() {
                return Ok(Some(jsonl_record(text, line, row)));
            }
        }
    }
}

/// A JSON object's members as raw text, refusing a repeated key.
struct Members(Vec<(String, Box<RawValue>)>);

impl<'de> Deserialize<'de> for Members {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Members;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a JSON object")
            }
            fn visit_map<A: MapAccess<'de>>(
                self,
                mut m: A,
            ) -> std::result::Result<Members, A::Error> {
                let mut v: Vec<(String, Box<RawValue>)> = Vec::new();
                while let Some((k, val)) = m.next_entry::<String, Box<RawValue>>()? {
                    if v.iter().any(|(x, _)| *x == k) {
                        return Err(A::Error::custom(format!(
                            "key `{}` appears twice",
                            clip(&k, 40)
                        )));
                    }
                    v.push((k, val));
                }
                Ok(Members(v))
            }
        }
        d.deserialize_map(V)
    }
}

impl Members {
    fn get(&self, key: &str) -> Option<&RawValue> {
        self.0.iter().find(|(k, _)| k == key).map(|(_, v)| &**v)
    }
}

fn jsonl_record(text: &str, line: u64, row: u64) -> PoseRecord {
    let idx = (row - 1).to_string();
    let v: Members = match serde_json::from_str(text) {
        Ok(v) => v,
        Err(e) => {
            return PoseRecord {
                seed: None,
                path: None,
                id: idx,
                pose: Err(format!(
                    "line {line}: not a valid JSON object: {}",
                    clip(&e.to_string(), 200)
                )),
            };
        }
    };
    let id = match v.get("id") {
        Some(raw) => {
            let t = raw.get().trim();
            if t.starts_with('"') {
                serde_json::from_str::<String>(t).unwrap_or(idx)
            } else if t.starts_with(|c: char| c == '-' || c.is_ascii_digit()) {
                t.to_string()
            } else {
                idx
            }
        }
        None => idx,
    };
    let num = |key: &str| -> std::result::Result<f64, String> {
        match v.get(key) {
            Some(x) => serde_json::from_str::<f64>(x.get())
                .map_err(|_| format!("line {line}, key `{key}`: not a number")),
            None => Err(format!("line {line}: key `{key}` is missing")),
        }
    };
    let pose = if let Some(m) = v.get("matrix") {
        match serde_json::from_str::<Vec<Vec<f64>>>(m.get()) {
            Ok(rs) if (rs.len() == 3 || rs.len() == 4) && rs.iter().all(|r| r.len() == 4) => {
                target_from_row(&rs.concat()).map_err(|e| format!("line {line}: {e}"))
            }
            _ => Err(format!(
                "line {line}, key `matrix`: expected 3 or 4 rows of 4 numbers"
            )),
        }
    } else {
        let keys: &[&str] = if v.get("qw").is_some() { &QUAT } else { &MAT };
        keys.iter()
            .map(|k| num(k))
            .collect::<std::result::Result<Vec<f64>, _>>()
            .and_then(|vals| target_from_row(&vals).map_err(|e| format!("line {line}: {e}")))
    };
    let path = v.get("path").and_then(|raw| {
        let t = raw.get().trim();
        if t.starts_with('"') {
            serde_json::from_str::<String>(t).ok()
        } else if t == "null" {
            None
        } else {
            Some(t.to_string())
        }
    });
    let (pose, seed) = match v.get("seed").map(|raw| raw.get().trim()) {
        None | Some("null") => (pose, None),
        Some(t) => match serde_json::from_str::<Vec<f64>>(t) {
            Ok(q) if q.iter().all(|v| v.is_finite()) => (pose, Some(q)),
            _ => (
                Err(format!(
                    "line {line}, key `seed`: expected an array of finite numbers"
                )),
                None,
            ),
        },
    };
    PoseRecord {
        id,
        pose,
        seed,
        path,
    }
}
