//! The world's primitives and their signed distances: the distance from a point to
//! the primitive's surface, negative inside (exact for every shape).

use crate::math::Iso;

/// The largest coordinate or size of the world (metres, robot units): a value
/// beyond it is refused as a typo.
pub const MAX_EXTENT: f64 = 1e4;

/// An obstacle of the world in the robot's base frame: the shapes of a world file
/// as a user gives them (`antik::Collision::with_obstacle`), checked and made a
/// [`Shape`] by [`Obstacle::to_shape`], which the world-file reader calls too.
#[derive(Clone, Debug, PartialEq)]
pub enum Obstacle {
    /// A box of these dimensions about `pose`'s origin, along its axes.
    Cuboid {
        /// Its dimensions.
        dims: [f64; 3],
        /// Its pose (rigid).
        pose: glam::DAffine3,
    },
    /// A ball.
    Sphere {
        /// Its centre.
        position: [f64; 3],
        /// Its radius.
        radius: f64,
    },
    /// The points within `radius` of the segment from `base` to `tip`.
    Capsule {
        /// One end of the axis.
        base: [f64; 3],
        /// The other end.
        tip: [f64; 3],
        /// Its radius.
        radius: f64,
    },
    /// A solid cylinder along `pose`'s z axis, centred on its origin.
    Cylinder {
        /// Its radius.
        radius: f64,
        /// Its height.
        height: f64,
        /// Its pose (rigid).
        pose: glam::DAffine3,
    },
    /// The solid behind the plane through `point` whose outward normal is `normal`
    /// (a floor, a table top).
    HalfSpace {
        /// The outward normal (any length but zero).
        normal: [f64; 3],
        /// A point of the plane.
        point: [f64; 3],
    },
}

impl Obstacle {
    /// The shape it is, after the one check of every obstacle (a world file's and
    /// a user's): every value finite within ±[`MAX_EXTENT`], every size positive,
    /// every pose rigid, a normal not zero. The error: the field at fault (`radius`,
    /// `dims[1]`, `pose`, …) and why.
    pub fn to_shape(&self) -> Result<Shape, (String, String)> {
        let bad = |field: &str, why: String| (field.to_string(), why);
        let finite = |field: &str, v: &[f64]| match v
            .iter()
            .find(|x| !x.is_finite() || x.abs() > MAX_EXTENT)
        {
            Some(x) => Err(bad(
                field,
                format!(
                    "{} is not a finite number within ±{MAX_EXTENT:e}",
                    crate::text::num(*x)
                ),
            )),
            None => Ok(()),
        };
        let positive = |field: &str, v: f64| {
            finite(field, &[v])?;
            if v > 0.0 {
                Ok(v)
            } else {
                Err(bad(
                    field,
                    format!("{} must be positive", crate::text::num(v)),
                ))
            }
        };
        let rigid = |p: &glam::DAffine3| -> Result<Iso, (String, String)> {
            let iso = Iso::from(*p);
            finite("pose", &iso.r.concat())?;
            finite("pose", &iso.t)?;
            match iso.not_rigid(1e-6) {
                Some(why) => Err(bad("pose", why)),
                None => Ok(iso),
            }
        };
        Ok(match *self {
            Obstacle::Cuboid { dims, pose } => Shape::Cuboid {
                half: {
                    finite("dims", &dims)?;
                    if let Some(k) = dims.iter().position(|d| *d <= 0.0) {
                        return Err(bad(&format!("dims[{k}]"), "must be positive".into()));
                    }
                    dims.map(|d| 0.5 * d)
                },
                pose: rigid(&pose)?,
            },
            Obstacle::Sphere { position, radius } => {
                finite("position", &position)?;
                Shape::Sphere {
                    center: position,
                    radius: positive("radius", radius)?,
                }
            }
            Obstacle::Capsule { base, tip, radius } => {
                finite("base", &base)?;
                finite("tip", &tip)?;
                Shape::Capsule {
                    a: base,
                    b: tip,
                    radius: positive("radius", radius)?,
                }
            }
            Obstacle::Cylinder {
                radius,
                height,
                pose,
            } => Shape::Cylinder {
                radius: positive("radius", radius)?,
                half_height: 0.5 * positive("height", height)?,
                pose: rigid(&pose)?,
            },
            Obstacle::HalfSpace { normal, point } => {
                finite("normal", &normal)?;
                finite("point", &point)?;
                let n =
                    (normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]).sqrt();
                if n < 1e-9 {
                    return Err(bad("normal", "must be a non-zero vector".into()));
                }
                Shape::HalfSpace {
                    normal: normal.map(|v| v / n),
                    point,
                }
            }
        })
    }
}

