//! Collision-aware IK on vendor robots (example-robot-data: Panda, UR5, xArm7, Kinova
//! Jaco 2, each with its SRDF) in a world of a floor and eight boxes, on targets
//! whose sampled joints clear the meshes by 2 cm, judged by exact mesh distance
//! (parry3d-f64 on the URDF's own meshes and primitives), not by antik's spheres:
//! every answer antik calls collision-free must be so by the judge, and ≥ 99.5 %
//! of the targets must be solved within the tolerances, inside the limits and
//! collision-free.
//!
//! `ANTIK_SCENE_TARGETS` (default 100) sets the targets a robot; the figures in
//! `docs/BENCHMARKS.md` are from 1000 (`--nocapture` prints the table rows).

use crate::meshes::{ARMS, robot_data};
use crate::support::Rng;
use antik::{Backend, Collision, Robot, Solver, Starts, Status};
use antik_core::collision::mesh;
use antik_core::math::Iso;
use antik_core::robot::chain::GeometryShape;
use glam::DAffine3;
use parry3d_f64::math::{Matrix, Pose, Rotation, Vector};
use parry3d_f64::shape::{SharedShape, TriMeshFlags};
use std::path::Path;

/// Each arm's SRDF (MoveIt's, in the package).
const SRDFS: [(&str, &str); 4] = [
    (
        "panda_description/urdf/panda.urdf",
        "panda_description/srdf/panda.srdf",
    ),
    (
        "ur_description/urdf/ur5_robot.urdf",
        "ur_description/srdf/ur5.srdf",
    ),
    (
        "xarm_description/urdf/xarm7.urdf",
        "xarm_description/srdf/xarm7.srdf",
    ),
    (
        "kinova_description/robots/kinova.urdf",
        "kinova_description/srdf/kinova.srdf",
    ),
];

fn pose_of(iso: &Iso) -> Pose {
    let r = &iso.r;
    let m = Matrix::from_cols(
        Vector::new(r[0][0], r[1][0], r[2][0]),
        Vector::new(r[0][1], r[1][1], r[2][1]),
        Vector::new(r[0][2], r[1][2], r[2][2]),
    );
    Pose::from_parts(
        Vector::new(iso.t[0], iso.t[1], iso.t[2]),
        Rotation::from_mat3(&m),
    )
}

/// A piece of a link's geometry: the link, its shape, its pose in the link's frame,
/// and its bounding ball there (centre, radius).
struct Body {
    link: usize,
    shape: SharedShape,
    at: Pose,
    ball: (Vector, f64),
}

/// A robot among obstacles, as the judge sees it.
struct Scene {
    robot: Robot,
    bodies: Vec<Body>,
    /// The pairs of bodies judged against each other: links neither adjacent nor
    /// disabled by the SRDF, not both fixed.
    pairs: Vec<(usize, usize)>,
    world: Vec<(SharedShape, Pose)>,
    /// The same world in antik's schema.
    yaml: String,
    srdf: Vec<(String, String)>,
}

/// The geometry of `robot`'s links, its meshes read from their files.
fn bodies(robot: &Robot) -> Vec<Body> {
    let opts = Collision::geometry_options(robot);
    let mut out = Vec::new();
    for (link, l) in robot.chain().links.iter().enumerate() {
        for g in &l.geometry {
            let origin = Iso::from_xyz_rpy(g.origin.0, g.origin.1);
            let (shape, at) = match &g.shape {
                GeometryShape::Mesh { filename, scale } => {
                    let (m, _) = mesh::read(&opts.paths.resolve(filename).unwrap()).unwrap();
                    let m = m.placed(*scale, &origin);
                    let v = m
                        .vertices
                        .iter()
                        .map(|p| Vector::new(p[0], p[1], p[2]))
                        .collect();
                    let shape =
                        SharedShape::trimesh_with_flags(v, m.triangles, TriMeshFlags::empty())
                            .unwrap();
                    (shape, Pose::IDENTITY)
                }
                GeometryShape::Box { size } => (
                    SharedShape::cuboid(size[0] / 2.0, size[1] / 2.0, size[2] / 2.0),
                    pose_of(&origin),
                ),
                GeometryShape::Sphere { radius } => (SharedShape::ball(*radius), pose_of(&origin)),
                GeometryShape::Capsule { radius, length } => (
                    SharedShape::capsule_z(length / 2.0, *radius),
                    pose_of(&origin),
                ),
                // parry's cylinders are along y, URDF's along z.
                GeometryShape::Cylinder { radius, length } => (
                    SharedShape::cylinder(length / 2.0, *radius),
                    pose_of(&origin)
                        * Pose::from_rotation(Rotation::from_rotation_x(
                            std::f64::consts::FRAC_PI_2,
                        )),
                ),
            };
            let b = shape.compute_bounding_sphere(&at);
            out.push(Body {
                link,
                shape,
                at,
                ball: (b.center, b.radius),
            });
        }
    }
    out
}

