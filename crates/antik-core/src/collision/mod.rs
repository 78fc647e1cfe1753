//! Collision-aware IK: a robot's collision spheres (cuRobo's robot-config schema:
//! spheres per link in the link's own frame, pairs of links to ignore, a
//! self-collision buffer per link), a world of primitives (cuRobo's world schema:
//! cuboids, spheres, capsules, cylinders, and half-spaces for a floor or a table),
//! and what a configuration's spheres are from it: the clearance (the smallest
//! distance between a sphere and a primitive, or two spheres of links that may
//! collide, minus their radii; buffers not included), whether it is collision-free
//! (world distances ≥ 0, self distances ≥ the two links' buffers), and the
//! penalty terms of the f64 polish with their gradients.

pub mod broad;
pub mod cover;
mod files;
pub mod fit;
pub mod fit_cache;
pub mod generate;
pub mod mesh;
pub mod shapes;
pub mod srdf;

pub use broad::Broad;
use broad::dist;
pub use files::adjacent_links;
pub use files::field_err;
pub use files::parse_spheres;
pub use files::{
    CUROBO_KEYS, MAX_OBSTACLES, MAX_SPHERES, Referenced, parse_spheres_in, parse_world,
};
pub use shapes::{Obstacle, Shape};

use crate::robot::Chain;
use std::cell::Cell;

/// A collision sphere on a link.
#[derive(Clone, Debug, PartialEq)]
pub struct Sphere {
    /// The chain's link it is on ([`Chain::links`]).
    pub link: usize,
    /// Its centre in the link's frame.
    pub center: [f64; 3],
    /// Its radius (> 0).
    pub radius: f64,
}

/// A robot's collision model and its world. Its `Debug` shows everything but
/// the pairs, which it shows as their number and a hash of them (a dense model
/// has hundreds of thousands).
#[derive(Clone, Default, PartialEq)]
pub struct Model {
    /// The spheres.
    pub spheres: Vec<Sphere>,
    /// The chain's link names (the index of [`Sphere::link`]).
    pub links: Vec<String>,
    /// The [`Chain::fingerprint`] of the chain it was made for: a model fits a
    /// robot of that geometry only, whatever its links are named.
    pub robot: u64,
    /// Per link, its self-collision buffer (metres, added to both spheres of a pair).
    pub buffers: Vec<f64>,
    /// Per link, whether no joint moves it (the base and what is rigid on it, and
    /// in a solve with held joints what only they move): its distances to the
    /// world are the same in every configuration, so they enter no penalty term
    /// (no joint changes them), but they are checked and count in the clearance
    /// like any other (a base inside an obstacle collides in every configuration).
    pub fixed: Vec<bool>,
    /// Pairs of spheres checked against each other (different links, not ignored).
    pub pairs: Vec<(u32, u32)>,
    /// The world: named primitives in the base frame.
    pub world: Vec<(String, Shape)>,
    /// The self pairs' broad phase, built by [`Model::with_ignored`].
    pub broad: Broad,
}

impl std::fmt::Debug for Model {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let bytes: Vec<u8> = self
            .pairs
            .iter()
            .flat_map(|&(i, j)| [i.to_le_bytes(), j.to_le_bytes()])
            .flatten()
            .collect();
        f.debug_struct("Model")
            .field("spheres", &self.spheres)
            .field("links", &self.links)
            .field("robot", &format_args!("{:016x}", self.robot))
            .field("buffers", &self.buffers)
            .field("fixed", &self.fixed)
            .field(
                "pairs",
                &format_args!(
                    "{} (fnv1a {:016x})",
                    self.pairs.len(),
                    crate::text::fnv1a(&bytes)
                ),
            )
            .field("world", &self.world)
            .field("broad", &self.broad)
            .finish()
    }
}

/// The closest pair of a configuration: what its clearance is measured between.
#[derive(Clone, Debug, PartialEq)]
pub struct Closest {
    /// The clearance (metres, signed): distance minus radii, buffers not included.
    pub clearance: f64,
    /// The two things: a link and an obstacle, or two links.
    pub between: (String, String),
}

