//! The façade: Robot, Solver, typed outcomes, glam at the boundary.

use antik::{Backend, Robot, Solver, Status};
use antik_core::math::Iso;
use glam::{DAffine3, DQuat, DVec3};

#[test]
fn daffine_and_iso_convert_both_ways() {
    let a = DAffine3::from_rotation_translation(
        DQuat::from_euler(glam::EulerRot::XYZ, 0.3, -1.1, 2.0),
        DVec3::new(0.1, -0.2, 0.7),
    );
    let i: Iso = a.into();
    let b: DAffine3 = i.into();
    assert!(a.abs_diff_eq(b, 1e-15));
    // The same rotation as glam's matrix·vector.
    let v = DVec3::new(0.3, 0.5, -0.2);
    let w = a.transform_point3(v);
    let r = &i.r;
    for k in 0..3 {
        let x = r[k][0] * v.x + r[k][1] * v.y + r[k][2] * v.z + i.t[k];
        assert!((x - w[k]).abs() < 1e-12);
    }
}

#[test]
fn round_trip_on_builtins_and_a_urdf() {
    let mut robots: Vec<Robot> = ["puma560", "UR5", "panda"]
        .iter()
        .map(|n| Robot::builtin(n).unwrap())
        .collect();
    robots.push(
        Robot::from_urdf(
            crate::support::repo("data/robots/puma560.urdf"),
            "link0",
            "tool",
        )
        .unwrap(),
    );
    for robot in &robots {
        let mut rng = crate::support::Rng(3);
        let qs: Vec<f64> = (0..20)
            .flat_map(|_| {
                robot
                    .limits()
                    .iter()
                    .map(|[lo, hi]| rng.range(*lo, *hi))
                    .collect::<Vec<_>>()
            })
            .collect();
        let targets = robot.fk_batch(&qs).unwrap();
        let solver = Solver::builder(robot)
            .backend(Backend::Cpu)
            .build()
            .unwrap();
        for (o, t) in solver.solve(&targets).unwrap().iter().zip(&targets) {
            assert_eq!(o.status, Status::Converged, "{}", robot.name());
            let a = robot.fk(&o.solutions[0].q).unwrap();
            assert!((a.translation - t.translation).length() <= 1e-5);
            assert!(robot.within_limits(&o.solutions[0].q));
        }
    }
}

#[test]
fn typed_statuses_and_checked_inputs() {
    let robot = Robot::builtin("puma560").unwrap();
    let solver = Solver::builder(&robot)
        .backend(Backend::Cpu)
        .max_iter(4)
        .build()
        .unwrap();
    let good = robot.fk(&[0.1, 0.2, -0.3, 0.4, 0.5, 0.6]).unwrap();
    let far = DAffine3::from_translation(DVec3::new(5.0, 0.0, 0.0));
    let mut skew = good;
    skew.matrix3.x_axis *= 2.0;
    let out = solver.solve(&[good, far, skew]).unwrap();
    assert_eq!(out[0].status, Status::Converged);
    assert_eq!(out[1].status, Status::NoSolution);
    assert!(robot.within_limits(&out[1].solutions[0].q));
    assert!(
        matches!(&out[2].status, Status::Invalid(why) if why.contains("not a rigid transform"))
    );
    assert!(out[2].solutions.is_empty());
    // Bad parameters and joint vectors are errors naming the parameter.
    let e = Solver::builder(&robot).solutions(0).build().unwrap_err();
    assert!(e.to_string().contains("solutions"), "{e}");
    let e = Solver::builder(&robot).fix(1, 9.0).build().unwrap_err();
    assert!(e.to_string().contains("limits"), "{e}");
    assert!(robot.fk(&[0.0; 5]).is_err());
    assert!(robot.fk(&[f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0]).is_err());
    assert!(robot.fk_batch(&[0.0; 7]).is_err());
    assert!(Robot::builtin("nosuch").is_err());
}

#[test]
fn chunks_solved_apart_equal_the_whole() {
    fn send_sync<T: Send + Sync>() {}
    send_sync::<Solver>();
    let robot = Robot::builtin("ur5").unwrap();
    let qs: Vec<f64> = (0..12 * 6)
        .map(|i| ((i * 37 % 100) as f64 / 50.0) - 1.0)
        .collect();
    let targets = robot.fk_batch(&qs).unwrap();
    let solver = Solver::builder(&robot)
        .backend(Backend::Cpu)
        .build()
        .unwrap();
    let whole = solver.solve(&targets).unwrap();
    let mut parts = solver.solve_rows(0, &targets[..5]).unwrap();
    parts.extend(solver.solve_rows(5, &targets[5..]).unwrap());
    assert_eq!((whole.len(), parts.len()), (12, 12));
    for (a, b) in whole.iter().zip(&parts) {
        assert_eq!(a.solutions, b.solutions);
    }
}

