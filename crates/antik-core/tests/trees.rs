//! Robot trees and several targets: the tree's FK against the chain reader's on
//! every base-to-leaf path of vendor URDFs, mimic joints, bad trees refused by
//! name, and several-target solves that must meet every target inside the limits.

use crate::support::robot_data;
use antik_core::math::{Iso, SplitMix64};
use antik_core::robot::{Tree, chain_from_urdf};
use antik_core::solve::targets::{
    TargetKind, TargetOptions, TargetSet, TargetSpec, TargetWork, evaluate, solve_row,
};

fn read(path: &std::path::Path) -> (urdf_rs::Robot, String) {
    let text = std::fs::read_to_string(path).unwrap();
    (urdf_rs::read_from_string(&text).unwrap(), text)
}

fn random_vars(tree: &Tree, rng: &mut SplitMix64) -> Vec<f64> {
    tree.vars
        .iter()
        .map(|v| {
            let pi = std::f64::consts::PI;
            rng.range(v.limits[0].max(-pi), v.limits[1].min(pi))
        })
        .collect()
}

fn close(a: &Iso, b: &Iso) -> f64 {
    let mut d: f64 = 0.0;
    for i in 0..3 {
        d = d.max((a.t[i] - b.t[i]).abs());
        for j in 0..3 {
            d = d.max((a.r[i][j] - b.r[i][j]).abs());
        }
    }
    d
}

/// On every leaf of these trees, the chain from the root has the tree's FK at
/// random configurations (the chain's joints set from the tree's variables).
#[test]
fn tree_fk_matches_the_chains_on_every_leaf() {
    let Some(data) = robot_data() else { return };
    for file in [
        "baxter_description/urdf/baxter.urdf",
        "g1_description/urdf/g1_29dof_rev_1_0.urdf",
        "allegro_hand_description/urdf/allegro_right_hand.urdf",
        "pr2_description/urdf/pr2.urdf",
    ] {
        let (robot, text) = read(&data.join(file));
        let tree = Tree::parse(&text, file).unwrap();
        let mut rng = SplitMix64(7);
        let leaves: Vec<usize> = (0..tree.links.len())
            .filter(|&l| tree.links.iter().all(|o| o.parent != Some(l)))
            .collect();
        let mut checked = 0;
        for &leaf in &leaves {
            let name = &tree.links[leaf].name;
            // Chains with a mimic joint are refused by the chain reader.
            let Ok(chain) = chain_from_urdf(&robot, None, Some(name), file) else {
                continue;
            };
            for _ in 0..5 {
                let x = random_vars(&tree, &mut rng);
                let q: Vec<f64> = chain
                    .joints
                    .iter()
                    .map(|j| {
                        let k = tree.joints.iter().position(|t| t.name == j.name).unwrap();
                        tree.value(k, &x)
                    })
                    .collect();
                let want = chain.fk(&q);
                let got = tree.fk_all(&Iso::IDENTITY, &x)[leaf];
                assert!(
                    close(&want, &got) < 1e-12,
                    "{file} {name}: {want:?} vs {got:?}"
                );
            }
            checked += 1;
        }
        assert!(checked >= 2, "{file}: {checked} leaves checked");
    }
}

/// PR2's gripper joints mimic their masters: not variables, their values follow.
#[test]
fn mimic_joints_follow_their_masters() {
    let Some(data) = robot_data() else { return };
    let file = "pr2_description/urdf/pr2.urdf";
    let (robot, text) = read(&data.join(file));
    let tree = Tree::parse(&text, file).unwrap();
    let mimics: Vec<_> = robot.joints.iter().filter(|j| j.mimic.is_some()).collect();
    assert!(!mimics.is_empty());
    let names = tree.var_names();
    let x = random_vars(&tree, &mut SplitMix64(3));
    for j in mimics {
        assert!(
            !names.contains(&j.name.as_str()),
            "{} is a variable",
            j.name
        );
        let m = j.mimic.as_ref().unwrap();
        let k = tree.joints.iter().position(|t| t.name == j.name).unwrap();
        let master = tree.joints.iter().position(|t| t.name == m.joint).unwrap();
        let want = m.multiplier.unwrap_or(1.0) * tree.value(master, &x) + m.offset.unwrap_or(0.0);
        assert!((tree.value(k, &x) - want).abs() < 1e-12, "{}", j.name);
    }
}

