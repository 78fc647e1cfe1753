//! Collision models from files, and holds.

use crate::args::*;
use crate::error::*;
use crate::*;
use antik::Collision;
use std::ffi::c_char;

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
        let names: &[*const c_char] = match n_package_paths {
            0 => &[],
            n => unsafe { slice(package_paths, n, "package_paths") }?,
        };
        for (k, &p) in names.iter().enumerate() {
            let pair = unsafe { text(p, &format!("package_paths[{k}]")) }?;
            let (name, dir) = pair.split_once('=').ok_or_else(|| {
                invalid(format!("package_paths[{k}] `{pair}`: expected NAME=DIR"))
            })?;
            if opts.paths.packages.iter().any(|(n, _)| n == name) {
                return Err(invalid(format!("package_paths[{k}]: `{name}` given twice")));
            }
            if !std::path::Path::new(dir).is_dir() {
                return Err(invalid(format!("package_paths[{k}]: `{dir}` is no folder")));
            }
            opts.paths.packages.push((name.to_string(), dir.into()));
        }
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
