//! Named typed columns whose buffers stay in Rust (`_native.Columns`), and the Parquet writer of a
//! table of them (`_native.write_parquet`, over `deorbit-io`).
//!
//! A run's series cross the FFI as a `Columns`: a read-only mapping name -> numpy array in which each
//! array is made only when Python asks for it (numpy is imported then, not before), so that a run that
//! only writes its table never imports numpy. `derive` computes output columns (a component, a unit
//! factor, an integer type) from the buffers, `write_parquet` writes them.

use deorbit_io::{write_parquet as io_write_parquet, ColumnData, TableError};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{PyKeyError, PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;

/// One column's values.
#[derive(Clone, Debug)]
pub enum Col {
    F64(Vec<f64>),
    /// An (n, width) float series, row by row (a position, a quaternion).
    Rows {
        data: Vec<f64>,
        width: usize,
    },
    I64(Vec<i64>),
    I32(Vec<i32>),
    I8(Vec<i8>),
    Bool(Vec<bool>),
    Utf8(Vec<String>),
}

impl Col {
    /// Fixed-width rows, flattened.
    pub fn rows<const N: usize>(v: &[[f64; N]]) -> Col {
        Col::Rows {
            data: v.iter().flat_map(|r| r.iter().copied()).collect(),
            width: N,
        }
    }

    fn len(&self) -> usize {
        match self {
            Col::F64(v) => v.len(),
            Col::Rows { data, width } => data.len() / width,
            Col::I64(v) => v.len(),
            Col::I32(v) => v.len(),
            Col::I8(v) => v.len(),
            Col::Bool(v) => v.len(),
            Col::Utf8(v) => v.len(),
        }
    }

    /// The numpy dtype name of the column's array.
    fn dtype(&self) -> &'static str {
        match self {
            Col::F64(_) | Col::Rows { .. } => "float64",
            Col::I64(_) => "int64",
            Col::I32(_) => "int32",
            Col::I8(_) => "int8",
            Col::Bool(_) => "bool",
            Col::Utf8(_) => "str",
        }
    }

    fn to_numpy(&self, py: Python<'_>) -> PyResult<PyObject> {
        Ok(match self {
            Col::F64(v) => PyArray1::from_slice(py, v).into_any().unbind(),
            Col::Rows { data, width } => PyArray1::from_slice(py, data)
                .reshape([data.len() / width, *width])?
                .into_any()
                .unbind(),
            Col::I64(v) => PyArray1::from_slice(py, v).into_any().unbind(),
            Col::I32(v) => PyArray1::from_slice(py, v).into_any().unbind(),
            Col::I8(v) => PyArray1::from_slice(py, v).into_any().unbind(),
            Col::Bool(v) => PyArray1::from_slice(py, v).into_any().unbind(),
            Col::Utf8(v) => py
                .import("numpy")?
                .call_method1("array", (PyList::new(py, v)?, "str"))?
                .unbind(),
        })
    }

    fn data(&self) -> Option<ColumnData<'_>> {
        Some(match self {
            Col::F64(v) => ColumnData::F64(v),
            Col::Rows { .. } => return None,
            Col::I64(v) => ColumnData::I64(v),
            Col::I32(v) => ColumnData::I32(v),
            Col::I8(v) => ColumnData::I8(v),
            Col::Bool(v) => ColumnData::Bool(v),
            Col::Utf8(v) => ColumnData::Utf8(v),
        })
    }

    /// A 1-D array (numpy float64, int64, int32, int8 or bool; a float64 (n, k) array) or a list of str.
    fn from_py(name: &str, values: &Bound<'_, PyAny>) -> PyResult<Col> {
        if let Ok(a) = values.extract::<PyReadonlyArray1<'_, f64>>() {
            return Ok(Col::F64(a.as_array().iter().copied().collect()));
        }
        if let Ok(a) = values.extract::<PyReadonlyArray2<'_, f64>>() {
            let a = a.as_array();
            return Ok(Col::Rows {
                data: a.iter().copied().collect(), // logical (row-major) order, whatever the strides
                width: a.ncols().max(1),
            });
        }
        if let Ok(a) = values.extract::<PyReadonlyArray1<'_, i64>>() {
            return Ok(Col::I64(a.as_array().iter().copied().collect()));
        }
        if let Ok(a) = values.extract::<PyReadonlyArray1<'_, i32>>() {
            return Ok(Col::I32(a.as_array().iter().copied().collect()));
        }
        if let Ok(a) = values.extract::<PyReadonlyArray1<'_, i8>>() {
            return Ok(Col::I8(a.as_array().iter().copied().collect()));
        }
        if let Ok(a) = values.extract::<PyReadonlyArray1<'_, bool>>() {
            return Ok(Col::Bool(a.as_array().iter().copied().collect()));
        }
        if values.is_instance_of::<PyList>() {
            if let Ok(v) = values.extract::<Vec<String>>() {
                return Ok(Col::Utf8(v));
            }
        }
        Err(PyTypeError::new_err(format!(
            "column {name:?}: a 1-D numpy array of float64, int64, int32, int8 or bool, an (n, k) float64 \
             array, or a list of str is needed, got {}",
            describe(values)
        )))
    }
}

