//! Sphere models made for a chain: spheres along the segments between consecutive
//! link origins (for DH tables, which carry no geometry; the `antik spheres`
//! command), the self-collision pairs to ignore by sampling (MoveIt's setup
//! assistant: adjacent links, and link pairs that collide in all or in none of N
//! random configurations), and the YAML of a model, in cuRobo's schema.

use super::{Model, Sphere};
use crate::math::Iso;
use crate::robot::Chain;

/// The spheres of radius `radius` along the segments between consecutive link
/// origins of `chain` (at joint values 0), on whichever of the two links the segment
/// is rigid in, spaced `radius` apart (so that the union covers a capsule of that
/// radius around the segment, and reaches at most `radius` beyond its ends).
pub fn along_links(chain: &Chain, radius: f64) -> Model {
    let zero = vec![0.0; chain.dof()];
    let moved: Vec<f64> = zero.iter().map(|_| 0.5).collect();
    let (f0, f1) = (chain.link_frames(&zero), chain.link_frames(&moved));
    let mut spheres = Vec::new();
    for i in 1..chain.links.len() {
        let (a, b) = (i - 1, i);
        // The segment's far end in each link's frame, at two configurations: it is
        // rigid in the link where it does not move.
        let in_frame = |f: &[Iso], at: usize, other: usize| f[at].inverse().point(f[other].t);
        let (ab0, ab1) = (in_frame(&f0, a, b), in_frame(&f1, a, b));
        let (ba0, ba1) = (in_frame(&f0, b, a), in_frame(&f1, b, a));
        let close = |u: [f64; 3], v: [f64; 3]| (0..3).all(|k| (u[k] - v[k]).abs() < 1e-9);
        let (link, end) = if close(ab0, ab1) {
            (a, ab0)
        } else if close(ba0, ba1) {
            (b, ba0)
        } else {
            continue;
        };
        let len = (end[0] * end[0] + end[1] * end[1] + end[2] * end[2]).sqrt();
        let count = (len / radius).ceil() as usize;
        for k in 0..=count {
            let t = if count == 0 { 0.0 } else { k as f64 / count as f64 };
            spheres.push(Sphere {
                link,
                center: end.map(|v| v * t),
                radius,
            });
        }
    }
    Model::new(chain, spheres)
}

/// The link pairs to ignore for self-collision, by `samples` random configurations
/// inside the limits (seeded): adjacent links (one joint apart or on one joint),
/// and pairs that collide in every sample or in none.
pub fn sampled_ignore(model: &Model, chain: &Chain, samples: usize, seed: u64) -> Vec<(usize, usize)> {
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
    for _ in 0..samples {
        let q: Vec<f64> = chain
            .joints
            .iter()
            .map(|j| j.limits[0] + (j.limits[1] - j.limits[0]) * next())
            .collect();
        let c = all.centers(chain, &q);
        let mut seen = vec![false; n * n];
        for &(i, j) in &all.pairs {
            let (a, b) = (&all.spheres[i as usize], &all.spheres[j as usize]);
            let (ci, cj) = (c[i as usize], c[j as usize]);
            let d = ((ci[0] - cj[0]).powi(2) + (ci[1] - cj[1]).powi(2) + (ci[2] - cj[2]).powi(2)).sqrt();
            if d < a.radius + b.radius {
                let (x, y) = (a.link.min(b.link), a.link.max(b.link));
                seen[x * n + y] = true;
            }
        }
        for (h, s) in hits.iter_mut().zip(seen) {
            *h += usize::from(s);
        }
    }
    let has = |l: usize| model.spheres.iter().any(|s| s.link == l);
    for x in 0..n {
        for y in x + 1..n {
            let h = hits[x * n + y];
            if has(x) && has(y) && (h == 0 || h == samples) && !ignore.contains(&(x, y)) {
                ignore.push((x, y));
            }
        }
    }
    ignore
}

/// The YAML of a sphere model with its ignore list, in cuRobo's schema.
pub fn to_yaml(model: &Model, ignore: &[(usize, usize)], comment: &str) -> String {
    let mut y = String::new();
    for line in comment.lines() {
        y += &format!("# {line}\n");
    }
    y += "collision_spheres:\n";
    for (l, name) in model.links.iter().enumerate() {
        let on: Vec<&Sphere> = model.spheres.iter().filter(|s| s.link == l).collect();
        if on.is_empty() {
            continue;
        }
        y += &format!("  {name}:\n");
        for s in on {
            let c = s.center;
            y += &format!(
                "    - center: [{}, {}, {}]\n      radius: {}\n",
                round(c[0]),
                round(c[1]),
                round(c[2]),
                round(s.radius)
            );
        }
    }
    y += "self_collision_ignore:\n";
    for (l, name) in model.links.iter().enumerate() {
        let others: Vec<&str> = ignore
            .iter()
            .filter(|p| p.0 == l)
            .map(|p| model.links[p.1].as_str())
            .collect();
        if !others.is_empty() {
            y += &format!("  {name}: [{}]\n", others.join(", "));
        }
    }
    y
}

fn round(v: f64) -> f64 {
    (v * 1e6).round() / 1e6
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::parse_spheres;
    use crate::robot::builtin;

    #[test]
    fn spheres_along_the_panda_cover_its_links_and_round_trip() {
        let chain = builtin("panda").unwrap();
        let m = along_links(&chain, 0.06);
        assert!(m.spheres.len() > 15, "{}", m.spheres.len());
        // Every link origin is the centre of some sphere (the segments' ends).
        let q = [0.1, -0.3, 0.2, -1.8, 0.1, 1.6, 0.3];
        let c = m.centers(&chain, &q);
        let t = chain.fk(&q);
        assert!(c.iter().any(|p| (0..3).all(|k| (p[k] - t.t[k]).abs() < 1e-9)), "the tool");
        let ignore = sampled_ignore(&m, &chain, 200, 1);
        let yaml = to_yaml(&m, &ignore, "test");
        let back = parse_spheres(&yaml, "gen.yml", &chain).unwrap();
        assert_eq!(back.spheres.len(), m.spheres.len());
        assert_eq!(back.pairs, m.clone().with_ignored(&ignore).pairs);
        // At the limits' middle the arm does not collide with itself.
        let mid: Vec<f64> = chain.joints.iter().map(|j| 0.5 * (j.limits[0] + j.limits[1])).collect();
        assert!(back.free(&back.centers(&chain, &mid)));
    }
}