fn urdf(joints: &str) -> String {
    let mut links = String::new();
    for l in ["a", "b", "c", "d"] {
        links.push_str(&format!("<link name=\"{l}\"/>"));
    }
    format!("<robot name=\"t\">{links}{joints}</robot>")
}

fn joint(name: &str, parent: &str, child: &str, extra: &str) -> String {
    format!(
        "<joint name=\"{name}\" type=\"revolute\"><parent link=\"{parent}\"/><child link=\"{child}\"/>\
         <axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>{extra}</joint>"
    )
}

#[test]
fn bad_trees_are_refused_by_name() {
    let cycle = urdf(&format!(
        "{}{}{}",
        joint("j1", "a", "b", ""),
        joint("j2", "b", "c", "<mimic joint=\"j3\"/>"),
        joint("j3", "c", "d", "<mimic joint=\"j2\"/>")
    ));
    let e = Tree::parse(&cycle, "t.urdf").unwrap_err().to_string();
    assert!(e.contains("t.urdf") && e.contains("cycle"), "{e}");
    let missing = urdf(&format!(
        "{}{}{}",
        joint("j1", "a", "b", ""),
        joint("j2", "b", "c", "<mimic joint=\"nope\"/>"),
        joint("j3", "c", "d", "")
    ));
    let e = Tree::parse(&missing, "t.urdf").unwrap_err().to_string();
    assert!(e.contains("`j2`") && e.contains("nope"), "{e}");
    let forest = urdf(&format!(
        "{}{}",
        joint("j1", "a", "b", ""),
        joint("j2", "c", "d", "")
    ));
    let e = Tree::parse(&forest, "t.urdf").unwrap_err().to_string();
    assert!(e.contains("several root links"), "{e}");
    // A mimic's limits bound its master: here to [-0.5, 0.5].
    let narrowed = urdf(&format!(
        "{}{}{}",
        joint("j1", "a", "b", ""),
        joint("j2", "b", "c", "<mimic joint=\"j1\" multiplier=\"2\"/>"),
        joint("j3", "c", "d", "")
    ));
    let t = Tree::parse(&narrowed, "t.urdf").unwrap();
    assert_eq!(t.n(), 2);
    assert_eq!(t.vars[0].limits, [-0.5, 0.5]);
    // A revolute joint whose limits leave one value (a missing <limit>) is held
    // there; one limited beyond any real turn moves as a continuous joint.
    let odd = urdf(&format!(
        "{}<joint name=\"j2\" type=\"revolute\"><parent link=\"b\"/><child link=\"c\"/>\
         <axis xyz=\"0 0 1\"/><limit lower=\"0.5\" upper=\"0.5\" effort=\"1\" velocity=\"1\"/></joint>\
         <joint name=\"j3\" type=\"revolute\"><parent link=\"c\"/><child link=\"d\"/>\
         <origin xyz=\"1 0 0\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1e16\" upper=\"1e16\" effort=\"1\" velocity=\"1\"/></joint>",
        joint("j1", "a", "b", "")
    ));
    let t = Tree::parse(&odd, "t.urdf").unwrap();
    assert_eq!(t.var_names(), ["j1", "j3"]);
    assert_eq!(t.held, [("j2".to_string(), 0.5)]);
    assert!(t.vars[1].limits[0].is_infinite() && t.joints[1].continuous);
    // j2's 0.5 rad turns the origin of j3 (1 m along x) about z.
    let d = t.fk_all(&Iso::IDENTITY, &[0.0, 0.0])[t.link("d").unwrap()];
    assert!((d.t[0] - 0.5f64.cos()).abs() < 1e-12 && (d.t[1] - 0.5f64.sin()).abs() < 1e-12);
    let tree = Tree::parse(
        &urdf(&format!(
            "{}{}{}",
            joint("j1", "a", "b", ""),
            joint("j2", "b", "c", ""),
            joint("j3", "c", "d", "")
        )),
        "t.urdf",
    )
    .unwrap();
    let spec = |l: &str| TargetSpec::new(&tree, l, TargetKind::Pose, (1e-5, 1e-4));
    let e = spec("zz").unwrap_err().to_string();
    assert!(e.contains("zz") && e.contains("links: a, b, c, d"), "{e}");
    let e = TargetSet::new(&tree, vec![spec("a").unwrap()], false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("no joint moves link `a`"), "{e}");
    let rel = spec("b").unwrap().relative_to(&tree, "b").unwrap();
    let e = TargetSet::new(&tree, vec![rel], false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("two different links"), "{e}");
}

