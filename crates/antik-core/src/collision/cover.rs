//! Sphere models from a URDF's geometry: each `<collision>` sphere, box, cylinder
//! and capsule covered by spheres in its link's frame, with a bound on the error,
//! and each mesh fitted by [`super::fit`].
//!
//! The cover is conservative: every point of a primitive is inside some sphere, and
//! every point of a sphere is within `max_error` of the primitive (the model is at
//! most `max_error` fatter than the geometry, never thinner). A sphere is itself; a
//! capsule of radius r is spheres of radius √(r² + (s/2)²) on its axis, s apart,
//! ends included (error √(r² + (s/2)²) − r); a box or a cylinder is a grid of
//! equal cells over its bounding box, one sphere per cell that meets the shape,
//! circumscribing the cell (radius R, the cell's half-diagonal), the grid refined
//! along its longest cell side until max over spheres of (R + the signed distance
//! from its centre to the shape) is at most `max_error`: a point of a sphere is
//! within R of its centre, and the centre within that signed distance of the shape.

use super::mesh::{self, MeshPaths};
use super::{Model, Shape, Sphere};
use crate::error::{Error, Result};
use crate::math::Iso;
use crate::robot::Chain;
use crate::robot::chain::{GeometryShape, LinkGeometry};
use crate::text::num;

/// Most spheres one primitive may take.
const MAX_SPHERES: usize = 4096;

use crate::collision::shapes::MAX_EXTENT;

/// How a sphere model is made from a chain's geometry: the error bounds of
/// primitives and of meshes, and where mesh files are found.
#[derive(Clone, Debug, PartialEq)]
pub struct GeometryOptions {
    /// How far spheres may reach beyond a primitive (metres).
    pub primitive_error: f64,
    /// How far spheres may reach beyond a mesh (metres).
    pub mesh_error: f64,
    /// Where mesh files are found.
    pub paths: MeshPaths,
    /// Where fitted spheres are cached ([`super::fit_cache`]; `None`: not cached).
    pub cache: Option<std::path::PathBuf>,
    /// The link pairs not checked for self-collision besides the adjacent links
    /// (an SRDF's disabled pairs, by name); `None`: found by sampling.
    pub ignore: Option<Vec<(String, String)>>,
}

impl GeometryOptions {
    /// The default bound for primitives, metres.
    pub const PRIMITIVE_ERROR: f64 = 0.02;
    /// The default bound for meshes, metres.
    pub const MESH_ERROR: f64 = 0.01;

    /// The default bounds, mesh files found through `paths`.
    pub fn new(paths: MeshPaths) -> GeometryOptions {
        GeometryOptions {
            primitive_error: Self::PRIMITIVE_ERROR,
            mesh_error: Self::MESH_ERROR,
            paths,
            cache: None,
            ignore: None,
        }
    }

    /// The bounds checked: positive lengths, the mesh's above [`super::fit::SLACK`].
    pub fn check(&self) -> Result<()> {
        for (name, v, least) in [
            ("max error", self.primitive_error, 0.0),
            ("mesh max error", self.mesh_error, 4.0 * super::fit::SLACK),
        ] {
            if !(v.is_finite() && v > least && v <= MAX_EXTENT) {
                return Err(Error::Parameter {
                    name: name.into(),
                    value: num(v),
                    message: format!("must be a length above {} m", num(least)),
                });
            }
        }
        Ok(())
    }
}

/// What a link's sphere model came from, for the notes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LinkReport {
    /// The link's name.
    pub link: String,
    /// Spheres from primitives.
    pub primitive_spheres: usize,
    /// Spheres from meshes.
    pub mesh_spheres: usize,
    /// Triangles of its meshes.
    pub triangles: usize,
}

