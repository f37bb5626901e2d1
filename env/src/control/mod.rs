//! The autopilot chain of thesis chapter 4: second-order reference models (`refmodel`) and
//! the heading, surge and yaw-rate controllers with the thrust/nozzle allocation
//! (`autopilot`).

pub mod autopilot;
pub mod refmodel;
