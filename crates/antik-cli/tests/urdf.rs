//! URDF robots: a hand-written URDF against FK computed independently, the PUMA 560
//! described as URDF and as DH, and the errors of broken files.

use crate::support::{Rng, random_q};
use antik::io::load_robot_with;
use antik_core::math::Iso;
use antik_core::pose_error::norm1;
use antik_core::robot::{builtin, parse_urdf};
use std::f64::consts::FRAC_PI_2;

const TWO_AXES: &str = r#"<?xml version="1.0"?>
<robot name="two">
  <link name="base"/><link name="upper"/><link name="fore"/><link name="hand"/><link name="camera"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/>
    <origin xyz="0 0 1" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="elbow" type="continuous">
    <parent link="upper"/><child link="fore"/>
    <origin xyz="0 0 0.5" rpy="0 0 1.5707963267948966"/><axis xyz="-1 0 0"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="fore"/><child link="hand"/>
    <origin xyz="0.3 0 0" rpy="0.2 0 0"/><axis xyz="0 0 2"/>
    <limit lower="0" upper="0.4" effort="1" velocity="1"/>
  </joint>
  <joint name="cam" type="fixed">
    <parent link="hand"/><child link="camera"/>
    <origin xyz="0 0.1 0" rpy="0 0 0"/>
  </joint>
</robot>"#;

#[test]
fn hand_written_urdf_matches_fk_by_hand() {
    let c = parse_urdf(TWO_AXES, None, None, "two.urdf").unwrap();
    assert_eq!(c.dof(), 3);
    assert_eq!(
        c.joints[1].limits,
        [-std::f64::consts::PI, std::f64::consts::PI]
    );
    let mut rng = Rng(3);
    for _ in 0..20 {
        let q = random_q(&c, &mut rng);
        // origin · motion(axis, q) for each joint, written out.
        let want = Iso::trans(0.0, 0.0, 1.0)
            .mul(&Iso::rot_y(q[0]))
            .mul(&Iso::trans(0.0, 0.0, 0.5))
            .mul(&Iso::rot_z(FRAC_PI_2))
            .mul(&Iso::rot_x(-q[1]))
            .mul(&Iso::trans(0.3, 0.0, 0.0))
            .mul(&Iso::rot_x(0.2))
            .mul(&Iso::trans(0.0, 0.0, q[2]))
            .mul(&Iso::trans(0.0, 0.1, 0.0));
        assert!(norm1(&c.fk(&q), &want) < 1e-12, "{q:?}");
    }
    // A tip inside the chain.
    let short = parse_urdf(TWO_AXES, None, Some("fore"), "two.urdf").unwrap();
    assert_eq!(short.dof(), 2);
}

#[test]
fn puma560_as_urdf_matches_dh() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/data/robots/puma560.urdf");
    let u = load_robot_with(path, None, None).unwrap();
    let d = builtin("puma560").unwrap();
    assert_eq!(u.dof(), 6);
    let mut rng = Rng(9);
    for _ in 0..100 {
        let q = random_q(&d, &mut rng);
        assert!(norm1(&u.fk(&q), &d.fk(&q)) < 1e-12);
    }
    for (a, b) in u.joints.iter().zip(&d.joints) {
        assert!(
            (a.limits[0] - b.limits[0]).abs() < 1e-12 && (a.limits[1] - b.limits[1]).abs() < 1e-12
        );
    }
}