/// One term of the polish's collision penalty: how far a sphere's distance is
/// below the margin, and the unit direction in which it grows.
#[derive(Clone, Copy, Debug)]
pub struct Term {
    /// `margin − distance` (> 0: active).
    pub depth: f64,
    /// The sphere.
    pub a: u32,
    /// For a self pair, the other sphere.
    pub b: Option<u32>,
    /// The direction of growing distance at sphere `a` (away from the other).
    pub normal: [f64; 3],
}

impl Model {
    /// The model of `spheres` on `chain`'s links: no buffers, no pairs checked yet
    /// ([`Model::with_ignored`]), no world.
    pub fn new(chain: &Chain, spheres: Vec<Sphere>) -> Model {
        Model {
            spheres,
            fixed: chain.links.iter().map(|l| l.joint == 0).collect(),
            links: chain.links.iter().map(|l| l.name.clone()).collect(),
            robot: chain.fingerprint(),
            buffers: vec![0.0; chain.links.len()],
            pairs: Vec::new(),
            world: Vec::new(),
            broad: Broad::default(),
        }
    }

    /// Whether the model was made for `chain` (its geometry, not only its link
    /// names): why not, in words, when it was not.
    pub fn fits(&self, chain: &Chain) -> std::result::Result<(), String> {
        if self.robot == chain.fingerprint() && self.links.len() == chain.links.len() {
            return Ok(());
        }
        let alike = self.links.iter().eq(chain.links.iter().map(|l| &l.name));
        Err(format!(
            "the collision model was made for another robot than {}{}",
            chain.name,
            if alike {
                " (its links are named alike; their geometry differs)"
            } else {
                ""
            }
        ))
    }

    /// Sets which sphere pairs are checked for self-collision: every pair of
    /// spheres on two different links except the link pairs in `ignore`.
    pub fn with_ignored(mut self, ignore: &[(usize, usize)]) -> Self {
        let n = self.links.len();
        let skipped = pair_table(n, ignore);
        let skip = |a: usize, b: usize| a == b || skipped[a * n + b];
        self.pairs.clear();
        for i in 0..self.spheres.len() {
            for j in i + 1..self.spheres.len() {
                if !skip(self.spheres[i].link, self.spheres[j].link) {
                    self.pairs.push((i as u32, j as u32));
                }
            }
        }
        self.broad = Broad::of(&self.spheres, &self.pairs, self.links.len());
        self
    }

    /// The model without the self pairs between the link pairs in `more` (an SRDF's
    /// disabled pairs), the others kept as they are.
    pub fn ignoring(mut self, more: &[(usize, usize)]) -> Self {
        let spheres = &self.spheres;
        let n = self.links.len();
        let skipped = pair_table(n, more);
        self.pairs.retain(|&(i, j)| {
            let (a, b) = (spheres[i as usize].link, spheres[j as usize].link);
            !skipped[a * n + b]
        });
        self.broad = Broad::of(&self.spheres, &self.pairs, self.links.len());
        self
    }

    /// The model for a solve whose free joints are `free` (0-based, in `chain`):
    /// only the self pairs whose distance one of them changes (links moved by the
    /// same joints are rigid together: checking them finds the same answer in every
    /// configuration), and a link no free joint moves counted with the base (not
    /// checked against the world, whose distance to it no joint changes).
    pub fn for_free_joints(&self, chain: &Chain, free: &[usize]) -> Model {
        let joint = |l: usize| chain.links.get(l).map_or(0, |l| l.joint);
        // Whether a free joint k (1-based k + 1) lies in (lo, hi].
        let moves = |lo: usize, hi: usize| free.iter().any(|&k| lo <= k && k < hi);
        let mut m = self.clone();
        for (l, fixed) in m.fixed.iter_mut().enumerate() {
            *fixed |= !moves(0, joint(l));
        }
        let spheres = &m.spheres;
        m.pairs.retain(|&(i, j)| {
            let (a, b) = (
                joint(spheres[i as usize].link),
                joint(spheres[j as usize].link),
            );
            moves(a.min(b), a.max(b))
        });
        m.broad = Broad::of(&m.spheres, &m.pairs, m.links.len());
        m
    }