impl Scene {
    /// The arm `urdf` with tip `tip` (under `root`), its SRDF, and a world of a
    /// floor and eight boxes drawn from `seed` about its reach.
    fn new(root: &Path, urdf: &str, tip: &str, seed: u64) -> Scene {
        let robot = Robot::from_urdf_with(root.join(urdf), None, Some(tip)).unwrap();
        let srdf = root.join(SRDFS.iter().find(|(u, _)| *u == urdf).expect("an SRDF").1);
        let srdf = Collision::srdf_pairs(&robot, &srdf).unwrap();
        let chain = robot.chain();
        let bodies = bodies(&robot);
        let moving: Vec<bool> = chain.links.iter().map(|l| l.joint != 0).collect();
        let name = |l: usize| chain.links[l].name.as_str();
        let adjacent = antik_core::collision::adjacent_links(chain);
        let mut pairs = Vec::new();
        for (i, a) in bodies.iter().enumerate() {
            for (j, b) in bodies.iter().enumerate().skip(i + 1) {
                let (la, lb) = (a.link, b.link);
                let off = la == lb
                    || !(moving[la] || moving[lb])
                    || adjacent.contains(&(la.min(lb), la.max(lb)))
                    || srdf.iter().any(|(x, y)| {
                        (x == name(la) && y == name(lb)) || (x == name(lb) && y == name(la))
                    });
                if !off {
                    pairs.push((i, j));
                }
            }
        }
        let mut s = Scene {
            robot,
            bodies,
            pairs,
            world: Vec::new(),
            yaml: String::new(),
            srdf,
        };
        s.place_world(seed);
        s
    }

    /// The floor (3 cm below the lowest geometry at zero, the base's included: the
    /// spheres fitted to it reach up to 1 cm beyond it) and eight boxes, 3–10 cm
    /// half-sides, turned about z, 30–85 % of the reach out.
    fn place_world(&mut self, seed: u64) {
        let mut rng = Rng(seed);
        let n = self.robot.dof();
        let frames = self.robot.chain().link_frames(&vec![0.0; n]);
        let lowest = self
            .bodies
            .iter()
            .map(|b| {
                b.shape
                    .compute_aabb(&(pose_of(&frames[b.link]) * b.at))
                    .mins
                    .z
            })
            .fold(f64::INFINITY, f64::min);
        let floor = (lowest - 0.03).min(0.0);
        let limits = self.robot.limits();
        let reach = (0..300)
            .map(|_| {
                let q: Vec<f64> = limits.iter().map(|l| rng.range(l[0], l[1])).collect();
                self.robot.fk(&q).unwrap().translation.length()
            })
            .fold(0.0, f64::max);
        let mut yaml = format!(
            "halfspace:\n  floor: {{normal: [0, 0, 1], point: [0, 0, {floor}]}}\ncuboid:\n"
        );
        self.world.push((
            SharedShape::halfspace(Vector::Z),
            Pose::from_translation(Vector::new(0.0, 0.0, floor)),
        ));
        for k in 0..8 {
            let half = [0; 3].map(|_| rng.range(0.03, 0.10));
            let (r, a) = (
                rng.range(0.3, 0.85) * reach,
                rng.range(0.0, std::f64::consts::TAU),
            );
            let z = floor + half[2] + rng.range(0.0, 0.8 * reach);
            let yaw = rng.range(0.0, std::f64::consts::PI);
            let t = [r * a.cos(), r * a.sin(), z];
            let (w, qz) = ((yaw / 2.0).cos(), (yaw / 2.0).sin());
            yaml += &format!(
                "  b{k}: {{dims: [{}, {}, {}], pose: [{}, {}, {}, {w}, 0, 0, {qz}]}}\n",
                2.0 * half[0],
                2.0 * half[1],
                2.0 * half[2],
                t[0],
                t[1],
                t[2]
            );
            self.world.push((
                SharedShape::cuboid(half[0], half[1], half[2]),
                Pose::from_parts(
                    Vector::new(t[0], t[1], t[2]),
                    Rotation::from_rotation_z(yaw),
                ),
            ));
        }
        self.yaml = yaml;
    }

