//! Collision models from files, and holds.

use crate::args::*;
use crate::error::*;
use crate::*;
use antik::Collision;
use std::ffi::{CString, c_char};
use std::path::PathBuf;

/// A collision model: the robot's spheres and the world (opaque).
pub struct AntikCollision {
    pub(crate) collision: Collision,
}

/// A collision model for `robot` from a sphere file (cuRobo's schema; NULL: spheres
/// made from the URDF's geometry: its `<collision>` primitives covered and its
/// meshes fitted) and a world file (NULL: no obstacles), or NULL. Meshes are found
/// beside the URDF and through `ROS_PACKAGE_PATH`; [`antik_collision_from_files_ex`]
/// takes package folders, an SRDF and the fit's error too.
///
/// # Safety
/// `robot` is a live robot; `spheres` and `world` are NULL or NUL-terminated strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn antik_collision_from_files(
    robot: *const AntikRobot,
    spheres: *const c_char,
    world: *const c_char,
) -> *mut AntikCollision {
    handle(|| {
        use antik::CollisionSource as Src;
        // SAFETY: as the caller's.
        let (r, spheres, world) = unsafe {
            (
                borrow(robot, "robot")?,
                optional(spheres, "spheres")?,
                optional(world, "world")?,
            )
        };
        let loaded = Collision::from_sources(
            &r.robot,
            spheres.map(|p| Src::File(p.as_ref())),
            world.map(|p| Src::File(p.as_ref())),
        )?;
        let (collision, _) = loaded.ok_or_else(|| invalid("spheres and world: both NULL"))?;
        Ok(AntikCollision { collision })
    })
}

/// [`antik_collision_from_files`] with MoveIt's other inputs: `srdf` (NULL: none;
/// its `<disable_collisions>` pairs are not checked for self-collision, and with
/// neither spheres nor world the model checks self-collision alone),
/// `package_paths` (`n_package_paths` strings `NAME=DIR`, where `package://NAME/…`
/// mesh names point, each folder existing, no name twice), and `max_error` (how
/// far spheres made from the URDF's geometry may reach beyond it, metres; 0: the
/// defaults, 0.02 for primitives and 0.01 for meshes). NULL on failure.
///
/// # Safety
/// As [`antik_collision_from_files`]; `srdf` is NULL or a NUL-terminated string,
/// `package_paths` NULL (with `n_package_paths` 0) or `n_package_paths` of them.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn antik_collision_from_files_ex(
    robot: *const AntikRobot,
    spheres: *const c_char,
    world: *const c_char,
    srdf: *const c_char,
    package_paths: *const *const c_char,
    n_package_paths: usize,
    max_error: f64,
) -> *mut AntikCollision {
    handle(|| {
        use antik::CollisionSource as Src;
        // SAFETY: as the caller's.
        let (r, spheres, world, srdf) = unsafe {
            (
                borrow(robot, "robot")?,
                optional(spheres, "spheres")?,
                optional(world, "world")?,
                optional(srdf, "srdf")?,
            )
        };
        let mut opts = Collision::geometry_options(&r.robot);
        if max_error != 0.0 {
            if !(max_error.is_finite() && max_error > 0.0) {
                return Err(invalid(format!(
                    "max_error {max_error}: need 0 (the defaults) or a positive distance"
                )));
            }
            opts.primitive_error = max_error;
            opts.mesh_error = max_error;
        }
        // SAFETY: as the caller's.
        opts.paths.packages = unsafe { packages(package_paths, n_package_paths) }?;
        if let Some(f) = srdf {
            opts.ignore = Some(Collision::srdf_pairs(&r.robot, f.as_ref())?);
        }
        let collision = match (spheres, world) {
            (None, None) if srdf.is_some() => Collision::from_geometry(&r.robot, &opts, None)?.0,
            (None, None) => return Err(invalid("spheres, world and srdf: all NULL")),
            (s, w) => {
                let loaded = Collision::from_sources_with(
                    &r.robot,
                    s.map(|p| Src::File(p.as_ref())),
                    w.map(|p| Src::File(p.as_ref())),
                    &opts,
                )?;
                let c = loaded.expect("a sphere file or a world").0;
                match (&opts.ignore, s) {
                    (Some(pairs), Some(_)) => c.ignoring(pairs),
                    _ => c,
                }
            }
        };
        Ok(AntikCollision { collision })
    })
}

/// The `n` strings `NAME=DIR` at `p` as package folders: each folder existing, no
/// name twice (NULL with `n` 0: none).
///
/// # Safety
/// `p` is NULL (with `n` 0) or points to `n` NUL-terminated strings.
unsafe fn packages(p: *const *const c_char, n: usize) -> Result<Vec<(String, PathBuf)>, Fail> {
    let names: &[*const c_char] = match n {
        0 => &[],
        // SAFETY: as the caller's.
        n => unsafe { slice(p, n, "package_paths") }?,
    };
    let mut out: Vec<(String, PathBuf)> = Vec::new();
    for (k, &p) in names.iter().enumerate() {
        // SAFETY: as the caller's.
        let pair = unsafe { text(p, &format!("package_paths[{k}]")) }?;
        let (name, dir) = pair
            .split_once('=')
            .ok_or_else(|| invalid(format!("package_paths[{k}] `{pair}`: expected NAME=DIR")))?;
        if out.iter().any(|(n, _)| n == name) {
            return Err(invalid(format!("package_paths[{k}]: `{name}` given twice")));
        }
        if !std::path::Path::new(dir).is_dir() {
            return Err(invalid(format!("package_paths[{k}]: `{dir}` is no folder")));
        }
        out.push((name.to_string(), dir.into()));
    }
    Ok(out)
}