    /// No self-collision checks.
    pub fn without_self_collision(mut self) -> Self {
        self.pairs.clear();
        self.broad = Broad::of(&self.spheres, &self.pairs, self.links.len());
        self
    }

    /// The spheres' centres (base frame) at the full joint vector `q` of `chain`.
    pub fn centers(&self, chain: &Chain, q: &[f64]) -> Vec<[f64; 3]> {
        let frames = chain.link_frames(q);
        self.spheres
            .iter()
            .map(|s| frames[s.link].point(s.center))
            .collect()
    }

    /// The distances behind every check: self pairs then world pairs, as (distance
    /// minus radii, with buffers for self pairs, sphere, other sphere or obstacle).
    /// A world pair whose distance is surely at least `cutoff` (by the obstacle's
    /// bounding ball) is skipped: `f64::INFINITY` visits every pair.
    /// (The cutoff may fall while the pairs are visited: [`Model::closest`] lowers
    /// it to the best distance so far.) With `moving`, the fixed links' world
    /// pairs are left out (no joint changes them).
    fn each(
        &self,
        c: &[[f64; 3]],
        cutoff: &Cell<f64>,
        moving: bool,
        mut f: impl FnMut(f64, f64, u32, Other),
    ) {
        let mut pair = |i: u32, j: u32| {
            let (a, b) = (&self.spheres[i as usize], &self.spheres[j as usize]);
            let d = dist(c[i as usize], c[j as usize]) - a.radius - b.radius;
            let buffered = d - self.buffers[a.link] - self.buffers[b.link];
            f(d, buffered, i, Other::Sphere(j));
        };
        let broad = &self.broad;
        if broad.built_for != (self.pairs.len(), self.spheres.len()) {
            for &(i, j) in &self.pairs {
                pair(i, j);
            }
            self.each_obstacle(c, cutoff, moving, &mut |d, i, k| {
                pair_world(&mut f, d, i, k)
            });
            return;
        }
        // The self pairs link pair by link pair: one whose links' balls are surely
        // at least `cutoff` apart (buffers included) is passed over, and within
        // one of every pair of two sets, a pair of clusters that is; then the world.
        for run in &broad.runs {
            let grow = (self.buffers[run.a] + self.buffers[run.b]).max(0.0);
            let apart = |ia: u32, ra: f64, ib: u32, rb: f64| {
                dist(c[ia as usize], c[ib as usize]) - ra - rb - grow >= cutoff.get()
            };
            if let (Some((ia, ra)), Some((ib, rb))) = (broad.anchors[run.a], broad.anchors[run.b])
                && apart(ia, ra, ib, rb)
            {
                continue;
            }
            let Some((xs, ys)) = &run.blocks else {
                for &(i, j) in &run.pairs {
                    pair(i, j);
                }
                continue;
            };
            for x in xs {
                for y in ys {
                    if apart(x.anchor, x.radius, y.anchor, y.radius) {
                        continue;
                    }
                    for &i in &x.members {
                        let (ci, ri) = (c[i as usize], self.spheres[i as usize].radius + grow);
                        for &j in &y.members {
                            // Surely at least `cutoff` apart, by squares (no root).
                            let reach = cutoff.get() + ri + self.spheres[j as usize].radius;
                            let cj = c[j as usize];
                            let d2 = (ci[0] - cj[0]).powi(2)
                                + (ci[1] - cj[1]).powi(2)
                                + (ci[2] - cj[2]).powi(2);
                            if reach > 0.0 && d2 > reach * reach * (1.0 + 1e-12) {
                                continue;
                            }
                            pair(i, j);
                        }
                    }
                }
            }
        }
        self.each_obstacle(c, cutoff, moving, &mut |d, i, k| {
            pair_world(&mut f, d, i, k)
        });
    }

