//! Output files that never destroy data.
//!
//! Every file antik writes goes through [`Output`]: the rows go to `OUT.partial`, which
//! is created fresh and exclusively (never through an existing link: a unique name
//! is created with `O_EXCL`, locked, and published by a hard link that fails where
//! the name exists), held under an advisory lock while the run writes (a second run
//! on the same `OUT` is refused), and renamed to `OUT` only when the run completes.
//! Beside it, `OUT.partial.meta` holds the run's fingerprint (the robot, its joints,
//! the layout and the options that change answers), so that `--resume` can refuse a
//! partial written by another run. Before any work, [`check_output`] refuses an
//! output that is one of the run's inputs (after links, or a hard link of one), a
//! directory, or a path without a file name.

use crate::error::{Error, Result};
use std::fs::{File, OpenOptions};
use std::io::Read;
use std::path::{Path, PathBuf};

/// The `.partial` file next to `path`.
pub fn partial_path(path: &Path) -> PathBuf {
    suffixed(path, ".partial")
}

/// The fingerprint file next to `path`'s partial (`OUT.partial.meta`).
pub fn meta_path(path: &Path) -> PathBuf {
    suffixed(path, ".partial.meta")
}

fn suffixed(path: &Path, suffix: &str) -> PathBuf {
    let mut p = path.as_os_str().to_owned();
    p.push(suffix);
    PathBuf::from(p)
}

fn path_err(path: &Path, message: impl Into<String>) -> Error {
    Error::OutputPath {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// Whether `a` and `b` name the same existing file (after links; hard links too).
pub fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b)) {
            return x.dev() == y.dev() && x.ino() == y.ino();
        }
        false
    }
    #[cfg(not(unix))]
    {
        match (a.canonicalize(), b.canonicalize()) {
            (Ok(x), Ok(y)) => x == y,
            _ => false,
        }
    }
}

/// Checks an output path before any work is done: it has a file name (not `DIR/`),
/// is not a directory, its directory exists, and neither it, its partial nor its
/// fingerprint file is one of `inputs` (the same file after links, or a hard link).
/// An output that is an input is a usage error ([`Error::Parameter`] on `out`);
/// the others are [`Error::OutputPath`].
pub fn check_output(out: &Path, inputs: &[&Path]) -> Result<()> {
    check_outputs(&[("out", out)], inputs)
}

