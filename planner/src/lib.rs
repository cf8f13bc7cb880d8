//! MAPF planning for hola (SEMANTICS §2): plans for given and generated instances.
//!
//! - [`prioritized`]: prioritized space-time A*, with [`lacam`], the complete LaCAM search,
//!   as its fallback; [`heuristic`]: the goal distances both use;
//! - [`generate`]: seeded generators of maps (random, warehouse) and instances, with plans;
//! - [`rng`]: the project's own small PRNG, so that a seed gives byte-identical output
//!   across dependency upgrades.
//!
//! Every plan returned validates under [`hola_core::validate::validate_plan`].
#![deny(missing_docs)]
#![forbid(unsafe_code)]

pub mod generate;
pub mod heuristic;
pub mod lacam;
pub mod prioritized;
pub mod rng;
