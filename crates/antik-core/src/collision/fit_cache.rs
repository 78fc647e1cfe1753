//! A cache of fitted spheres: one small JSON file a mesh, named by a hash of what
//! the fit depends on (the mesh file's bytes, its scale and origin, the error, the
//! fit's version), so that a second run reads the spheres instead of fitting them.
//! Its folder is the caller's (the front door reads it from the environment).
//!
//! A file read back is checked before it is used, against the mesh itself: its
//! key, finite spheres within bounds, every piece of the mesh's surface held by a
//! sphere (the cover's guarantee), no sphere reaching more than the error beyond
//! the mesh (the fit's bound), and its `closed` and `capped` as the mesh has them;
//! a file that fails, is not a regular file or is larger than 8 MiB is fitted
//! again and replaced. Files are written whole: a temporary file created
//! exclusively (never through a link planted at its name) and renamed, so a crash
//! leaves no half file under the final name.

use super::fit::{self, Fit};
use super::mesh::TriMesh;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The fit's version: a change to the fit that changes its spheres bumps it.
const VERSION: &str = "antik-fit-1";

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

/// The largest cache entry read, bytes.
const MAX_ENTRY_BYTES: u64 = 8 << 20;

fn read(path: &Path, key: &str, mesh: &TriMesh, error: f64) -> Option<Fit> {
    // Not a FIFO (which would block) nor a device (which may not end).
    let bytes = crate::file::read_regular(path, MAX_ENTRY_BYTES).ok()?;
    let e: Entry = serde_json::from_slice(&bytes).ok()?;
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
    if !sane || !fit::holds(mesh, error, &spheres) {
        return None;
    }
    let (solid, capped) = fit::solid_of(mesh);
    let honest = e.closed == solid.is_some() && e.capped == capped;
    (honest && fit::within_error(mesh, solid.as_ref(), error, &spheres)).then_some(Fit {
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
    // A fresh name, created exclusively: a link planted at a name is never
    // written through.
    use std::io::Write as _;
    for attempt in 0..16u32 {
        let tmp = dir.join(format!(
            ".{key}.{}.{:08x}.tmp",
            std::process::id(),
            crate::text::fnv1a(format!("{:?}{attempt}", std::time::SystemTime::now()).as_bytes())
                as u32
        ));
        let mut f = match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
        {
            Ok(f) => f,
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(_) => return,
        };
        let ok = f.write_all(text.as_bytes()).is_ok() && f.sync_all().is_ok();
        drop(f);
        if !ok || std::fs::rename(&tmp, path).is_err() {
            let _ = std::fs::remove_file(&tmp);
        }
        return;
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

    #[test]
    fn an_entry_that_reaches_past_the_error_or_lies_about_the_mesh_is_refused() {
        let dir = std::env::temp_dir().join(format!("antik-fit-lies-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let m = box_mesh([0.05, 0.03, 0.02]);
        let k = key(b"box", [1.0; 3], ([0.0; 3], [0.0; 3]), 0.01);
        let first = fit_cached(Some(&dir), &k, &m, 0.01).unwrap();
        let file = dir.join(format!("{k}.json"));
        let good: Entry = serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
        let edited = |f: &dyn Fn(&mut Entry)| {
            let mut e: Entry =
                serde_json::from_str(&serde_json::to_string(&good).unwrap()).unwrap();
            f(&mut e);
            std::fs::write(&file, serde_json::to_string(&e).unwrap()).unwrap();
            read(&file, &k, &m, 0.01)
        };
        assert_eq!(edited(&|_| {}).unwrap(), first);
        // A 3 m sphere holds everything and reaches 2.9 m past the mesh.
        assert!(edited(&|e| e.spheres.push([0.0, 0.0, 0.0, 3.0])).is_none());
        // Every sphere grown by 2 cm: the cover holds, the bound does not.
        assert!(edited(&|e| e.spheres.iter_mut().for_each(|s| s[3] += 0.02)).is_none());
        // A sphere moved outside by 1 cm with its radius.
        assert!(edited(&|e| e.spheres.push([0.06, 0.0, 0.0, 0.0105])).is_none());
        // The mesh's closedness and capped holes are the mesh's, not the file's.
        assert!(edited(&|e| e.closed = false).is_none());
        assert!(edited(&|e| e.capped = 3).is_none());
        // Fitted again and replaced.
        assert_eq!(fit_cached(Some(&dir), &k, &m, 0.01).unwrap(), first);
        assert_eq!(read(&file, &k, &m, 0.01).unwrap(), first);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn entries_that_are_no_regular_files_are_not_read_and_links_are_not_written_through() {
        let dir = std::env::temp_dir().join(format!("antik-fit-links-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let m = box_mesh([0.05, 0.03, 0.02]);
        let k = key(b"links", [1.0; 3], ([0.0; 3], [0.0; 3]), 0.01);
        let file = dir.join(format!("{k}.json"));
        // A link to an endless device, and a FIFO: passed over at once, and
        // replaced by a real entry.
        std::os::unix::fs::symlink("/dev/zero", &file).unwrap();
        let t = std::time::Instant::now();
        assert!(read(&file, &k, &m, 0.01).is_none());
        let first = fit_cached(Some(&dir), &k, &m, 0.01).unwrap();
        assert!(std::fs::symlink_metadata(&file).unwrap().is_file());
        std::fs::remove_file(&file).unwrap();
        if std::process::Command::new("mkfifo")
            .arg(&file)
            .status()
            .is_ok_and(|s| s.success())
        {
            assert!(read(&file, &k, &m, 0.01).is_none());
            std::fs::remove_file(&file).unwrap();
        }
        assert!(t.elapsed().as_secs() < 20);
        // A link planted at the entry's name to another file: the file is left as
        // it was, the link replaced.
        let victim = dir.join("victim.txt");
        std::fs::write(&victim, "keep me").unwrap();
        std::os::unix::fs::symlink(&victim, &file).unwrap();
        assert_eq!(fit_cached(Some(&dir), &k, &m, 0.01).unwrap(), first);
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "keep me");
        assert!(std::fs::symlink_metadata(&file).unwrap().is_file());
        // No temporary file left behind.
        let left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
            .collect();
        assert!(left.is_empty(), "{left:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// The reach of sphere (c, r) beyond the box of half sizes `h` about the
    /// origin, exactly: r less the depth inside, or r plus the distance outside.
    fn reach_beyond_box(h: [f64; 3], c: [f64; 3], r: f64) -> f64 {
        let out: f64 = (0..3)
            .map(|k| (c[k].abs() - h[k]).max(0.0).powi(2))
            .sum::<f64>()
            .sqrt();
        if out > 0.0 {
            r + out
        } else {
            r - (0..3)
                .map(|k| h[k] - c[k].abs())
                .fold(f64::INFINITY, f64::min)
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
        /// An entry edited at random (spheres grown, moved, dropped or added; its
        /// flags changed): whatever is taken holds the box's surface and reaches
        /// no more than the error beyond it, by the box's own geometry.
        #[test]
        fn an_edited_entry_is_taken_only_when_it_keeps_the_fits_promises(
            edits in proptest::collection::vec((0u8..6, 0usize..64, -0.03f64..0.03), 1..6),
        ) {
            let h = [0.05, 0.03, 0.02];
            let m = box_mesh(h);
            let dir = std::env::temp_dir().join(format!("antik-fit-prop-{}", std::process::id()));
            let k = key(b"prop box", [1.0; 3], ([0.0; 3], [0.0; 3]), 0.01);
            fit_cached(Some(&dir), &k, &m, 0.01).unwrap();
            let file = dir.join(format!("{k}.json"));
            let mut e: Entry = serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
            for (what, at, v) in edits {
                let n = e.spheres.len();
                match what {
                    0 if n > 0 => e.spheres[at % n][3] += v,
                    1 if n > 0 => e.spheres[at % n][at % 3] += v,
                    2 if n > 1 => { e.spheres.remove(at % n); }
                    3 => e.spheres.push([v, -v, v / 2.0, 0.005 + v.abs()]),
                    4 => e.closed = !e.closed,
                    _ => e.capped = at % 3,
                }
            }
            std::fs::write(&file, serde_json::to_string(&e).unwrap()).unwrap();
            if let Some(f) = read(&file, &k, &m, 0.01) {
                for (c, r) in &f.spheres {
                    proptest::prop_assert!(reach_beyond_box(h, *c, *r) <= 0.01 + 1e-9);
                }
                // Every corner and edge midpoint of the box is in a sphere.
                for i in 0..27 {
                    let p = [0, 1, 2].map(|a| h[a] * ((i / 3usize.pow(a as u32)) % 3) as f64 - h[a]);
                    let on_surface = (0..3).any(|a| (p[a].abs() - h[a]).abs() < 1e-12);
                    if on_surface {
                        let held = f.spheres.iter().any(|(c, r)| {
                            (0..3).map(|a| (p[a] - c[a]).powi(2)).sum::<f64>().sqrt() <= *r + 1e-12
                        });
                        proptest::prop_assert!(held, "{p:?} in no sphere");
                    }
                }
                proptest::prop_assert!(f.closed && f.capped == 0);
            }
            let _ = std::fs::remove_dir_all(&dir);
        }
    }
}
