//! The one place where Rust errors become Python exceptions.
//!
//! ```text
//! ColavError(Exception)                  anything colavgym raises on purpose
//! ├── InvalidInputError(ColavError, ValueError)   bad actions, seeds, masks, arguments
//! │   └── ConfigError(InvalidInputError)          bad config, scenario file or sampler
//! ```
//!
//! The classes are made once per interpreter with `type(name, bases, ns)`, since a class
//! with two bases (`ColavError` and `ValueError`) is beyond `create_exception!`. Every
//! message is the Rust error's `Display`, which names what was wrong, where (field, file,
//! env index, component) and what was expected. A Rust panic is caught at the binding's
//! edge and raised as a plain `ColavError`, never as pyo3's `PanicException` (a
//! `BaseException` that would escape `except Exception`).

use std::any::Any;
use std::panic::{catch_unwind, AssertUnwindSafe};

use colav_env::ConfigError as EnvConfigError;
use colav_vec_env::VecEnvError;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};

/// Which class of the hierarchy an error belongs to: `Internal` is `ColavError`,
/// `InvalidInput` `InvalidInputError`, `Config` `ConfigError` (the vector env's kinds,
/// whose mapping its own tests check; the panic guard is checked from Python,
/// `tests/python/test_errors.py`).
pub use colav_vec_env::ErrorKind as Kind;

/// An error on its way to Python: the class and the full message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Error {
    kind: Kind,
    message: String,
}

/// Result alias of the binding.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// An `InvalidInputError` with `message`.
    pub fn invalid(message: impl Into<String>) -> Self {
        Self {
            kind: Kind::InvalidInput,
            message: message.into(),
        }
    }

    /// A `ConfigError` with `message`.
    pub fn config(message: impl Into<String>) -> Self {
        Self {
            kind: Kind::Config,
            message: message.into(),
        }
    }

    /// A `MemoryError` with `message`.
    pub fn memory(message: impl Into<String>) -> Self {
        Self {
            kind: Kind::Memory,
            message: message.into(),
        }
    }

    /// A `ColavError` with `message`.
    pub fn internal(message: impl Into<String>) -> Self {
        Self {
            kind: Kind::Internal,
            message: message.into(),
        }
    }
}

impl Error {
    /// Whether this is a plain `ColavError` (a panic caught by [`guard`], a broken
    /// invariant), not an error of the caller's input.
    pub fn is_internal(&self) -> bool {
        self.kind == Kind::Internal
    }
}

impl From<EnvConfigError> for Error {
    fn from(e: EnvConfigError) -> Self {
        Self::config(e.to_string())
    }
}

impl From<VecEnvError> for Error {
    fn from(e: VecEnvError) -> Self {
        Self {
            kind: e.kind(),
            message: e.to_string(),
        }
    }
}

impl From<Error> for PyErr {
    fn from(e: Error) -> Self {
        if e.kind == Kind::Memory {
            return pyo3::exceptions::PyMemoryError::new_err(e.message);
        }
        Python::attach(|py| match classes(py) {
            Ok(c) => {
                let ty = match e.kind {
                    Kind::Internal | Kind::Memory => &c.colav,
                    Kind::InvalidInput => &c.invalid_input,
                    Kind::Config => &c.config,
                };
                PyErr::from_type(ty.bind(py).clone(), e.message)
            }
            Err(err) => err,
        })
    }
}

/// The three exception classes of one interpreter.
pub struct Classes {
    /// `ColavError`.
    pub colav: Py<PyType>,
    /// `InvalidInputError`.
    pub invalid_input: Py<PyType>,
    /// `ConfigError`.
    pub config: Py<PyType>,
}

static CLASSES: PyOnceLock<Classes> = PyOnceLock::new();

/// The exception classes, made on first use.
pub fn classes(py: Python<'_>) -> PyResult<&Classes> {
    CLASSES.get_or_try_init(py, || {
        let make = |name: &str, bases: Bound<'_, PyTuple>, doc: &str| -> PyResult<Py<PyType>> {
            let ns = PyDict::new(py);
            // Re-exported from the package, where users meet them (and pickle finds them).
            ns.set_item("__module__", "colavgym")?;
            ns.set_item("__doc__", doc)?;
            let ty = py.get_type::<PyType>().call1((name, bases, ns))?;
            Ok(ty.cast_into::<PyType>()?.unbind())
        };
        let exception = py.get_type::<pyo3::exceptions::PyException>();
        let value_error = py.get_type::<pyo3::exceptions::PyValueError>();
        let colav = make(
            "ColavError",
            PyTuple::new(py, [exception])?,
            "Base class of every error colavgym raises.",
        )?;
        let invalid_input = make(
            "InvalidInputError",
            PyTuple::new(py, [colav.bind(py).clone(), value_error])?,
            "An invalid value passed at run time (actions, seeds, reset mask, arguments); \
             also a ValueError.",
        )?;
        let config = make(
            "ConfigError",
            PyTuple::new(py, [invalid_input.bind(py).clone()])?,
            "An invalid configuration, scenario file or sampler parameter.",
        )?;
        Ok(Classes {
            colav,
            invalid_input,
            config,
        })
    })
}

/// Runs `f`, turning a panic into a `ColavError` that says what was running.
pub fn guard<T>(what: &str, f: impl FnOnce() -> T) -> Result<T> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|payload| {
        Error::internal(format!(
            "internal error in {what}: {} (a bug in colavgym; please report it). The \
             batch may be inconsistent: call reset() before stepping again",
            panic_message(payload.as_ref())
        ))
    })
}

/// The text of a panic payload.
fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "a panic without a message".to_owned()
    }
}

/// Adds the classes to `m`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    let c = classes(py)?;
    m.add("ColavError", c.colav.bind(py))?;
    m.add("InvalidInputError", c.invalid_input.bind(py))?;
    m.add("ConfigError", c.config.bind(py))?;
    Ok(())
}