/// The sphere model of `chain` from its links' geometry (`<collision>`, or
/// `<visual>` where a link has none): primitives covered within
/// `opts.primitive_error`, meshes fitted within `opts.mesh_error` ([`super::fit`]);
/// with notes (visual elements taken, open meshes) and a report a link. An error
/// names the link and the element when a primitive or a mesh is malformed or a mesh
/// file cannot be found or read, or says there is no geometry at all.
pub fn from_geometry(
    chain: &Chain,
    opts: &GeometryOptions,
) -> Result<(Model, Vec<String>, Vec<LinkReport>)> {
    let mut spheres = Vec::new();
    let mut notes = Vec::new();
    let mut reports = Vec::new();
    for (link, l) in chain.links.iter().enumerate() {
        let mut report = LinkReport {
            link: l.name.clone(),
            ..Default::default()
        };
        let shown = crate::text::clip(&l.name, 60);
        if l.geometry.iter().any(|g| g.visual) {
            notes.push(format!(
                "link `{shown}`: no <collision> element; its <visual> geometry is used"
            ));
        }
        for (k, g) in l.geometry.iter().enumerate() {
            let field = format!(
                "{} {}",
                if g.visual { "visual" } else { "collision" },
                k + 1
            );
            let err = |message: String| Error::RobotField {
                source_name: chain.source.clone(),
                location: format!("link `{shown}`: "),
                field: field.clone(),
                message,
            };
            let cover = if let GeometryShape::Mesh { filename, scale } = &g.shape {
                let (fit, triangles) = mesh_cover(g, filename, *scale, opts, &err)?;
                if fit.capped > 0 {
                    notes.push(format!(
                        "link `{shown}`: {field}: mesh `{}` has {} hole(s), capped to find \
                         its inside",
                        crate::text::clip(filename, 120),
                        fit.capped
                    ));
                }
                if !fit.closed {
                    notes.push(format!(
                        "link `{shown}`: {field}: mesh `{}` is not closed: its surface is \
                         covered (the error is measured from the surface)",
                        crate::text::clip(filename, 120)
                    ));
                }
                report.mesh_spheres += fit.spheres.len();
                report.triangles += triangles;
                fit.spheres
            } else {
                let at = primitive(g, &err)?;
                let c = cover(&at, opts.primitive_error).ok_or_else(|| {
                    err(format!(
                        "cannot be covered within {} m by {MAX_SPHERES} spheres; allow a larger error",
                        num(opts.primitive_error)
                    ))
                })?;
                report.primitive_spheres += c.len();
                c
            };
            spheres.extend(cover.into_iter().map(|(center, radius)| Sphere {
                link,
                center,
                radius,
            }));
            if spheres.len() > super::MAX_SPHERES {
                return Err(err(format!(
                    "the geometry needs more than {} spheres within {} m (primitives) and {} m \
                     (meshes); allow a larger error",
                    super::MAX_SPHERES,
                    num(opts.primitive_error),
                    num(opts.mesh_error)
                )));
            }
        }
        if report.primitive_spheres + report.mesh_spheres > 0 {
            reports.push(report);
        }
    }
    if spheres.is_empty() {
        return Err(Error::Robot {
            source_name: chain.source.clone(),
            message: "no <collision> (or <visual>) geometry on the chain's links: give a \
                      sphere file, or make one along the links (antik spheres --from links)"
                .into(),
        });
    }
    Ok((Model::new(chain, spheres), notes, reports))
}

/// The spheres fitted to the mesh of `g` (placed in its link's frame) and its
/// triangle count.
fn mesh_cover(
    g: &LinkGeometry,
    filename: &str,
    scale: [f64; 3],
    opts: &GeometryOptions,
    err: &dyn Fn(String) -> Error,
) -> Result<(super::fit::Fit, usize)> {
    mesh::check_scale(scale).map_err(err)?;
    let pose = origin(g, err)?;
    let path = opts.paths.resolve(filename).map_err(err)?;
    let (m, bytes) = mesh::read(&path).map_err(err)?;
    let m = m.placed(scale, &pose);
    let key = super::fit_cache::key(&bytes, scale, g.origin, opts.mesh_error);
    if !mesh::within_extent(&m) {
        return Err(err(format!(
            "mesh `{}`: a vertex lies beyond 1e4 m (check its scale)",
            path.display()
        )));
    }
    let triangles = m.triangles.len();
    let fit = super::fit_cache::fit_cached(opts.cache.as_deref(), &key, &m, opts.mesh_error);
    let fit = fit.ok_or_else(|| {
        err(format!(
            "mesh `{}`: too large to fit within {} m (more than {} pieces); allow a larger error",
            path.display(),
            num(opts.mesh_error),
            super::fit::MAX_PIECES
        ))
    })?;
    Ok((fit, triangles))
}

/// The origin of `g` as a pose in its link's frame, checked: finite, within ±1e4 m.
fn origin(g: &LinkGeometry, err: &dyn Fn(String) -> Error) -> Result<Iso> {
    let (xyz, rpy) = g.origin;
    if xyz.iter().chain(&rpy).any(|v| !v.is_finite()) || xyz.iter().any(|v| v.abs() > MAX_EXTENT) {
        return Err(err("origin must be finite and within ±1e4 m".into()));
    }
    Ok(Iso::from_xyz_rpy(xyz, rpy))
}

