//! Spheres fitted to a triangle mesh: a conservative cover of its surface with a
//! bound on how far the spheres reach beyond it, by few spheres.
//!
//! - **Cover.** Every triangle is cut (halving its longest edge) into pieces no
//!   longer than `max_error` a side. A piece lies in a sphere when its three corners
//!   do (a ball is convex), and every piece is given to a sphere that holds it, so
//!   every point of the surface lies inside the spheres.
//! - **Reach beyond the mesh.** For a closed, consistently oriented mesh a sphere
//!   centred inside at depth d (the distance to the surface) with radius ≤ d + e
//!   holds the ball of radius d about its centre, which is inside the solid, so none
//!   of its points is more than e from the solid. A sphere centred on the surface
//!   with radius ≤ e is within e of the surface. A mesh with a few holes is
//!   capped to find its inside (the caps add to the solid, not to what must be
//!   held); an open mesh (or one whose inside is not defined) has only the second
//!   kind, and its error is measured from the surface.
//! - **Few spheres.** Candidates are the grid points inside the solid (radius d + e)
//!   and the pieces' centroids (radius e); a greedy set cover takes the candidate
//!   holding the most pieces not yet held, again and again, and each taken sphere is
//!   then shrunk to the farthest corner of the pieces it holds.

use super::mesh::{TriMesh, cross, dot, norm, sub};
use rayon::prelude::*;
use std::collections::{BinaryHeap, HashMap};

/// The most pieces the surface is cut into (a larger mesh or a smaller error is an
/// error: allow a larger error).
pub const MAX_PIECES: usize = 2_000_000;

/// The most grid points tried as inner centres (the grid's step grows to keep
/// within it).
const MAX_GRID: usize = 40_000;

/// Room left for the f32 arithmetic of the kernels: radii grow by this, metres,
/// and the error aimed at is `max_error` less it.
pub const SLACK: f64 = 1e-6;

/// A fitted cover: spheres (centre, radius) and whether the mesh was closed (its
/// error then measured from the solid, else from the surface).
#[derive(Clone, Debug, PartialEq)]
pub struct Fit {
    /// The spheres, centre and radius, in the mesh's frame.
    pub spheres: Vec<([f64; 3], f64)>,
    /// Whether the mesh is closed and consistently oriented (after capping).
    pub closed: bool,
    /// Holes capped to close it ([`TriMesh::capped`]).
    pub capped: usize,
}

/// Spheres covering `mesh`'s surface, reaching at most `max_error` beyond it (see
/// the module's notes). `None` when the surface would need more than
/// [`MAX_PIECES`] pieces; `max_error` must be positive and more than
/// [`SLACK`]·4.
pub fn fit(mesh: &TriMesh, max_error: f64) -> Option<Fit> {
    let e = max_error - SLACK;
    let pieces = cut(mesh, e)?;
    let (solid, capped) = solid_of(mesh);
    let closed = solid.is_some();
    let mut cands: Vec<([f64; 3], f64)> = Vec::new();
    if let Some(solid) = &solid {
        cands.extend(inner_candidates(solid, e));
    }
    cands.extend(pieces.iter().map(|p| (centroid(p), e)));
    let hold = holdings(&pieces, &cands, e);
    let chosen = greedy(&hold, pieces.len());
    // Each piece to the first chosen sphere that holds it; each sphere shrunk to
    // the farthest corner of its pieces.
    let mut owner = vec![usize::MAX; pieces.len()];
    for (k, &c) in chosen.iter().enumerate() {
        for &p in &hold[c] {
            if owner[p as usize] == usize::MAX {
                owner[p as usize] = k;
            }
        }
    }
    let mut radius = vec![0.0f64; chosen.len()];
    for (p, &k) in owner.iter().enumerate() {
        let c = cands[chosen[k]].0;
        for v in &pieces[p] {
            radius[k] = radius[k].max(norm(sub(*v, c)));
        }
    }
    let spheres = chosen
        .iter()
        .zip(radius)
        .map(|(&c, r)| (cands[c].0, r + SLACK))
        .collect();
    Some(Fit {
        spheres,
        closed,
        capped,
    })
}

/// The solid of a mesh: the mesh when it is closed, the mesh capped when it has
/// a few small holes ([`TriMesh::capped`]; the inside of such a mesh is that of
/// the mesh capped, and the pieces to hold stay the mesh's own), else none; and
/// how many holes were capped.
pub fn solid_of(mesh: &TriMesh) -> (Option<TriMesh>, usize) {
    match mesh.is_closed() {
        true => (Some(mesh.clone()), 0),
        false => mesh.capped().map_or((None, 0), |(m, n)| (Some(m), n)),
    }
}

