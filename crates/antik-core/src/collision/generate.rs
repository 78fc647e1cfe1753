//! Sphere models made for a chain: spheres along the segments between consecutive
//! link origins (for DH tables, which carry no geometry; the `antik spheres`
//! command), the self-collision pairs to ignore by sampling (MoveIt's setup
//! assistant: adjacent links, link pairs in contact in ≥ 95 % of N random
//! configurations, and pairs in contact at home), and the YAML of a model, in cuRobo's schema.

use super::{Model, Sphere};
use crate::robot::Chain;

/// The spheres of radius `radius` along the segments between consecutive link
/// origins of `chain`, spaced `radius` apart (so that the union holds every point
/// of each segment, and reaches at most `radius` beyond it). A segment rigid in one
/// of its two links (at joint values 0) gets its spheres on that link. A segment
/// that moves in both, with the joint between them (a prismatic joint's travel, or
/// a revolute joint off the child's origin), is covered over the joint's whole
/// range, on the parent link: along the union of its positions when they lie on one
/// line through the parent's origin (a prismatic boom: from its shortest to its
/// longest extension), else by spheres on a grid over the surface it sweeps. An
/// error when `radius` is not a
/// positive length within the sphere files' bounds, or the model would have more
/// than [`super::MAX_SPHERES`] spheres (counted before any is made).
pub fn along_links(chain: &Chain, radius: f64) -> crate::Result<Model> {
    if !(radius.is_finite() && radius > 0.0 && radius <= super::files::MAX_EXTENT) {
        return Err(crate::Error::param(
            "radius",
            crate::text::num(radius),
            format!(
                "must be a positive length within {:e}",
                super::files::MAX_EXTENT
            ),
        ));
    }
    let mut segments: Vec<(usize, [f64; 3], [f64; 3])> = Vec::new();
    for i in 1..chain.links.len() {
        segments.extend(link_segments(chain, i - 1, i, radius));
    }
    // Counted first: a small radius over long links must not allocate without bound.
    let mut count = 0f64;
    for (_, a, b) in &segments {
        count += spheres_on(*a, *b, radius) as f64;
    }
    if count > super::MAX_SPHERES as f64 {
        return Err(crate::Error::param(
            "radius",
            crate::text::num(radius),
            format!(
                "spheres of this radius along the links would be {count:.0}, more than the {} a model may have; a larger radius",
                super::MAX_SPHERES
            ),
        ));
    }
    let mut spheres = Vec::with_capacity(count as usize);
    for (link, a, b) in segments {
        let m = spheres_on(a, b, radius) - 1;
        for k in 0..=m {
            let t = if m == 0 { 0.0 } else { k as f64 / m as f64 };
            spheres.push(Sphere {
                link,
                center: std::array::from_fn(|c| a[c] + (b[c] - a[c]) * t),
                radius,
            });
        }
    }
    Ok(Model::new(chain, spheres))
}

/// The spheres of a segment from `a` to `b`: `radius` apart, ends included.
fn spheres_on(a: [f64; 3], b: [f64; 3], radius: f64) -> usize {
    let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt();
    let gaps = (len / radius).ceil();
    if gaps.is_finite() && gaps < 1e15 {
        gaps as usize + 1
    } else {
        usize::MAX / 2
    }
}

