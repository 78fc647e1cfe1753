//! Robots: built-in, TOML or URDF; FK, limits and sampled poses.

use crate::args::*;
use crate::error::*;
use antik::Robot;
use glam::DAffine3;
use std::ffi::c_char;

/// A robot (opaque).
pub struct AntikRobot {
    pub(crate) robot: Robot,
}

/// A built-in robot by name (`antik robots` lists them), or NULL.
///
/// # Safety
/// `name` is a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn antik_robot_builtin(name: *const c_char) -> *mut AntikRobot {
    handle(|| {
        // SAFETY: as the caller's.
        let name = unsafe { text(name, "name") }?;
        Ok(AntikRobot {
            robot: Robot::builtin(name)?,
        })
    })
}

/// A robot from a TOML DH file, or NULL.
///
/// # Safety
/// `path` is a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn antik_robot_from_toml(path: *const c_char) -> *mut AntikRobot {
    handle(|| {
        // SAFETY: as the caller's.
        let path = unsafe { text(path, "path") }?;
        Ok(AntikRobot {
            robot: Robot::from_toml(path)?,
        })
    })
}

/// A robot from a URDF file: the chain from `base` to `tip` (each NULL for the
/// root link and the single leaf), or NULL.
///
/// # Safety
/// `path` is a NUL-terminated string; `base` and `tip` are NULL or such strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn antik_robot_from_urdf(
    path: *const c_char,
    base: *const c_char,
    tip: *const c_char,
) -> *mut AntikRobot {
    handle(|| {
        // SAFETY: as the caller's.
        let (path, base, tip) = unsafe {
            (
                text(path, "path")?,
                optional(base, "base")?,
                optional(tip, "tip")?,
            )
        };
        Ok(AntikRobot {
            robot: Robot::from_urdf_with(path, base, tip)?,
        })
    })
}

/// A robot from URDF text (`base`, `tip` as [`antik_robot_from_urdf`]), or NULL.
///
/// # Safety
/// `urdf` is a NUL-terminated string; `base` and `tip` are NULL or such strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn antik_robot_from_urdf_string(
    urdf: *const c_char,
    base: *const c_char,
    tip: *const c_char,
) -> *mut AntikRobot {
    handle(|| {
        // SAFETY: as the caller's.
        let (urdf, base, tip) = unsafe {
            (
                text(urdf, "urdf")?,
                optional(base, "base")?,
                optional(tip, "tip")?,
            )
        };
        Ok(AntikRobot {
            robot: Robot::from_urdf_str(urdf, base, tip, "URDF text")?,
        })
    })
}

/// Frees a robot (NULL: nothing).
///
/// # Safety
/// `robot` is NULL or a robot not freed before.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn antik_robot_free(robot: *mut AntikRobot) {
    if !robot.is_null() {
        // SAFETY: a handle from Box::into_raw, freed once.
        drop(unsafe { Box::from_raw(robot) });
    }
}

/// The robot's number of joints (0 for NULL).
///
/// # Safety
/// `robot` is NULL or a live robot.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn antik_robot_dof(robot: *const AntikRobot) -> usize {
    // SAFETY: as the caller's.
    unsafe { robot.as_ref() }.map_or(0, |r| r.robot.dof())
}

/// Writes the robot's joint limits, `[lower, upper]` a joint, into `out` (2·dof
/// values).
///
/// # Safety
/// `robot` is a live robot; `out` holds 2·dof writable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn antik_robot_limits(robot: *const AntikRobot, out: *mut f64) -> i32 {
    code(|| {
        // SAFETY: as the caller's.
        let r = unsafe { borrow(robot, "robot") }?;
        let out = unsafe { slice_mut(out, 2 * r.robot.dof(), "out") }?;
        for (o, l) in out.chunks_mut(2).zip(r.robot.limits()) {
            o.copy_from_slice(&l);
        }
        Ok(())
    })
}