    /// Whether every judged distance at the joints `q` is more than `gap`: every
    /// body's (the fixed ones' too) from the world, and the judged pairs'.
    fn clear(&self, q: &[f64], gap: f64) -> bool {
        let frames = self.robot.chain().link_frames(q);
        let at: Vec<Pose> = self
            .bodies
            .iter()
            .map(|b| pose_of(&frames[b.link]) * b.at)
            .collect();
        let far = |i: usize, p: Vector, r: f64| {
            let (c, rb) = self.bodies[i].ball;
            (at[i] * c - p).length() - rb - r > gap
        };
        let apart = |p1: &Pose, s1: &SharedShape, p2: &Pose, s2: &SharedShape| {
            parry3d_f64::query::distance(p1, s1.as_ref(), p2, s2.as_ref())
                .unwrap()
                .distance
                > gap
        };
        // Every body against the world, the fixed ones too (antik's rule: their
        // distance no joint changes, but a base in an obstacle collides).
        for (i, b) in self.bodies.iter().enumerate() {
            for (shape, p) in &self.world {
                let ball = shape.compute_bounding_sphere(p);
                let bounded = ball.radius.is_finite() && far(i, ball.center, ball.radius);
                if !bounded && !apart(&at[i], &b.shape, p, shape) {
                    return false;
                }
            }
        }
        self.pairs.iter().all(|&(i, j)| {
            let (c, r) = self.bodies[j].ball;
            far(i, at[j] * c, r)
                || apart(&at[i], &self.bodies[i].shape, &at[j], &self.bodies[j].shape)
        })
    }

    /// `n` targets of configurations clear of everything by `gap`, with them.
    fn targets(&self, n: usize, gap: f64, seed: u64) -> (Vec<Vec<f64>>, Vec<DAffine3>) {
        let mut rng = Rng(seed);
        let limits = self.robot.limits();
        let mut qs = Vec::new();
        let mut tries = 0;
        while qs.len() < n {
            tries += 1;
            assert!(tries < 10_000 * n.max(1), "too few clear configurations");
            let q: Vec<f64> = limits.iter().map(|l| rng.range(l[0], l[1])).collect();
            if self.clear(&q, gap) {
                qs.push(q);
            }
        }
        let targets = qs.iter().map(|q| self.robot.fk(q).unwrap()).collect();
        (qs, targets)
    }

    /// antik's collision model of the scene: spheres fitted to the meshes, the
    /// SRDF's pairs not checked.
    fn collision(&self) -> Collision {
        let mut opts = Collision::geometry_options(&self.robot);
        opts.ignore = Some(self.srdf.clone());
        Collision::from_geometry(&self.robot, &opts, Some((&self.yaml, "scene.yml")))
            .unwrap()
            .0
    }
}

/// What the judge says of a batch of answers.
#[derive(Debug, Default)]
struct Verdict {
    /// Solved within the tolerances, inside the limits, free by exact distance.
    solved: usize,
    /// Called converged (collision-free) by antik but colliding by exact distance.
    false_claims: usize,
    /// Called converged but off the target or outside the limits.
    wrong: usize,
}

fn judge(scene: &Scene, targets: &[DAffine3], outcomes: &[antik::Outcome]) -> Verdict {
    let mut v = Verdict::default();
    for (t, o) in targets.iter().zip(outcomes) {
        if o.status != Status::Converged {
            continue;
        }
        let q = &o.solutions[0].q;
        let f = scene.robot.fk(q).unwrap();
        let pos = (f.translation - t.translation).length();
        let r = f.matrix3.transpose() * t.matrix3;
        let angle = ((r.x_axis.x + r.y_axis.y + r.z_axis.z - 1.0) / 2.0)
            .clamp(-1.0, 1.0)
            .acos();
        let met = pos <= 1e-5 * (1.0 + 1e-6) && angle <= 1e-4 * (1.0 + 1e-6) + 1e-12;
        let free = scene.clear(q, 0.0);
        if !free {
            v.false_claims += 1;
        }
        if !met || !scene.robot.within_limits(q) {
            v.wrong += 1;
        }
        v.solved += (free && met && scene.robot.within_limits(q)) as usize;
    }
    v
}