fn describe(values: &Bound<'_, PyAny>) -> String {
    let kind = values
        .get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_default();
    match values
        .getattr("dtype")
        .and_then(|d| d.str().map(|s| s.to_string()))
    {
        Ok(dtype) => format!("{kind} of {dtype}"),
        Err(_) => kind,
    }
}

/// Named columns of one length, in order. As a mapping, `cols[name]` is a new numpy array (a copy of
/// the buffer; an (n, k) array for a series of rows).
#[pyclass(module = "deorbit._native", name = "Columns")]
#[derive(Clone, Debug, Default)]
pub struct Columns {
    names: Vec<String>,
    cols: Vec<Col>,
}

impl Columns {
    /// Appends a column (same length as the others, a new name).
    pub fn push(&mut self, name: impl Into<String>, col: Col) -> PyResult<()> {
        let name = name.into();
        if self.names.contains(&name) {
            return Err(PyValueError::new_err(format!(
                "column {name:?} is already in the table"
            )));
        }
        if let Some(first) = self.cols.first() {
            if first.len() != col.len() {
                return Err(PyValueError::new_err(format!(
                    "column {name:?} holds {} values, the table's columns {}",
                    col.len(),
                    first.len()
                )));
            }
        }
        self.names.push(name);
        self.cols.push(col);
        Ok(())
    }

    fn find(&self, name: &str) -> PyResult<&Col> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|k| &self.cols[k])
            .ok_or_else(|| PyKeyError::new_err(name.to_string()))
    }

    /// A column of fixed-width rows (`r_gcrf_m`: (n, 3)) as rows.
    pub fn rows3(&self, name: &str) -> PyResult<Vec<[f64; 3]>> {
        match self.find(name)? {
            Col::Rows { data, width: 3 } => {
                Ok(data.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
            }
            other => Err(PyValueError::new_err(format!(
                "column {name:?} must be an (n, 3) float series, got {}",
                shape(other)
            ))),
        }
    }

    /// A 1-D float column.
    pub fn f64s(&self, name: &str) -> PyResult<&[f64]> {
        match self.find(name)? {
            Col::F64(v) => Ok(v),
            other => Err(PyValueError::new_err(format!(
                "column {name:?} must be a 1-D float series, got {}",
                shape(other)
            ))),
        }
    }
}

fn shape(c: &Col) -> String {
    match c {
        Col::Rows { width, .. } => format!("an (n, {width}) float series"),
        other => format!("a 1-D {} series", other.dtype()),
    }
}

/// One output column of `Columns.derive`: (name, source, component, times, over, dtype).
type Derived = (String, String, Option<usize>, f64, f64, Option<String>);

#[pymethods]
impl Columns {
    #[new]
    fn py_new() -> Self {
        Self::default()
    }

    /// Appends the column `name` (see `Col::from_py` for the types taken).
    fn insert(&mut self, name: String, values: &Bound<'_, PyAny>) -> PyResult<()> {
        let col = Col::from_py(&name, values)?;
        self.push(name, col)
    }

    /// The rows of the table (0 without columns).
    #[getter]
    fn nrows(&self) -> usize {
        self.cols.first().map_or(0, Col::len)
    }

    fn keys(&self) -> Vec<String> {
        self.names.clone()
    }

    fn values(&self, py: Python<'_>) -> PyResult<Vec<PyObject>> {
        self.cols.iter().map(|c| c.to_numpy(py)).collect()
    }

    fn items(&self, py: Python<'_>) -> PyResult<Vec<(String, PyObject)>> {
        self.names
            .iter()
            .zip(&self.cols)
            .map(|(n, c)| Ok((n.clone(), c.to_numpy(py)?)))
            .collect()
    }

