//! Built-in arms, each with the source of its numbers.

use super::chain::Chain;
use super::dh::{Convention, DhJoint, DhRobot};
use crate::error::{Error, Result};
use crate::math::Iso;
use std::f64::consts::{FRAC_PI_2, PI};

const DEG: f64 = PI / 180.0;

/// `(name, description)` of every built-in robot.
pub const BUILTINS: &[(&str, &str)] = &[
    ("paper", "the paper's 6-DOF arm, Table 2 (cm), standard DH"),
    ("puma560", "Unimation PUMA 560, 6R, standard DH (m)"),
    (
        "stanford",
        "Stanford arm, RRPRRR, prismatic joint 3, standard DH (m)",
    ),
    ("kr5", "KUKA KR5, 6R, standard DH (m)"),
    ("irb140", "ABB IRB 140, 6R, standard DH (m)"),
    ("ur5", "Universal Robots UR5, 6R, standard DH (m)"),
    (
        "panda",
        "Franka Emika Panda, 7R, modified DH with flange (m)",
    ),
    ("lwr4", "KUKA LWR 4+, 7R, standard DH (m)"),
];

/// Names of the built-in robots.
pub fn builtin_names() -> Vec<&'static str> {
    BUILTINS.iter().map(|b| b.0).collect()
}

fn std_robot(name: &str, unit: &str, joints: Vec<DhJoint>) -> DhRobot {
    DhRobot {
        name: name.into(),
        convention: Convention::Standard,
        unit: Some(unit.into()),
        base: Iso::IDENTITY,
        tool: Iso::IDENTITY,
        joints,
    }
}

fn deg(lo: f64, hi: f64) -> [f64; 2] {
    [lo * DEG, hi * DEG]
}

/// The DH table of a built-in robot, or `None` for an unknown name.
pub fn builtin_dh(name: &str) -> Option<DhRobot> {
    six_axis(name).or_else(|| seven_axis(name))
}

/// The built-in 6-axis arms' DH tables.
fn six_axis(name: &str) -> Option<DhRobot> {
    let r = DhJoint::revolute;
    Some(match name {
        // The paper, Table 2: a, α, d in cm, limits in rad.
        "paper" => std_robot(
            "paper",
            "cm",
            vec![
                r(10.0, 0.0, 0.0, [0.0, PI]),
                r(0.0, 0.0, -FRAC_PI_2, [0.0, PI]),
                r(0.0, 12.5, 0.0, [-FRAC_PI_2, 0.0]),
                r(0.0, 10.0, 0.0, [-FRAC_PI_2, FRAC_PI_2]),
                r(0.0, 3.0, FRAC_PI_2, [0.0, FRAC_PI_2]),
                r(15.0, 0.0, 0.0, [-FRAC_PI_2, FRAC_PI_2]),
            ],
        ),
        // Corke & Armstrong-Hélouvry, "A search for consensus among model parameters
        // reported for the PUMA 560 robot", ICRA 1994, as in the Robotics Toolbox
        // (Puma560, with the 0.672 m shoulder height); limits from Wang & Chen 1991.
        "puma560" => std_robot(
            "puma560",
            "m",
            vec![
                r(0.672, 0.0, FRAC_PI_2, deg(-160.0, 160.0)),
                r(0.0, 0.4318, 0.0, deg(-45.0, 225.0)),
                r(0.15005, 0.0203, -FRAC_PI_2, deg(-225.0, 45.0)),
                r(0.4318, 0.0, FRAC_PI_2, deg(-110.0, 170.0)),
                r(0.0, 0.0, -FRAC_PI_2, deg(-100.0, 100.0)),
                r(0.0, 0.0, 0.0, deg(-266.0, 266.0)),
            ],
        ),
        // Stanford AIM-177, Figure 2.3, as in the Robotics Toolbox (Stanford);
        // prismatic joint 3 from 12 to 50 inches.
        "stanford" => std_robot(
            "stanford",
            "m",
            vec![
                r(0.412, 0.0, -FRAC_PI_2, deg(-170.0, 170.0)),
                r(0.154, 0.0, FRAC_PI_2, deg(-170.0, 170.0)),
                DhJoint::prismatic(-FRAC_PI_2, 0.0203, 0.0, [12.0 * 0.0254, 50.0 * 0.0254]),
                r(0.0, 0.0, -FRAC_PI_2, deg(-170.0, 170.0)),
                r(0.0, 0.0, FRAC_PI_2, deg(-90.0, 90.0)),
                r(0.0, 0.0, 0.0, deg(-170.0, 170.0)),
            ],
        ),
        // G. Sinha (IIT Kanpur), as in the Robotics Toolbox (KR5).
        "kr5" => std_robot(
            "kr5",
            "m",
            vec![
                r(0.4, 0.18, FRAC_PI_2, deg(-155.0, 155.0)),
                r(0.135, 0.6, PI, deg(-180.0, 65.0)),
                r(0.135, 0.12, -FRAC_PI_2, deg(-110.0, 170.0)),
                r(0.62, 0.0, FRAC_PI_2, deg(-165.0, 165.0)),
                r(0.0, 0.0, -FRAC_PI_2, deg(-140.0, 140.0)),
                r(0.0, 0.0, 0.0, deg(-180.0, 180.0)),
            ],
        ),
        // ABB "IRB 140 data sheet" lengths, DH as in the Robotics Toolbox (IRB140).
        "irb140" => std_robot(
            "irb140",
            "m",
            vec![
                r(0.352, 0.070, -FRAC_PI_2, deg(-180.0, 180.0)),
                r(0.0, 0.360, 0.0, deg(-100.0, 100.0)),
                r(0.0, 0.0, -FRAC_PI_2, deg(-220.0, 60.0)),
                r(0.380, 0.0, FRAC_PI_2, deg(-200.0, 200.0)),
                r(0.0, 0.0, -FRAC_PI_2, deg(-120.0, 120.0)),
                r(0.065, 0.0, 0.0, deg(-400.0, 400.0)),
            ],
        ),
        // Universal Robots' published DH parameters for the UR5; ±360° on every joint.
        "ur5" => std_robot(
            "ur5",
            "m",
            vec![
                r(0.089159, 0.0, FRAC_PI_2, deg(-360.0, 360.0)),
                r(0.0, -0.425, 0.0, deg(-360.0, 360.0)),
                r(0.0, -0.39225, 0.0, deg(-360.0, 360.0)),
                r(0.10915, 0.0, FRAC_PI_2, deg(-360.0, 360.0)),
                r(0.09465, 0.0, -FRAC_PI_2, deg(-360.0, 360.0)),
                r(0.0823, 0.0, 0.0, deg(-360.0, 360.0)),
            ],
        ),
        _ => return None,
    })
}

