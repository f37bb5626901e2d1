//! The vessel plant, thesis chapters 3 and 4: everything between a USV's surge and heading
//! references and its motion. Read in the order the step runs:
//! - `refmodel`: the second-order reference models (4.9)–(4.15);
//! - `autopilot`: the heading, surge and yaw-rate controllers (4.1)–(4.7);
//! - `waterjet`: the two water jets and the thrust/nozzle allocation (3.11)–(3.19), (4.16)–(4.17);
//! - `vessel`: the 3-DOF hull with the Appendix A coefficients (3.1)–(3.10);
//! - `usv`: one USV as a whole (hull, jets, autopilot) and its physics step;
//! - `cable`: the towed sweep cable between the two hulls' tow points and the tow force it
//!   puts back into each hull.

pub mod autopilot;
pub mod cable;
pub mod refmodel;
pub mod usv;
pub mod vessel;
pub mod waterjet;

pub use usv::{Usv, UsvCommand, UsvParams};