#[test]
fn broken_urdfs_are_clear_errors() {
    let e = |text: &str, base: Option<&str>, tip: Option<&str>| {
        parse_urdf(text, base, tip, "r.urdf")
            .unwrap_err()
            .to_string()
    };
    assert!(e(TWO_AXES, None, Some("nowhere")).contains("tip link `nowhere`"));
    assert!(e(TWO_AXES, Some("nowhere"), None).contains("base link `nowhere`"));
    assert!(e(TWO_AXES, Some("hand"), Some("upper")).contains("not below base"));
    let mimic = TWO_AXES.replace(
        r#"<axis xyz="-1 0 0"/>"#,
        r#"<axis xyz="-1 0 0"/><mimic joint="shoulder"/>"#,
    );
    assert!(e(&mimic, None, None).contains("mimic"));
    let zero_axis = TWO_AXES.replace(r#"<axis xyz="0 1 0"/>"#, r#"<axis xyz="0 0 0"/>"#);
    assert!(e(&zero_axis, None, None).contains("axis"));
    let bad_limits = TWO_AXES.replace(r#"lower="-2" upper="2""#, r#"lower="2" upper="-2""#);
    assert!(e(&bad_limits, None, None).contains("`shoulder`"));
    let branched = TWO_AXES.replace("</robot>", r#"<link name="other"/><joint name="b" type="fixed"><parent link="base"/><child link="other"/></joint></robot>"#);
    assert!(e(&branched, None, None).contains("several leaf links"));
    assert!(e("<robot", None, None).contains("r.urdf"));
}

/// An arm with a hand and two fingers beside the chain's tip (`tool`), one on a
/// prismatic joint, one on a revolute joint whose limits exclude 0.
const FINGERS: &str = r#"<?xml version="1.0"?>
<robot name="fingers">
  <link name="base"/><link name="arm"/><link name="tool"/><link name="left"/><link name="right"/><link name="tip_r"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="arm"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="arm"/><child link="tool"/>
    <origin xyz="0 0 0.4" rpy="0.1 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="slide_l" type="prismatic">
    <parent link="arm"/><child link="left"/>
    <origin xyz="0.05 0 0.45" rpy="0 0.3 0"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="1" velocity="1"/>
  </joint>
  <joint name="turn_r" type="revolute">
    <parent link="arm"/><child link="right"/>
    <origin xyz="-0.05 0 0.45" rpy="0 0 0.2"/><axis xyz="0 0 1"/>
    <limit lower="0.2" upper="1.0" effort="1" velocity="1"/>
  </joint>
  <joint name="pad" type="fixed">
    <parent link="right"/><child link="tip_r"/>
    <origin xyz="0 0.02 0.03" rpy="0 0 0"/>
  </joint>
</robot>"#;

#[test]
fn links_beside_the_chain_sit_at_their_held_joints() {
    let arm =
        antik::Robot::from_urdf_str(FINGERS, Some("base"), Some("tool"), "fingers.urdf").unwrap();
    // Held by default at 0, or the nearest limit where 0 is outside.
    let held = arm.held_joints();
    let names: Vec<&str> = held.iter().map(|h| h.0.as_str()).collect();
    assert_eq!(names, ["slide_l", "turn_r"]);
    assert_eq!((held[0].1, held[1].1), (0.0, 0.2));
    let moved = arm
        .with_holds(&[("slide_l".into(), 0.03), ("turn_r".into(), 0.7)])
        .unwrap();
    // Each finger where the chain through it (the finger as the tip) puts it, at
    // the same arm joint and the held value: a computation that is not the hold's.
    let mut rng = Rng(5);
    for _ in 0..20 {
        let q = random_q(arm.chain(), &mut rng);
        let frames = moved.chain().link_frames(&q);
        for (tip, value) in [("left", 0.03), ("right", 0.7), ("tip_r", 0.7)] {
            let through = parse_urdf(FINGERS, Some("base"), Some(tip), "f.urdf").unwrap();
            let want = through.fk(&[q[0], value]);
            let k = moved.chain().link(tip).unwrap();
            assert!(norm1(&frames[k], &want) < 1e-12, "{tip}");
        }
        // The chain's own FK does not change.
        assert!(norm1(&arm.chain().fk(&q), &moved.chain().fk(&q)) < 1e-15);
    }
    // Errors name the joint: a chain joint, an unknown one, a value outside.
    for (name, v, want) in [
        ("j2", 0.1, "is a joint of the chain"),
        ("thumb", 0.1, "joints held: slide_l, turn_r"),
        ("slide_l", 0.05, "outside the joint's limits [0, 0.04]"),
        ("turn_r", f64::NAN, "outside"),
    ] {
        let e = arm.with_holds(&[(name.into(), v)]).unwrap_err().to_string();
        assert!(
            e.contains(&format!("hold {name}")) && e.contains(want),
            "{e}"
        );
    }
    // The command line: --hold names the joint (exit 2), and needs a collision model.
    let dir = crate::support::scratch_dir("hold");
    let urdf = dir.join("fingers.urdf");
    std::fs::write(&urdf, FINGERS).unwrap();
    let (u, out) = (urdf.to_str().unwrap(), dir.join("s.csv"));
    let o = out.to_str().unwrap();
    let world = "data/worlds/ten_boxes.yml";
    for (args, code, want) in [
        (
            vec!["--world", world, "--hold", "thumb=0.1"],
            2,
            "hold thumb",
        ),
        (
            vec!["--world", world, "--hold", "slide_l"],
            2,
            "JOINT=VALUE",
        ),
    ] {
        let mut a = vec![
            "sample", "--robot", u, "--tip", "tool", "--poses", "2", "--out", o,
        ];
        a.extend(args);
        let (c, _, err) = crate::support::run(&a);
        assert_eq!(c, Some(code), "{err}");
        assert!(err.contains(want), "{err}");
        assert!(!out.exists());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
