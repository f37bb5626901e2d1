//! Formation guidance of thesis chapter 6: paths and LOS (`path`), and the null-space-based
//! (NSB) composition of the inter-vessel, formation and path-following tasks (`nsb`).

pub mod nsb;
pub mod path;