/// A primitive of the world, in the robot's base frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// A box: half its dimensions, about its pose's origin, along its pose's axes.
    Cuboid {
        /// Half the dimensions.
        half: [f64; 3],
        /// Its pose (the box's frame in the base frame).
        pose: Iso,
    },
    /// A ball.
    Sphere {
        /// Its centre.
        center: [f64; 3],
        /// Its radius.
        radius: f64,
    },
    /// The points within `radius` of the segment from `a` to `b` (base frame).
    Capsule {
        /// One end of the axis.
        a: [f64; 3],
        /// The other end.
        b: [f64; 3],
        /// Its radius.
        radius: f64,
    },
    /// A solid cylinder along its pose's z axis, centred on its pose's origin.
    Cylinder {
        /// Its radius.
        radius: f64,
        /// Half its height.
        half_height: f64,
        /// Its pose.
        pose: Iso,
    },
    /// The half-space below a plane (a floor, a table top): the points `p` with
    /// `normal · (p − point) < 0` are inside.
    HalfSpace {
        /// The plane's unit normal, pointing out of the solid.
        normal: [f64; 3],
        /// A point of the plane.
        point: [f64; 3],
    },
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// The point `p` of the base frame in the frame `pose`.
fn local(pose: &Iso, p: [f64; 3]) -> [f64; 3] {
    let d = sub(p, pose.t);
    let r = &pose.r;
    std::array::from_fn(|i| r[0][i] * d[0] + r[1][i] * d[1] + r[2][i] * d[2])
}

impl Shape {
    /// A ball holding the shape (centre, radius), `None` for a half-space: a point
    /// at distance `e` from the centre is at least `e − radius` from the shape.
    pub fn bound(&self) -> Option<([f64; 3], f64)> {
        match self {
            Shape::Cuboid { half, pose } => Some((pose.t, norm(*half))),
            Shape::Sphere { center, radius } => Some((*center, *radius)),
            Shape::Capsule { a, b, radius } => Some((
                std::array::from_fn(|i| 0.5 * (a[i] + b[i])),
                0.5 * norm(sub(*b, *a)) + radius,
            )),
            Shape::Cylinder {
                radius,
                half_height,
                pose,
            } => Some((pose.t, (radius * radius + half_height * half_height).sqrt())),
            Shape::HalfSpace { .. } => None,
        }
    }

    /// A wireframe of the shape (segments in the base frame) for pictures: a box's
    /// twelve edges, circles for balls, capsules and cylinders, and for a
    /// half-space a grid square of half-side `extent` around its point.
    pub fn edges(&self, extent: f64) -> Vec<[[f64; 3]; 2]> {
        let mut out = Vec::new();
        // A circle of radius r about `c` in the plane of unit vectors u, v.
        let mut circle = |c: [f64; 3], u: [f64; 3], v: [f64; 3], r: f64| {
            let at = |k: usize| {
                let t = k as f64 * std::f64::consts::TAU / 32.0;
                std::array::from_fn(|i| c[i] + r * (t.cos() * u[i] + t.sin() * v[i]))
            };
            for k in 0..32 {
                out.push([at(k), at(k + 1)]);
            }
        };
        const X: [f64; 3] = [1.0, 0.0, 0.0];
        const Y: [f64; 3] = [0.0, 1.0, 0.0];
        const Z: [f64; 3] = [0.0, 0.0, 1.0];
        match self {
            Shape::Cuboid { half, pose } => {
                let corner = |k: usize| {
                    pose.point(std::array::from_fn(|i| {
                        if k >> i & 1 == 1 { half[i] } else { -half[i] }
                    }))
                };
                for k in 0..8 {
                    for i in 0..3 {
                        if k >> i & 1 == 0 {
                            out.push([corner(k), corner(k | 1 << i)]);
                        }
                    }
                }
            }
            Shape::Sphere { center, radius } => {
                circle(*center, X, Y, *radius);
                circle(*center, X, Z, *radius);
                circle(*center, Y, Z, *radius);
            }
            Shape::Capsule { a, b, radius } => {
                for c in [a, b] {
                    circle(*c, X, Y, *radius);
                    circle(*c, X, Z, *radius);
                    circle(*c, Y, Z, *radius);
                }
                out.push([*a, *b]);
            }
            Shape::Cylinder {
                radius,
                half_height,
                pose,
            } => {
                let (u, v, w) = (pose.vector(X), pose.vector(Y), pose.vector(Z));
                for s in [-1.0, 1.0] {
                    circle(pose.point([0.0, 0.0, s * half_height]), u, v, *radius);
                }
                for d in [u, v] {
                    for s in [-radius, *radius] {
                        let base: [f64; 3] = std::array::from_fn(|i| pose.t[i] + s * d[i]);
                        out.push([
                            std::array::from_fn(|i| base[i] - half_height * w[i]),
                            std::array::from_fn(|i| base[i] + half_height * w[i]),
                        ]);
                    }
                }
            }
            Shape::HalfSpace { normal, point } => {
                // Two unit vectors in the plane.
                let helper = if normal[0].abs() < 0.9 { X } else { Y };
                let cross = |a: [f64; 3], b: [f64; 3]| {
                    [
                        a[1] * b[2] - a[2] * b[1],
                        a[2] * b[0] - a[0] * b[2],
                        a[0] * b[1] - a[1] * b[0],
                    ]
                };
                let u = cross(*normal, helper);
                let u = u.map(|x| x / norm(u));
                let v = cross(*normal, u);
                let at = |a: f64, b: f64| std::array::from_fn(|i| point[i] + a * u[i] + b * v[i]);
                for k in 0..=4 {
                    let t = extent * (k as f64 / 2.0 - 1.0);
                    out.push([at(t, -extent), at(t, extent)]);
                    out.push([at(-extent, t), at(extent, t)]);
                }
            }
        }
        out
    }

