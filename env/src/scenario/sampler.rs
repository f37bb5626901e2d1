//! Seeded encounter sampler (SPEC 7.5). Filled in by the sampler work.
