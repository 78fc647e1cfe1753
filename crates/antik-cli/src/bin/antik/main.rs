//! `antik`: batch inverse kinematics with the fuzzy ant colony algorithm.
//!
//! Exit codes: 0 success; 1 runtime failure (writing output, the GPU, a full disk);
//! 2 usage error (a bad flag or parameter value); 3 bad input (a robot or pose file
//! that is missing, unreadable or malformed, every row invalid, an invalid row under
//! `--strict`); 130 interrupted (Ctrl-C; the finished rows stay in `OUT.partial`);
//! 141 standard output closed (a broken pipe ends quietly).

/// `writeln!` to standard output, returning a [`StdoutError`] on failure.
macro_rules! outln {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout().lock(), $($t)*).map_err(crate::StdoutError)?;
    }};
}

/// `write!` to standard output, returning a [`StdoutError`] on failure.
macro_rules! out {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        write!(std::io::stdout().lock(), $($t)*).map_err(crate::StdoutError)?;
    }};
}

/// `eprintln!` that never panics: a closed or full standard error loses the line,
/// not the run.
macro_rules! warn {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr().lock(), $($t)*);
    }};
}

/// Returns a usage error (exit 2).
macro_rules! usage_bail {
    ($($t:tt)*) => {
        return Err(crate::usage(format!($($t)*)))
    };
}

mod cmd_bench;
mod cmd_clearance;
mod cmd_eval;
mod cmd_fk;
mod cmd_fuzzy;
mod cmd_invert;
mod cmd_paper;
mod cmd_path;
mod cmd_place;
mod cmd_reach;
mod cmd_render;
mod cmd_robots;
mod cmd_sample;
mod cmd_solve;
mod cmd_spheres;
mod cmd_view;
mod common;
mod plot;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Batch inverse kinematics for serial arms with the fuzzy ant colony algorithm,
/// on any GPU (wgpu) or on the CPU (rayon).
#[derive(Parser)]
#[command(name = "antik", version, about, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// List the built-in robots.
    Robots(cmd_robots::Args),
    /// Forward kinematics of a robot at given joint values.
    Fk(cmd_fk::Args),
    /// Show the fuzzy Q controller, optionally as an SVG heat map.
    Fuzzy(cmd_fuzzy::Args),
    /// Reproduce the paper's experiment (§3, Tables 3 and 4, Figure 5).
    Paper(cmd_paper::Args),
    /// Compare backends on a synthetic batch: throughput and where the time goes.
    Bench(cmd_bench::Args),
    /// Solve a file of target poses.
    Solve(cmd_solve::Args),
    /// Solve random reachable poses and report success, errors and speed.
    Eval(cmd_eval::Args),
    /// Write a pose file: random reachable poses, near-limit ones, or out of reach.
    Sample(cmd_sample::Args),
    /// A Cartesian path planned whole: the fewest jumps, then the least joint motion.
    Path(cmd_path::Args),
    /// A reachability map: voxels × orientations solved, to `.npz` (and an SVG).
    Reach(cmd_reach::Args),
    /// Where to put the robot: a base placement for task poses from a map, confirmed by IK.
    Place(cmd_place::Args),
    /// A map's inverse: the arm's base in the tool's frame for every reached query.
    Invert(cmd_invert::Args),
    /// A self-contained HTML page of the robot in 3D (three.js, no network):
    /// solutions or a path on a slider, a reach map's voxels, a placement's
    /// floor heatmap, the world, the collision spheres.
    View(cmd_view::Args),
    /// Write a sphere model for a robot (collision-aware IK).
    Spheres(cmd_spheres::Args),
    /// The clearance of joint vectors from a world and the robot itself.
    Clearance(cmd_clearance::Args),
    /// An SVG of the robot's spheres at given joints and the world, in three views.
    Render(cmd_render::Args),
}

/// Writing to standard output failed.
#[derive(Debug)]
pub struct StdoutError(pub std::io::Error);

impl std::fmt::Display for StdoutError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "writing to standard output: {}", self.0)
    }
}

impl std::error::Error for StdoutError {}

/// An error with the exit code it earns.
#[derive(Debug)]
pub struct Exit {
    /// The process exit code.
    pub code: u8,
    /// What to print.
    pub message: String,
}

impl std::fmt::Display for Exit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Exit {}

/// Exit code of a usage error.
pub const EXIT_USAGE: u8 = 2;
/// Exit code of bad input.
pub const EXIT_INPUT: u8 = 3;
/// Exit code of a runtime failure.
pub const EXIT_RUNTIME: u8 = 1;
/// Exit code after Ctrl-C.
pub const EXIT_INTERRUPTED: u8 = 130;
/// Exit code when standard output is closed (as if killed by SIGPIPE).
pub const EXIT_PIPE: u8 = 141;

/// A usage error (exit 2).
pub fn usage(message: impl Into<String>) -> anyhow::Error {
    Exit {
        code: EXIT_USAGE,
        message: message.into(),
    }
    .into()
}