/// Whether `spheres` hold every piece of `mesh`'s surface cut as [`fit`] cuts it
/// within `max_error` (each piece's three corners inside one sphere): the cover's
/// guarantee, checked (for a fit read back from a cache).
pub fn holds(mesh: &TriMesh, max_error: f64, spheres: &[([f64; 3], f64)]) -> bool {
    let Some(pieces) = cut(mesh, max_error - SLACK) else {
        return false;
    };
    let hold = holdings(&pieces, spheres, max_error - SLACK);
    let mut held = vec![false; pieces.len()];
    for h in &hold {
        for &p in h {
            held[p as usize] = true;
        }
    }
    held.iter().all(|&h| h)
}

/// Whether no sphere of `spheres` reaches more than `max_error` beyond `mesh` (the
/// fit's bound, checked for a fit read back from a cache): for a closed mesh
/// (`solid`, the mesh or the mesh capped) a sphere centred inside at depth d
/// reaches at most r − d beyond the solid, one centred outside at distance d at
/// most r + d; for an open mesh (`solid` is `None`), at most r + d beyond the
/// surface. A hair (1e-9 m) is allowed for rounding.
pub fn within_error(
    mesh: &TriMesh,
    solid: Option<&TriMesh>,
    max_error: f64,
    spheres: &[([f64; 3], f64)],
) -> bool {
    let of = |m: &TriMesh| -> Vec<[[f64; 3]; 3]> {
        m.triangles
            .iter()
            .map(|t| t.map(|i| m.vertices[i as usize]))
            .collect()
    };
    let tris = of(solid.unwrap_or(mesh));
    if tris.is_empty() {
        return false;
    }
    let near = Nearest::new(&tris, max_error.max(1e-6));
    spheres.par_iter().all(|&(c, r)| {
        let d = near.distance(c);
        let inside = solid.is_some() && winding(&tris, c).abs() > 0.5;
        let reach = if inside { r - d } else { r + d };
        reach <= max_error + 1e-9
    })
}

/// The surface cut into pieces no side of which is longer than `h`.
fn cut(mesh: &TriMesh, h: f64) -> Option<Vec<[[f64; 3]; 3]>> {
    let mut out = Vec::new();
    let mut stack = Vec::new();
    for t in &mesh.triangles {
        stack.push(t.map(|i| mesh.vertices[i as usize]));
        while let Some(p) = stack.pop() {
            let len = [0, 1, 2].map(|k| norm(sub(p[(k + 1) % 3], p[k])));
            let k = (0..3)
                .max_by(|&a, &b| len[a].total_cmp(&len[b]))
                .expect("3 sides");
            if len[k] <= h {
                out.push(p);
                if out.len() > MAX_PIECES {
                    return None;
                }
                continue;
            }
            let (a, b, c) = (p[k], p[(k + 1) % 3], p[(k + 2) % 3]);
            let m = [0, 1, 2].map(|i| 0.5 * (a[i] + b[i]));
            stack.push([a, m, c]);
            stack.push([m, b, c]);
        }
    }
    Some(out)
}

fn centroid(p: &[[f64; 3]; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| (p[0][i] + p[1][i] + p[2][i]) / 3.0)
}

/// Grid points strictly inside the closed `mesh`, each with radius depth + `e`:
/// inside by the parity of a ray's crossings along z (one ray a grid column), the
/// depth by [`Nearest`].
fn inner_candidates(mesh: &TriMesh, e: f64) -> Vec<([f64; 3], f64)> {
    let (lo, hi) = bounds_of(&mesh.vertices);
    let size = [0, 1, 2].map(|i| hi[i] - lo[i]);
    let volume: f64 = size.iter().map(|s| s.max(e)).product();
    let step = (0.5 * e).max((volume / MAX_GRID as f64).cbrt());
    let n = size.map(|s| ((s / step).floor() as usize).max(1));
    let tris: Vec<[[f64; 3]; 3]> = mesh
        .triangles
        .iter()
        .map(|t| t.map(|i| mesh.vertices[i as usize]))
        .collect();
    let near = Nearest::new(&tris, e);
    // Cell centres (a thin mesh still gets a layer), the columns' x and y nudged off
    // the mesh's edges by an irrational fraction of a cell.
    let at =
        |a: usize, k: usize, nudge: f64| lo[a] + size[a] * (k as f64 + 0.5 + nudge) / n[a] as f64;
    (0..n[0] * n[1])
        .into_par_iter()
        .flat_map_iter(|col| {
            let (x, y) = (at(0, col % n[0], 1.3e-4), at(1, col / n[0], 2.7e-4));
            let mut hits: Vec<f64> = tris.iter().filter_map(|t| crossing(t, x, y)).collect();
            hits.sort_by(f64::total_cmp);
            let near = &near;
            (0..n[2]).filter_map(move |k| {
                let c = [x, y, at(2, k, 0.0)];
                let below = hits.partition_point(|&z| z < c[2]);
                if below % 2 == 0 {
                    return None;
                }
                let d = near.distance(c);
                // A point on (or within rounding of) the surface is no inner centre.
                (d > 1e-9).then_some((c, d + e))
            })
        })
        .collect()
}