/// The robot with its tool frame (a torch's tip, a gripper's TCP) at `pose` (7
/// values `x y z qw qx qy qz`) in the frame of `link`, a link that moves with the
/// last joint, or NULL (a link it lacks or before the last joint, a pose not finite
/// or not a unit quaternion; the message names the link).
///
/// # Safety
/// `robot` is a live robot; `link` a NUL-terminated string; `pose` 7 readable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn antik_robot_with_tool(
    robot: *const AntikRobot,
    link: *const c_char,
    pose: *const f64,
) -> *mut AntikRobot {
    handle(|| {
        // SAFETY: as the caller's.
        let (r, link, pose) = unsafe {
            (
                borrow(robot, "robot")?,
                text(link, "link")?,
                slice(pose, 7, "pose")?,
            )
        };
        let pose: [f64; 7] = pose.try_into().expect("7 values");
        Ok(AntikRobot {
            robot: r.robot.with_tool(link, &pose)?,
        })
    })
}

/// The tool poses of `n` joint vectors (`q`: n·dof values) as row-major 4×4
/// matrices into `out` (n·16 values).
///
/// # Safety
/// `robot` is a live robot; `q` holds n·dof readable doubles, `out` n·16 writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn antik_fk(
    robot: *const AntikRobot,
    q: *const f64,
    n: usize,
    out: *mut f64,
) -> i32 {
    code(|| {
        // SAFETY: as the caller's.
        let r = unsafe { borrow(robot, "robot") }?;
        let dof = r.robot.dof();
        let len = n.checked_mul(dof).ok_or_else(|| invalid("n: too large"))?;
        let q = unsafe { slice(q, len, "q") }?;
        let out = unsafe {
            slice_mut(
                out,
                n.checked_mul(16).ok_or_else(|| invalid("n: too large"))?,
                "out",
            )
        }?;
        for (row, m) in q.chunks(dof).zip(out.chunks_mut(16)) {
            m.copy_from_slice(&matrix(&r.robot.fk(row)?));
        }
        Ok(())
    })
}

/// `n` random poses of `robot`, as `antik sample --seed SEED` makes them: FK of
/// uniformly random joints inside the limits (reachable by construction). Writes
/// `poses_out` (n·7: `x y z qw qx qy qz`, as `antik_solve` takes them with width
/// 7) and, unless NULL, `q_out` (n·dof: the joints each came from).
///
/// # Safety
/// `robot` is a live robot; `poses_out` holds n·7 writable doubles and `q_out` is
/// NULL or holds n·dof.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn antik_sample(
    robot: *const AntikRobot,
    n: usize,
    seed: u64,
    poses_out: *mut f64,
    q_out: *mut f64,
) -> i32 {
    code(|| {
        // SAFETY: as the caller's.
        let r = unsafe { borrow(robot, "robot") }?;
        let dof = r.robot.dof();
        let too_large = || invalid("n: too large");
        let poses = unsafe {
            slice_mut(
                poses_out,
                n.checked_mul(7).ok_or_else(too_large)?,
                "poses_out",
            )
        }?;
        let mut q = if q_out.is_null() {
            None
        } else {
            let len = n.checked_mul(dof).ok_or_else(too_large)?;
            Some(unsafe { slice_mut(q_out, len, "q_out") }?)
        };
        let sampler = antik::sample::Sampler::new(&r.robot, seed, 0, &[], false)?;
        for (k, s) in sampler.take(n).enumerate() {
            poses[k * 7..(k + 1) * 7].copy_from_slice(&s.pose);
            if let Some(q) = q.as_deref_mut() {
                q[k * dof..(k + 1) * dof].copy_from_slice(&s.q);
            }
        }
        Ok(())
    })
}

/// A pose as a row-major 4×4 matrix.
pub(crate) fn matrix(t: &DAffine3) -> [f64; 16] {
    let (m, p) = (t.matrix3, t.translation);
    [
        m.x_axis.x, m.y_axis.x, m.z_axis.x, p.x, m.x_axis.y, m.y_axis.y, m.z_axis.y, p.y,
        m.x_axis.z, m.y_axis.z, m.z_axis.z, p.z, 0.0, 0.0, 0.0, 1.0,
    ]
}