/// A library rule's error worded for the command line: a parameter it names is
/// the flag of that name (`max_error` is `--max-error`), a usage error (exit 2);
/// any other error as it is.
pub fn flag_error(e: antik::Error) -> anyhow::Error {
    match e {
        antik::Error::Parameter {
            name,
            value,
            message,
        } => {
            // The option's name is the flag; what follows it (a link) stays as it is.
            let flag = match name.split_once(' ') {
                Some((o, rest)) => format!("{} {rest}", o.replace('_', "-")),
                None => name.replace('_', "-"),
            };
            usage(if value.is_empty() {
                format!("--{flag}: {message}")
            } else {
                format!("--{flag} {value}: {message}")
            })
        }
        e => e.into(),
    }
}

/// A bad-input error (exit 3).
pub fn bad_input(message: impl Into<String>) -> anyhow::Error {
    Exit {
        code: EXIT_INPUT,
        message: message.into(),
    }
    .into()
}

/// The exit code an error earns (see the module docs); `None` for a broken pipe,
/// which ends quietly.
fn exit_code(e: &anyhow::Error) -> Option<u8> {
    for cause in e.chain() {
        if let Some(x) = cause.downcast_ref::<Exit>() {
            return Some(x.code);
        }
        if let Some(x) = cause.downcast_ref::<StdoutError>() {
            return (x.0.kind() != std::io::ErrorKind::BrokenPipe).then_some(EXIT_RUNTIME);
        }
        if let Some(x) = cause.downcast_ref::<antik::Error>() {
            use antik::Error as E;
            return Some(match x {
                E::Parameter { .. } => EXIT_USAGE,
                E::Pose { .. }
                | E::Robot { .. }
                | E::RobotField { .. }
                | E::UnknownRobot { .. }
                | E::Trajectory { .. } => EXIT_INPUT,
                // Writing the output: a closed pipe ends quietly, anything else is a
                // runtime failure (a full disk, no permission), not bad input.
                E::Write { source, .. } => match source.kind() {
                    std::io::ErrorKind::BrokenPipe => return None,
                    _ => EXIT_RUNTIME,
                },
                E::OutputPath { .. } => EXIT_RUNTIME,
                E::Io { source, .. } => match source.kind() {
                    std::io::ErrorKind::BrokenPipe => return None,
                    std::io::ErrorKind::NotFound
                    | std::io::ErrorKind::PermissionDenied
                    | std::io::ErrorKind::IsADirectory
                    | std::io::ErrorKind::InvalidData => EXIT_INPUT,
                    _ => EXIT_RUNTIME,
                },
                E::Interrupted => EXIT_INTERRUPTED,
                _ => EXIT_RUNTIME,
            });
        }
    }
    Some(EXIT_RUNTIME)
}

/// Longest error line printed (user text in messages is clipped where it is made;
/// this is the last guard).
const MAX_MESSAGE: usize = 2000;

/// Without a desktop session (no `XDG_RUNTIME_DIR`), the Vulkan driver's Wayland
/// probe prints "XDG_RUNTIME_DIR is invalid" for each instance: antik draws no
/// window, so the probe is pointed at a display that cannot exist and stays quiet.
fn quiet_display_probe() {
    let unset = |k: &str| std::env::var_os(k).is_none_or(|v| v.is_empty());
    if unset("XDG_RUNTIME_DIR") && unset("WAYLAND_DISPLAY") {
        // SAFETY: called first thing in main, before any thread exists.
        #[allow(unsafe_code)]
        unsafe {
            std::env::set_var("WAYLAND_DISPLAY", "/nonexistent/antik-no-display");
        }
    }
}

fn main() -> ExitCode {
    quiet_display_probe();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Robots(a) => cmd_robots::run(a),
        Command::Fk(a) => cmd_fk::run(a),
        Command::Fuzzy(a) => cmd_fuzzy::run(a),
        Command::Paper(a) => cmd_paper::run(a),
        Command::Bench(a) => cmd_bench::run(a),
        Command::Eval(a) => cmd_eval::run(a),
        Command::Solve(a) => cmd_solve::run(a),
        Command::Sample(a) => cmd_sample::run(a),
        Command::Path(a) => cmd_path::run(a),
        Command::Reach(a) => cmd_reach::run(a),
        Command::Place(a) => cmd_place::run(a),
        Command::Invert(a) => cmd_invert::run(a),
        Command::View(a) => cmd_view::run(a),
        Command::Spheres(a) => cmd_spheres::run(a),
        Command::Clearance(a) => cmd_clearance::run(a),
        Command::Render(a) => cmd_render::run(a),
    }
    .and_then(|()| {
        use std::io::Write as _;
        std::io::stdout().flush().map_err(|e| StdoutError(e).into())
    });
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let Some(code) = exit_code(&e) else {
                return ExitCode::from(EXIT_PIPE);
            };
            warn!("error: {}", antik::io::clip(&e.to_string(), MAX_MESSAGE));
            // A cause whose text the message above already holds says nothing new.
            let mut shown = e.to_string();
            for cause in e.chain().skip(1) {
                let text = cause.to_string();
                if !shown.contains(&text) {
                    warn!("  caused by: {}", antik::io::clip(&text, MAX_MESSAGE));
                }
                shown = text;
            }
            ExitCode::from(code)
        }
    }
}