fn targets_per_robot() -> usize {
    std::env::var("ANTIK_SCENE_TARGETS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(100)
}

/// Each arm's scene and its targets, made once for the tests below.
fn scenes(root: &Path) -> &'static [(Scene, Vec<DAffine3>)] {
    static SCENES: std::sync::OnceLock<Vec<(Scene, Vec<DAffine3>)>> = std::sync::OnceLock::new();
    SCENES.get_or_init(|| {
        let n = targets_per_robot();
        ARMS.iter()
            .enumerate()
            .map(|(k, (urdf, tip))| {
                let scene = Scene::new(root, urdf, tip, 11 + k as u64);
                let (_, targets) = scene.targets(n, 0.02, 100 + k as u64);
                (scene, targets)
            })
            .collect()
    })
}

#[test]
fn vendor_arms_among_boxes_are_solved_collision_free_by_exact_mesh_distance() {
    let Some(root) = robot_data() else { return };
    for ((urdf, _), (scene, targets)) in ARMS.iter().zip(scenes(&root)) {
        let n = targets.len();
        let c = scene.collision();
        let solver = |c: Option<&Collision>| {
            let mut b = Solver::builder(&scene.robot).backend(Backend::Cpu);
            if let Some(c) = c {
                b = b.collision(c);
            }
            b.build().unwrap()
        };
        let aware = solver(Some(&c)).solve(targets).unwrap();
        let plain = solver(None).solve(targets).unwrap();
        let plain_colliding = plain
            .iter()
            .filter(|o| o.status == Status::Converged && !scene.clear(&o.solutions[0].q, 0.0))
            .count();
        let v = judge(scene, targets, &aware);
        let (spheres, _, _) = c.counts();
        eprintln!(
            "| {urdf} | {spheres} | {n} | {:.2} % | {} | {} | {:.2} % |",
            100.0 * v.solved as f64 / n as f64,
            v.false_claims,
            v.wrong,
            100.0 * plain_colliding as f64 / n as f64,
        );
        assert_eq!(v.false_claims, 0, "{urdf}: {v:?}");
        assert_eq!(v.wrong, 0, "{urdf}: {v:?}");
        assert!(
            v.solved as f64 >= 0.995 * n as f64,
            "{urdf}: {} of {n} solved ({v:?})",
            v.solved
        );
    }
}

/// Colony against random multistart on the targets whose plain answer collides
/// (by the judge), by colony iterations (deterministic, unlike a time budget):
/// printed, not asserted beyond both being judged right (the docs report it).
#[test]
fn colony_and_random_multistart_on_the_hard_targets() {
    let Some(root) = robot_data() else { return };
    for ((urdf, _), (scene, targets)) in ARMS.iter().zip(scenes(&root)) {
        let plain = Solver::builder(&scene.robot)
            .backend(Backend::Cpu)
            .build()
            .unwrap()
            .solve(targets)
            .unwrap();
        let hard: Vec<DAffine3> = targets
            .iter()
            .zip(&plain)
            .filter(|(_, o)| o.status != Status::Converged || !scene.clear(&o.solutions[0].q, 0.0))
            .map(|(t, _)| *t)
            .collect();
        let c = scene.collision();
        let mut row = format!("| {urdf} | {} |", hard.len());
        for iters in [1, 2, 4] {
            for starts in [Starts::Colony, Starts::Random] {
                let s = Solver::builder(&scene.robot)
                    .backend(Backend::Cpu)
                    .collision(&c)
                    .starts(starts)
                    .max_iter(iters)
                    .build()
                    .unwrap();
                let o = s.solve(&hard).unwrap();
                let v = judge(scene, &hard, &o);
                assert_eq!((v.false_claims, v.wrong), (0, 0), "{urdf}: {v:?}");
                row += &format!(
                    " {:.2} % |",
                    100.0 * v.solved as f64 / hard.len().max(1) as f64
                );
            }
        }
        eprintln!("{row}");
    }
}