/// A primitive as a [`Shape`] in its link's frame, checked.
fn primitive(g: &LinkGeometry, err: &dyn Fn(String) -> Error) -> Result<Shape> {
    let pose = origin(g, err)?;
    let size = |what: &str, v: f64, zero_ok: bool| -> Result<f64> {
        if v.is_finite() && v <= MAX_EXTENT && (v > 0.0 || (zero_ok && v == 0.0)) {
            Ok(v)
        } else {
            Err(err(format!(
                "{what} {} must be a {} length within 1e4 m",
                num(v),
                if zero_ok { "non-negative" } else { "positive" }
            )))
        }
    };
    Ok(match &g.shape {
        GeometryShape::Sphere { radius } => Shape::Sphere {
            center: pose.t,
            radius: size("radius", *radius, false)?,
        },
        GeometryShape::Box { size: s } => Shape::Cuboid {
            half: [
                0.5 * size("size x", s[0], false)?,
                0.5 * size("size y", s[1], false)?,
                0.5 * size("size z", s[2], false)?,
            ],
            pose,
        },
        GeometryShape::Cylinder { radius, length } => Shape::Cylinder {
            radius: size("radius", *radius, false)?,
            half_height: 0.5 * size("length", *length, false)?,
            pose,
        },
        GeometryShape::Capsule { radius, length } => {
            let h = 0.5 * size("length", *length, true)?;
            Shape::Capsule {
                a: pose.point([0.0, 0.0, -h]),
                b: pose.point([0.0, 0.0, h]),
                radius: size("radius", *radius, false)?,
            }
        }
        GeometryShape::Mesh { .. } => unreachable!("meshes are fitted, not covered"),
    })
}

/// Spheres (centre, radius) covering `shape` within `max_error`; `None` when more
/// than 4096 would be needed.
pub fn cover(shape: &Shape, max_error: f64) -> Option<Vec<([f64; 3], f64)>> {
    match *shape {
        Shape::Sphere { center, radius } => Some(vec![(center, radius)]),
        Shape::Capsule { a, b, radius } => {
            let len = (0..3).map(|i| (b[i] - a[i]).powi(2)).sum::<f64>().sqrt();
            let step = 2.0 * ((radius + max_error).powi(2) - radius * radius).sqrt();
            let gaps = (len / step).ceil().max(if len > 0.0 { 1.0 } else { 0.0 });
            if gaps as usize + 1 > MAX_SPHERES {
                return None;
            }
            let s = if gaps > 0.0 { len / gaps } else { 0.0 };
            let r = (radius * radius + 0.25 * s * s).sqrt();
            Some(
                (0..=gaps as usize)
                    .map(|k| {
                        let t = if gaps > 0.0 { k as f64 / gaps } else { 0.0 };
                        (std::array::from_fn(|i| a[i] + t * (b[i] - a[i])), r)
                    })
                    .collect(),
            )
        }
        Shape::Cuboid { half, pose } => grid(shape, half, &pose, max_error),
        Shape::Cylinder {
            radius,
            half_height,
            pose,
        } => polar(radius, half_height, &pose, max_error),
        Shape::HalfSpace { .. } => None,
    }
}

/// The cover of a cylinder (radius `r`, half height `h`, along `pose`'s z) by polar
/// cells: slabs along the axis, rings, and sectors in each ring (as many as its
/// outer arc needs), each circumscribed by a sphere about the cell's middle, the
/// count refined along the cell's longest extent.
fn polar(r: f64, h: f64, pose: &Iso, max_error: f64) -> Option<Vec<([f64; 3], f64)>> {
    let (mut slabs, mut rings, mut sectors) = (1usize, 1usize, 1usize);
    loop {
        let c = h / slabs as f64;
        let mut out = Vec::new();
        let mut worst = f64::NEG_INFINITY;
        for j in 0..rings {
            let (r0, r1) = (
                r * j as f64 / rings as f64,
                r * (j + 1) as f64 / rings as f64,
            );
            let n = (sectors * (j + 1)).div_ceil(rings).max(1);
            let width = std::f64::consts::TAU / n as f64;
            let rm = if n == 1 { 0.0 } else { 0.5 * (r0 + r1) };
            // The farthest point of the cell from its middle is a corner.
            let corner = |rho: f64, phi: f64| {
                let (x, y) = (rho * phi.cos() - rm, rho * phi.sin());
                (x * x + y * y + c * c).sqrt()
            };
            let rad = if n == 1 {
                (r1 * r1 + c * c).sqrt()
            } else {
                let half = 0.5 * width;
                corner(r0, half).max(corner(r1, half))
            };
            // The middle's depth inside the cylinder.
            let depth = (r - rm).min(c);
            worst = worst.max(rad - depth);
            for k in 0..n {
                let phi = width * (k as f64 + 0.5);
                for l in 0..slabs {
                    let z = -h + c * (2 * l + 1) as f64;
                    out.push((pose.point([rm * phi.cos(), rm * phi.sin(), z]), rad));
                }
            }
        }
        if worst <= max_error {
            return Some(out);
        }
        let extents = [
            2.0 * c,
            r / rings as f64,
            std::f64::consts::TAU * r / sectors as f64,
        ];
        match (0..3).max_by(|&x, &y| extents[x].total_cmp(&extents[y])) {
            Some(0) => slabs += 1,
            Some(1) => rings += 1,
            _ => sectors += 1,
        }
        if out.len() > MAX_SPHERES {
            return None;
        }
    }
}

