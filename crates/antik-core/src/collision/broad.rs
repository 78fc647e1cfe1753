//! The broad phase of a collision model: balls that hold groups of spheres, so that
//! a check passes over a group whose ball is surely beyond the check's cutoff.
//!
//! Three levels: a ball per link (about its first sphere), clusters of at most
//! [`LEAF`] neighbouring spheres of a link (each a ball about its middle sphere),
//! and the spheres. Self pairs run by link pair; a run that is every pair of two
//! sphere sets (as [`super::Model::with_ignored`] makes them) is visited cluster
//! pair by cluster pair. The world is visited obstacle by obstacle, cluster by
//! cluster: every obstacle's distance is an exact signed distance, so a sphere
//! `s` of a cluster about anchor `a` with radius `R` has distance
//! `≥ distance(a) − R`, one distance for the whole cluster.
//!
//! Every ball is about one of the spheres' own centres (a rigid point of its
//! link), so the base-frame centres the check computes anyway place it.

use super::Sphere;

/// The most spheres in a cluster.
pub const LEAF: usize = 8;

/// A ball holding some spheres of one link.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Cluster {
    /// The sphere whose centre is the ball's.
    pub anchor: u32,
    /// The ball's radius: it holds every member sphere whole.
    pub radius: f64,
    /// The spheres it holds (indices into the model's spheres).
    pub members: Vec<u32>,
}

/// The self pairs of one link pair.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Run {
    /// The link of each pair's first sphere.
    pub a: usize,
    /// The link of each pair's second sphere.
    pub b: usize,
    /// The pairs, in the model's order, when they are not every pair of two sets.
    pub pairs: Vec<(u32, u32)>,
    /// When the pairs are every pair of two sphere sets: their clusters (the first
    /// spheres', the second's), visited pair by pair.
    pub blocks: Option<(Vec<Cluster>, Vec<Cluster>)>,
}

/// A model's broad phase (see the module's text). Its `Debug` names only what it
/// was built for: the rest follows from the model's spheres and pairs.
#[derive(Clone, Default, PartialEq)]
pub struct Broad {
    /// Per link: its first sphere and the radius, about that sphere's centre, of a
    /// ball holding all its spheres (`None`: no sphere).
    pub anchors: Vec<Option<(u32, f64)>>,
    /// The self pairs grouped by link pair (in the order the pairs first meet it).
    pub runs: Vec<Run>,
    /// Every link's spheres in clusters, for the world, link by link.
    pub world: Vec<(usize, Cluster)>,
    /// Per link with spheres: (the link, its clusters' range in `world`).
    pub world_links: Vec<(usize, std::ops::Range<usize>)>,
    /// The number of pairs and spheres it was built for (else it is not used).
    pub built_for: (usize, usize),
}

impl std::fmt::Debug for Broad {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Broad")
            .field("built_for", &self.built_for)
            .finish_non_exhaustive()
    }
}

/// Rounding room: a ball must hold its spheres, never just touch them.
fn grown(r: f64) -> f64 {
    r * (1.0 + 1e-12) + 1e-12
}

/// The distance between two points.
pub(super) fn dist(p: [f64; 3], q: [f64; 3]) -> f64 {
    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
}

/// The ball about `anchor`'s centre holding `members`.
fn ball(spheres: &[Sphere], anchor: u32, members: Vec<u32>) -> Cluster {
    let c = spheres[anchor as usize].center;
    let radius = members
        .iter()
        .map(|&m| grown(dist(spheres[m as usize].center, c) + spheres[m as usize].radius))
        .fold(0.0, f64::max);
    Cluster {
        anchor,
        radius,
        members,
    }
}

/// `members` (spheres of one link) in clusters of at most [`LEAF`]: split at the
/// median along the widest extent of their centres until small enough; each
/// cluster about its sphere nearest the middle of its centres' box.
pub fn clusters(spheres: &[Sphere], members: Vec<u32>) -> Vec<Cluster> {
    let mut out = Vec::new();
    let mut todo = vec![members];
    while let Some(mut m) = todo.pop() {
        if m.is_empty() {
            continue;
        }
        let at = |i: u32| spheres[i as usize].center;
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for &i in &m {
            for k in 0..3 {
                lo[k] = lo[k].min(at(i)[k]);
                hi[k] = hi[k].max(at(i)[k]);
            }
        }
        if m.len() <= LEAF {
            let mid: [f64; 3] = std::array::from_fn(|k| 0.5 * (lo[k] + hi[k]));
            let anchor = *m
                .iter()
                .min_by(|&&i, &&j| dist(at(i), mid).total_cmp(&dist(at(j), mid)))
                .expect("not empty");
            out.push(ball(spheres, anchor, m));
            continue;
        }
        let axis = (0..3)
            .max_by(|&i, &j| (hi[i] - lo[i]).total_cmp(&(hi[j] - lo[j])))
            .expect("three axes");
        m.sort_by(|&i, &j| at(i)[axis].total_cmp(&at(j)[axis]).then(i.cmp(&j)));
        let right = m.split_off(m.len() / 2);
        todo.push(right);
        todo.push(m);
    }
    out
}

