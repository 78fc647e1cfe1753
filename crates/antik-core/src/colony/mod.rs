//! The host side of the fuzzy ant colony algorithm: the fuzzy Q controller
//! (Table 1), the pheromone updates (eqs. 7–8) and the colony loop (§2.3). What runs
//! per ant (the walk, eq. 6, the encoding, eq. 5, the random numbers) is in
//! [`crate::kernel`].

pub mod fuzzy;
pub mod learning;
pub mod params;
pub mod pheromone;
pub mod ranking;
pub mod run;
pub mod state;

pub use crate::kernel::encoding::Codec;
pub use crate::kernel::encoding::EncodingKind;
pub use fuzzy::{FuzzyParams, FuzzyQ};
pub use params::ColonyParams;
pub use params::{PheromoneModel, Reinforce, Walk};
pub use run::Colony;
pub use state::{Best, ProblemState, Secondary, StopRule, Termination, TimeSplit};