    /// The numpy dtype name of a column's array ("float64", "int8", "bool", "str", ...).
    fn dtype(&self, name: &str) -> PyResult<&'static str> {
        Ok(self.find(name)?.dtype())
    }

    #[pyo3(signature = (name, default=None))]
    fn get(&self, py: Python<'_>, name: &str, default: Option<PyObject>) -> PyResult<PyObject> {
        match self.find(name) {
            Ok(c) => c.to_numpy(py),
            Err(_) => Ok(default.unwrap_or_else(|| py.None())),
        }
    }

    fn __getitem__(&self, py: Python<'_>, name: &str) -> PyResult<PyObject> {
        self.find(name)?.to_numpy(py)
    }

    fn __contains__(&self, name: &str) -> bool {
        self.names.iter().any(|n| n == name)
    }

    fn __len__(&self) -> usize {
        self.names.len()
    }

    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(PyList::new(py, &self.names)?.try_iter()?.into_any())
    }

    fn __repr__(&self) -> String {
        format!(
            "Columns({} rows: {})",
            self.nrows(),
            self.names
                .iter()
                .zip(&self.cols)
                .map(|(n, c)| format!("{n} {}", c.dtype()))
                .collect::<Vec<_>>()
                .join(", ")
        )
    }

    /// A copy of the table.
    fn copy(&self) -> Self {
        self.clone()
    }

    /// Appends the columns of `other` (names new to this table, same length).
    fn update(&mut self, other: &Columns) -> PyResult<()> {
        for (n, c) in other.names.iter().zip(&other.cols) {
            self.push(n.clone(), c.clone())?;
        }
        Ok(())
    }

    /// A new table of 1-D columns, each (name, source, component, times, over, dtype): the float
    /// column `source` (its `component` for a series of rows) as `x * times / over` (the same floats as
    /// numpy's `x * times / over`), or an integer/bool column as it is; `dtype` "int8" makes a bool or
    /// integer column int8 (None: keep the type).
    fn derive(&self, layout: Vec<Derived>) -> PyResult<Columns> {
        let mut out = Columns::default();
        for (name, source, component, times, over, dtype) in layout {
            let col = self.find(&source)?;
            let picked = match (col, component) {
                (Col::Rows { data, width }, Some(k)) if k < *width => Col::F64(
                    data.iter()
                        .skip(k)
                        .step_by(*width)
                        .map(|x| x * times / over)
                        .collect(),
                ),
                (Col::F64(v), None) => Col::F64(v.iter().map(|x| x * times / over).collect()),
                (c, None) if times == 1.0 && over == 1.0 && !matches!(c, Col::Rows { .. }) => {
                    c.clone()
                }
                (c, _) => {
                    let what = match component {
                        Some(k) => format!("component {k}"),
                        None => "the whole column".to_string(),
                    };
                    return Err(PyValueError::new_err(format!(
                        "output column {name:?}: cannot take {what} (times {times}, over {over}) of \
                         {source:?}, {}",
                        shape(c)
                    )));
                }
            };
            let picked = match dtype.as_deref() {
                None => picked,
                Some("int8") => Col::I8(match &picked {
                    Col::Bool(v) => v.iter().map(|&b| i8::from(b)).collect(),
                    Col::I8(v) => v.clone(),
                    other => {
                        return Err(PyValueError::new_err(format!(
                            "output column {name:?}: {source:?} is {}, not bool or int8",
                            shape(other)
                        )))
                    }
                }),
                Some(other) => {
                    return Err(PyValueError::new_err(format!(
                        "output column {name:?}: dtype must be 'int8' or None, got {other:?}"
                    )))
                }
            };
            out.push(name, picked)?;
        }
        Ok(out)
    }
}

/// Writes the 1-D columns of `columns` with the schema metadata `metadata` (str -> str) to `path` as
/// Parquet (see `deorbit-io`), the GIL released. The caller renames the file into place.
#[pyfunction]
#[pyo3(signature = (path, columns, metadata=None))]
fn write_parquet(
    py: Python<'_>,
    path: PathBuf,
    columns: PyRef<'_, Columns>,
    metadata: Option<&Bound<'_, PyDict>>,
) -> PyResult<()> {
    let mut kv = Vec::new();
    if let Some(m) = metadata {
        for (k, v) in m.iter() {
            kv.push((k.extract::<String>()?, v.extract::<String>()?));
        }
    }
    let table: &Columns = &columns;
    let mut data = Vec::with_capacity(table.cols.len());
    for (n, c) in table.names.iter().zip(&table.cols) {
        let d = c.data().ok_or_else(|| {
            PyValueError::new_err(format!(
                "column {n:?} is {}: a table holds 1-D columns",
                shape(c)
            ))
        })?;
        data.push((n.as_str(), d));
    }
    py.allow_threads(|| io_write_parquet(&path, &data, &kv))
        .map_err(|e| match e {
            TableError::Io { .. } => PyOSError::new_err(e.to_string()),
            other => PyValueError::new_err(other.to_string()),
        })
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Columns>()?;
    m.add_function(wrap_pyfunction!(write_parquet, m)?)?;
    Ok(())
}