#[test]
fn a_path_is_solved_in_order_with_small_steps() {
    // A circle of the tool through a PUMA 560 configuration in the middle of its
    // joint ranges: each pose seeded by the previous solution, every step small.
    let robot = Robot::builtin("puma560").unwrap();
    let solver = Solver::builder(&robot)
        .backend(Backend::Cpu)
        .build()
        .unwrap();
    let q0 = [0.3, 0.8, -2.6, 0.4, 0.6, 0.2];
    let t0 = robot.fk(&q0).unwrap();
    let path: Vec<DAffine3> = (0..300)
        .map(|k| {
            let th = k as f64 / 300.0 * std::f64::consts::TAU;
            let mut t = t0;
            t.translation += DVec3::new(0.05 * (th.cos() - 1.0), 0.05 * th.sin(), 0.0);
            t
        })
        .collect();
    let out = solver.solve_trajectory(&path, Some(&q0), 0.5).unwrap();
    let steps: Vec<f64> = out.iter().map(|o| o.step.unwrap_or(f64::NAN)).collect();
    let bad: Vec<usize> = (0..out.len())
        .filter(|&k| out[k].status != Status::Converged)
        .collect();
    assert!(bad.is_empty(), "not converged: {bad:?} {:?}", out[bad[0]]);
    assert!(steps[0].is_nan());
    let worst = steps[1..].iter().fold(0.0f64, |a, &b| a.max(b));
    // The circle's step is 1.05 mm; at this configuration no joint moves 0.02 rad.
    assert!(worst < 0.02, "largest joint step {worst}");
    let first = &out[0].solutions[0].q;
    assert!(first.iter().zip(&q0).all(|(a, b)| (a - b).abs() < 1e-3));
    // A start of the wrong length makes the first pose invalid, naming the seed.
    let out = solver
        .solve_trajectory(&path[..2], Some(&q0[..3]), 0.5)
        .unwrap();
    assert!(matches!(&out[0].status, Status::Invalid(why) if why.contains("seed has 3 values")));
    assert!(solver.solve_trajectory(&path, Some(&q0), -1.0).is_err());
}

/// A two-link arm whose tip `tcp` is a fixed joint at `xyz 0.05 0.02 0.1`, `rpy 0.3
/// -0.2 1.1` from `link2`.
const TCP_URDF: &str = r#"<robot name="two">
  <link name="base"/><link name="link1"/><link name="link2"/><link name="tcp"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="link1"/><child link="link2"/>
    <origin xyz="0.4 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="fixed_tcp" type="fixed"><parent link="link2"/><child link="tcp"/>
    <origin xyz="0.05 0.02 0.1" rpy="0.3 -0.2 1.1"/></joint>
</robot>"#;

#[test]
fn a_tool_frame_is_the_urdf_s_fixed_joint_without_editing_the_file() {
    // The URDF's own fixed joint to `tcp` against `--tool link2=` the same origin
    // (URDF's rpy: Rz(yaw)·Ry(pitch)·Rx(roll)), by glam's rotation here.
    let to_tcp = Robot::from_urdf_str(TCP_URDF, Some("base"), Some("tcp"), "two.urdf").unwrap();
    let to_link2 = Robot::from_urdf_str(TCP_URDF, Some("base"), Some("link2"), "two.urdf").unwrap();
    let r =
        DQuat::from_rotation_z(1.1) * DQuat::from_rotation_y(-0.2) * DQuat::from_rotation_x(0.3);
    let tool = to_link2
        .with_tool("link2", &[0.05, 0.02, 0.1, r.w, r.x, r.y, r.z])
        .unwrap();
    for q in [[0.0, 0.0], [0.7, -1.2], [-2.5, 2.9]] {
        let (a, b) = (to_tcp.fk(&q).unwrap(), tool.fk(&q).unwrap());
        assert!(a.abs_diff_eq(b, 1e-12), "{q:?}: {a:?} against {b:?}");
    }
    // Solved with the tool, every converged answer reaches the target with it.
    let targets: Vec<DAffine3> = [[0.4, 0.9], [-1.0, 0.3]]
        .iter()
        .map(|q| tool.fk(q).unwrap())
        .collect();
    let solver = Solver::builder(&tool)
        .backend(Backend::Cpu)
        .pos_tol(1e-6)
        .build()
        .unwrap();
    for (t, o) in targets.iter().zip(solver.solve(&targets).unwrap()) {
        assert_eq!(o.status, Status::Converged, "{o:?}");
        let reached = tool.fk(&o.solutions[0].q).unwrap();
        assert!(reached.translation.distance(t.translation) < 1e-5);
    }
    // What is refused, by name.
    for (link, pose, says) in [
        ("link1", [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0], "last joint"),
        (
            "wrist",
            [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
            "no link of that name",
        ),
        ("link2", [0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0], "norm is 2"),
        (
            "link2",
            [f64::NAN, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
            "not finite",
        ),
        ("link2", [1e5, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0], "within 1e4"),
    ] {
        let e = to_link2.with_tool(link, &pose).unwrap_err().to_string();
        assert!(
            e.contains(&format!("tool {link}")) && e.contains(says),
            "{link}: {e}"
        );
    }
}
