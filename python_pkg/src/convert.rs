//! Conversions between Python values and TOML tables (config overrides, sampler
//! parameters), and checks of numpy arguments that name what was expected.

use numpy::{
    PyArray1, PyArray2, PyArrayDescrMethods, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

use crate::errors::{Error, Result};

/// A TOML table from TOML text or a (nested) dict; `what` names the argument in errors.
pub fn table(obj: &Bound<'_, PyAny>, what: &str) -> Result<toml::Table> {
    if let Ok(s) = obj.cast::<PyString>() {
        let text = s
            .to_str()
            .map_err(|e| Error::config(format!("{what}: {e}")))?;
        return text.parse::<toml::Table>().map_err(|e| {
            Error::config(format!(
                "{what}: invalid TOML: {} (expected a TOML table)",
                e.to_string().trim_end().replace('\n', " | ")
            ))
        });
    }
    match value(obj, what)? {
        toml::Value::Table(t) => Ok(t),
        _ => Err(Error::config(format!(
            "{what}: got a {}, expected a dict or TOML text",
            type_name(obj)
        ))),
    }
}

/// One Python value as TOML: bool, int, float, str, list/tuple, dict, or anything with
/// `tolist()` (numpy scalars and arrays). `path` is the dotted key, for errors.
fn value(obj: &Bound<'_, PyAny>, path: &str) -> Result<toml::Value> {
    if obj.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(obj.is_truthy().unwrap_or(false)));
    }
    if obj.is_instance_of::<PyInt>() {
        return obj.extract::<i64>().map(toml::Value::Integer).map_err(|_| {
            Error::config(format!(
                "{path}: integer out of range (expected a 64-bit integer)"
            ))
        });
    }
    if let Ok(f) = obj.cast::<PyFloat>() {
        return Ok(toml::Value::Float(f.value()));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(toml::Value::String(s.to_string()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, v) in d.iter() {
            let key: String = k.extract().map_err(|_| {
                Error::config(format!(
                    "{path}: key {k} is not a string (expected string keys)"
                ))
            })?;
            let sub = if path.is_empty() {
                key.clone()
            } else {
                format!("{path}.{key}")
            };
            t.insert(key, value(&v, &sub)?);
        }
        return Ok(toml::Value::Table(t));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut out = Vec::new();
        for (i, item) in obj
            .try_iter()
            .map_err(|e| Error::config(format!("{path}: {e}")))?
            .enumerate()
        {
            let item = item.map_err(|e| Error::config(format!("{path}: {e}")))?;
            out.push(value(&item, &format!("{path}[{i}]"))?);
        }
        return Ok(toml::Value::Array(out));
    }
    if obj.hasattr("tolist").unwrap_or(false) {
        if let Ok(plain) = obj.call_method0("tolist") {
            if !plain.is(obj) {
                return value(&plain, path);
            }
        }
    }
    Err(Error::config(format!(
        "{path}: a {} cannot be a config value (expected bool, int, float, str, list or dict)",
        type_name(obj)
    )))
}

/// An integer argument `what` (a Python int or a numpy integer; a bool is refused) as an
/// `i64`: an integer beyond it (2**70) is an `InvalidInputError` naming the argument and
/// the range, not pyo3's `OverflowError`. The caller checks the range it accepts.
pub fn int_arg(obj: &Bound<'_, PyAny>, what: &str) -> Result<i64> {
    let shown = || obj.repr().map(|r| r.to_string()).unwrap_or_default();
    if obj.is_instance_of::<pyo3::types::PyBool>() {
        return Err(Error::invalid(format!(
            "{what} = {} (expected an int, not a bool)",
            shown()
        )));
    }
    obj.extract::<i64>().map_err(|_| {
        let is_int =
            obj.is_instance_of::<pyo3::types::PyInt>() || obj.hasattr("__index__").unwrap_or(false);
        Error::invalid(if is_int {
            format!(
                "{what} = {} is out of range (expected an int in [-2**63, 2**63 - 1], and \
                 within the argument's own range)",
                shown()
            )
        } else {
            format!(
                "{what} = {} (expected an int, got a {})",
                shown(),
                type_name(obj)
            )
        })
    })
}

/// A seed argument `what` in [0, 2**64 - 1] (a bool refused): an `InvalidInputError`
/// naming it otherwise, not pyo3's `OverflowError`.
pub fn seed_arg(obj: &Bound<'_, PyAny>, what: &str) -> Result<u64> {
    if obj.is_instance_of::<pyo3::types::PyBool>() {
        return Err(Error::invalid(format!(
            "{what} = {obj} (expected an int in [0, 2**64 - 1], not a bool)"
        )));
    }
    obj.extract::<u64>().map_err(|_| {
        Error::invalid(format!(
            "{what} = {} is not a seed (expected an int in [0, 2**64 - 1])",
            obj.repr().map(|r| r.to_string()).unwrap_or_default()
        ))
    })
}

