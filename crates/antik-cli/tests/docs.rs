//! Every `antik` command of the README, docs/GUIDE.md and docs/FORMATS.md runs as
//! written: the files a command names without a folder (`t.csv`, `map.npz`, …) are
//! made for its robot in a scratch folder first (sampled poses, a solve's output, a
//! coarse map, a plan), the vendor URDFs (`arm.urdf`, `panda.urdf`, `panda.srdf`,
//! `DIR`) are example-robot-data's, and the heavy options are scaled down (a map at
//! 0.3 instead of 0.05, 4 orientations, 20 poses). Each must exit 0 and write its
//! `--out`. Without example-robot-data the commands of vendor URDFs are not run
//! (said; with `REQUIRE_ROBOT_DATA=1` that fails).

use crate::support::{antik_bin, npy_header, scratch_dir};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The documents whose shell blocks are run.
const DOCS: [&str; 3] = ["README.md", "docs/GUIDE.md", "docs/FORMATS.md"];

/// The shell commands of `text`'s ```sh blocks, continuation lines joined, comments
/// dropped.
fn commands(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut inside = false;
    let mut line = String::new();
    for l in text.lines() {
        if l.trim_start().starts_with("```") {
            inside = l.trim() == "```sh";
            continue;
        }
        if !inside {
            continue;
        }
        let l = l.split("  #").next().unwrap_or("").trim_end();
        if let Some(head) = l.strip_suffix('\\') {
            line += head;
            continue;
        }
        line += l;
        if !line.trim().is_empty() {
            out.push(line.trim().to_string());
        }
        line.clear();
    }
    out
}

/// The value after `flag` in `args`.
fn value<'a>(args: &'a [String], flag: &str) -> Option<&'a str> {
    args.iter()
        .position(|a| a == flag)
        .and_then(|i| args.get(i + 1))
        .map(String::as_str)
}

/// A placeholder: a file name without a folder, with an extension.
fn placeholder(a: &str) -> bool {
    let ext = a.rsplit_once('.').map(|(_, e)| e);
    !a.starts_with('-')
        && !a.contains(['/', ',', '='])
        && ext.is_some_and(|e| !e.is_empty() && e.chars().all(|c| c.is_ascii_alphabetic()))
}

/// What the documents' file names stand for.
struct Fixtures {
    dir: PathBuf,
    /// The robot (as the command names it) each made file was made for.
    made: HashMap<String, String>,
    /// example-robot-data's robots folder.
    data: Option<PathBuf>,
}

impl Fixtures {
    fn path(&self, name: &str) -> String {
        self.dir.join(name).display().to_string()
    }

    /// `antik ARGS` from the repository's root; panics with its messages unless it
    /// exits 0.
    fn antik(&self, args: &[String], what: &str) {
        let out = antik_bin().args(args).output().unwrap();
        assert!(
            out.status.success(),
            "{what}: `antik {}` exited {:?}: {}",
            args.join(" "),
            out.status.code(),
            String::from_utf8_lossy(&out.stderr)
        );
    }

    /// `--robot R` (and `--base`, `--tip`) of a command, with its URDF placeholder
    /// resolved.
    fn robot_args(&self, args: &[String]) -> Vec<String> {
        let mut r = Vec::new();
        for flag in ["--robot", "--base", "--tip"] {
            if let Some(v) = value(args, flag) {
                r.push(flag.to_string());
                r.push(v.to_string());
            }
        }
        r
    }