    /// The shape moved by the rigid `by`: each of its points `p` becomes `by · p`.
    /// With `by` the inverse of a frame's pose, the same solid in that frame's
    /// coordinates.
    pub fn moved(&self, by: &Iso) -> Shape {
        match self {
            Shape::Cuboid { half, pose } => Shape::Cuboid {
                half: *half,
                pose: by.mul(pose),
            },
            Shape::Sphere { center, radius } => Shape::Sphere {
                center: by.point(*center),
                radius: *radius,
            },
            Shape::Capsule { a, b, radius } => Shape::Capsule {
                a: by.point(*a),
                b: by.point(*b),
                radius: *radius,
            },
            Shape::Cylinder {
                radius,
                half_height,
                pose,
            } => Shape::Cylinder {
                radius: *radius,
                half_height: *half_height,
                pose: by.mul(pose),
            },
            Shape::HalfSpace { normal, point } => Shape::HalfSpace {
                normal: by.vector(*normal),
                point: by.point(*point),
            },
        }
    }

    /// The signed distance from `p` (base frame) to the shape's surface.
    pub fn distance(&self, p: [f64; 3]) -> f64 {
        match self {
            Shape::Cuboid { half, pose } => {
                let l = local(pose, p);
                let q: [f64; 3] = std::array::from_fn(|i| l[i].abs() - half[i]);
                let outside = norm(q.map(|v| v.max(0.0)));
                let inside = q[0].max(q[1]).max(q[2]).min(0.0);
                outside + inside
            }
            Shape::Sphere { center, radius } => norm(sub(p, *center)) - radius,
            Shape::Capsule { a, b, radius } => norm(from_segment(*a, *b, p)) - radius,
            Shape::Cylinder {
                radius,
                half_height,
                pose,
            } => {
                let l = local(pose, p);
                let dr = (l[0] * l[0] + l[1] * l[1]).sqrt() - radius;
                let dz = l[2].abs() - half_height;
                let outside = (dr.max(0.0).powi(2) + dz.max(0.0).powi(2)).sqrt();
                outside + dr.max(dz).min(0.0)
            }
            Shape::HalfSpace { normal, point } => dot(*normal, sub(p, *point)),
        }
    }