    /// The world half of [`Model::each`]: `f(distance − radius, sphere, obstacle)`
    /// for each sphere (each moving one with `moving`) and obstacle not surely at
    /// least `cutoff` apart.
    fn each_obstacle(
        &self,
        c: &[[f64; 3]],
        cutoff: &Cell<f64>,
        moving: bool,
        f: &mut dyn FnMut(f64, u32, usize),
    ) {
        let broad = &self.broad;
        let built = broad.built_for.1 == self.spheres.len() && !broad.world.is_empty();
        for (k, (_, shape)) in self.world.iter().enumerate() {
            if !built {
                for (i, s) in self.spheres.iter().enumerate() {
                    if !(moving && self.fixed[s.link]) {
                        f(shape.distance(c[i]) - s.radius, i as u32, k);
                    }
                }
                continue;
            }
            // Exact signed distances: a cluster's spheres are at least its anchor's
            // distance less its radius away.
            let bound = shape.bound();
            let far = |anchor: u32, radius: f64| {
                let p = c[anchor as usize];
                // By the obstacle's ball first (no distance), then exactly.
                if let Some((o, r)) = bound {
                    let reach = cutoff.get() + r + radius;
                    let e2 = (p[0] - o[0]).powi(2) + (p[1] - o[1]).powi(2) + (p[2] - o[2]).powi(2);
                    if reach > 0.0 && e2 > reach * reach * (1.0 + 1e-12) {
                        return true;
                    }
                }
                shape.distance(p) - radius >= cutoff.get()
            };
            for (link, range) in &broad.world_links {
                match broad.anchors[*link] {
                    _ if moving && self.fixed[*link] => continue,
                    Some((a, r)) if far(a, r) => continue,
                    _ => {}
                }
                for (_, cl) in &broad.world[range.clone()] {
                    if far(cl.anchor, cl.radius) {
                        continue;
                    }
                    for &i in &cl.members {
                        let d = shape.distance(c[i as usize]) - self.spheres[i as usize].radius;
                        f(d, i, k);
                    }
                }
            }
        }
    }

    /// The closest pair of a fixed link's sphere and an obstacle at the centres `c`
    /// (a distance no joint changes: below 0, every configuration collides);
    /// `None` without a world or fixed spheres.
    pub fn fixed_closest(&self, c: &[[f64; 3]]) -> Option<Closest> {
        let mut best: Option<(f64, usize, usize)> = None;
        for (k, (_, shape)) in self.world.iter().enumerate() {
            for (i, s) in self.spheres.iter().enumerate() {
                if self.fixed[s.link] {
                    let d = shape.distance(c[i]) - s.radius;
                    if best.is_none_or(|b| d < b.0) {
                        best = Some((d, i, k));
                    }
                }
            }
        }
        best.map(|(d, i, k)| Closest {
            clearance: d,
            between: (
                self.links[self.spheres[i].link].clone(),
                self.world[k].0.clone(),
            ),
        })
    }

    /// The smallest distance (minus radii, no buffers) of a few of the pairs
    /// [`Model::each`] visits: one per link pair and per link and obstacle, from the
    /// broad phase's anchors (`f64::INFINITY` without it or without checks).
    fn some_distance(&self, c: &[[f64; 3]]) -> f64 {
        let broad = &self.broad;
        if broad.built_for != (self.pairs.len(), self.spheres.len()) {
            return f64::INFINITY;
        }
        let d = |i: u32, j: u32| {
            dist(c[i as usize], c[j as usize])
                - self.spheres[i as usize].radius
                - self.spheres[j as usize].radius
        };
        let mut best = f64::INFINITY;
        for run in &broad.runs {
            let pair = match &run.blocks {
                Some((xs, ys)) => xs
                    .first()
                    .zip(ys.first())
                    .map(|(x, y)| (x.anchor, y.anchor)),
                None => run.pairs.first().copied(),
            };
            if let Some((i, j)) = pair {
                best = best.min(d(i, j));
            }
        }
        for (_, shape) in &self.world {
            for (_, range) in &broad.world_links {
                if let Some((_, cl)) = broad.world.get(range.start) {
                    let a = cl.anchor as usize;
                    best = best.min(shape.distance(c[a]) - self.spheres[a].radius);
                }
            }
        }
        best
    }

