//! Robot models: one chain form for DH tables (both conventions) and URDF,
//! forward kinematics as a pure function, the built-in arms, and both robot file
//! parsers (TOML DH tables and URDF).

pub mod builtin;
pub mod chain;
mod dh;
mod toml;
mod urdf;

pub use builtin::{BUILTINS, builtin, builtin_names};
pub use chain::Joint;
pub use chain::{Chain, FreeChain, JointKind, MAX_VARS};
pub use dh::{Convention, DhJoint, DhRobot};
pub use toml::{parse_robot_dh, parse_robot_toml};
pub use urdf::chain_from_urdf;
pub use urdf::parse_urdf;
pub use urdf::urdf_element;
pub mod tree;
pub use tree::Tree;
