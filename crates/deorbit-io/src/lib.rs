//! deorbit's output tables: named, equal-length 1-D columns with key/value metadata, written as
//! Parquet the way pyarrow writes them by default (one row group, nullable columns with no nulls, plain
//! encoding, no dictionary, Snappy pages, statistics), so that pyarrow reads back the same column
//! names, types, values and schema metadata.
//!
//! No models here and no Python: the bindings hand in borrowed column buffers.

use std::fs::File;
use std::path::Path;
use std::sync::Arc;

use parquet::basic::{Compression, LogicalType, Repetition, Type as PhysicalType};
use parquet::data_type::{BoolType, ByteArray, ByteArrayType, DoubleType, Int32Type, Int64Type};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;

/// One column's values, borrowed.
#[derive(Clone, Copy, Debug)]
pub enum ColumnData<'a> {
    F64(&'a [f64]),
    I64(&'a [i64]),
    I32(&'a [i32]),
    /// Stored as Parquet INT32 annotated as an 8-bit signed integer (Arrow's `int8`).
    I8(&'a [i8]),
    Bool(&'a [bool]),
    /// UTF-8 text (Arrow's `string`).
    Utf8(&'a [String]),
}

impl ColumnData<'_> {
    pub fn len(&self) -> usize {
        match self {
            ColumnData::F64(v) => v.len(),
            ColumnData::I64(v) => v.len(),
            ColumnData::I32(v) => v.len(),
            ColumnData::I8(v) => v.len(),
            ColumnData::Bool(v) => v.len(),
            ColumnData::Utf8(v) => v.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn schema_field(&self, name: &str) -> parquet::errors::Result<Type> {
        let (physical, logical) = match self {
            ColumnData::F64(_) => (PhysicalType::DOUBLE, None),
            ColumnData::I64(_) => (PhysicalType::INT64, None),
            ColumnData::I32(_) => (PhysicalType::INT32, None),
            ColumnData::I8(_) => (PhysicalType::INT32, Some(LogicalType::integer(8, true))),
            ColumnData::Bool(_) => (PhysicalType::BOOLEAN, None),
            ColumnData::Utf8(_) => (PhysicalType::BYTE_ARRAY, Some(LogicalType::String)),
        };
        Type::primitive_type_builder(name, physical)
            .with_repetition(Repetition::OPTIONAL) // pyarrow's fields are nullable
            .with_logical_type(logical)
            .build()
    }
}

/// Why a table was not written.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    #[error("column {name:?} holds {len} values, the first column {rows}")]
    Length {
        name: String,
        len: usize,
        rows: usize,
    },
    #[error("column name {0:?} appears twice")]
    Duplicate(String),
    #[error("cannot write {path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("cannot write {path}: {source}")]
    Parquet {
        path: String,
        source: parquet::errors::ParquetError,
    },
}

/// Writes `columns` (in order) with the schema metadata `metadata` to `path` as one Parquet row group.
/// The file is created or truncated; the caller makes the write atomic (a temporary path, renamed).
pub fn write_parquet(
    path: &Path,
    columns: &[(&str, ColumnData<'_>)],
    metadata: &[(String, String)],
) -> Result<(), TableError> {
    let rows = columns.first().map_or(0, |(_, c)| c.len());
    for (k, (name, col)) in columns.iter().enumerate() {
        if col.len() != rows {
            return Err(TableError::Length {
                name: (*name).to_string(),
                len: col.len(),
                rows,
            });
        }
        if columns[..k].iter().any(|(other, _)| other == name) {
            return Err(TableError::Duplicate((*name).to_string()));
        }
    }
    let shown = path.display().to_string();
    let parquet_err = |source| TableError::Parquet {
        path: shown.clone(),
        source,
    };
    let file = File::create(path).map_err(|source| TableError::Io {
        path: shown.clone(),
        source,
    })?;
    let fields = columns
        .iter()
        .map(|(name, col)| col.schema_field(name).map(Arc::new))
        .collect::<parquet::errors::Result<Vec<_>>>()
        .map_err(parquet_err)?;
    let schema = Type::group_type_builder("schema")
        .with_fields(fields)
        .build()
        .map_err(parquet_err)?;
    let kv: Vec<KeyValue> = metadata
        .iter()
        .map(|(k, v)| KeyValue::new(k.clone(), v.clone()))
        .collect();
    let props = WriterProperties::builder()
        .set_compression(Compression::SNAPPY)
        .set_dictionary_enabled(false) // float samples rarely repeat: plain pages, as before
        .set_key_value_metadata((!kv.is_empty()).then_some(kv))
        .build();
    let mut writer =
        SerializedFileWriter::new(file, Arc::new(schema), Arc::new(props)).map_err(parquet_err)?;
    let mut group = writer.next_row_group().map_err(parquet_err)?;
    let present = vec![1i16; rows]; // every value is present: definition level 1
    for (_, col) in columns {
        let mut column = group
            .next_column()
            .map_err(parquet_err)?
            .expect("one column writer per schema field");
        let defs = Some(present.as_slice());
        let written = match col {
            ColumnData::F64(v) => column.typed::<DoubleType>().write_batch(v, defs, None),
            ColumnData::I64(v) => column.typed::<Int64Type>().write_batch(v, defs, None),
            ColumnData::I32(v) => column.typed::<Int32Type>().write_batch(v, defs, None),
            ColumnData::I8(v) => {
                let wide: Vec<i32> = v.iter().map(|&x| i32::from(x)).collect();
                column.typed::<Int32Type>().write_batch(&wide, defs, None)
            }
            ColumnData::Bool(v) => column.typed::<BoolType>().write_batch(v, defs, None),
            ColumnData::Utf8(v) => {
                let bytes: Vec<ByteArray> = v.iter().map(|s| ByteArray::from(s.as_str())).collect();
                column
                    .typed::<ByteArrayType>()
                    .write_batch(&bytes, defs, None)
            }
        };
        written.map_err(parquet_err)?;
        column.close().map_err(parquet_err)?;
    }
    group.close().map_err(parquet_err)?;
    writer.close().map_err(parquet_err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unequal_and_duplicate_columns_are_refused_before_the_file_is_made() {
        let dir = std::env::temp_dir().join(format!("deorbit-io-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.parquet");
        let a = [1.0, 2.0];
        let b = [1i64];
        let err = write_parquet(
            &path,
            &[("a", ColumnData::F64(&a)), ("b", ColumnData::I64(&b))],
            &[],
        );
        assert!(
            matches!(err, Err(TableError::Length { ref name, len: 1, rows: 2 }) if name == "b")
        );
        let err = write_parquet(
            &path,
            &[("a", ColumnData::F64(&a)), ("a", ColumnData::F64(&a))],
            &[],
        );
        assert!(matches!(err, Err(TableError::Duplicate(ref n)) if n == "a"));
        assert!(!path.exists());
        let text = ["x".to_string(), "é".to_string()];
        let flags = [true, false];
        write_parquet(
            &path,
            &[
                ("a", ColumnData::F64(&a)),
                ("s", ColumnData::Utf8(&text)),
                ("f", ColumnData::Bool(&flags)),
            ],
            &[("k".into(), "v".into())],
        )
        .unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[..4], b"PAR1");
        assert_eq!(&bytes[bytes.len() - 4..], b"PAR1");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