    /// The clearance of the centres `c` and its closest pair; `None` without checks.
    pub fn closest(&self, c: &[[f64; 3]]) -> Option<Closest> {
        self.closest_and_free(c).0
    }

    /// [`Model::closest`] and [`Model::free`] of the centres `c` in one pass.
    pub fn closest_and_free(&self, c: &[[f64; 3]]) -> (Option<Closest>, bool) {
        let mut best: Option<(f64, u32, Other)> = None;
        let mut free = true;
        // Above the distance of some pair checked: the closest is below it. Pairs
        // passed over are at least the cutoff apart, buffers included: not below
        // the best, and free when the cutoff is not below 0.
        let ub = self.some_distance(c);
        let cutoff = Cell::new((ub + 1e-9 + ub.abs() * 1e-12).max(0.0));
        self.each(c, &cutoff, false, |d, buffered, i, o| {
            free &= buffered >= 0.0;
            if best.is_none_or(|b| d < b.0) {
                best = Some((d, i, o));
                cutoff.set(d.max(0.0));
            }
        });
        let closest = best.map(|(d, i, o)| Closest {
            clearance: d,
            between: (
                self.links[self.spheres[i as usize].link].clone(),
                match o {
                    Other::Obstacle(k) => self.world[k].0.clone(),
                    Other::Sphere(j) => self.links[self.spheres[j as usize].link].clone(),
                },
            ),
        });
        (closest, free)
    }

    /// Per sphere, whether it collides (with an obstacle, or a sphere of a link it
    /// may collide with) at the centres `c`.
    pub fn colliding(&self, c: &[[f64; 3]]) -> Vec<bool> {
        let mut hit = vec![false; self.spheres.len()];
        self.each(c, &Cell::new(0.0), false, |_, buffered, i, o| {
            if buffered < 0.0 {
                hit[i as usize] = true;
                if let Other::Sphere(j) = o {
                    hit[j as usize] = true;
                }
            }
        });
        hit
    }

    /// Whether the centres `c` are collision-free: every world distance ≥ 0 and every
    /// self distance ≥ the buffers.
    pub fn free(&self, c: &[[f64; 3]]) -> bool {
        let mut ok = true;
        self.each(c, &Cell::new(0.0), false, |_, buffered, _, _| {
            ok &= buffered >= 0.0
        });
        ok
    }

    /// The penalty terms of the centres `c`: every check whose (buffered) distance
    /// is below `margin`.
    pub fn terms(&self, c: &[[f64; 3]], margin: f64, out: &mut Vec<Term>) {
        out.clear();
        self.each(c, &Cell::new(margin), true, |_, buffered, i, o| {
            if buffered >= margin {
                return;
            }
            let ci = c[i as usize];
            let (b, normal) = match o {
                Other::Obstacle(k) => (None, self.world[k].1.gradient(ci)),
                Other::Sphere(j) => {
                    let cj = c[j as usize];
                    let v = [ci[0] - cj[0], ci[1] - cj[1], ci[2] - cj[2]];
                    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                    let normal = if n > 1e-12 {
                        v.map(|x| x / n)
                    } else {
                        [0.0, 0.0, 1.0]
                    };
                    (Some(j), normal)
                }
            };
            out.push(Term {
                depth: margin - buffered,
                a: i,
                b,
                normal,
            });
        });
    }
}

/// The `n × n` table of the link pairs in `pairs` (both ways round).
fn pair_table(n: usize, pairs: &[(usize, usize)]) -> Vec<bool> {
    let mut table = vec![false; n * n];
    for &(x, y) in pairs {
        if x < n && y < n {
            table[x * n + y] = true;
            table[y * n + x] = true;
        }
    }
    table
}

/// Hands a world distance to `each`'s visitor (no buffer: `d` twice).
#[inline]
fn pair_world(f: &mut impl FnMut(f64, f64, u32, Other), d: f64, i: u32, k: usize) {
    f(d, d, i, Other::Obstacle(k));
}