    /// The unit gradient of [`Shape::distance`] at `p` (the direction in which the
    /// distance grows fastest): exact where the distance is smooth, and at a point
    /// where it is not (a ball's or a segment's own centre, a box's middle plane)
    /// by central differences of the exact distance.
    pub fn gradient(&self, p: [f64; 3]) -> [f64; 3] {
        let unit = |v: [f64; 3]| {
            let n = norm(v);
            (n > 1e-12).then(|| v.map(|x| x / n))
        };
        let exact = match self {
            Shape::HalfSpace { normal, .. } => return *normal,
            Shape::Sphere { center, .. } => unit(sub(p, *center)),
            Shape::Capsule { a, b, .. } => unit(from_segment(*a, *b, p)),
            Shape::Cuboid { half, pose } => {
                let l = local(pose, p);
                let q: [f64; 3] = std::array::from_fn(|i| l[i].abs() - half[i]);
                let g = if q.iter().any(|&v| v > 0.0) {
                    unit(std::array::from_fn(|i| l[i].signum() * q[i].max(0.0)))
                } else {
                    let k = (0..3).max_by(|&i, &j| q[i].total_cmp(&q[j])).expect("3");
                    let tie = (0..3).any(|i| i != k && q[i] == q[k]);
                    (!tie && l[k] != 0.0)
                        .then(|| std::array::from_fn(|i| if i == k { l[k].signum() } else { 0.0 }))
                };
                g.map(|g| turn(pose, g))
            }
            Shape::Cylinder {
                radius,
                half_height,
                pose,
            } => {
                let l = local(pose, p);
                let rho = (l[0] * l[0] + l[1] * l[1]).sqrt();
                let (dr, dz) = (rho - radius, l[2].abs() - half_height);
                let radial = (rho > 1e-12).then(|| [l[0] / rho, l[1] / rho]);
                let g = match radial {
                    _ if dr > 0.0 || dz > 0.0 => radial.map(|[x, y]| {
                        let (a, b) = (dr.max(0.0), dz.max(0.0));
                        let n = (a * a + b * b).sqrt();
                        [x * a / n, y * a / n, l[2].signum() * b / n]
                    }),
                    _ if dz > dr && l[2] != 0.0 => Some([0.0, 0.0, l[2].signum()]),
                    Some([x, y]) if dr > dz => Some([x, y, 0.0]),
                    _ => None,
                };
                g.map(|g| turn(pose, g))
            }
        };
        exact.unwrap_or_else(|| self.numeric_gradient(p))
    }

    /// The unit gradient of [`Shape::distance`] by central differences.
    fn numeric_gradient(&self, p: [f64; 3]) -> [f64; 3] {
        let h = 1e-7;
        let g: [f64; 3] = std::array::from_fn(|i| {
            let (mut a, mut b) = (p, p);
            a[i] += h;
            b[i] -= h;
            (self.distance(a) - self.distance(b)) / (2.0 * h)
        });
        let n = norm(g);
        if n > 1e-12 {
            g.map(|v| v / n)
        } else {
            [0.0, 0.0, 1.0]
        }
    }
}

