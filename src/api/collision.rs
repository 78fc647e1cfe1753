//! [`Collision`]: a robot's collision spheres and its world, for collision-aware IK.

use super::Robot;
use crate::collision::{Model, parse_spheres, parse_world};
use crate::error::Result;
use std::path::Path;
use std::sync::Arc;

/// A robot's collision spheres and the world around it (cuRobo's schemas, YAML:
/// see the README), for [`crate::SolverBuilder::collision`]. A solution must then
/// be collision-free: no sphere inside an obstacle, no two spheres of links that
/// may collide overlapping (beyond their self-collision buffers).
#[derive(Clone, Debug)]
pub struct Collision {
    pub(crate) model: Arc<Model>,
}

impl Collision {
    /// The spheres of `robot` from a sphere file's text, and the world from a world
    /// file's text (`None`: no obstacles); the sources name them in messages.
    pub fn from_yaml(
        robot: &Robot,
        spheres: &str,
        spheres_source: &str,
        world: Option<(&str, &str)>,
    ) -> Result<Collision> {
        let mut model = parse_spheres(spheres, spheres_source, robot.chain())?;
        if let Some((text, source)) = world {
            model.world = parse_world(text, source)?;
        }
        Ok(Collision {
            model: Arc::new(model),
        })
    }

    /// [`Collision::from_yaml`] from files (regular files, at most 16 MiB each).
    pub fn from_files(robot: &Robot, spheres: &Path, world: Option<&Path>) -> Result<Collision> {
        let s = crate::io::read_robot_text(spheres)?;
        let w = match world {
            Some(p) => Some((crate::io::read_robot_text(p)?, p.display().to_string())),
            None => None,
        };
        Self::from_yaml(
            robot,
            &s,
            &spheres.display().to_string(),
            w.as_ref().map(|(t, s)| (t.as_str(), s.as_str())),
        )
    }

    /// The same without self-collision checks (the world only).
    pub fn without_self_collision(&self) -> Collision {
        Collision {
            model: Arc::new((*self.model).clone().without_self_collision()),
        }
    }

    /// The spheres, the obstacles, and the sphere pairs checked for self-collision.
    pub fn counts(&self) -> (usize, usize, usize) {
        let m = &self.model;
        (m.spheres.len(), m.world.len(), m.pairs.len())
    }

    /// The clearance of `robot` at joints `q` (all joints) and what it is measured
    /// between; `None` when there is nothing to check (no obstacles and no pairs).
    pub fn clearance(&self, robot: &Robot, q: &[f64]) -> Result<Option<crate::Clearance>> {
        robot.fk(q)?;
        let c = self.model.centers(robot.chain(), q);
        Ok(self.model.closest(&c).map(|k| crate::Clearance {
            distance: k.clearance,
            link: k.between.0,
            other: k.between.1,
        }))
    }

    /// Whether `robot` at joints `q` (all joints) is collision-free: no sphere inside
    /// an obstacle, no checked pair overlapping beyond its buffers.
    pub fn is_free(&self, robot: &Robot, q: &[f64]) -> Result<bool> {
        robot.fk(q)?;
        let c = self.model.centers(robot.chain(), q);
        Ok(self.model.free(&c))
    }
}