    /// Makes the input `name` for the command's robot, unless it was made for it.
    fn make(&mut self, name: &str, robot: &[String]) {
        let key = robot.join(" ");
        // A command without a robot (`antik invert`) takes the file as it is.
        let any = robot.is_empty() && self.made.contains_key(name);
        if any || self.made.get(name) == Some(&key) {
            return;
        }
        let p = self.path(name);
        let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
        let with = |v: &[&str]| [robot.to_vec(), s(v)].concat();
        match name {
            "w.yml" => {
                let root = Path::new(env!("CARGO_MANIFEST_DIR"));
                std::fs::copy(root.join("data/worlds/table_boxes.yml"), &p).unwrap();
            }
            "s.yml" => self.antik(
                &[s(&["spheres"]), with(&["--out", &p])[..].to_vec()].concat(),
                name,
            ),
            "map.npz" => self.antik(
                &[
                    s(&["reach"]),
                    with(&[
                        "--resolution",
                        "0.3",
                        "--orientations",
                        "4",
                        "--backend",
                        "cpu",
                    ]),
                    s(&["--quiet", "--out", &p]),
                ]
                .concat(),
                name,
            ),
            "seeds.npy" | "t.npy" => self.make_npy(name, robot),
            "s.csv" | "solutions.csv" => {
                self.make("t.csv", robot);
                let t = self.path("t.csv");
                self.antik(
                    &[
                        s(&["solve"]),
                        with(&["--poses", &t, "--backend", "cpu", "--quiet", "--out", &p]),
                    ]
                    .concat(),
                    name,
                );
            }
            "plan.csv" => {
                self.make("path.csv", robot);
                let w = self.path("path.csv");
                self.antik(
                    &[s(&["path"]), with(&["--poses", &w, "--out", &p])].concat(),
                    name,
                );
            }
            // The G1's hands and feet, its base floating (several targets).
            "hands_feet.csv" => {
                let mut args = s(&["sample"]);
                args.extend(with(&["--poses", "12", "--floating-base", "--out", &p]));
                for l in [
                    "left_rubber_hand",
                    "right_rubber_hand",
                    "left_ankle_roll_link",
                    "right_ankle_roll_link",
                ] {
                    args.extend(s(&["--target", l]));
                }
                self.antik(&args, name)
            }
            n if n.ends_with(".csv") => self.antik(
                &[
                    s(&["sample"]),
                    with(&["--poses", "12", "--seed", "1", "--out", &p]),
                ]
                .concat(),
                name,
            ),
            other => panic!("the documents name `{other}`: no fixture says what it stands for"),
        }
        self.made.insert(name.to_string(), key);
    }

    /// `t.npy` (N, 7) poses or `seeds.npy` (N, n) joints, of one sample whose poses
    /// become `t.csv` too, so that the seeds go with them.
    fn make_npy(&mut self, name: &str, robot: &[String]) {
        let key = robot.join(" ");
        let p = self.path(name);
        let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
        let with = |v: &[&str]| [robot.to_vec(), s(v)].concat();
        // The joints and the poses of one sample, as (N, n) and (N, 7).
        let csv = self.path("sample.csv");
        self.antik(
            &[
                s(&["sample"]),
                with(&["--poses", "12", "--seed", "1", "--joints", "--out", &csv]),
            ]
            .concat(),
            name,
        );
        let text = std::fs::read_to_string(&csv).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let cols: Vec<usize> = header
            .iter()
            .enumerate()
            .filter(|(_, h)| {
                if name == "t.npy" {
                    ["x", "y", "z", "qw", "qx", "qy", "qz"].contains(h)
                } else {
                    h.starts_with('q') && h[1..].parse::<usize>().is_ok()
                }
            })
            .map(|(k, _)| k)
            .collect();
        let rows: Vec<Vec<f64>> = lines
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                cols.iter().map(|&c| f[c].parse().unwrap()).collect()
            })
            .collect();
        let mut b = npy_header("<f8", &format!("({}, {})", rows.len(), cols.len()));
        rows.iter()
            .flatten()
            .for_each(|v| b.extend(v.to_le_bytes()));
        std::fs::write(&p, b).unwrap();
        // The seeds go with the sample's poses.
        std::fs::copy(&csv, self.path("t.csv")).unwrap();
        self.made.insert("t.csv".into(), key.clone());
    }
}