/// Where the vertical line through (x, y) crosses triangle `t`: its z, or `None`
/// when it misses (or the triangle is vertical).
fn crossing(t: &[[f64; 3]; 3], x: f64, y: f64) -> Option<f64> {
    let [a, b, c] = *t;
    let d = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]);
    if d == 0.0 {
        return None;
    }
    let u = ((b[0] - x) * (c[1] - y) - (c[0] - x) * (b[1] - y)) / d;
    let v = ((c[0] - x) * (a[1] - y) - (a[0] - x) * (c[1] - y)) / d;
    let w = 1.0 - u - v;
    (u >= 0.0 && v >= 0.0 && w >= 0.0).then(|| u * a[2] + v * b[2] + w * c[2])
}

/// Exact distances to a set of triangles, through a uniform grid of cells each
/// listing the triangles whose bounding boxes meet it, searched ring by ring out
/// from the query's cell until no unseen triangle can be nearer.
pub struct Nearest<'a> {
    tris: &'a [[[f64; 3]; 3]],
    cell: f64,
    lo: [f64; 3],
    n: [i64; 3],
    cells: HashMap<[i64; 3], Vec<u32>>,
}

impl<'a> Nearest<'a> {
    /// The grid of `tris` with cells about `cell` wide (wider where the mesh is
    /// large, at most 64³ cells).
    pub fn new(tris: &'a [[[f64; 3]; 3]], cell: f64) -> Nearest<'a> {
        let all: Vec<[f64; 3]> = tris.iter().flatten().copied().collect();
        let (lo, hi) = bounds_of(&all);
        let longest = (0..3).map(|i| hi[i] - lo[i]).fold(0.0, f64::max);
        let cell = cell.max(longest / 64.0).max(1e-9);
        let key = |p: [f64; 3]| [0, 1, 2].map(|i| ((p[i] - lo[i]) / cell).floor() as i64);
        let n = key(hi).map(|k| k + 1);
        let mut cells: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
        for (k, t) in tris.iter().enumerate() {
            let (a, b) = bounds_of(t);
            let (ka, kb) = (key(a), key(b));
            for i in ka[0]..=kb[0] {
                for j in ka[1]..=kb[1] {
                    for l in ka[2]..=kb[2] {
                        cells.entry([i, j, l]).or_default().push(k as u32);
                    }
                }
            }
        }
        Nearest {
            tris,
            cell,
            lo,
            n,
            cells,
        }
    }

    /// The distance from `p` to the nearest triangle.
    pub fn distance(&self, p: [f64; 3]) -> f64 {
        let home = [0, 1, 2].map(|i| ((p[i] - self.lo[i]) / self.cell).floor() as i64);
        let mut best = f64::INFINITY;
        let mut seen = std::collections::HashSet::new();
        let reach = (0..3)
            .map(|i| home[i].abs().max((self.n[i] - home[i]).abs()))
            .max()
            .unwrap_or(0)
            + 1;
        for ring in 0..=reach {
            for i in home[0] - ring..=home[0] + ring {
                for j in home[1] - ring..=home[1] + ring {
                    for l in home[2] - ring..=home[2] + ring {
                        let edge = (i - home[0])
                            .abs()
                            .max((j - home[1]).abs())
                            .max((l - home[2]).abs());
                        if edge != ring {
                            continue;
                        }
                        let Some(list) = self.cells.get(&[i, j, l]) else {
                            continue;
                        };
                        for &t in list {
                            if seen.insert(t) {
                                let q = closest_on_triangle(p, &self.tris[t as usize]);
                                best = best.min(norm(sub(q, p)));
                            }
                        }
                    }
                }
            }
            // Every triangle not seen lies outside the block of cells within
            // `ring` of the query's, at least ring · cell away.
            if best <= ring as f64 * self.cell {
                break;
            }
        }
        best
    }
}

/// The smallest and largest coordinates of `v`.
pub fn bounds_of(v: &[[f64; 3]]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in v {
        for i in 0..3 {
            lo[i] = lo[i].min(p[i]);
            hi[i] = hi[i].max(p[i]);
        }
    }
    (lo, hi)
}

/// The generalized winding number of the triangles about `p` (±1 inside a closed
/// oriented surface, 0 outside): the sum of their solid angles over 4π.
pub fn winding(tris: &[[[f64; 3]; 3]], p: [f64; 3]) -> f64 {
    let mut sum = 0.0;
    for t in tris {
        let (a, b, c) = (sub(t[0], p), sub(t[1], p), sub(t[2], p));
        let (la, lb, lc) = (norm(a), norm(b), norm(c));
        let num = dot(a, cross(b, c));
        let den = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
        sum += 2.0 * num.atan2(den);
    }
    sum / (4.0 * std::f64::consts::PI)
}

/// The point of triangle `t` closest to `p` (Ericson, Real-Time Collision
/// Detection, 5.1.5).
pub fn closest_on_triangle(p: [f64; 3], t: &[[f64; 3]; 3]) -> [f64; 3] {
    let [a, b, c] = *t;
    let (ab, ac, ap) = (sub(b, a), sub(c, a), sub(p, a));
    let (d1, d2) = (dot(ab, ap), dot(ac, ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = sub(p, b);
    let (d3, d4) = (dot(ab, bp), dot(ac, bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let at = |o: [f64; 3], d: [f64; 3], s: f64| [0, 1, 2].map(|i| o[i] + s * d[i]);
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return at(a, ab, d1 / (d1 - d3));
    }
    let cp = sub(p, c);
    let (d5, d6) = (dot(ab, cp), dot(ac, cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return at(a, ac, d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return at(b, sub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let den = va + vb + vc;
    if den.abs() < 1e-300 {
        // A degenerate (collinear) triangle: the nearest of its sides.
        let sides = [(a, b), (b, c), (a, c)];
        return sides
            .iter()
            .map(|&(u, v)| closest_on_segment(p, u, v))
            .min_by(|x, y| norm(sub(*x, p)).total_cmp(&norm(sub(*y, p))))
            .expect("3 sides");
    }
    let (v, w) = (vb / den, vc / den);
    [0, 1, 2].map(|i| a[i] + ab[i] * v + ac[i] * w)
}

fn closest_on_segment(p: [f64; 3], a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    let ab = sub(b, a);
    let l = dot(ab, ab);
    let s = if l > 0.0 {
        (dot(sub(p, a), ab) / l).clamp(0.0, 1.0)
    } else {
        0.0
    };
    [0, 1, 2].map(|i| a[i] + s * ab[i])
}

/// For each candidate, the pieces all of whose corners it holds (pieces found
/// through a hash grid of their centroids).
fn holdings(pieces: &[[[f64; 3]; 3]], cands: &[([f64; 3], f64)], e: f64) -> Vec<Vec<u32>> {
    let cell = (2.5 * e).max(1e-9);
    let key = |p: [f64; 3]| p.map(|x| (x / cell).floor() as i64);
    let mut grid: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
    for (k, p) in pieces.iter().enumerate() {
        grid.entry(key(centroid(p))).or_default().push(k as u32);
    }
    cands
        .par_iter()
        .map(|&(c, r)| {
            // A held piece's centroid is within r of the centre.
            let (lo, hi) = (key(c.map(|x| x - r)), key(c.map(|x| x + r)));
            let r2 = r * r;
            let mut held = Vec::new();
            for i in lo[0]..=hi[0] {
                for j in lo[1]..=hi[1] {
                    for k in lo[2]..=hi[2] {
                        let Some(list) = grid.get(&[i, j, k]) else {
                            continue;
                        };
                        for &p in list {
                            let inside = pieces[p as usize]
                                .iter()
                                .all(|v| dot(sub(*v, c), sub(*v, c)) <= r2);
                            if inside {
                                held.push(p);
                            }
                        }
                    }
                }
            }
            held
        })
        .collect()
}

/// A greedy set cover: candidates (indices into `hold`) until every piece is held,
/// each the one holding the most pieces not yet held (lazy evaluation; ties to
/// the lower index).
fn greedy(hold: &[Vec<u32>], pieces: usize) -> Vec<usize> {
    let mut held = vec![false; pieces];
    let mut left = pieces;
    let mut heap: BinaryHeap<(usize, std::cmp::Reverse<usize>)> = hold
        .iter()
        .enumerate()
        .filter(|(_, h)| !h.is_empty())
        .map(|(c, h)| (h.len(), std::cmp::Reverse(c)))
        .collect();
    let mut chosen = Vec::new();
    while left > 0 {
        let Some((gain, std::cmp::Reverse(c))) = heap.pop() else {
            break;
        };
        let now = hold[c].iter().filter(|&&p| !held[p as usize]).count();
        if now < gain {
            if now > 0 {
                heap.push((now, std::cmp::Reverse(c)));
            }
            continue;
        }
        for &p in &hold[c] {
            if !held[p as usize] {
                held[p as usize] = true;
                left -= 1;
            }
        }
        chosen.push(c);
    }
    debug_assert_eq!(left, 0, "every piece holds itself");
    chosen
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::mesh::box_mesh;

    /// The distance from `p` to the solid box of half sizes `h` (0 inside).
    fn box_distance(p: [f64; 3], h: [f64; 3]) -> f64 {
        let d = [0, 1, 2].map(|i| (p[i].abs() - h[i]).max(0.0));
        norm(d)
    }

    #[test]
    fn a_box_is_covered_within_the_error_by_few_spheres() {
        let h = [0.1, 0.04, 0.03];
        let m = box_mesh(h);
        assert!(m.is_closed());
        let f = fit(&m, 0.01).unwrap();
        assert!(f.closed);
        // Points of the surface: a dense grid on each face.
        let n = 40;
        for axis in 0..3 {
            for sign in [-1.0, 1.0] {
                for a in 0..=n {
                    for b in 0..=n {
                        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                        let mut p = [0.0; 3];
                        p[axis] = sign * h[axis];
                        p[u] = h[u] * (2.0 * a as f64 / n as f64 - 1.0);
                        p[v] = h[v] * (2.0 * b as f64 / n as f64 - 1.0);
                        assert!(
                            f.spheres.iter().any(|(c, r)| norm(sub(p, *c)) <= *r),
                            "{p:?} not covered"
                        );
                    }
                }
            }
        }
        // The farthest point of each sphere from the box.
        for (c, r) in &f.spheres {
            for k in 0..200 {
                let z = 1.0 - 2.0 * (k as f64 + 0.5) / 200.0;
                let t = k as f64 * 2.399_963_229_728_653;
                let s = (1.0 - z * z).sqrt();
                let p = [c[0] + r * s * t.cos(), c[1] + r * s * t.sin(), c[2] + r * z];
                assert!(
                    box_distance(p, h) <= 0.01 + 1e-9,
                    "sphere {c:?} {r} reaches beyond"
                );
            }
        }
        // 68 at this writing; the bound catches a cover that falls apart.
        assert!(f.spheres.len() < 80, "{} spheres", f.spheres.len());
    }

    #[test]
    fn an_open_mesh_is_covered_from_its_surface() {
        let mut m = box_mesh([0.05, 0.05, 0.05]);
        m.triangles.truncate(10);
        let f = fit(&m, 0.01).unwrap();
        assert!(!f.closed);
        for (_, r) in &f.spheres {
            assert!(*r <= 0.01 + 1e-12);
        }
        for t in &m.triangles {
            for v in t.map(|i| m.vertices[i as usize]) {
                assert!(f.spheres.iter().any(|(c, r)| norm(sub(v, *c)) <= *r));
            }
        }
    }

    #[test]
    fn winding_and_closest_points_of_a_box() {
        let m = box_mesh([1.0, 1.0, 1.0]);
        let tris: Vec<_> = m
            .triangles
            .iter()
            .map(|t| t.map(|i| m.vertices[i as usize]))
            .collect();
        assert!((winding(&tris, [0.2, 0.1, -0.3]) - 1.0).abs() < 1e-9);
        assert!(winding(&tris, [2.2, 0.1, -0.3]).abs() < 1e-9);
        let d = tris
            .iter()
            .map(|t| {
                norm(sub(
                    closest_on_triangle([0.2, 0.1, -0.3], t),
                    [0.2, 0.1, -0.3],
                ))
            })
            .fold(f64::INFINITY, f64::min);
        assert!((d - 0.7).abs() < 1e-12);
        let d = tris
            .iter()
            .map(|t| {
                norm(sub(
                    closest_on_triangle([2.0, 2.0, 0.0], t),
                    [2.0, 2.0, 0.0],
                ))
            })
            .fold(f64::INFINITY, f64::min);
        assert!((d - 2f64.sqrt()).abs() < 1e-12);
    }
}