/// The clearance of `n` joint vectors of `robot` (`q`: n·dof values, all joints)
/// with `collision`, as `antik clearance` measures it: `distance_out[i]` (robot
/// units, signed: below 0 is a collision; NaN where there is nothing to check)
/// and, unless NULL, `free_out[i]` (1: collision-free, buffers counted; 0: not).
/// A vector that is not dof finite values fails the call, its index named.
///
/// # Safety
/// `collision` and `robot` are live handles; `q` holds n·dof readable doubles,
/// `distance_out` n writable doubles, `free_out` NULL or n writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn antik_clearance(
    collision: *const AntikCollision,
    robot: *const AntikRobot,
    q: *const f64,
    n: usize,
    distance_out: *mut f64,
    free_out: *mut u8,
) -> i32 {
    code(|| {
        // SAFETY: as the caller's.
        let (c, r) = unsafe { (borrow(collision, "collision")?, borrow(robot, "robot")?) };
        let dof = r.robot.dof();
        let len = n.checked_mul(dof).ok_or_else(|| invalid("n: too large"))?;
        // SAFETY: as the caller's.
        let q = unsafe { slice(q, len, "q") }?;
        let distance = unsafe { slice_mut(distance_out, n, "distance_out") }?;
        let mut free = if free_out.is_null() {
            None
        } else {
            // SAFETY: as the caller's.
            Some(unsafe { slice_mut(free_out, n, "free_out") }?)
        };
        for (i, row) in q.chunks(dof.max(1)).take(n).enumerate() {
            let at = |e: antik::Error| invalid(format!("q row {i}: {e}"));
            let (k, ok) = c.collision.check(&r.robot, row).map_err(at)?;
            distance[i] = k.map_or(f64::NAN, |k| k.distance);
            if let Some(f) = free.as_deref_mut() {
                f[i] = u8::from(ok);
            }
        }
        Ok(())
    })
}

/// A sphere model of `robot` as `antik spheres` writes it, to the byte (cuRobo's
/// YAML, its comment naming the command): `source` `"collision"` (the URDF's
/// geometry: primitives covered, meshes fitted within `max_error`, 0: 0.02 m and
/// 0.01 m), `"links"` (spheres of `radius` along the links, 0: 0.06) or NULL /
/// `"auto"` (the geometry when the robot has any); `srdf` (NULL: none; geometry
/// only) and `package_paths` as [`antik_collision_from_files_ex`]'s; `samples`
/// random configurations for the ignore list (0: 2000). A NUL-terminated string
/// to free with [`antik_string_free`], or NULL (the message names the option at
/// fault).
///
/// # Safety
/// `robot` is a live robot; `source` and `srdf` NULL or NUL-terminated strings;
/// `package_paths` as [`antik_collision_from_files_ex`]'s.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn antik_spheres(
    robot: *const AntikRobot,
    source: *const c_char,
    radius: f64,
    max_error: f64,
    srdf: *const c_char,
    package_paths: *const *const c_char,
    n_package_paths: usize,
    samples: usize,
) -> *mut c_char {
    let made = guard(|| {
        // SAFETY: as the caller's.
        let (r, source, srdf) = unsafe {
            (
                borrow(robot, "robot")?,
                optional(source, "source")?,
                optional(srdf, "srdf")?,
            )
        };
        let defaults = antik::SphereOptions::default();
        let opts = antik::SphereOptions {
            from: match source {
                None => antik::SphereSource::Auto,
                Some(s) => s.parse().map_err(|why| invalid(format!("source {why}")))?,
            },
            radius: if radius == 0.0 {
                defaults.radius
            } else {
                radius
            },
            max_error: (max_error != 0.0).then_some(max_error),
            // SAFETY: as the caller's.
            package_paths: unsafe { packages(package_paths, n_package_paths) }?,
            srdf: srdf.map(PathBuf::from),
            samples: if samples == 0 {
                defaults.samples
            } else {
                samples
            },
            made_by: None,
        };
        let file = Collision::sphere_file(&r.robot, &opts)?;
        CString::new(file.yaml).map_err(|_| invalid("the sphere file holds a NUL"))
    });
    match made {
        Ok(s) => s.into_raw(),
        Err(_) => std::ptr::null_mut(),
    }
}

/// Frees a string antik returned ([`antik_spheres`]; NULL: nothing).
///
/// # Safety
/// `s` is NULL or a string from antik not freed before.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn antik_string_free(s: *mut c_char) {
    if !s.is_null() {
        // SAFETY: a string from CString::into_raw, freed once.
        drop(unsafe { CString::from_raw(s) });
    }
}

/// The robot with a joint beside its chain (a finger below the tip) held at
/// `value` instead of 0 (its links' geometry is checked there), or NULL (a joint it
/// does not have beside the chain, a value outside the joint's limits).
///
/// # Safety
/// `robot` is a live robot; `joint` a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn antik_robot_with_hold(
    robot: *const AntikRobot,
    joint: *const c_char,
    value: f64,
) -> *mut AntikRobot {
    handle(|| {
        // SAFETY: as the caller's.
        let (r, joint) = unsafe { (borrow(robot, "robot")?, text(joint, "joint")?) };
        Ok(AntikRobot {
            robot: r.robot.with_holds(&[(joint.to_string(), value)])?,
        })
    })
}

/// Frees a collision model (NULL: nothing).
///
/// # Safety
/// `collision` is NULL or a model not freed before.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn antik_collision_free(collision: *mut AntikCollision) {
    if !collision.is_null() {
        // SAFETY: a handle from Box::into_raw, freed once.
        drop(unsafe { Box::from_raw(collision) });
    }
}