/// A document's command as run here: placeholders made and pointed into the scratch
/// folder, vendor files resolved, heavy options scaled down. `None` where it needs
/// example-robot-data and it is not installed.
fn prepare(fx: &mut Fixtures, line: &str) -> Option<Vec<String>> {
    let mut args: Vec<String> = line.split_whitespace().skip(1).map(String::from).collect();
    // Vendor files.
    for a in args.iter_mut() {
        let vendor = match a.as_str() {
            "arm.urdf" => Some("ur_description/urdf/ur5_robot.urdf"),
            "panda.urdf" => Some("panda_description/urdf/panda.urdf"),
            "panda.srdf" => Some("panda_description/srdf/panda.srdf"),
            "baxter.urdf" => Some("baxter_description/urdf/baxter.urdf"),
            "g1.urdf" => Some("g1_description/urdf/g1_29dof_rev_1_0.urdf"),
            "allegro.urdf" => Some("allegro_hand_description/urdf/allegro_right_hand.urdf"),
            _ => None,
        };
        if let Some(v) = vendor {
            *a = fx.data.as_ref()?.join(v).display().to_string();
        }
        if a == "example-robot-data=DIR" {
            let root = fx.data.as_ref()?.parent().unwrap().display().to_string();
            *a = format!("example-robot-data={root}");
        }
    }
    // Heavy options, scaled down.
    for (flag, small) in [
        ("--resolution", "0.3"),
        ("--orientations", "4"),
        ("--poses", "20"),
        ("--recall", "20"),
    ] {
        if let Some(i) = args.iter().position(|a| a == flag)
            && args[i + 1].parse::<f64>().is_ok()
        {
            args[i + 1] = small.to_string();
        }
    }
    let robot = fx.robot_args(&args);
    let outputs: Vec<String> = ["--out", "--plot"]
        .iter()
        .filter_map(|f| value(&args, f).map(String::from))
        .collect();
    for k in 0..args.len() {
        if !placeholder(&args[k]) {
            continue;
        }
        let name = args[k].clone();
        if !outputs.contains(&name) {
            fx.make(&name, &robot);
        }
        args[k] = fx.path(&name);
    }
    Some(args)
}

#[test]
fn every_command_of_the_readme_and_the_guide_runs_as_written() {
    let dir = scratch_dir("docs");
    let mut fx = Fixtures {
        dir: dir.clone(),
        made: HashMap::new(),
        data: crate::meshes::robot_data(),
    };
    let root = crate::support::root();
    let (mut ran, mut skipped) = (0, Vec::new());
    for doc in DOCS {
        let text = std::fs::read_to_string(root.join(doc)).unwrap();
        for line in commands(&text) {
            if line.starts_with("cargo ") {
                continue; // the two set-up commands, run by CI itself
            }
            assert!(
                line.starts_with("antik "),
                "{doc}: `{line}` is no antik command"
            );
            assert!(!line.contains('…'), "{doc}: `{line}` leaves options out");
            let Some(args) = prepare(&mut fx, &line) else {
                assert!(fx.data.is_none());
                skipped.push(line); // needs example-robot-data (said above)
                continue;
            };
            fx.antik(&args, doc);
            // What it wrote stands for its robot's file from now on.
            let robot = fx.robot_args(&args).join(" ");
            for flag in ["--out", "--plot"] {
                if let Some(o) = value(&args, flag)
                    && let Some(name) = Path::new(o).file_name()
                    && Path::new(o).starts_with(&fx.dir)
                {
                    fx.made.insert(name.to_string_lossy().into(), robot.clone());
                }
            }
            if let Some(out) = value(&args, "--out").filter(|o| *o != "-") {
                let len = std::fs::metadata(out).map(|m| m.len()).unwrap_or(0);
                assert!(len > 0, "{doc}: `{line}` wrote no {out}");
            }
            ran += 1;
        }
    }
    eprintln!("{ran} commands of the documents run; not run: {skipped:#?}");
    // 23 of them need no vendor robot.
    assert!(ran >= 23, "only {ran} commands ran");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The README's blocks fenced as `lang`, each whole.
fn blocks(text: &str, lang: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur: Option<String> = None;
    for l in text.lines() {
        match &mut cur {
            None if l.trim() == format!("```{lang}") => cur = Some(String::new()),
            Some(b) if l.trim() == "```" => {
                out.push(std::mem::take(b));
                cur = None;
            }
            Some(b) => {
                b.push_str(l);
                b.push('\n');
            }
            None => {}
        }
    }
    out
}

#[test]
fn the_readme_s_c_and_cpp_programs_are_the_examples_that_the_c_tests_build_and_run() {
    // crates/antik-ffi/tests/run.sh compiles and runs both files whole.
    let root = crate::support::root();
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    for (lang, file) in [("c", "solve.c"), ("cpp", "solve.cpp")] {
        let example =
            std::fs::read_to_string(root.join("crates/antik-ffi/examples").join(file)).unwrap();
        assert_eq!(
            blocks(&readme, lang),
            vec![example],
            "README's ```{lang} block"
        );
    }
}