impl Broad {
    /// The broad phase of `spheres` and `pairs` on `links` links.
    pub fn of(spheres: &[Sphere], pairs: &[(u32, u32)], links: usize) -> Broad {
        let mut anchors: Vec<Option<(u32, f64)>> = vec![None; links];
        let mut by_link: Vec<Vec<u32>> = vec![Vec::new(); links];
        for (i, s) in spheres.iter().enumerate() {
            let a = anchors[s.link].get_or_insert((i as u32, 0.0));
            let d = dist(s.center, spheres[a.0 as usize].center);
            a.1 = a.1.max(grown(d + s.radius));
            by_link[s.link].push(i as u32);
        }
        let mut runs: Vec<Run> = Vec::new();
        let mut index = std::collections::HashMap::new();
        for &(i, j) in pairs {
            let ls = (spheres[i as usize].link, spheres[j as usize].link);
            let k = *index.entry(ls).or_insert_with(|| {
                runs.push(Run {
                    a: ls.0,
                    b: ls.1,
                    ..Run::default()
                });
                runs.len() - 1
            });
            runs[k].pairs.push((i, j));
        }
        for r in &mut runs {
            r.blocks = blocks(spheres, &r.pairs);
            if r.blocks.is_some() {
                r.pairs = Vec::new();
            }
        }
        let (mut world, mut world_links) = (Vec::new(), Vec::new());
        for (l, m) in by_link.into_iter().enumerate() {
            if m.is_empty() {
                continue;
            }
            let start = world.len();
            world.extend(clusters(spheres, m).into_iter().map(|c| (l, c)));
            world_links.push((l, start..world.len()));
        }
        Broad {
            anchors,
            runs,
            world,
            world_links,
            built_for: (pairs.len(), spheres.len()),
        }
    }
}

/// The clusters of a run's two sphere sets when the run is every pair of them
/// once (each pair's first sphere before its second in the model's order).
fn blocks(spheres: &[Sphere], run: &[(u32, u32)]) -> Option<(Vec<Cluster>, Vec<Cluster>)> {
    let mut a: Vec<u32> = run.iter().map(|p| p.0).collect();
    let mut b: Vec<u32> = run.iter().map(|p| p.1).collect();
    a.sort_unstable();
    a.dedup();
    b.sort_unstable();
    b.dedup();
    let mut seen = run.to_vec();
    seen.sort_unstable();
    seen.dedup();
    if seen.len() != run.len() || a.len() * b.len() != run.len() || a.len() * b.len() < 2 {
        return None;
    }
    Some((clusters(spheres, a), clusters(spheres, b)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clusters_hold_their_spheres_and_every_sphere_once() {
        let mut rng = crate::math::SplitMix64(0x9e37_79b9_7f4a_7c15);
        let mut u = || rng.f64();
        let spheres: Vec<Sphere> = (0..100)
            .map(|_| Sphere {
                link: 0,
                center: [u() - 0.5, 2.0 * u(), 0.1 * u()],
                radius: 0.001 + 0.05 * u(),
            })
            .collect();
        let cl = clusters(&spheres, (0..100).collect());
        let mut all: Vec<u32> = cl.iter().flat_map(|c| c.members.clone()).collect();
        all.sort_unstable();
        assert_eq!(all, (0..100).collect::<Vec<u32>>());
        assert!(
            cl.iter()
                .all(|c| c.members.len() <= LEAF && c.members.contains(&c.anchor))
        );
        for c in &cl {
            let a = spheres[c.anchor as usize].center;
            for &m in &c.members {
                let s = &spheres[m as usize];
                assert!(dist(a, s.center) + s.radius < c.radius);
            }
        }
        // Tighter than one ball for all of them.
        let one = ball(&spheres, 0, (0..100).collect()).radius;
        assert!(cl.iter().all(|c| c.radius < 0.6 * one), "{one}");
    }

    #[test]
    fn a_run_that_is_not_every_pair_is_visited_as_listed() {
        let s = |link| Sphere {
            link,
            center: [0.0; 3],
            radius: 0.1,
        };
        let spheres = vec![s(0), s(0), s(1), s(1)];
        assert!(blocks(&spheres, &[(0, 2), (0, 3), (1, 2), (1, 3)]).is_some());
        assert!(blocks(&spheres, &[(0, 2), (0, 3), (1, 2)]).is_none());
        assert!(blocks(&spheres, &[(0, 2), (0, 2), (1, 2), (1, 3)]).is_none());
    }
}