/// The segments (link, from, to; in that link's frame) that cover the segment
/// between the origins of links `a` and `b`, at every value of the joint between
/// them (see [`along_links`]).
fn link_segments(
    chain: &Chain,
    a: usize,
    b: usize,
    radius: f64,
) -> Vec<(usize, [f64; 3], [f64; 3])> {
    let n = chain.dof();
    // The far end in `at`'s frame, with the joints at `q`.
    let end = |q: &[f64], at: usize, other: usize| {
        let f = chain.link_frames(q);
        f[at].inverse().point(f[other].t)
    };
    let zero = vec![0.0; n];
    let moved = vec![0.5; n];
    let close = |u: [f64; 3], v: [f64; 3]| (0..3).all(|k| (u[k] - v[k]).abs() < 1e-9);
    let (ab0, ba0) = (end(&zero, a, b), end(&zero, b, a));
    if close(ab0, end(&moved, a, b)) {
        return vec![(a, [0.0; 3], ab0)];
    }
    if close(ba0, end(&moved, b, a)) {
        return vec![(b, [0.0; 3], ba0)];
    }
    // The segment moves in both links: the joint of the child moves it.
    let (ja, jb) = (chain.links[a].joint, chain.links[b].joint);
    let (parent, joint) = if ja < jb { (a, jb) } else { (b, ja) };
    let child = if parent == a { b } else { a };
    let [lo, hi] = chain.joints[joint - 1].limits;
    let at = |v: f64| {
        let mut q = zero.clone();
        q[joint - 1] = v;
        end(&q, parent, child)
    };
    // The far end's path over the range, finely sampled.
    const FINE: usize = 256;
    let fine: Vec<[f64; 3]> = (0..=FINE)
        .map(|k| at(lo + (hi - lo) * k as f64 / FINE as f64))
        .collect();
    let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let far = fine
        .iter()
        .copied()
        .max_by(|x, y| norm(*x).total_cmp(&norm(*y)))
        .unwrap_or([0.0; 3]);
    let reach = norm(far);
    if reach < 1e-12 {
        return vec![(parent, [0.0; 3], [0.0; 3])];
    }
    let dir = far.map(|v| v / reach);
    let along = |p: [f64; 3]| p[0] * dir[0] + p[1] * dir[1] + p[2] * dir[2];
    let off_line = |p: [f64; 3]| {
        let t = along(p);
        norm([p[0] - t * dir[0], p[1] - t * dir[1], p[2] - t * dir[2]])
    };
    if fine.iter().all(|&p| off_line(p) < 1e-9 * (1.0 + reach)) {
        // One line through the parent's origin: the union of the segments is the
        // interval from the least to the largest extension (and the origin).
        let (mut t0, mut t1) = (0.0f64, 0.0f64);
        for &p in &fine {
            t0 = t0.min(along(p));
            t1 = t1.max(along(p));
        }
        return vec![(parent, dir.map(|v| v * t0), dir.map(|v| v * t1))];
    }
    // Else the union of the segments is a swept surface (a triangle for a
    // prismatic joint off the parent's origin): points on it at most δ = r/4 apart,
    // and one sphere of radius r at the centre of every cube of a grid of side
    // 2(r − δ)/√3 that holds one of them. A point of the surface is within δ of a
    // sample, a sample within half a cube's diagonal, r − δ, of its cube's centre.
    let delta = 0.25 * radius;
    let path: f64 = fine
        .windows(2)
        .map(|w| norm([w[1][0] - w[0][0], w[1][1] - w[0][1], w[1][2] - w[0][2]]))
        .sum();
    // Steps of the joint and along each segment of at most δ (half-steps δ/2).
    let cap = (super::MAX_SPHERES + 1) as f64 * 64.0;
    let steps = (path / delta).ceil().clamp(1.0, cap) as usize;
    let stride = (reach / delta).ceil().clamp(1.0, cap) as usize;
    let side = 2.0 * (radius - delta) / 3f64.sqrt();
    let mut cells = std::collections::BTreeSet::new();
    'sweep: for k in 0..=steps {
        let e = at(lo + (hi - lo) * k as f64 / steps as f64);
        for l in 0..=stride {
            let t = l as f64 / stride as f64;
            cells.insert(e.map(|v| (v * t / side).floor() as i64));
            if cells.len() > super::MAX_SPHERES {
                break 'sweep; // refused by the count
            }
        }
    }
    cells
        .into_iter()
        .map(|c| {
            let centre = c.map(|i| (i as f64 + 0.5) * side);
            (parent, centre, centre)
        })
        .collect()
}