/// The grid cover of a box whose half extents in `pose` are `half`.
fn grid(shape: &Shape, half: [f64; 3], pose: &Iso, max_error: f64) -> Option<Vec<([f64; 3], f64)>> {
    let mut k = [1usize; 3];
    loop {
        let a: [f64; 3] = std::array::from_fn(|i| half[i] / k[i] as f64);
        let r = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        let mut out = Vec::new();
        let mut worst = f64::NEG_INFINITY;
        for i in 0..k[0] {
            for j in 0..k[1] {
                for l in 0..k[2] {
                    let at = |n: usize, c: usize| -half[c] + a[c] * (2 * n + 1) as f64;
                    let c = pose.point([at(i, 0), at(j, 1), at(l, 2)]);
                    let d = shape.distance(c);
                    // The cell meets the shape only if its circumscribed ball does.
                    if d <= r {
                        worst = worst.max(r + d);
                        out.push((c, r));
                    }
                }
            }
        }
        if worst <= max_error {
            return Some(out);
        }
        let longest = (0..3).max_by(|&x, &y| a[x].total_cmp(&a[y])).unwrap_or(0);
        k[longest] += 1;
        if k[0] * k[1] * k[2] > MAX_SPHERES {
            return None;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Samples points of a shape's bounding box: those inside the shape must be in
    /// some sphere, and every sphere's farthest point along a few directions within
    /// `max_error` of the shape.
    fn check(shape: &Shape, lo: [f64; 3], hi: [f64; 3], max_error: f64) -> usize {
        let s = cover(shape, max_error).unwrap();
        let mut rng = 7u64;
        let mut next = || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..20000 {
            let p: [f64; 3] = std::array::from_fn(|i| lo[i] + (hi[i] - lo[i]) * next());
            if shape.distance(p) <= 0.0 {
                let inside = s.iter().any(|(c, r)| {
                    (0..3).map(|i| (p[i] - c[i]).powi(2)).sum::<f64>().sqrt() <= r + 1e-12
                });
                assert!(inside, "{p:?} of {shape:?} not covered");
            }
        }
        for (c, r) in &s {
            for _ in 0..50 {
                let u: [f64; 3] = std::array::from_fn(|_| next() - 0.5);
                let n = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
                let p: [f64; 3] = std::array::from_fn(|i| c[i] + r * u[i] / n);
                assert!(
                    shape.distance(p) <= max_error + 1e-12,
                    "{p:?} beyond {max_error}"
                );
            }
        }
        s.len()
    }

    #[test]
    fn covers_hold_every_point_and_stay_within_the_error() {
        let pose = Iso::from_xyz_rpy([0.1, -0.2, 0.3], [0.3, -0.5, 1.1]);
        let boxed = Shape::Cuboid {
            half: [0.05, 0.1, 0.02],
            pose,
        };
        let (lo, hi) = ([-0.3, -0.5, 0.0], [0.5, 0.1, 0.6]);
        for e in [0.005, 0.02, 0.05] {
            check(&boxed, lo, hi, e);
        }
        let disc = Shape::Cylinder {
            radius: 0.12,
            half_height: 0.01,
            pose,
        };
        let rod = Shape::Cylinder {
            radius: 0.03,
            half_height: 0.2,
            pose,
        };
        let capsule = Shape::Capsule {
            a: [0.0, 0.0, 0.0],
            b: [0.2, 0.1, -0.1],
            radius: 0.04,
        };
        for e in [0.01, 0.03] {
            check(&disc, lo, hi, e);
            check(&rod, lo, hi, e);
            check(&capsule, [-0.1, -0.1, -0.2], [0.3, 0.2, 0.1], e);
        }
        // A cube within (√3 − 1)·h of its half side h is one sphere; tighter takes more.
        let cube = Shape::Cuboid {
            half: [0.05; 3],
            pose: Iso::IDENTITY,
        };
        assert_eq!(cover(&cube, 0.0367).unwrap().len(), 1);
        assert_eq!(cover(&cube, 0.02).unwrap().len(), 8);
        assert!(cover(&cube, 1e-6).is_none(), "too many spheres");
    }
}
