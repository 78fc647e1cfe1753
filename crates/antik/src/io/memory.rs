//! How much memory a run may take: the default bound, and what the machine has (the
//! engine's [`antik_core::memory`]).

pub use antik_core::memory::{DEFAULT_MAX_MEMORY, available_memory, default_max_memory};
