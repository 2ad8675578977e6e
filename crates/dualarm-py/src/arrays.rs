//! numpy in and out: arguments read into Rust buffers (a fast path for float64 arrays, numpy's own
//! conversion for anything else), results written into new float64 arrays in C order.

use dualarm::spatial::Pose;
use nalgebra::{Matrix3, Matrix6xX, Rotation3, Translation3, Vector3};
use numpy::{
    PyArray1, PyArray2, PyArrayDescrMethods, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyString;

use crate::errors::input_error;

/// The shape of an array as Python prints it: `(6,)`, `(3, 3)`, `()`.
fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// `obj` as a float64 ndarray: itself when it is one; a float, integer or unsigned array cast to
/// float64; any other object through `numpy.asarray` with the same dtype rule. Other dtypes (bool,
/// complex, strings, objects) are a `TypeError` naming the argument.
fn as_float_array<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Bound<'py, PyAny>> {
    let py = obj.py();
    if obj.is_none() || obj.cast::<PyString>().is_ok() {
        return Err(PyTypeError::new_err(format!(
            "{name}: expected an array of real numbers, got {}",
            type_name(obj)
        )));
    }
    let (array, converted) = match obj.cast::<PyUntypedArray>() {
        Ok(a) => (a.clone(), false),
        Err(_) => {
            let numpy = py.import("numpy")?;
            let converted = numpy.call_method1("asarray", (obj,)).map_err(|e| {
                // numpy's own message (ragged nesting, say), under the argument's name.
                if e.is_instance_of::<pyo3::exceptions::PyValueError>(py) {
                    input_error(format!("{name}: {}", e.value(py)))
                } else {
                    e
                }
            })?;
            let array = converted.cast_into::<PyUntypedArray>().map_err(|_| {
                PyTypeError::new_err(format!(
                    "{name}: expected an array of real numbers, got {}",
                    type_name(obj)
                ))
            })?;
            (array, true)
        }
    };
    let dtype = array.dtype();
    match dtype.kind() {
        b'f' | b'i' | b'u' => {
            if dtype.is_equiv_to(&numpy::dtype::<f64>(py)) {
                Ok(array.into_any())
            } else {
                array.call_method1("astype", ("float64",))
            }
        }
        _ if converted => Err(PyTypeError::new_err(format!(
            "{name}: expected an array of real numbers, got a {} that numpy reads as dtype {}",
            type_name(obj),
            dtype.str()?
        ))),
        _ => Err(PyTypeError::new_err(format!(
            "{name}: expected an array of real numbers (float64), got an array of dtype {}",
            dtype.str()?
        ))),
    }
}

/// The Python type name of `obj`, for messages.
pub fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into())
}

/// Copies the vector argument `name` (shape `(out.len(),)`) into `out`.
///
/// A C-contiguous float64 array is copied straight from its buffer; any other array-like goes
/// through numpy's conversion (float, integer and unsigned dtypes only). The values are not checked for finiteness here.
pub fn read_vector(obj: &Bound<'_, PyAny>, name: &str, out: &mut [f64]) -> PyResult<()> {
    if let Ok(array) = obj.cast::<PyArray1<f64>>() {
        return copy_vector(array, name, out);
    }
    let array = as_float_array(obj, name)?;
    match array.cast::<PyArray1<f64>>() {
        Ok(array) => copy_vector(array, name, out),
        Err(_) => {
            let shape = array.cast::<PyUntypedArray>()?.shape().to_vec();
            Err(input_error(format!(
                "{name}: expected shape ({},), got shape {}",
                out.len(),
                shape_text(&shape)
            )))
        }
    }
}

fn copy_vector(array: &Bound<'_, PyArray1<f64>>, name: &str, out: &mut [f64]) -> PyResult<()> {
    let n = array.len();
    if n != out.len() {
        return Err(input_error(format!(
            "{name}: expected shape ({},), got shape ({n},)",
            out.len()
        )));
    }
    // SAFETY: the GIL is held and nothing here calls back into Python, so no Python code runs
    // while the slice lives; it is copied at once and dropped. This is how numpy's own C functions
    // read an argument; it skips rust-numpy's borrow registry, which costs more than the copy.
    if let Ok(slice) = unsafe { array.as_slice() } {
        out.copy_from_slice(slice);
        return Ok(());
    }
    let view = array
        .try_readonly()
        .map_err(|e| input_error(format!("{name}: {e}")))?;
    for (o, v) in out.iter_mut().zip(view.as_array().iter()) {
        *o = *v;
    }
    Ok(())
}

/// Whether numpy allows writing into `array`.
pub fn is_writeable(array: &Bound<'_, PyArray1<f64>>) -> bool {
    // SAFETY: reads the flags of a live array object, the GIL held (as rust-numpy itself does).
    unsafe {
        (*numpy::npyffi::_PyArray_GET_ITEM_DATA(array.as_array_ptr())).flags
            & numpy::npyffi::NPY_ARRAY_WRITEABLE
            != 0
    }
}

