//! A cache of fitted spheres: one small JSON file a mesh, named by a hash of what
//! the fit depends on (the mesh file's bytes, its scale and origin, the error, the
//! fit's version), so that a second run reads the spheres instead of fitting them.
//!
//! A file read back is checked before it is used: its key, finite spheres within
//! bounds, and every piece of the mesh's surface held by a sphere (the cover's
//! guarantee, cheap to check); a file that fails is fitted again and replaced.
//! Files are written whole (a temporary file renamed), so a crash leaves no half
//! file under the final name.

use super::fit::{self, Fit};
use super::mesh::TriMesh;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The fit's version: a change to the fit that changes its spheres bumps it.
const VERSION: &str = "antik-fit-1";

/// The cache's folder: `ANTIK_CACHE_DIR` (empty: no cache), else
/// `$XDG_CACHE_HOME/antik`, else `$HOME/.cache/antik`.
pub fn default_dir() -> Option<PathBuf> {
    match std::env::var_os("ANTIK_CACHE_DIR") {
        Some(d) if d.is_empty() => None,
        Some(d) => Some(PathBuf::from(d)),
        None => std::env::var_os("XDG_CACHE_HOME")
            .filter(|d| !d.is_empty())
            .map(|d| PathBuf::from(d).join("antik"))
            .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache/antik"))),
    }
    .map(|d| d.join("spheres"))
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Entry {
    key: String,
    spheres: Vec<[f64; 4]>,
    closed: bool,
    capped: usize,
}

/// The key of a fit of the mesh file `bytes` placed by `scale`, `origin`
/// (xyz, rpy), within `error`.
pub fn key(bytes: &[u8], scale: [f64; 3], origin: ([f64; 3], [f64; 3]), error: f64) -> String {
    let mut k = Vec::with_capacity(bytes.len() + 128);
    k.extend(VERSION.as_bytes());
    for v in scale
        .iter()
        .chain(&origin.0)
        .chain(&origin.1)
        .chain([&error])
    {
        k.extend(v.to_bits().to_le_bytes());
    }
    k.extend(bytes);
    format!("{:016x}{:08x}", crate::text::fnv1a(&k), bytes.len() as u32)
}

/// The fit of `mesh` within `error` under `key`: read from `dir` when a checked
/// entry is there, else fitted (and written there, best effort: a cache that
/// cannot be written is no error). `None` as [`fit::fit`].
pub fn fit_cached(dir: Option<&Path>, key: &str, mesh: &TriMesh, error: f64) -> Option<Fit> {
    let path = dir.map(|d| d.join(format!("{key}.json")));
    if let Some(f) = path.as_deref().and_then(|p| read(p, key, mesh, error)) {
        return Some(f);
    }
    let f = fit::fit(mesh, error)?;
    if let Some(p) = &path {
        write(p, key, &f);
    }
    Some(f)
}

fn read(path: &Path, key: &str, mesh: &TriMesh, error: f64) -> Option<Fit> {
    let text = std::fs::read_to_string(path).ok()?;
    if text.len() > 8 << 20 {
        return None;
    }
    let e: Entry = serde_json::from_str(&text).ok()?;
    let sane = e.key == key
        && !e.spheres.is_empty()
        && e.spheres.len() <= super::MAX_SPHERES
        && e.spheres.iter().all(|s| {
            s.iter().all(|v| v.is_finite() && v.abs() <= 1e4) && s[3] > 0.0 && s[3] <= 1e4
        });
    let spheres: Vec<([f64; 3], f64)> = e
        .spheres
        .iter()
        .map(|s| ([s[0], s[1], s[2]], s[3]))
        .collect();
    (sane && fit::holds(mesh, error, &spheres)).then_some(Fit {
        spheres,
        closed: e.closed,
        capped: e.capped,
    })
}

fn write(path: &Path, key: &str, f: &Fit) {
    let entry = Entry {
        key: key.to_string(),
        spheres: f
            .spheres
            .iter()
            .map(|(c, r)| [c[0], c[1], c[2], *r])
            .collect(),
        closed: f.closed,
        capped: f.capped,
    };
    let Ok(text) = serde_json::to_string(&entry) else {
        return;
    };
    let Some(dir) = path.parent() else { return };
    if std::fs::create_dir_all(dir).is_err() {
        return;
    }
    let tmp = dir.join(format!(".{key}.{}.tmp", std::process::id()));
    if std::fs::write(&tmp, text).is_ok() && std::fs::rename(&tmp, path).is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::mesh::box_mesh;

    #[test]
    fn a_second_fit_is_read_back_and_a_bad_entry_is_fitted_again() {
        let dir = std::env::temp_dir().join(format!("antik-fit-cache-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let m = box_mesh([0.05, 0.03, 0.02]);
        let k = key(b"mesh bytes", [1.0; 3], ([0.0; 3], [0.0; 3]), 0.01);
        assert_ne!(k, key(b"mesh bytes", [1.0; 3], ([0.0; 3], [0.0; 3]), 0.02));
        assert_ne!(k, key(b"mesh bytez", [1.0; 3], ([0.0; 3], [0.0; 3]), 0.01));
        let first = fit_cached(Some(&dir), &k, &m, 0.01).unwrap();
        let file = dir.join(format!("{k}.json"));
        assert!(file.is_file());
        assert_eq!(read(&file, &k, &m, 0.01).unwrap(), first);
        // An entry that does not hold the mesh (one sphere shrunk away) is refused,
        // fitted again and replaced.
        let mut bad: Entry =
            serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
        bad.spheres.truncate(1);
        std::fs::write(&file, serde_json::to_string(&bad).unwrap()).unwrap();
        assert!(read(&file, &k, &m, 0.01).is_none());
        assert_eq!(fit_cached(Some(&dir), &k, &m, 0.01).unwrap(), first);
        assert_eq!(read(&file, &k, &m, 0.01).unwrap(), first);
        // Another key, garbage, and no folder at all.
        assert!(read(&file, "other", &m, 0.01).is_none());
        std::fs::write(&file, "{ not json").unwrap();
        assert!(read(&file, &k, &m, 0.01).is_none());
        assert_eq!(fit_cached(None, &k, &m, 0.01).unwrap(), first);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
