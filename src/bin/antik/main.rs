//! `antik`: batch inverse kinematics with the fuzzy ant colony algorithm.

mod cmd_bench;
mod cmd_eval;
mod cmd_fuzzy;
mod cmd_paper;
mod cmd_robots;
mod cmd_solve;
mod common;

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
    Fk(cmd_robots::FkArgs),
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
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Robots(a) => cmd_robots::run(a),
        Command::Fk(a) => cmd_robots::fk(a),
        Command::Fuzzy(a) => cmd_fuzzy::run(a),
        Command::Paper(a) => cmd_paper::run(a),
        Command::Bench(a) => cmd_bench::run(a),
        Command::Eval(a) => cmd_eval::run(a),
        Command::Solve(a) => cmd_solve::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            for cause in e.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            ExitCode::from(2)
        }
    }
}