/// The link pairs to ignore for self-collision, as MoveIt's Setup Assistant
/// derives them without an SRDF: adjacent links (one joint apart or on one
/// joint), pairs in contact in at least 95 % of `samples` random configurations
/// inside the limits (seeded; "always"), and pairs in contact at the home
/// configuration (every joint at 0, or at its nearest limit; "default"). Pairs
/// never in contact in the samples stay checked (the Setup Assistant's "never"
/// rule is left out: a pair the samples miss may still collide).
pub fn sampled_ignore(
    model: &Model,
    chain: &Chain,
    samples: usize,
    seed: u64,
) -> Vec<(usize, usize)> {
    let n = chain.links.len();
    let mut ignore = super::files::adjacent_links(chain);
    let all = model.clone().with_ignored(&ignore);
    let mut hits = vec![0usize; n * n];
    let mut rng = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut next = || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        (rng >> 11) as f64 / (1u64 << 53) as f64
    };
    let home: Vec<f64> = chain
        .joints
        .iter()
        .map(|j| 0.0f64.clamp(j.limits[0], j.limits[1]))
        .collect();
    let mut at_home = vec![false; n * n];
    for k in 0..=samples {
        let q: Vec<f64> = if k == samples {
            home.clone()
        } else {
            chain
                .joints
                .iter()
                .map(|j| j.limits[0] + (j.limits[1] - j.limits[0]) * next())
                .collect()
        };
        let c = all.centers(chain, &q);
        let mut seen = vec![false; n * n];
        for &(i, j) in &all.pairs {
            let (a, b) = (&all.spheres[i as usize], &all.spheres[j as usize]);
            let (ci, cj) = (c[i as usize], c[j as usize]);
            let d = ((ci[0] - cj[0]).powi(2) + (ci[1] - cj[1]).powi(2) + (ci[2] - cj[2]).powi(2))
                .sqrt();
            if d < a.radius + b.radius {
                let (x, y) = (a.link.min(b.link), a.link.max(b.link));
                seen[x * n + y] = true;
            }
        }
        if k == samples {
            at_home = seen;
        } else {
            for (h, s) in hits.iter_mut().zip(seen) {
                *h += usize::from(s);
            }
        }
    }
    let has = |l: usize| model.spheres.iter().any(|s| s.link == l);
    for x in 0..n {
        for y in x + 1..n {
            let always = hits[x * n + y] * 100 >= samples * 95;
            let default = at_home[x * n + y];
            if has(x) && has(y) && (always || default) && !ignore.contains(&(x, y)) {
                ignore.push((x, y));
            }
        }
    }
    ignore
}

/// Refuses a model [`super::parse_spheres`] would refuse: more than
/// [`super::MAX_SPHERES`] spheres, a radius that is not positive, a radius or
/// coordinate beyond ±1e4.
fn within_bounds(model: &Model) -> crate::Result<()> {
    if model.spheres.len() > super::MAX_SPHERES {
        return Err(crate::Error::param(
            "spheres",
            model.spheres.len(),
            format!("a sphere file holds at most {}", super::MAX_SPHERES),
        ));
    }
    let lim = super::files::MAX_EXTENT;
    for s in &model.spheres {
        let ok = s.radius.is_finite()
            && s.radius > 0.0
            && s.radius <= lim
            && s.center.iter().all(|c| c.is_finite() && c.abs() <= lim);
        if !ok {
            return Err(crate::Error::param(
                "spheres",
                format!("link `{}`", crate::text::clip(&model.links[s.link], 60)),
                format!(
                    "a sphere of radius {} at {:?}: radii must be positive and within {lim:e}, centres within ±{lim:e}",
                    crate::text::num(s.radius),
                    s.center
                ),
            ));
        }
    }
    Ok(())
}

