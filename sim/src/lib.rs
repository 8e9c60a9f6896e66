//! `pdac-sim`: the generic simulator behind the `pdac` binary — the robot adapter
//! ([`robot`]), the reduced and full plants ([`plant`]) and the walk ([`walk`]).

pub mod plant;
pub mod robot;
pub mod walk;
