//! Collision-aware IK: a robot's collision spheres (cuRobo's robot-config schema:
//! spheres per link in the link's own frame, pairs of links to ignore, a
//! self-collision buffer per link), a world of primitives (cuRobo's world schema:
//! cuboids, spheres, capsules, cylinders, and half-spaces for a floor or a table),
//! and what a configuration's spheres are from it: the clearance (the smallest
//! distance between a sphere and a primitive, or two spheres of links that may
//! collide, minus their radii; buffers not included), whether it is collision-free
//! (world distances ≥ 0, self distances ≥ the two links' buffers), and the
//! penalty terms of the f64 polish with their gradients.

pub mod cover;
mod files;
pub mod fit;
pub mod fit_cache;
pub mod generate;
pub mod mesh;
pub mod shapes;
pub mod srdf;

pub use files::adjacent_links;
pub use files::field_err;
pub use files::parse_spheres;
pub use files::{
    CUROBO_KEYS, MAX_OBSTACLES, MAX_SPHERES, Referenced, parse_spheres_in, parse_world,
};
pub use shapes::Shape;

use crate::robot::Chain;
use std::cell::Cell;

/// The time spent in collision terms (sphere centres, distances, penalty terms and
/// their Jacobian rows), summed over threads, while profiling is on (`antik bench
/// --solve` with a collision model); off, a timer costs one relaxed load.
pub mod profile {
    use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
    use std::time::{Duration, Instant};

    static ON: AtomicBool = AtomicBool::new(false);
    static NANOS: AtomicU64 = AtomicU64::new(0);

    /// Turns profiling on or off and zeroes the sum.
    pub fn enable(on: bool) {
        ON.store(on, Ordering::Relaxed);
        NANOS.store(0, Ordering::Relaxed);
    }

    /// The sum so far, zeroed.
    pub fn take() -> Duration {
        Duration::from_nanos(NANOS.swap(0, Ordering::Relaxed))
    }

    /// Adds the time until it is dropped (nothing while profiling is off).
    pub struct Timer(Option<Instant>);

    impl Drop for Timer {
        fn drop(&mut self) {
            if let Some(t0) = self.0 {
                NANOS.fetch_add(t0.elapsed().as_nanos() as u64, Ordering::Relaxed);
            }
        }
    }

    /// Starts timing a stretch of collision work (a no-op while profiling is off).
    #[inline]
    pub fn timer() -> Timer {
        Timer(ON.load(Ordering::Relaxed).then(Instant::now))
    }
}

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

/// A robot's collision model and its world.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Model {
    /// The spheres.
    pub spheres: Vec<Sphere>,
    /// The chain's link names (the index of [`Sphere::link`]).
    pub links: Vec<String>,
    /// Per link, its self-collision buffer (metres, added to both spheres of a pair).
    pub buffers: Vec<f64>,
    /// Per link, whether no joint moves it (the base and what is rigid on it): its
    /// spheres are not checked against the world, since their distances do not
    /// depend on the joints (a robot mounted on a table would otherwise collide in
    /// every configuration); they are checked against the moving links.
    pub fixed: Vec<bool>,
    /// Pairs of spheres checked against each other (different links, not ignored).
    pub pairs: Vec<(u32, u32)>,
    /// The world: named primitives in the base frame.
    pub world: Vec<(String, Shape)>,
    /// The self pairs' broad phase, built by [`Model::with_ignored`].
    pub broad: Broad,
}

/// A broad phase for the self pairs: each link's spheres held by one ball about
/// its first sphere's centre, and the pairs in runs of one link pair, so that a
/// run whose two balls are far apart is passed over whole. It keeps the pairs'
/// order: what a check finds is what it finds without it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Broad {
    /// Per link: its first sphere and the radius, about that sphere's centre, of a
    /// ball holding all its spheres (`None`: no sphere).
    pub anchors: Vec<Option<(u32, f64)>>,
    /// Runs of consecutive pairs on one link pair: (end in `pairs`, exclusive; the
    /// two links).
    pub runs: Vec<(u32, usize, usize)>,
    /// The number of pairs and spheres it was built for (else it is not used).
    pub built_for: (usize, usize),
}