/// The YAML of a sphere model with its ignore list, in cuRobo's schema, written by
/// the YAML crate's emitter (so that any link name is quoted as it must be) with
/// every number in its shortest exact form, `comment` at its top. An error when
/// the model breaks the sphere files' bounds ([`super::parse_spheres`] would refuse
/// it): more than [`super::MAX_SPHERES`] spheres, a radius that is not positive, a
/// radius or coordinate beyond ±1e4.
pub fn to_yaml(model: &Model, ignore: &[(usize, usize)], comment: &str) -> crate::Result<String> {
    use serde::ser::{SerializeMap, Serializer};
    within_bounds(model)?;
    #[derive(serde::Serialize)]
    struct Out {
        center: [f64; 3],
        radius: f64,
    }
    /// Entries in chain order (serde's maps would sort or hash them).
    struct Ordered<K, V>(Vec<(K, V)>);
    impl<K: serde::Serialize, V: serde::Serialize> serde::Serialize for Ordered<K, V> {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            let mut m = s.serialize_map(Some(self.0.len()))?;
            for (k, v) in &self.0 {
                m.serialize_entry(k, v)?;
            }
            m.end()
        }
    }
    #[derive(serde::Serialize)]
    struct Doc<'a> {
        collision_spheres: Ordered<&'a str, Vec<serde_saphyr::FlowMap<Out>>>,
        self_collision_ignore: Ordered<&'a str, serde_saphyr::FlowSeq<Vec<&'a str>>>,
    }
    let links = |l: usize| model.links[l].as_str();
    let spheres = (0..model.links.len())
        .map(|l| {
            let on: Vec<_> = model
                .spheres
                .iter()
                .filter(|s| s.link == l)
                .map(|s| {
                    serde_saphyr::FlowMap(Out {
                        center: s.center,
                        radius: s.radius,
                    })
                })
                .collect();
            (links(l), on)
        })
        .filter(|(_, on)| !on.is_empty())
        .collect();
    let ignored = (0..model.links.len())
        .map(|l| {
            let others: Vec<&str> = ignore
                .iter()
                .filter(|p| p.0 == l)
                .map(|p| links(p.1))
                .collect();
            (links(l), serde_saphyr::FlowSeq(others))
        })
        .filter(|(_, o)| !o.0.is_empty())
        .collect();
    let doc = Doc {
        collision_spheres: Ordered(spheres),
        self_collision_ignore: Ordered(ignored),
    };
    let body = serde_saphyr::to_string(&doc).map_err(|e| {
        crate::Error::param(
            "spheres",
            "model",
            format!("cannot be written as YAML: {e}"),
        )
    })?;
    let mut y = String::new();
    for line in comment.lines() {
        // A comment line may not hold a line break YAML knows (nor other controls).
        let clean: String = line
            .chars()
            .map(|c| {
                if c.is_control() || c == '\u{2028}' || c == '\u{2029}' {
                    '?'
                } else {
                    c
                }
            })
            .collect();
        y += &format!("# {clean}\n");
    }
    Ok(y + &body)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::parse_spheres;
    use crate::robot::builtin;

    #[test]
    fn spheres_along_the_panda_cover_its_links_and_round_trip() {
        let chain = builtin("panda").unwrap();
        let m = along_links(&chain, 0.06).unwrap();
        assert!(m.spheres.len() > 15, "{}", m.spheres.len());
        // Every link origin is the centre of some sphere (the segments' ends).
        let q = [0.1, -0.3, 0.2, -1.8, 0.1, 1.6, 0.3];
        let c = m.centers(&chain, &q);
        let t = chain.fk(&q);
        assert!(
            c.iter()
                .any(|p| (0..3).all(|k| (p[k] - t.t[k]).abs() < 1e-9)),
            "the tool"
        );
        let ignore = sampled_ignore(&m, &chain, 200, 1);
        let yaml = to_yaml(&m, &ignore, "test").unwrap();
        let back = parse_spheres(&yaml, "gen.yml", &chain).unwrap();
        assert_eq!(back.spheres.len(), m.spheres.len());
        assert_eq!(back.pairs, m.clone().with_ignored(&ignore).pairs);
        // At the limits' middle the arm does not collide with itself.
        let mid: Vec<f64> = chain
            .joints
            .iter()
            .map(|j| 0.5 * (j.limits[0] + j.limits[1]))
            .collect();
        assert!(back.free(&back.centers(&chain, &mid)));
    }

    #[test]
    fn a_prismatic_boom_is_covered_over_its_travel() {
        // The Stanford arm's joint 3 slides its boom: the segment from link 2's
        // origin to link 3's, at joint 3's extremes, lies in the spheres.
        let chain = builtin("stanford").unwrap();
        let m = along_links(&chain, 0.06).unwrap();
        let [lo, hi] = chain.joints[2].limits;
        for d in [lo, 0.5 * (lo + hi), hi] {
            let mut q = vec![0.3; chain.dof()];
            q[2] = d;
            let c = m.centers(&chain, &q);
            let f = chain.link_frames(&q);
            for k in 0..=10 {
                let t = k as f64 / 10.0;
                let p: [f64; 3] = std::array::from_fn(|i| f[2].t[i] + (f[3].t[i] - f[2].t[i]) * t);
                let inside = c.iter().zip(&m.spheres).any(|(c, s)| {
                    ((c[0] - p[0]).powi(2) + (c[1] - p[1]).powi(2) + (c[2] - p[2]).powi(2)).sqrt()
                        <= s.radius
                });
                assert!(inside, "d3 = {d}: {p:?} uncovered");
            }
        }
        // Too many spheres, or a radius beyond the files' bound: refused.
        assert!(along_links(&chain, 1e-6).is_err());
        assert!(along_links(&chain, 2e4).is_err());
        assert!(along_links(&chain, f64::NAN).is_err());
    }

    proptest::proptest! {
        #[test]
        fn any_link_names_round_trip_through_the_yaml(
            names in proptest::collection::vec("\\PC{0,12}", 9),
            r in 1e-6f64..1e4,
            c in proptest::array::uniform3(-1e4f64..1e4),
        ) {
            // Names as URDF links may have them (`#2`, `null`, `007`, `a: b`, `yes`,
            // `[a]`, spaces, quotes, any Unicode): written, read back the same.
            let mut chain = builtin("panda").unwrap();
            let mut seen = std::collections::HashSet::new();
            for (l, n) in chain.links.iter_mut().zip(&names) {
                let n = if seen.insert(n.clone()) { n.clone() } else { format!("{n}#{}", seen.len()) };
                seen.insert(n.clone());
                l.name = n;
            }
            let spheres: Vec<Sphere> = (0..chain.links.len())
                .map(|link| Sphere { link, center: c, radius: r })
                .collect();
            let m = Model::new(&chain, spheres);
            let ignore = vec![(0, 3), (2, 5)];
            let yaml = to_yaml(&m, &ignore, "a comment\rwith: a break").unwrap();
            let back = parse_spheres(&yaml, "gen.yml", &chain).unwrap();
            // The reader takes the links in its own order: compare each link's
            // spheres, and the checked pairs by (link, place on the link).
            let key = |m: &Model| -> Vec<(usize, usize)> {
                let mut seen = vec![0; m.links.len()];
                m.spheres.iter().map(|s| { seen[s.link] += 1; (s.link, seen[s.link]) }).collect()
            };
            let spheres = |m: &Model| {
                let mut v: Vec<_> = key(m).into_iter().zip(&m.spheres).map(|(k, s)| (k, s.center, s.radius)).collect();
                v.sort_by_key(|a| a.0);
                v
            };
            let pairs = |m: &Model| {
                let k = key(m);
                let mut v: Vec<_> = m.pairs.iter().map(|&(i, j)| {
                    let (a, b) = (k[i as usize], k[j as usize]);
                    (a.min(b), a.max(b))
                }).collect();
                v.sort();
                v
            };
            let want = m.clone().with_ignored(&ignore);
            proptest::prop_assert_eq!(spheres(&back), spheres(&want));
            proptest::prop_assert_eq!(pairs(&back), pairs(&want));
        }
    }

    #[test]
    fn the_reader_s_bounds_hold_on_writing() {
        let chain = builtin("panda").unwrap();
        let one = |radius: f64, center: [f64; 3]| {
            Model::new(
                &chain,
                vec![Sphere {
                    link: 1,
                    center,
                    radius,
                }],
            )
        };
        assert!(to_yaml(&one(2e4, [0.0; 3]), &[], "").is_err());
        assert!(to_yaml(&one(0.0, [0.0; 3]), &[], "").is_err());
        assert!(to_yaml(&one(0.1, [0.0, 2e4, 0.0]), &[], "").is_err());
        let many = Model::new(
            &chain,
            vec![
                Sphere {
                    link: 1,
                    center: [0.0; 3],
                    radius: 0.1
                };
                super::super::MAX_SPHERES + 1
            ],
        );
        assert!(to_yaml(&many, &[], "").is_err());
    }
}