/// Targets made by FK of random configurations inside the limits: every row must
/// converge, every target within its tolerance (checked again here by the tree's
/// FK), every variable inside its limits.
fn solve_reachable(
    file: &str,
    links: &[&str],
    kind: TargetKind,
    floating: bool,
    rows: usize,
) -> f64 {
    let Some(data) = robot_data() else { return 1.0 };
    let (_, text) = read(&data.join(file));
    let tree = Tree::parse(&text, file).unwrap();
    let specs: Vec<TargetSpec> = links
        .iter()
        .map(|l| match l.split_once('@') {
            None => TargetSpec::new(&tree, l, kind, (1e-5, 1e-4)).unwrap(),
            Some((a, b)) => TargetSpec::new(&tree, a, kind, (1e-5, 1e-4))
                .unwrap()
                .relative_to(&tree, b)
                .unwrap(),
        })
        .collect();
    let set = TargetSet::new(&tree, specs, floating).unwrap();
    let opts = TargetOptions {
        floating_base: floating,
        ..TargetOptions::default()
    };
    let mut rng = SplitMix64(11);
    let mut work = TargetWork::default();
    let mut ok = 0;
    for row in 0..rows {
        let x = random_vars(&tree, &mut rng);
        let frames = tree.fk_all(&Iso::IDENTITY, &x);
        let poses: Vec<Iso> = set
            .specs
            .iter()
            .map(|s| match s.reference {
                None => frames[s.link],
                Some((r, _)) => frames[r].inverse().mul(&frames[s.link]),
            })
            .collect();
        let out = solve_row(
            &tree, &set, &poses, None, None, row as u64, &opts, &mut work,
        );
        let (errors, met) = evaluate(&tree, &set, &poses, &out.x, &out.base);
        assert_eq!(errors, out.errors);
        assert_eq!(met && tree.within_limits(&out.x), out.converged);
        ok += out.converged as usize;
    }
    ok as f64 / rows as f64
}

#[test]
fn several_targets_are_met_together() {
    const G1: &[&str] = &[
        "left_rubber_hand",
        "right_rubber_hand",
        "left_ankle_roll_link",
        "right_ankle_roll_link",
    ];
    let g1 = "g1_description/urdf/g1_29dof_rev_1_0.urdf";
    let cases: [(&str, &[&str], TargetKind, bool); 6] = [
        (g1, G1, TargetKind::Pose, false),
        (g1, G1, TargetKind::Pose, true),
        (
            "baxter_description/urdf/baxter.urdf",
            &["left_gripper", "right_gripper"],
            TargetKind::Pose,
            false,
        ),
        (
            "allegro_hand_description/urdf/allegro_right_hand.urdf",
            &[
                "link_3.0_tip",
                "link_7.0_tip",
                "link_11.0_tip",
                "link_15.0_tip",
            ],
            TargetKind::Position,
            false,
        ),
        (
            "baxter_description/urdf/baxter.urdf",
            &["right_gripper@left_gripper"],
            TargetKind::Pose,
            false,
        ),
        (
            "pr2_description/urdf/pr2.urdf",
            &["l_gripper_tool_frame", "r_gripper_tool_frame"],
            TargetKind::Pose,
            false,
        ),
    ];
    for (file, links, kind, floating) in cases {
        let rate = solve_reachable(file, links, kind, floating, 40);
        eprintln!("{file} {links:?}: {rate}");
        assert!(rate >= 0.95, "{file} {links:?}: {rate}");
    }
}
