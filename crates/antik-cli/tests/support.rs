//! Shared helpers for the integration tests.

// The engine's own test helpers (the GPU, random poses, the robots folder), shared.
#[path = "../../antik-core/tests/support.rs"]
mod engine;
pub use engine::{Rng, gpu, npy_header, random_q, random_targets, robot_data};

/// The repository's root (the README, the docs, the other crates; `data/` is also
/// reachable from this crate's folder, where the tests run).
pub fn root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The `antik` binary, to run from the crate's root.
pub fn antik_bin() -> std::process::Command {
    let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_antik"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

/// Sends Ctrl-C (SIGINT) to `child` as soon as `ready()` holds, or after 60 s.
pub fn interrupt_when(child: &std::process::Child, ready: impl Fn() -> bool) {
    let t0 = std::time::Instant::now();
    while !ready() && t0.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
}

/// `antik ARGS` from the crate's root: its exit code, standard output and standard
/// error.
pub fn run(args: &[&str]) -> (Option<i32>, String, String) {
    let out = antik_bin().args(args).output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

/// A fresh, empty scratch folder for a test (`tag` names it).
pub fn scratch_dir(tag: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("antik-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
