//! Robot models: one chain form for DH tables (both conventions) and URDF,
//! forward kinematics as a pure function, and the built-in arms.

pub mod builtin;
pub mod chain;
mod dh;
mod urdf;

pub use builtin::{BUILTINS, builtin, builtin_names};
pub use chain::{Chain, FreeChain, JointKind, MAX_VARS};
#[cfg(any(test, feature = "internals"))]
pub use chain::Joint;
pub use dh::{Convention, DhJoint, DhRobot};
pub use urdf::parse_urdf;
#[cfg(any(test, feature = "internals"))]
pub use urdf::chain_from_urdf;
