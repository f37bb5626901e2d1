//! The errors of the vectorised envs: [`VecEnvError`], each naming what was wrong, where
//! and what was expected.

use thiserror::Error;

/// Errors of the vectorised env. Each names what was wrong, where and what was expected.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum VecEnvError {
    /// The configuration or a scenario is invalid.
    #[error(transparent)]
    Config(#[from] colav_env::ConfigError),
    /// The action batch has the wrong length.
    #[error(
        "action batch has {got} values, expected {expected} ({num_envs} envs × {dim} components)"
    )]
    ActionLength {
        /// Values given.
        got: usize,
        /// Values expected.
        expected: usize,
        /// Number of envs.
        num_envs: usize,
        /// Action components per env.
        dim: usize,
    },
    /// An action component is NaN or infinite.
    #[error(
        "action of env {env} component {component} is {value}, expected a finite number in [-1, 1]"
    )]
    ActionNotFinite {
        /// Env index.
        env: usize,
        /// Component index.
        component: usize,
        /// The value.
        value: f32,
    },
    /// An action component of one agent of a formation is NaN or infinite
    /// ([`MultiAgentVecEnv`](crate::MultiAgentVecEnv)).
    #[error(
        "action of formation {env} agent {agent:?} component {component} is {value}, expected a finite number in [-1, 1]"
    )]
    AgentActionNotFinite {
        /// Formation index.
        env: usize,
        /// Agent name.
        agent: &'static str,
        /// Component index within the agent's action.
        component: usize,
        /// The value.
        value: f32,
    },
    /// A per-env seed list or reset mask has the wrong length.
    #[error("{what} has {got} entries, expected {expected} (one per env)")]
    BatchLength {
        /// Which argument.
        what: &'static str,
        /// Entries given.
        got: usize,
        /// Entries expected.
        expected: usize,
    },
    /// A constructor argument is out of range.
    #[error("{what} = {value} is out of range (expected {expected})")]
    Argument {
        /// Which argument.
        what: &'static str,
        /// The value.
        value: usize,
        /// What is accepted.
        expected: &'static str,
    },
    /// A buffer sized by the number of envs could not be allocated (checked with
    /// `try_reserve` before anything is written, so it is an error, not an abort).
    #[error(
        "cannot allocate {bytes} bytes for the {what} of {num_envs} envs (out of memory: \
         expected fewer envs, about {per_env} bytes each for this buffer)"
    )]
    Memory {
        /// Which buffer.
        what: &'static str,
        /// Bytes asked for.
        bytes: usize,
        /// Number of envs.
        num_envs: usize,
        /// Bytes per env of this buffer.
        per_env: usize,
    },
    /// The thread pool could not be built.
    #[error("could not build a rayon pool of {0} threads")]
    ThreadPool(usize),
    /// A saved state that cannot be restored into this env ([`state`](crate::state)).
    #[error("cannot restore the env state: {reason}")]
    State {
        /// Why.
        reason: String,
    },
}

/// Result alias of colav-vec-env.
pub type Result<T> = std::result::Result<T, VecEnvError>;

/// What kind of failure an error is: the class a caller sorts it into (the Python
/// binding raises `ColavError`, `InvalidInputError`, `ConfigError` or `MemoryError` by it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorKind {
    /// An internal failure (a panic, a thread pool that would not start).
    Internal,
    /// A value passed at run time (actions, seeds, masks, indices, arguments, states).
    InvalidInput,
    /// A configuration, scenario or sampler that cannot be used.
    Config,
    /// A batch whose buffers do not fit in memory (checked with `try_reserve` before
    /// anything is allocated in full).
    Memory,
}

impl VecEnvError {
    /// The kind of failure this is.
    pub fn kind(&self) -> ErrorKind {
        match self {
            VecEnvError::Config(_) => ErrorKind::Config,
            VecEnvError::ActionLength { .. }
            | VecEnvError::ActionNotFinite { .. }
            | VecEnvError::AgentActionNotFinite { .. }
            | VecEnvError::BatchLength { .. }
            | VecEnvError::Argument { .. }
            | VecEnvError::State { .. } => ErrorKind::InvalidInput,
            VecEnvError::ThreadPool(_) => ErrorKind::Internal,
            VecEnvError::Memory { .. } => ErrorKind::Memory,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_error_has_its_kind_and_names_where() {
        let e = VecEnvError::ActionNotFinite {
            env: 3,
            component: 1,
            value: f32::NAN,
        };
        assert_eq!(e.kind(), ErrorKind::InvalidInput);
        let message = e.to_string();
        assert!(message.contains("env 3") && message.contains("component 1"));
        assert_eq!(VecEnvError::ThreadPool(4).kind(), ErrorKind::Internal);
        let e = VecEnvError::Config(colav_env::ConfigError::Invalid {
            field: "dt".into(),
            message: "bad".into(),
            expected: "good".into(),
        });
        assert_eq!(e.kind(), ErrorKind::Config);
    }
}