impl Broad {
    /// The broad phase of `spheres` and `pairs` on `links` links.
    pub fn of(spheres: &[Sphere], pairs: &[(u32, u32)], links: usize) -> Broad {
        let mut anchors: Vec<Option<(u32, f64)>> = vec![None; links];
        for (i, s) in spheres.iter().enumerate() {
            let a = anchors[s.link].get_or_insert((i as u32, 0.0));
            let c = spheres[a.0 as usize].center;
            let d = (0..3)
                .map(|k| (s.center[k] - c[k]).powi(2))
                .sum::<f64>()
                .sqrt();
            // Rounding room: the balls must hold, never just touch.
            a.1 = a.1.max((d + s.radius) * (1.0 + 1e-12) + 1e-12);
        }
        let mut runs: Vec<(u32, usize, usize)> = Vec::new();
        for (k, &(i, j)) in pairs.iter().enumerate() {
            let ls = (spheres[i as usize].link, spheres[j as usize].link);
            match runs.last_mut() {
                Some(r) if (r.1, r.2) == ls => r.0 = k as u32 + 1,
                _ => runs.push((k as u32 + 1, ls.0, ls.1)),
            }
        }
        Broad {
            anchors,
            runs,
            built_for: (pairs.len(), spheres.len()),
        }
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
            buffers: vec![0.0; chain.links.len()],
            pairs: Vec::new(),
            world: Vec::new(),
            broad: Broad::default(),
        }
    }

    /// Sets which sphere pairs are checked for self-collision: every pair of
    /// spheres on two different links except the link pairs in `ignore`.
    pub fn with_ignored(mut self, ignore: &[(usize, usize)]) -> Self {
        let skip = |a: usize, b: usize| {
            a == b
                || ignore
                    .iter()
                    .any(|&(x, y)| (x, y) == (a, b) || (y, x) == (a, b))
        };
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
        self.pairs.retain(|&(i, j)| {
            let (a, b) = (spheres[i as usize].link, spheres[j as usize].link);
            !more
                .iter()
                .any(|&(x, y)| (x, y) == (a, b) || (y, x) == (a, b))
        });
        self.broad = Broad::of(&self.spheres, &self.pairs, self.links.len());
        self
    }

    /// No self-collision checks.
    pub fn without_self_collision(mut self) -> Self {
        self.pairs.clear();
        self.broad = Broad::of(&self.spheres, &self.pairs, self.links.len());
        self
    }

    /// The spheres' centres (base frame) at the full joint vector `q` of `chain`.
    pub fn centers(&self, chain: &Chain, q: &[f64]) -> Vec<[f64; 3]> {
        let _t = profile::timer();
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
    /// it to the best distance so far.)
    fn each(&self, c: &[[f64; 3]], cutoff: &Cell<f64>, mut f: impl FnMut(f64, f64, u32, Other)) {
        let _t = profile::timer();
        // The self pairs first, run by run where the broad phase is built: a run
        // whose links' balls are surely at least `cutoff` apart (buffers included)
        // is passed over; then the world.
        let mut pair = |i: u32, j: u32| {
            let (a, b) = (&self.spheres[i as usize], &self.spheres[j as usize]);
            let ci = c[i as usize];
            let cj = c[j as usize];
            let d = ((ci[0] - cj[0]).powi(2) + (ci[1] - cj[1]).powi(2) + (ci[2] - cj[2]).powi(2))
                .sqrt()
                - a.radius
                - b.radius;
            let buffered = d - self.buffers[a.link] - self.buffers[b.link];
            f(d, buffered, i, Other::Sphere(j));
        };
        let broad = &self.broad;
        if broad.built_for == (self.pairs.len(), self.spheres.len()) {
            let mut start = 0;
            for &(end, la, lb) in &broad.runs {
                let run = &self.pairs[start..end as usize];
                start = end as usize;
                if let (Some((ia, ra)), Some((ib, rb))) = (broad.anchors[la], broad.anchors[lb]) {
                    let (p, q) = (c[ia as usize], c[ib as usize]);
                    let gap =
                        ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2))
                            .sqrt()
                            - ra
                            - rb
                            - (self.buffers[la] + self.buffers[lb]).max(0.0);
                    if gap >= cutoff.get() {
                        continue;
                    }
                }
                for &(i, j) in run {
                    pair(i, j);
                }
            }
        } else {
            for &(i, j) in &self.pairs {
                pair(i, j);
            }
        }
        for (k, (_, shape)) in self.world.iter().enumerate() {
            let bound = shape.bound();
            for (i, s) in self.spheres.iter().enumerate() {
                if self.fixed[s.link] {
                    continue;
                }
                if let Some((o, r)) = bound {
                    let reach = cutoff.get() + r + s.radius;
                    let e = [c[i][0] - o[0], c[i][1] - o[1], c[i][2] - o[2]];
                    if reach > 0.0 && e[0] * e[0] + e[1] * e[1] + e[2] * e[2] >= reach * reach {
                        continue;
                    }
                }
                let d = shape.distance(c[i]) - s.radius;
                f(d, d, i as u32, Other::Obstacle(k));
            }
        }
    }

    /// The clearance of the centres `c` and its closest pair; `None` without checks.
    pub fn closest(&self, c: &[[f64; 3]]) -> Option<Closest> {
        let mut best: Option<(f64, u32, Other)> = None;
        let cutoff = Cell::new(f64::INFINITY);
        self.each(c, &cutoff, |d, _, i, o| {
            if best.is_none_or(|b| d < b.0) {
                best = Some((d, i, o));
                cutoff.set(d);
            }
        });
        best.map(|(d, i, o)| Closest {
            clearance: d,
            between: (
                self.links[self.spheres[i as usize].link].clone(),
                match o {
                    Other::Obstacle(k) => self.world[k].0.clone(),
                    Other::Sphere(j) => self.links[self.spheres[j as usize].link].clone(),
                },
            ),
        })
    }

    /// Per sphere, whether it collides (with an obstacle, or a sphere of a link it
    /// may collide with) at the centres `c`.
    pub fn colliding(&self, c: &[[f64; 3]]) -> Vec<bool> {
        let mut hit = vec![false; self.spheres.len()];
        self.each(c, &Cell::new(0.0), |_, buffered, i, o| {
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
        self.each(c, &Cell::new(0.0), |_, buffered, _, _| {
            ok &= buffered >= 0.0
        });
        ok
    }

    /// The penalty terms of the centres `c`: every check whose (buffered) distance
    /// is below `margin`.
    pub fn terms(&self, c: &[[f64; 3]], margin: f64, out: &mut Vec<Term>) {
        out.clear();
        self.each(c, &Cell::new(margin), |_, buffered, i, o| {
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
        let m = m.with_ignored(&[]);
        assert!(m.broad.runs.len() > 1 && m.broad.runs.len() < m.pairs.len());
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
            for margin in [0.0, 0.02, 0.2] {
                let (mut a, mut b) = (Vec::new(), Vec::new());
                m.terms(&c, margin, &mut a);
                plain.terms(&c, margin, &mut b);
                let key = |t: &Term| (t.a, t.b, t.depth.to_bits(), t.normal.map(f64::to_bits));
                assert_eq!(
                    a.iter().map(key).collect::<Vec<_>>(),
                    b.iter().map(key).collect::<Vec<_>>()
                );
            }
            // How many pairs the broad phase passed over at cutoff 0.
            let mut seen = 0;
            m.each(&c, &Cell::new(0.0), |_, _, _, o| {
                seen += matches!(o, Other::Sphere(_)) as usize
            });
            skipped += m.pairs.len() - seen;
        }
        assert!(skipped > 0, "the broad phase never passed a run over");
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
