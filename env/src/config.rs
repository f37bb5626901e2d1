//! EnvConfig: grows with the Episode.