#[derive(Clone, Copy, Debug)]
enum Other {
    Obstacle(usize),
    Sphere(u32),
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::builtin;

    #[test]
    fn the_broad_phase_changes_no_check() {
        // Spheres along the PUMA's links (a dense model, self pairs on every link
        // pair), some buffers negative, and configurations from folded to open.
        let chain = builtin("puma560").unwrap();
        let mut m = generate::along_links(&chain, 0.03).unwrap();
        m.buffers = (0..chain.links.len())
            .map(|k| 0.01 * (k as f64 - 3.0))
            .collect();
        let mut m = m.with_ignored(&[]);
        assert!(m.broad.runs.len() > 1 && m.broad.runs.len() < m.pairs.len());
        assert!(m.broad.runs.iter().any(|r| r.blocks.is_some()));
        // A world of every kind of obstacle about the arm's reach.
        m.world = vec![
            (
                "box".into(),
                Shape::Cuboid {
                    half: [0.2, 0.1, 0.3],
                    pose: crate::math::Iso::trans(0.5, 0.1, 0.2),
                },
            ),
            (
                "ball".into(),
                Shape::Sphere {
                    center: [-0.3, 0.4, 0.5],
                    radius: 0.15,
                },
            ),
            (
                "rod".into(),
                Shape::Capsule {
                    a: [0.0, -0.5, 0.0],
                    b: [0.2, -0.4, 0.8],
                    radius: 0.05,
                },
            ),
            (
                "post".into(),
                Shape::Cylinder {
                    radius: 0.1,
                    half_height: 0.4,
                    pose: crate::math::Iso::trans(-0.4, -0.3, 0.0),
                },
            ),
            (
                "floor".into(),
                Shape::HalfSpace {
                    normal: [0.0, 0.0, 1.0],
                    point: [0.0, 0.0, -0.3],
                },
            ),
        ];
        assert!(!m.broad.world.is_empty());
        let mut plain = m.clone();
        plain.broad = Broad::default();
        let mut x = 0x2545_f491_4f6c_dd1du64;
        let mut skipped = 0;
        for _ in 0..400 {
            let q: Vec<f64> = chain
                .joints
                .iter()
                .map(|j| {
                    x ^= x << 13;
                    x ^= x >> 7;
                    x ^= x << 17;
                    let u = (x >> 11) as f64 / (1u64 << 53) as f64;
                    j.limits[0] + u * (j.limits[1] - j.limits[0])
                })
                .collect();
            let c = m.centers(&chain, &q);
            assert_eq!(m.free(&c), plain.free(&c));
            assert_eq!(m.colliding(&c), plain.colliding(&c));
            assert_eq!(m.closest(&c), plain.closest(&c));
            assert_eq!(m.closest_and_free(&c), (plain.closest(&c), plain.free(&c)));
            for margin in [0.0, 0.02, 0.2] {
                let (mut a, mut b) = (Vec::new(), Vec::new());
                m.terms(&c, margin, &mut a);
                plain.terms(&c, margin, &mut b);
                // The same terms, bit for bit, in the broad phase's order.
                let key = |t: &Term| (t.a, t.b, t.depth.to_bits(), t.normal.map(f64::to_bits));
                let sorted = |v: &[Term]| {
                    let mut k: Vec<_> = v.iter().map(key).collect();
                    k.sort_unstable();
                    k
                };
                assert_eq!(sorted(&a), sorted(&b));
            }
            // How many pairs the broad phase passed over at cutoff 0.
            let mut seen = 0;
            m.each(&c, &Cell::new(0.0), false, |_, _, _, o| {
                seen += matches!(o, Other::Sphere(_)) as usize
            });
            skipped += m.pairs.len() - seen;
        }
        assert!(skipped > 0, "the broad phase never passed a run over");
    }

