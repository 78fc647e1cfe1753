//! Robot models: one chain form for DH tables (both conventions) and URDF,
//! forward kinematics as a pure function, and the built-in arms.

pub mod builtin;
pub mod chain;
mod dh;
mod urdf;

pub use builtin::{BUILTINS, builtin, builtin_names};
pub use chain::Joint;
pub use chain::{Chain, FreeChain, JointKind, MAX_VARS};
pub use dh::{Convention, DhJoint, DhRobot};
pub use urdf::chain_from_urdf;
pub use urdf::parse_urdf;
pub use urdf::urdf_element;
