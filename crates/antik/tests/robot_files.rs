//! Robot files (SPEC §2): a good file parses to the same arm as the built-in; every
//! kind of bad file gets an error naming the file, the joint and the field.

use crate::support::{Rng, random_q};
use antik::io::{load_robot, parse_robot_toml};
use antik_core::robot::builtin;

const PANDA: &str = include_str!("../../../data/robots/panda.toml");

fn err(text: &str) -> String {
    parse_robot_toml(text, "bad.toml")
        .expect_err("must be rejected")
        .to_string()
}

const GOOD_JOINT: &str = "[[joint]]\nd = 0.3\na = 0.0\nalpha = 0.0\nlimits = [-1.0, 1.0]\n";

fn with_header(body: &str) -> String {
    format!("name = \"x\"\nconvention = \"standard\"\n{body}")
}

#[test]
fn bundled_panda_file_matches_builtin() {
    let file = parse_robot_toml(PANDA, "panda.toml").unwrap();
    let built = builtin("panda").unwrap();
    let mut rng = Rng(5);
    for _ in 0..50 {
        let q = random_q(&built, &mut rng);
        let (a, b) = (file.fk(&q), built.fk(&q));
        assert!(antik_core::pose_error::norm1(&a, &b) < 1e-12);
    }
    assert_eq!(
        file.joints.iter().map(|j| j.limits).collect::<Vec<_>>(),
        built.joints.iter().map(|j| j.limits).collect::<Vec<_>>()
    );
}

#[test]
fn spec_prismatic_example_parses() {
    let text = with_header(
        "[[joint]]\ntype = \"prismatic\"\ntheta = -1.5707963267948966\na = 0.0203\nalpha = 0.0\nlimits = [0.3048, 1.27]\n",
    );
    let c = parse_robot_toml(&text, "p.toml").unwrap();
    let t = c.fk(&[0.5]);
    assert!(
        (t.t[2] - 0.5).abs() < 1e-12 && (t.t[1] + 0.0203).abs() < 1e-12,
        "{:?}",
        t.t
    );
}

#[test]
fn bad_files_name_file_joint_and_field() {
    let cases: Vec<(String, &[&str])> = vec![
        (
            with_header("[[joint]]\na = 0.0\nalpha = 0.0\n"),
            &["bad.toml", "joint 1", "`d`", "missing"],
        ),
        (
            with_header("[[joint]]\nd = 0.1\na = 0.0\nalpha = 0.0\nlenght = 2\n"),
            &["joint 1", "`lenght`", "unknown field"],
        ),
        (
            with_header(&format!(
                "{GOOD_JOINT}[[joint]]\nd = nan\na = 0.0\nalpha = 0.0\n"
            )),
            &["joint 2", "`d`", "finite"],
        ),
        (with_header(""), &["bad.toml", "no joints"]),
        (with_header("joint = []\n"), &["no joints"]),
        (
            with_header("[[joint]]\nd = 0.1\na = 0.0\nalpha = 0.0\nlimits = [2.0, 1.0]\n"),
            &["joint 1", "`limits`", "lower 2 > upper 1"],
        ),
        (
            with_header("[[joint]]\ntype = \"prismatic\"\ntheta = 0.0\na = 0.0\nalpha = 0.0\n"),
            &["joint 1", "`limits`", "prismatic"],
        ),
        (
            with_header("[[joint]]\ntheta = 0.2\nd = 0.1\na = 0.0\nalpha = 0.0\n"),
            &["joint 1", "`theta`", "revolute"],
        ),
        (
            with_header(
                "[[joint]]\ntype = \"prismatic\"\nd = 0.1\ntheta = 0.0\na = 0.0\nalpha = 0.0\nlimits = [0, 1]\n",
            ),
            &["joint 1", "`d`", "prismatic"],
        ),
        (
            with_header("[[joint]]\ntype = \"spherical\"\nd = 0.1\na = 0.0\nalpha = 0.0\n"),
            &["joint 1", "`type`", "spherical"],
        ),
        (
            format!("name = \"x\"\nconvention = \"craig\"\n{GOOD_JOINT}"),
            &["`convention`", "craig"],
        ),
        (
            format!("name = \"x\"\n{GOOD_JOINT}"),
            &["`convention`", "missing"],
        ),
        (
            format!("convention = \"standard\"\n{GOOD_JOINT}"),
            &["`name`", "missing"],
        ),
        (
            with_header(&format!(
                "base = [[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]\n{GOOD_JOINT}"
            )),
            &["`base`", "not a rigid"],
        ),
        (
            with_header(&format!(
                "tool = [[1,0,0,0],[0,1,0,0],[0,0,-1,0],[0,0,0,1]]\n{GOOD_JOINT}"
            )),
            &["`tool`", "not a rigid"],
        ),
        (
            with_header(&format!(
                "tool = [[1,0,0,0],[0,1,0,0],[0,0,1,0]]\n{GOOD_JOINT}"
            )),
            &["`tool`", "4 rows"],
        ),
        (
            with_header(&format!("colour = \"red\"\n{GOOD_JOINT}")),
            &["`colour`", "unknown field"],
        ),
        (
            with_header("[[joint]]\nd = \"tall\"\na = 0.0\nalpha = 0.0\n"),
            &["joint 1", "`d`", "number"],
        ),
        (
            "name = \"x\"\nconvention = \"standard\"\n[[joint]\n".to_string(),
            &["bad.toml", "TOML"],
        ),
    ];
    for (text, needles) in cases {
        let msg = err(&text);
        for n in needles {
            assert!(msg.contains(n), "`{msg}` should mention `{n}` for\n{text}");
        }
    }
}

#[test]
fn unknown_robot_lists_builtins() {
    let e = load_robot("r2d2").unwrap_err().to_string();
    assert!(e.contains("r2d2") && e.contains("puma560"), "{e}");
    let e = load_robot("missing-file.toml").unwrap_err().to_string();
    assert!(e.contains("missing-file.toml"), "{e}");
}