    #[test]
    fn pairs_no_free_joint_moves_apart_are_not_checked() {
        // Every pair of the PUMA's spheres along its links; joints 2 and 5 held.
        let chain = builtin("puma560").unwrap();
        let m = generate::along_links(&chain, 0.03)
            .unwrap()
            .with_ignored(&[]);
        let free = [0usize, 2, 3, 5];
        let pruned = m.for_free_joints(&chain, &free);
        assert!(pruned.pairs.len() < m.pairs.len() && !pruned.pairs.is_empty());
        let mut rng = crate::math::SplitMix64(0x9e37_79b9_7f4a_7c15);
        let mut q = || -> Vec<f64> {
            chain
                .joints
                .iter()
                .enumerate()
                // Held joints at one value, the free ones anywhere.
                .map(|(k, j)| {
                    let u = rng.f64();
                    if free.contains(&k) {
                        j.limits[0] + u * (j.limits[1] - j.limits[0])
                    } else {
                        0.3
                    }
                })
                .collect()
        };
        let d = |c: &[[f64; 3]], (i, j): (u32, u32)| dist(c[i as usize], c[j as usize]);
        let (a, b) = (m.centers(&chain, &q()), m.centers(&chain, &q()));
        // A dropped pair is rigid: the same distance at two configurations; a kept
        // one is not, for some pair of configurations.
        for &p in &m.pairs {
            let kept = pruned.pairs.contains(&p);
            let same = (d(&a, p) - d(&b, p)).abs() < 1e-12;
            assert!(kept || same, "{p:?} dropped but moves");
        }
        let moved = pruned
            .pairs
            .iter()
            .filter(|&&p| (d(&a, p) - d(&b, p)).abs() > 1e-9)
            .count();
        assert!(
            moved > pruned.pairs.len() / 2,
            "{moved} of {}",
            pruned.pairs.len()
        );
        // The base and link1 (joint 1 free) move against the world as before; with
        // joint 1 held too, link1 counts with the base.
        let held = m.for_free_joints(&chain, &[2, 3, 5]);
        let l1 = chain.link("link1").unwrap();
        assert!(!pruned.fixed[l1] && held.fixed[l1]);
    }

    #[test]
    fn clearance_of_a_sphere_on_a_link_by_hand() {
        // The PUMA 560 at zero: one sphere at link 6's origin, a box beside it.
        let chain = builtin("puma560").unwrap();
        let q = [0.0; 6];
        let l6 = chain.link("link6").unwrap();
        let mut m = Model {
            spheres: vec![Sphere {
                link: l6,
                center: [0.0; 3],
                radius: 0.05,
            }],
            links: chain.links.iter().map(|l| l.name.clone()).collect(),
            robot: chain.fingerprint(),
            buffers: vec![0.0; chain.links.len()],
            fixed: chain.links.iter().map(|l| l.joint == 0).collect(),
            pairs: Vec::new(),
            world: Vec::new(),
            broad: Broad::default(),
        };
        let c = m.centers(&chain, &q);
        // Link 6's frame is the FK frame without the tool (the PUMA has none).
        let t = chain.fk(&q);
        assert!(
            (0..3).all(|i| (c[0][i] - t.t[i]).abs() < 1e-12),
            "{c:?} {:?}",
            t.t
        );
        m.world.push((
            "wall".into(),
            Shape::HalfSpace {
                normal: [1.0, 0.0, 0.0],
                point: [t.t[0] + 0.3, 0.0, 0.0],
            },
        ));
        // The half-space is the side x > wall: normal pointing −x out of it.
        m.world[0].1 = Shape::HalfSpace {
            normal: [-1.0, 0.0, 0.0],
            point: [t.t[0] + 0.3, 0.0, 0.0],
        };
        let cl = m.closest(&c).unwrap();
        assert!((cl.clearance - 0.25).abs() < 1e-12, "{cl:?}");
        assert_eq!(cl.between, ("link6".to_string(), "wall".to_string()));
        assert!(m.free(&c));
        let mut terms = Vec::new();
        m.terms(&c, 0.3, &mut terms);
        assert_eq!(terms.len(), 1);
        assert!((terms[0].depth - 0.05).abs() < 1e-12);
    }
}
