//! The fuzzy ant colony algorithm: encodings (eq. 5), counter-based random numbers,
//! the fuzzy Q controller (Table 1), pheromone updates (eqs. 7–8), the ant walk
//! (eq. 6) and the colony loop (§2.3).

pub mod encoding;
pub mod fuzzy;
pub mod local;
pub mod params;
pub mod pheromone;
pub mod rng;
pub mod solver;
pub mod walk;

pub use encoding::{Codec, EncodingKind};
pub use fuzzy::{FuzzyParams, FuzzyQ};
pub use params::{ColonyParams, PheromoneModel, Reinforce, Walk};
pub use solver::{Best, Colony, ProblemState, Secondary, StopRule, Termination, TimeSplit};
pub use walk::WalkSpec;
