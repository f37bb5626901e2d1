//! Placeholder: filled in by the nsb work.