/// The Python type name of `obj`.
pub fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".to_owned())
}

/// Shape and dtype of a numpy array argument, or an error naming what was expected.
fn untyped<'a, 'py>(
    obj: &'a Bound<'py, PyAny>,
    what: &str,
    expected: &str,
) -> Result<&'a Bound<'py, PyUntypedArray>> {
    obj.cast::<PyUntypedArray>().map_err(|_| {
        Error::invalid(format!(
            "{what} must be a numpy.ndarray {expected}, got a {}",
            type_name(obj)
        ))
    })
}

/// Copies a `float32` array of exactly `shape` into `out` (len = rows·cols), checking
/// type, shape and dtype first; errors say expected vs got.
pub fn copy_f32_2d(
    obj: &Bound<'_, PyAny>,
    what: &str,
    rows: usize,
    cols: usize,
    out: &mut [f32],
) -> Result<()> {
    let expected = format!("of dtype float32 and shape ({rows}, {cols})");
    let arr = untyped(obj, what, &expected)?;
    let shape = arr.shape();
    if shape != [rows, cols] {
        return Err(Error::invalid(format!(
            "{what} has shape {}, expected ({rows}, {cols}) ({rows} envs × {cols} action components)",
            fmt_shape(shape)
        )));
    }
    let py = obj.py();
    if !arr.dtype().is_equiv_to(&numpy::dtype::<f32>(py)) {
        return Err(Error::invalid(format!(
            "{what} has dtype {}, expected float32",
            arr.dtype()
        )));
    }
    let typed = obj
        .cast::<PyArray2<f32>>()
        .map_err(|_| Error::invalid(format!("{what} must be a float32 numpy array")))?;
    let ro = typed.readonly();
    match ro.as_slice() {
        Ok(s) => out.copy_from_slice(s),
        Err(_) => {
            for (o, v) in out.iter_mut().zip(ro.as_array().iter()) {
                *o = *v;
            }
        }
    }
    Ok(())
}

/// A `bool` array of shape `(n,)` as a Vec, checking type, shape and dtype first.
pub fn bool_1d(obj: &Bound<'_, PyAny>, what: &str, n: usize) -> Result<Vec<bool>> {
    let expected = format!("of dtype bool and shape ({n},)");
    let arr = untyped(obj, what, &expected)?;
    if arr.shape() != [n] {
        return Err(Error::invalid(format!(
            "{what} has shape {}, expected ({n},) (one entry per env)",
            fmt_shape(arr.shape())
        )));
    }
    let py = obj.py();
    if !arr.dtype().is_equiv_to(&numpy::dtype::<bool>(py)) {
        return Err(Error::invalid(format!(
            "{what} has dtype {}, expected bool",
            arr.dtype()
        )));
    }
    let typed = obj
        .cast::<PyArray1<bool>>()
        .map_err(|_| Error::invalid(format!("{what} must be a bool numpy array")))?;
    Ok(typed.readonly().as_array().to_vec())
}

/// `(a, b)` like numpy prints shapes.
fn fmt_shape(shape: &[usize]) -> String {
    match shape {
        [a] => format!("({a},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|s| s.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// A row-major `rows × cols` copy of `data` as a 2-D numpy array.
pub fn array2<'py, T: numpy::Element + Copy>(
    py: Python<'py>,
    data: &[T],
    rows: usize,
    cols: usize,
) -> PyResult<Bound<'py, PyArray2<T>>> {
    PyArray1::from_slice(py, data).reshape([rows, cols])
}

/// Rows `rows` (each `cols` long) of the row-major `data`, as a `(rows.len(), cols)` array.
pub fn gather_rows<'py, T: numpy::Element + Copy>(
    py: Python<'py>,
    data: &[T],
    cols: usize,
    rows: &[usize],
) -> PyResult<Bound<'py, PyArray2<T>>> {
    let mut out = Vec::with_capacity(rows.len() * cols);
    for &r in rows {
        out.extend_from_slice(&data[r * cols..(r + 1) * cols]);
    }
    array2(py, &out, rows.len(), cols)
}

/// A TOML table as a nested dict (datetimes become their TOML text).
pub fn table_to_dict<'py>(py: Python<'py>, t: &toml::Table) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in t {
        d.set_item(k, to_py(py, v)?)?;
    }
    Ok(d)
}

fn to_py<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        toml::Value::String(s) => PyString::new(py, s).into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(f) => PyFloat::new(py, *f).into_any(),
        toml::Value::Boolean(b) => PyBool::new(py, *b).to_owned().into_any(),
        toml::Value::Datetime(d) => PyString::new(py, &d.to_string()).into_any(),
        toml::Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        toml::Value::Table(t) => table_to_dict(py, t)?.into_any(),
    })
}