/// [`check_output`] for every output of a run, each named by its parameter
/// (`out`, `plot`, ...), and no two of them the same file: neither an output nor
/// its partial or fingerprint file may be another output, its partial or its
/// fingerprint (compared after links, where the files do not exist yet by their
/// directory's real path). A clash is a usage error ([`Error::Parameter`] on the
/// later output).
pub fn check_outputs(outputs: &[(&str, &Path)], inputs: &[&Path]) -> Result<()> {
    for (k, &(name, out)) in outputs.iter().enumerate() {
        check_one(name, out, inputs)?;
        let mine = derived(out);
        for &(earlier, other) in &outputs[..k] {
            let theirs = derived(other);
            if mine.iter().any(|a| theirs.iter().any(|b| a == b)) {
                return Err(Error::param(
                    name,
                    out.display(),
                    format!(
                        "is the same file as `{earlier}` ({}) or its partial; give each output its own name",
                        other.display()
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The files an output's run writes (the output, its partial, its fingerprint), by
/// their real paths.
fn derived(out: &Path) -> [PathBuf; 3] {
    [
        resolved(out),
        resolved(&partial_path(out)),
        resolved(&meta_path(out)),
    ]
}

/// `path` after links: its canonical form where it exists, else its directory's
/// canonical form joined with its name.
fn resolved(path: &Path) -> PathBuf {
    if let Ok(p) = path.canonicalize() {
        return p;
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    match (dir.canonicalize(), path.file_name()) {
        (Ok(d), Some(name)) => d.join(name),
        _ => path.to_path_buf(),
    }
}

fn check_one(name: &str, out: &Path, inputs: &[&Path]) -> Result<()> {
    let text = out.as_os_str().to_string_lossy();
    if out.file_name().is_none() || text.ends_with('/') || text.ends_with(std::path::MAIN_SEPARATOR)
    {
        return Err(path_err(out, "names a directory, not a file"));
    }
    if std::fs::metadata(out).is_ok_and(|m| m.is_dir()) {
        return Err(path_err(out, "is a directory"));
    }
    let dir = match out.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    match std::fs::metadata(dir) {
        Ok(m) if m.is_dir() => {}
        Ok(_) => {
            return Err(path_err(
                out,
                format!("{} is not a directory", dir.display()),
            ));
        }
        Err(e) => {
            return Err(path_err(
                out,
                format!("its directory {} cannot be used: {e}", dir.display()),
            ));
        }
    }
    let (partial, meta) = (partial_path(out), meta_path(out));
    for input in inputs {
        for o in [out, partial.as_path(), meta.as_path()] {
            if same_file(o, input) {
                return Err(Error::param(
                    name,
                    o.display(),
                    format!(
                        "that is the input file {}; refusing to overwrite it",
                        input.display()
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Opens an existing file for reading and writing without following a link.
fn open_no_follow(path: &Path, write: bool) -> std::io::Result<File> {
    let mut o = OpenOptions::new();
    o.read(true).write(write);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        o.custom_flags(libc::O_NOFOLLOW);
    }
    o.open(path)
}

/// Creates `path`, which must not exist (`O_EXCL`: a link there is not followed).
fn create_exclusive(path: &Path) -> std::io::Result<File> {
    let mut o = OpenOptions::new();
    o.read(true).write(true).create_new(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        o.custom_flags(libc::O_NOFOLLOW);
    }
    o.open(path)
}

/// What is at `path` without following a link: `None` when nothing is.
fn kind_at(path: &Path) -> Result<Option<std::fs::FileType>> {
    match std::fs::symlink_metadata(path) {
        Ok(m) => Ok(Some(m.file_type())),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(Error::write(path, e)),
    }
}

/// Refuses an output path where something other than a regular file or a link
/// stands (a device such as `/dev/null`, a FIFO, a socket, a folder): the finished
/// output would replace it (as root, `/dev/null` itself).
fn replaceable(target: &Path) -> Result<()> {
    match kind_at(target)? {
        Some(kind) if !kind.is_file() && !kind.is_symlink() => Err(path_err(
            target,
            "exists and is not a regular file: the output would replace it (for no \
             output file, write to standard output with `-`)",
        )),
        _ => Ok(()),
    }
}

/// Refuses a link or anything but a regular file at `path`.
fn must_be_plain(path: &Path, kind: std::fs::FileType) -> Result<()> {
    if kind.is_symlink() {
        return Err(path_err(
            path,
            "is a symbolic link; refusing to write through it (remove it)",
        ));
    }
    if !kind.is_file() {
        return Err(path_err(
            path,
            "exists and is not a regular file (remove it)",
        ));
    }
    Ok(())
}

/// Takes the run's lock on an open partial, or says that another run holds it.
fn lock(file: &File, partial: &Path) -> Result<()> {
    match file.try_lock() {
        Ok(()) => Ok(()),
        Err(std::fs::TryLockError::WouldBlock) => Err(path_err(
            partial,
            "another antik run is writing this output (its partial file is locked); \
             wait for it or choose another --out",
        )),
        Err(std::fs::TryLockError::Error(e)) => Err(Error::write(partial, e)),
    }
}

/// Whether the open `file` is the file at `path` (not replaced meanwhile).
fn is_at(file: &File, path: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (file.metadata(), std::fs::symlink_metadata(path)) {
            (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        let _ = (file, path);
        true
    }
}

/// An output file being written: `OUT.partial`, exclusively created and locked,
/// renamed to `OUT` by [`Output::finish`].
#[derive(Debug)]
pub struct Output {
    file: File,
    partial: PathBuf,
    target: PathBuf,
}

impl Output {
    /// Starts `target` afresh: a partial left by an earlier run that is not running
    /// any more is replaced (one that is running is refused), a link at the partial's
    /// name is refused, and the new partial is created exclusively and locked before
    /// it gets its name.
    pub fn create(target: &Path) -> Result<Output> {
        replaceable(target)?;
        let partial = partial_path(target);
        for _ in 0..8 {
            match kind_at(&partial)? {
                Some(kind) => {
                    must_be_plain(&partial, kind)?;
                    Self::remove_stale(&partial)?;
                }
                None => {
                    if let Some(file) = Self::publish(&partial)? {
                        remove_meta(target)?;
                        return Ok(Output {
                            file,
                            partial,
                            target: target.to_path_buf(),
                        });
                    }
                }
            }
        }
        Err(path_err(
            &partial,
            "another process keeps creating this file; refusing to write",
        ))
    }

    /// Continues the partial of `target` left by an interrupted run: opened without
    /// following a link and locked (a run still writing it is refused). `None` when
    /// there is no partial.
    pub fn resume(target: &Path) -> Result<Option<Output>> {
        let partial = partial_path(target);
        let Some(kind) = kind_at(&partial)? else {
            return Ok(None);
        };
        must_be_plain(&partial, kind)?;
        let file = open_no_follow(&partial, true).map_err(|e| Error::write(&partial, e))?;
        lock(&file, &partial)?;
        Ok(Some(Output {
            file,
            partial,
            target: target.to_path_buf(),
        }))
    }

    /// Removes a partial left by a run that is no longer writing it.
    fn remove_stale(partial: &Path) -> Result<()> {
        let file = match open_no_follow(partial, false) {
            Ok(f) => f,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
            Err(e) => return Err(Error::write(partial, e)),
        };
        lock(&file, partial)?;
        // Holding its lock, the file is ours to remove, if it is still the one there.
        if is_at(&file, partial) {
            match std::fs::remove_file(partial) {
                Ok(()) => {}
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => return Err(Error::write(partial, e)),
            }
        }
        Ok(())
    }

    /// Creates the partial under a unique name, locks it, and gives it the name
    /// `partial` by a hard link, which fails where the name exists (then `None`).
    fn publish(partial: &Path) -> Result<Option<File>> {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.subsec_nanos());
        let tmp = suffixed(partial, &format!(".{}-{nanos}.tmp", std::process::id()));
        let file = create_exclusive(&tmp).map_err(|e| Error::write(&tmp, e))?;
        let locked = lock(&file, &tmp);
        let linked = locked.and_then(|()| match std::fs::hard_link(&tmp, partial) {
            Ok(()) => Ok(true),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Ok(false),
            // A file system without hard links: rename (no other run can have
            // created the name between our check and now without the lock).
            Err(_) => match kind_at(partial)? {
                None => std::fs::rename(&tmp, partial)
                    .map(|()| true)
                    .map_err(|e| Error::write(partial, e)),
                Some(_) => Ok(false),
            },
        });
        // The unique name goes whatever happened (after a rename it is gone already).
        let _ = std::fs::remove_file(&tmp);
        Ok(linked?.then_some(file))
    }

    /// The open partial file.
    pub fn file(&mut self) -> &mut File {
        &mut self.file
    }

    /// The partial's path.
    pub fn partial(&self) -> &Path {
        &self.partial
    }

    /// Records the run's fingerprint beside the partial (`OUT.partial.meta`, written
    /// under a unique name and renamed over, so a link there is replaced, not
    /// followed).
    pub fn write_meta(&self, text: &str) -> Result<()> {
        let meta = meta_path(&self.target);
        let tmp = suffixed(&meta, &format!(".{}.tmp", std::process::id()));
        let _ = std::fs::remove_file(&tmp);
        let mut f = create_exclusive(&tmp).map_err(|e| Error::write(&tmp, e))?;
        use std::io::Write;
        f.write_all(text.as_bytes())
            .map_err(|e| Error::write(&tmp, e))?;
        std::fs::rename(&tmp, &meta).map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            Error::write(&meta, e)
        })
    }

    /// The fingerprint recorded beside `target`'s partial, if any (at most 64 KiB,
    /// from a regular file).
    pub fn read_meta(target: &Path) -> Result<Option<String>> {
        let meta = meta_path(target);
        let Some(kind) = kind_at(&meta)? else {
            return Ok(None);
        };
        must_be_plain(&meta, kind)?;
        let f = open_no_follow(&meta, false).map_err(|e| Error::write(&meta, e))?;
        let mut text = String::new();
        f.take(64 << 10)
            .read_to_string(&mut text)
            .map_err(|e| Error::write(&meta, e))?;
        Ok(Some(text))
    }

    /// Gives the partial its final name (the caller has flushed it); the
    /// fingerprint goes.
    pub fn finish(self) -> Result<()> {
        self.finish_synced(false)
    }

    /// [`Output::finish`], first forcing the file to disk when `sync`.
    pub fn finish_synced(self, sync: bool) -> Result<()> {
        if sync {
            self.file
                .sync_all()
                .map_err(|e| Error::write(&self.partial, e))?;
        }
        replaceable(&self.target)?;
        std::fs::rename(&self.partial, &self.target).map_err(|e| Error::write(&self.target, e))?;
        remove_meta(&self.target)
    }
}

fn remove_meta(target: &Path) -> Result<()> {
    let meta = meta_path(target);
    match std::fs::remove_file(&meta) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(Error::write(&meta, e)),
    }
}

/// Writes `bytes` to `target` through an [`Output`] (partial, then rename).
pub fn write_whole(target: &Path, bytes: &[u8]) -> Result<()> {
    let mut out = Output::create(target)?;
    use std::io::Write;
    let partial = out.partial().to_path_buf();
    out.file()
        .write_all(bytes)
        .map_err(|e| Error::write(&partial, e))?;
    out.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("antik-output-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_partial_is_locked_renamed_when_finished_and_its_meta_removed() {
        let d = dir("finish");
        let out = d.join("o.csv");
        let o = Output::create(&out).unwrap();
        o.write_meta("{}").unwrap();
        assert!(partial_path(&out).exists() && meta_path(&out).exists());
        // A second writer is refused while the first holds the lock.
        let e = Output::create(&out).unwrap_err();
        assert!(e.to_string().contains("another antik run"), "{e}");
        assert_eq!(Output::read_meta(&out).unwrap().as_deref(), Some("{}"));
        o.finish().unwrap();
        assert!(out.exists() && !partial_path(&out).exists() && !meta_path(&out).exists());
        // A stale partial (no run holds it) is replaced by a new run.
        std::fs::write(partial_path(&out), "old").unwrap();
        let o = Output::create(&out).unwrap();
        assert_eq!(std::fs::read(partial_path(&out)).unwrap(), b"");
        drop(o);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn links_and_directories_are_refused() {
        let d = dir("links");
        let out = d.join("o.csv");
        std::fs::write(d.join("victim"), "keep").unwrap();
        std::os::unix::fs::symlink(d.join("victim"), partial_path(&out)).unwrap();
        assert!(Output::create(&out).is_err());
        assert!(Output::resume(&out).is_err());
        assert_eq!(std::fs::read_to_string(d.join("victim")).unwrap(), "keep");
        assert!(check_output(&d, &[]).is_err());
        assert!(check_output(Path::new("nowhere/o.csv"), &[]).is_err());
        // An output that is an input, through a hard link.
        std::fs::hard_link(d.join("victim"), d.join("hard.csv")).unwrap();
        let e = check_output(&d.join("hard.csv"), &[&d.join("victim")]).unwrap_err();
        assert!(matches!(e, Error::Parameter { .. }), "{e}");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_device_or_a_folder_is_never_replaced_by_an_output() {
        // As root, renaming a finished output onto /dev/null made it a regular file.
        let e = replaceable(Path::new("/dev/null")).unwrap_err().to_string();
        assert!(
            e.contains("/dev/null") && e.contains("not a regular file"),
            "{e}"
        );
        let dir = std::env::temp_dir().join(format!("antik-out-dir-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let Err(e) = Output::create(&dir) else {
            panic!("a folder was taken as an output")
        };
        let e = e.to_string();
        assert!(e.contains("not a regular file"), "{e}");
        assert!(dir.is_dir() && !partial_path(&dir).exists());
        std::fs::remove_dir_all(&dir).unwrap();
        // A regular file or no file is fine.
        assert!(replaceable(&dir.join("new.csv")).is_ok());
    }

    #[test]
    fn two_outputs_may_not_be_one_file() {
        let d = dir("pairs");
        let (m, svg) = (d.join("m.npz"), d.join("m.svg"));
        check_outputs(&[("out", &m), ("plot", &svg)], &[]).unwrap();
        for other in [
            m.clone(),
            d.join("./m.npz"),
            d.join("sub/../m.npz"),
            partial_path(&m),
            meta_path(&m),
        ] {
            std::fs::create_dir_all(d.join("sub")).unwrap();
            let e = check_outputs(&[("out", &m), ("plot", &other)], &[]).unwrap_err();
            match &e {
                Error::Parameter { name, .. } => assert_eq!(name, "plot", "{e}"),
                e => panic!("{other:?}: {e}"),
            }
            assert!(e.to_string().contains("`out`"), "{e}");
        }
        // An output that is an input is named by its own parameter.
        std::fs::write(d.join("in.yml"), "x").unwrap();
        let e = check_outputs(
            &[("out", &m), ("plot", &d.join("in.yml"))],
            &[&d.join("in.yml")],
        )
        .unwrap_err();
        assert!(
            matches!(&e, Error::Parameter { name, .. } if name == "plot"),
            "{e}"
        );
        std::fs::remove_dir_all(&d).unwrap();
    }
}