/// Whether the joints between `a` and `b` (linearly, every 0.02 rad of the largest
/// change, both ends included) are clear of everything by the judge.
fn step_clear(scene: &Scene, a: &[f64], b: &[f64]) -> bool {
    let big = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((y - x).abs()));
    let n = (big / 0.02).ceil().max(1.0) as usize;
    (0..=n).all(|k| {
        let s = k as f64 / n as f64;
        let x: Vec<f64> = a.iter().zip(b).map(|(u, v)| u + (v - u) * s).collect();
        scene.clear(&x, 0.0)
    })
}

/// Per path the (jumps, steps that collide by the judge) of joint answers, a jump
/// being a step above 0.5 rad or after a waypoint without one.
fn path_verdict(scene: &Scene, qs: &[Option<Vec<f64>>]) -> (usize, usize) {
    let (mut jumps, mut colliding) = (0, 0);
    for w in qs.windows(2) {
        match (&w[0], &w[1]) {
            (Some(a), Some(b)) => {
                let big = a
                    .iter()
                    .zip(b)
                    .fold(0.0f64, |m, (x, y)| m.max((y - x).abs()));
                if big > 0.5 {
                    jumps += 1;
                } else if !step_clear(scene, a, b) {
                    colliding += 1;
                }
            }
            _ => jumps += 1,
        }
    }
    (jumps, colliding)
}

/// Cartesian paths through the scene, planned whole with edge checks, judged by
/// exact mesh distance at every waypoint and every 0.02 rad between: the plan's
/// waypoints and steps are clear, it never jumps more than greedy (`solve_trajectory`
/// with the same collision model), and on some paths greedy jumps or passes
/// through an obstacle where the plan does neither. Each path is a screw motion
/// (up to 0.25 m and 1.2 rad) from a configuration clear by 2 cm.
#[test]
fn cartesian_paths_among_boxes_are_planned_clear_by_exact_mesh_distance() {
    let Some(root) = robot_data() else { return };
    let (scene, _) = &scenes(&root)[1];
    let c = scene.collision();
    let solver = Solver::builder(&scene.robot)
        .backend(Backend::Cpu)
        .collision(&c)
        .solutions(8)
        .build()
        .unwrap();
    let opts = antik::PathOptions {
        edge_check: Some(0.02),
        ..antik::PathOptions::default()
    };
    let (starts, _) = scene.targets(PATHS, 0.02, 77);
    let mut rng = Rng(78);
    let (mut better, mut greedy_bad) = (0, 0);
    for a in &starts {
        let t0 = scene.robot.fk(a).unwrap();
        let mut unit =
            || glam::DVec3::new(rng.f64() - 0.5, rng.f64() - 0.5, rng.f64() - 0.5).normalize();
        let (v, axis) = (unit() * 0.25, unit());
        let angle = 1.2 * (2.0 * rng.f64() - 1.0);
        let poses: Vec<DAffine3> = (0..30)
            .map(|k| {
                let s = k as f64 / 29.0;
                t0 * DAffine3::from_translation(v * s) * DAffine3::from_axis_angle(axis, angle * s)
            })
            .collect();
        let plan = solver.plan_path(&poses, &opts).unwrap();
        for q in plan.q.iter().flatten() {
            assert!(scene.clear(q, 0.0), "a planned waypoint collides");
        }
        let (pj, pc) = path_verdict(scene, &plan.q);
        assert_eq!(pc, 0, "a planned step collides");
        let greedy: Vec<Option<Vec<f64>>> = solver
            .solve_trajectory(&poses, None, 0.5)
            .unwrap()
            .into_iter()
            .map(|o| match o.status {
                Status::Converged | Status::BranchChange => Some(o.solutions[0].q.clone()),
                _ => None,
            })
            .collect();
        let (gj, gc) = path_verdict(scene, &greedy);
        assert!(pj <= gj, "the plan jumps more ({pj}) than greedy ({gj})");
        greedy_bad += usize::from(gj + gc > pj);
        better += usize::from(gj + gc > 0 && pj == 0);
    }
    eprintln!(
        "ur5 among boxes: {PATHS} paths; greedy jumps or collides between waypoints more \
         than the plan on {greedy_bad}, the plan is continuous and clear where greedy is \
         not on {better}"
    );
    assert!(better >= 1, "no path where the plan beats greedy");
}

/// Screw paths of the scene test above.
const PATHS: usize = 8;
