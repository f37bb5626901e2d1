//! Placeholder: filled in by the path work.