/// The vector to `p` from its nearest point on the segment `a`–`b`.
fn from_segment(a: [f64; 3], b: [f64; 3], p: [f64; 3]) -> [f64; 3] {
    let (ab, ap) = (sub(b, a), sub(p, a));
    let len2 = dot(ab, ab);
    let t = if len2 > 0.0 {
        (dot(ap, ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    sub(ap, ab.map(|v| v * t))
}

/// The direction `v` of the frame `pose` in the base frame.
fn turn(pose: &Iso, v: [f64; 3]) -> [f64; 3] {
    let r = &pose.r;
    std::array::from_fn(|i| r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2])
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    /// A box, a cylinder (both at `pose`), a ball and a capsule.
    fn solids(pose: Iso) -> [Shape; 4] {
        [
            Shape::Cuboid {
                half: [0.2, 0.1, 0.3],
                pose,
            },
            Shape::Cylinder {
                radius: 0.15,
                half_height: 0.25,
                pose,
            },
            Shape::Sphere {
                center: [0.1, 0.2, 0.3],
                radius: 0.2,
            },
            Shape::Capsule {
                a: [0.0, 0.0, 0.0],
                b: [0.3, 0.1, 0.4],
                radius: 0.1,
            },
        ]
    }

    #[test]
    fn a_moved_shape_keeps_every_distance() {
        let by = Iso::from_xyz_rpy([0.4, -1.2, 0.3], [0.3, -0.7, 2.1]);
        let pose = Iso::from_xyz_rpy([0.1, 0.2, -0.3], [1.0, 0.2, -0.4]);
        let mut shapes = solids(pose).to_vec();
        shapes.push(Shape::HalfSpace {
            normal: [0.0, 0.6, 0.8],
            point: [0.1, 0.0, 0.2],
        });
        let mut rng = crate::math::SplitMix64(7);
        let mut u = || rng.f64() * 2.0 - 1.0;
        for s in &shapes {
            let m = s.moved(&by);
            for _ in 0..500 {
                let p = [u(), u(), u()];
                assert_abs_diff_eq!(s.distance(p), m.distance(by.point(p)), epsilon = 1e-12);
            }
            // Back again: the inverse undoes it.
            let back = m.moved(&by.inverse());
            let p = [0.3, -0.2, 0.1];
            assert_abs_diff_eq!(s.distance(p), back.distance(p), epsilon = 1e-12);
        }
    }

    #[test]
    fn exact_gradients_match_central_differences() {
        let pose = Iso {
            r: [[0.36, 0.48, -0.8], [-0.8, 0.6, 0.0], [0.48, 0.64, 0.6]],
            t: [0.3, -0.2, 0.5],
        };
        let shapes = solids(pose);
        let mut rng = crate::math::SplitMix64(0x2545_f491_4f6c_dd1d);
        let mut u = || rng.f64();
        for s in &shapes {
            for _ in 0..2000 {
                let p = [u() - 0.2, u() - 0.7, u()];
                let (a, b) = (s.gradient(p), s.numeric_gradient(p));
                // Away from the creases (where the numeric one straddles two sides).
                let h = 1e-5;
                let smooth = (0..3).all(|i| {
                    let (mut q, mut r) = (p, p);
                    q[i] += h;
                    r[i] -= h;
                    let second = s.distance(q) + s.distance(r) - 2.0 * s.distance(p);
                    second.abs() < 1e-6
                });
                if smooth {
                    assert!(norm(sub(a, b)) < 1e-5, "{s:?} at {p:?}: {a:?} {b:?}");
                }
                assert!((norm(a) - 1.0).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn distances_by_hand() {
        let boxed = Shape::Cuboid {
            half: [0.5, 0.25, 0.1],
            pose: Iso::trans(1.0, 0.0, 0.0),
        };
        assert_abs_diff_eq!(boxed.distance([2.0, 0.0, 0.0]), 0.5, epsilon = 1e-12);
        assert_abs_diff_eq!(boxed.distance([1.0, 0.0, 0.0]), -0.1, epsilon = 1e-12);
        // From a corner: the Euclidean distance to it.
        assert_abs_diff_eq!(
            boxed.distance([2.5, 1.25, 0.1]),
            (1.0f64 + 1.0).sqrt(),
            epsilon = 1e-12
        );
        let turned = Shape::Cuboid {
            half: [0.5, 0.25, 0.1],
            pose: Iso::rot_z(std::f64::consts::FRAC_PI_2),
        };
        assert_abs_diff_eq!(turned.distance([0.0, 1.0, 0.0]), 0.5, epsilon = 1e-12);
        let cap = Shape::Capsule {
            a: [0.0; 3],
            b: [0.0, 0.0, 1.0],
            radius: 0.1,
        };
        assert_abs_diff_eq!(cap.distance([0.3, 0.0, 0.5]), 0.2, epsilon = 1e-12);
        assert_abs_diff_eq!(cap.distance([0.0, 0.0, 1.5]), 0.4, epsilon = 1e-12);
        let cyl = Shape::Cylinder {
            radius: 0.2,
            half_height: 0.5,
            pose: Iso::IDENTITY,
        };
        assert_abs_diff_eq!(cyl.distance([0.5, 0.0, 0.0]), 0.3, epsilon = 1e-12);
        assert_abs_diff_eq!(cyl.distance([0.0, 0.0, 0.8]), 0.3, epsilon = 1e-12);
        assert_abs_diff_eq!(cyl.distance([0.5, 0.0, 0.9]), 0.5, epsilon = 1e-12);
        assert_abs_diff_eq!(cyl.distance([0.1, 0.0, 0.0]), -0.1, epsilon = 1e-12);
        let floor = Shape::HalfSpace {
            normal: [0.0, 0.0, 1.0],
            point: [0.0, 0.0, -0.1],
        };
        assert_abs_diff_eq!(floor.distance([3.0, 4.0, 0.4]), 0.5, epsilon = 1e-12);
        let g = boxed.gradient([2.0, 0.0, 0.0]);
        assert_abs_diff_eq!(g[0], 1.0, epsilon = 1e-6);
    }
}