/// The built-in 7-axis (redundant) arms' DH tables.
fn seven_axis(name: &str) -> Option<DhRobot> {
    let r = DhJoint::revolute;
    Some(match name {
        // Franka Emika's documented modified DH table and joint limits, flange 0.107 m
        // along the last z.
        "panda" => DhRobot {
            name: "panda".into(),
            convention: Convention::Modified,
            unit: Some("m".into()),
            base: Iso::IDENTITY,
            tool: Iso::trans(0.0, 0.0, 0.107),
            joints: vec![
                r(0.333, 0.0, 0.0, [-2.8973, 2.8973]),
                r(0.0, 0.0, -FRAC_PI_2, [-1.7628, 1.7628]),
                r(0.316, 0.0, FRAC_PI_2, [-2.8973, 2.8973]),
                r(0.0, 0.0825, FRAC_PI_2, [-3.0718, -0.0698]),
                r(0.384, -0.0825, -FRAC_PI_2, [-2.8973, 2.8973]),
                r(0.0, 0.0, FRAC_PI_2, [-0.0175, 3.7525]),
                r(0.0, 0.088, FRAC_PI_2, [-2.8973, 2.8973]),
            ],
        },
        // A. De Luca, "Robotics 1: DH frames for the KUKA LWR 4" (standard DH,
        // d1 = 0.31, d3 = 0.40, d5 = 0.39, d7 = 0.078 m); limits from KUKA's LWR 4+
        // specification (±170° on A1, A3, A5, A7; ±120° on A2, A4, A6).
        "lwr4" => std_robot(
            "lwr4",
            "m",
            vec![
                r(0.31, 0.0, FRAC_PI_2, deg(-170.0, 170.0)),
                r(0.0, 0.0, -FRAC_PI_2, deg(-120.0, 120.0)),
                r(0.40, 0.0, -FRAC_PI_2, deg(-170.0, 170.0)),
                r(0.0, 0.0, FRAC_PI_2, deg(-120.0, 120.0)),
                r(0.39, 0.0, FRAC_PI_2, deg(-170.0, 170.0)),
                r(0.0, 0.0, -FRAC_PI_2, deg(-120.0, 120.0)),
                r(0.078, 0.0, 0.0, deg(-170.0, 170.0)),
            ],
        ),
        _ => return None,
    })
}

/// A built-in robot's chain.
pub fn builtin(name: &str) -> Result<Chain> {
    match builtin_dh(name) {
        Some(dh) => dh.to_chain(&format!("built-in {name}")),
        None => Err(Error::UnknownRobot {
            name: crate::text::clip(name, 80),
            builtins: builtin_names().join(", "),
            suggestion: String::new(),
        }),
    }
}