/// Copies a 2-D argument `name` of shape `rows × cols` into `out` (row-major, `rows·cols` long).
pub fn read_matrix_into(
    obj: &Bound<'_, PyAny>,
    name: &str,
    rows: usize,
    cols: usize,
    out: &mut [f64],
) -> PyResult<()> {
    let wrong_shape = |shape: &[usize]| {
        input_error(format!(
            "{name}: expected shape ({rows}, {cols}), got shape {}",
            shape_text(shape)
        ))
    };
    let converted;
    let array = match obj.cast::<PyArray2<f64>>() {
        Ok(a) => a,
        Err(_) => {
            converted = as_float_array(obj, name)?;
            match converted.cast::<PyArray2<f64>>() {
                Ok(a) => a,
                Err(_) => return Err(wrong_shape(converted.cast::<PyUntypedArray>()?.shape())),
            }
        }
    };
    if array.shape() != [rows, cols] {
        return Err(wrong_shape(array.shape()));
    }
    if array.is_c_contiguous() {
        // SAFETY: as in `copy_vector`: the GIL is held, the slice is copied at once.
        if let Ok(slice) = unsafe { array.as_slice() } {
            out.copy_from_slice(slice);
            return Ok(());
        }
    }
    let view = array
        .try_readonly()
        .map_err(|e| input_error(format!("{name}: {e}")))?;
    for (o, v) in out.iter_mut().zip(view.as_array().iter()) {
        *o = *v;
    }
    Ok(())
}

/// A 2-D argument `name` of shape `rows × cols` as a row-major `Vec`.
pub fn read_matrix(
    obj: &Bound<'_, PyAny>,
    name: &str,
    rows: usize,
    cols: usize,
) -> PyResult<Vec<f64>> {
    let mut out = vec![0.0; rows * cols];
    read_matrix_into(obj, name, rows, cols, &mut out)?;
    Ok(out)
}

/// The shape of an array-like argument, or `None` when it has none (not an array, not a sequence
/// numpy can read).
pub fn shape_of(obj: &Bound<'_, PyAny>) -> Option<Vec<usize>> {
    if let Ok(a) = obj.cast::<PyUntypedArray>() {
        return Some(a.shape().to_vec());
    }
    let numpy = obj.py().import("numpy").ok()?;
    let shape = numpy.call_method1("shape", (obj,)).ok()?;
    shape.extract().ok()
}

/// A new C-ordered `rows × cols` float64 array filled by `value(row, column)`.
pub fn new_matrix<'py>(
    py: Python<'py>,
    rows: usize,
    cols: usize,
    value: impl Fn(usize, usize) -> f64,
) -> Bound<'py, PyArray2<f64>> {
    // SAFETY: the array is new, C-contiguous, of `rows·cols` elements, and no other reference to it
    // exists until it is returned: every element is written once through its data pointer before
    // Python can see it.
    unsafe {
        let array = PyArray2::<f64>::new(py, [rows, cols], false);
        let data = array.data();
        for r in 0..rows {
            for c in 0..cols {
                data.add(r * cols + c).write(value(r, c));
            }
        }
        array
    }
}

/// A new float64 vector holding `values`.
pub fn new_vector<'py>(py: Python<'py>, values: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, values)
}

/// A `(3,)` array.
pub fn vector3<'py>(py: Python<'py>, v: &Vector3<f64>) -> Bound<'py, PyArray1<f64>> {
    new_vector(py, &[v.x, v.y, v.z])
}

/// A `(3, 3)` array.
pub fn matrix3<'py>(py: Python<'py>, m: &Matrix3<f64>) -> Bound<'py, PyArray2<f64>> {
    new_matrix(py, 3, 3, |r, c| m[(r, c)])
}

/// Columns `from..from + count` of a 6-row Jacobian, placed at column `to` of a wider one.
pub struct Block<'a> {
    /// The source.
    pub jacobian: &'a Matrix6xX<f64>,
    /// First source column.
    pub from: usize,
    /// First destination column.
    pub to: usize,
    /// Number of columns.
    pub count: usize,
}

/// A `(6, cols)` array holding `blocks` and zeros elsewhere.
pub fn jacobian<'py>(
    py: Python<'py>,
    cols: usize,
    blocks: &[Block<'_>],
) -> Bound<'py, PyArray2<f64>> {
    new_matrix(py, 6, cols, |r, c| {
        blocks
            .iter()
            .find(|b| c >= b.to && c < b.to + b.count)
            .map_or(0.0, |b| b.jacobian[(r, b.from + c - b.to)])
    })
}

/// A `(n, 2)` array of `[lower, upper]` rows.
pub fn pairs<'py>(py: Python<'py>, rows: &[[f64; 2]]) -> Bound<'py, PyArray2<f64>> {
    new_matrix(py, rows.len(), 2, |r, c| rows[r][c])
}

/// `[[R, p], [0, 0, 0, 1]]` of a pose, (4, 4).
pub fn pose_matrix<'py>(py: Python<'py>, pose: &Pose) -> Bound<'py, PyArray2<f64>> {
    let t = pose.translation.vector;
    let r = pose.rotation.matrix();
    new_matrix(py, 4, 4, |row, col| match (row, col) {
        (3, 3) => 1.0,
        (3, _) => 0.0,
        (_, 3) => t[row],
        _ => r[(row, col)],
    })
}

/// Reads a (4, 4) homogeneous transform `[[R, p], [0, 0, 0, 1]]` into a pose; `R` is taken as
/// given (the caller checks that it is a rotation).
pub fn read_pose_matrix(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Pose> {
    let mut m = [0.0; 16];
    read_matrix_into(obj, name, 4, 4, &mut m)?;
    if let Some(i) = m[..12].iter().position(|v| !v.is_finite()) {
        return Err(input_error(format!(
            "{name}: element [{}, {}] is not finite",
            i / 4,
            i % 4
        )));
    }
    if m[12..] != [0.0, 0.0, 0.0, 1.0] {
        return Err(input_error(format!(
            "{name}: the last row of a homogeneous transform must be [0, 0, 0, 1], got {:?}",
            &m[12..]
        )));
    }
    let r = Matrix3::new(m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]);
    Ok(Pose::from_parts(
        Translation3::new(m[3], m[7], m[11]),
        Rotation3::from_matrix_unchecked(r),
    ))
}
