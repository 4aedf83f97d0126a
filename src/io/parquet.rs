//! A minimal Parquet table writer and reader (the `parquet` crate's column API, no Arrow): named
//! columns of numbers, flags, text and UTC times, some nullable, and the file's key-value
//! metadata. pandas, pyarrow and DuckDB read the files (zstd-compressed pages); the climatology
//! writes its part files, aggregate and per-profile rows with it and reads its parts back.

use parquet::basic::{Compression, ZstdLevel};
use parquet::data_type::{BoolType, ByteArray, ByteArrayType, DoubleType, Int32Type, Int64Type};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::parser::parse_message_type;
use std::io::Write;
use std::sync::Arc;
use thiserror::Error;

/// One column's values.
#[derive(Debug, Clone, PartialEq)]
pub enum ColumnData {
    /// Numbers, `None` for null (DOUBLE, optional).
    F64(Vec<Option<f64>>),
    /// Whole numbers (INT64, required).
    I64(Vec<i64>),
    /// Small whole numbers (INT32, required).
    I32(Vec<i32>),
    /// Flags (BOOLEAN, required).
    Bool(Vec<bool>),
    /// Text, `None` for null (BYTE_ARRAY UTF-8 string, optional).
    Text(Vec<Option<String>>),
    /// UTC times, milliseconds since 1970 (INT64 TIMESTAMP(MILLIS, UTC), required).
    TimeMs(Vec<i64>),
}

impl ColumnData {
    /// Number of values.
    pub fn len(&self) -> usize {
        match self {
            Self::F64(v) => v.len(),
            Self::I64(v) | Self::TimeMs(v) => v.len(),
            Self::I32(v) => v.len(),
            Self::Bool(v) => v.len(),
            Self::Text(v) => v.len(),
        }
    }

    /// Whether it has no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn schema(&self, name: &str) -> String {
        match self {
            Self::F64(_) => format!("OPTIONAL DOUBLE {name};"),
            Self::I64(_) => format!("REQUIRED INT64 {name};"),
            Self::I32(_) => format!("REQUIRED INT32 {name};"),
            Self::Bool(_) => format!("REQUIRED BOOLEAN {name};"),
            Self::Text(_) => format!("OPTIONAL BYTE_ARRAY {name} (STRING);"),
            Self::TimeMs(_) => format!("REQUIRED INT64 {name} (TIMESTAMP(MILLIS,true));"),
        }
    }
}

/// Named columns of equal length, and the file's key-value metadata.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    /// The columns, in file order: name and values.
    pub columns: Vec<(String, ColumnData)>,
    /// Key-value metadata (provenance).
    pub metadata: Vec<(String, String)>,
}

/// A Parquet file that cannot be written or read as a table.
#[derive(Debug, Error)]
pub enum ParquetError {
    /// The parquet crate's error, with the file.
    #[error("{source_name}: Parquet: {message}")]
    Format {
        /// The file.
        source_name: String,
        /// The crate's message.
        message: String,
    },
    /// A column that is missing or of another type than expected.
    #[error("{source_name}: column `{column}`: {message}")]
    Column {
        /// The file.
        source_name: String,
        /// The column.
        column: String,
        /// What is wrong.
        message: String,
    },
}

impl Table {
    /// The column named `name`.
    pub fn column(&self, name: &str) -> Option<&ColumnData> {
        self.columns.iter().find(|(n, _)| n == name).map(|(_, c)| c)
    }

    /// The metadata value of `key`.
    pub fn meta(&self, key: &str) -> Option<&str> {
        self.metadata.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }

    /// Number of rows (that of the first column).
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, |(_, c)| c.len())
    }
}

/// Writes `table` as one Parquet file to `writer` (one row group per 65,536 rows); `source_name`
/// names it in errors.
pub fn write_table<W: Write + Send>(writer: W, table: &Table, source_name: &str) -> Result<(), ParquetError> {
    let err = |e: parquet::errors::ParquetError| ParquetError::Format {
        source_name: source_name.to_string(),
        message: e.to_string(),
    };
    let schema: String = table.columns.iter().map(|(n, c)| c.schema(n)).collect::<Vec<_>>().join(" ");
    let schema = Arc::new(parse_message_type(&format!("message table {{ {schema} }}")).map_err(err)?);
    let metadata = table.metadata.iter().map(|(k, v)| KeyValue::new(k.clone(), v.clone())).collect();
    let properties = WriterProperties::builder()
        .set_compression(Compression::ZSTD(ZstdLevel::try_new(3).map_err(err)?))
        .set_key_value_metadata(Some(metadata))
        .build();
    let mut file = SerializedFileWriter::new(writer, schema, Arc::new(properties)).map_err(err)?;
    let rows = table.rows();
    const GROUP: usize = 65_536;
    for start in (0..rows.max(1)).step_by(GROUP) {
        let range = start..(start + GROUP).min(rows);
        let mut group = file.next_row_group().map_err(err)?;
        for (_, data) in &table.columns {
            let mut column = group.next_column().map_err(err)?.ok_or_else(|| ParquetError::Format {
                source_name: source_name.to_string(),
                message: "schema and columns disagree".into(),
            })?;
            let r = range.clone();
            match data {
                ColumnData::F64(v) => {
                    let values: Vec<f64> = v[r.clone()].iter().flatten().copied().collect();
                    let levels: Vec<i16> = v[r].iter().map(|x| i16::from(x.is_some())).collect();
                    column.typed::<DoubleType>().write_batch(&values, Some(&levels), None).map_err(err)?;
                }
                ColumnData::I64(v) | ColumnData::TimeMs(v) => {
                    column.typed::<Int64Type>().write_batch(&v[r], None, None).map_err(err)?;
                }
                ColumnData::I32(v) => {
                    column.typed::<Int32Type>().write_batch(&v[r], None, None).map_err(err)?;
                }
                ColumnData::Bool(v) => {
                    column.typed::<BoolType>().write_batch(&v[r], None, None).map_err(err)?;
                }
                ColumnData::Text(v) => {
                    let values: Vec<ByteArray> =
                        v[r.clone()].iter().flatten().map(|s| ByteArray::from(s.as_bytes().to_vec())).collect();
                    let levels: Vec<i16> = v[r].iter().map(|x| i16::from(x.is_some())).collect();
                    column.typed::<ByteArrayType>().write_batch(&values, Some(&levels), None).map_err(err)?;
                }
            }
            column.close().map_err(err)?;
        }
        group.close().map_err(err)?;
    }
    file.close().map_err(err)?;
    Ok(())
}

/// The key-value metadata of the Parquet file `file` (its footer only).
pub fn read_metadata(file: std::fs::File, source_name: &str) -> Result<Vec<(String, String)>, ParquetError> {
    let reader = open(file, source_name)?;
    Ok(metadata_of(&reader))
}

fn open(file: std::fs::File, source_name: &str) -> Result<SerializedFileReader<std::fs::File>, ParquetError> {
    SerializedFileReader::new(file)
        .map_err(|e| ParquetError::Format { source_name: source_name.to_string(), message: e.to_string() })
}

fn metadata_of(reader: &SerializedFileReader<std::fs::File>) -> Vec<(String, String)> {
    reader
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .map(|kv| kv.iter().map(|k| (k.key.clone(), k.value.clone().unwrap_or_default())).collect())
        .unwrap_or_default()
}

/// Reads the Parquet file `file` as a table: every column of a type [`ColumnData`] holds (a
/// required DOUBLE or STRING read as nullable), with its metadata.
pub fn read_table(file: std::fs::File, source_name: &str) -> Result<Table, ParquetError> {
    use parquet::basic::{LogicalType, Type as Physical};
    use parquet::column::reader::ColumnReader;
    let reader = open(file, source_name)?;
    let err = |e: parquet::errors::ParquetError| ParquetError::Format {
        source_name: source_name.to_string(),
        message: e.to_string(),
    };
    let schema = reader.metadata().file_metadata().schema_descr_ptr();
    let mut columns: Vec<(String, ColumnData)> = Vec::new();
    for k in 0..schema.num_columns() {
        let c = schema.column(k);
        let name = c.name().to_string();
        let timestamp = matches!(c.logical_type_ref(), Some(LogicalType::Timestamp { .. }));
        let data = match c.physical_type() {
            Physical::DOUBLE => ColumnData::F64(Vec::new()),
            Physical::INT64 if timestamp => ColumnData::TimeMs(Vec::new()),
            Physical::INT64 => ColumnData::I64(Vec::new()),
            Physical::INT32 => ColumnData::I32(Vec::new()),
            Physical::BOOLEAN => ColumnData::Bool(Vec::new()),
            Physical::BYTE_ARRAY => ColumnData::Text(Vec::new()),
            other => {
                return Err(ParquetError::Column {
                    source_name: source_name.to_string(),
                    column: name,
                    message: format!("type {other} is not read"),
                })
            }
        };
        columns.push((name, data));
    }
    for g in 0..reader.num_row_groups() {
        let group = reader.get_row_group(g).map_err(err)?;
        let rows = group.metadata().num_rows() as usize;
        for (k, (_, data)) in columns.iter_mut().enumerate() {
            let mut levels: Vec<i16> = Vec::with_capacity(rows);
            let max = schema.column(k).max_def_level();
            match (group.get_column_reader(k).map_err(err)?, data) {
                (ColumnReader::DoubleColumnReader(mut r), ColumnData::F64(out)) => {
                    let mut values = Vec::with_capacity(rows);
                    r.read_records(rows, Some(&mut levels), None, &mut values).map_err(err)?;
                    if max == 0 {
                        out.extend(values.into_iter().map(Some));
                    } else {
                        out.extend(spread(values, &levels, max));
                    }
                }
                (ColumnReader::Int64ColumnReader(mut r), ColumnData::I64(out) | ColumnData::TimeMs(out)) => {
                    r.read_records(rows, None, None, out).map_err(err)?;
                }
                (ColumnReader::Int32ColumnReader(mut r), ColumnData::I32(out)) => {
                    r.read_records(rows, None, None, out).map_err(err)?;
                }
                (ColumnReader::BoolColumnReader(mut r), ColumnData::Bool(out)) => {
                    r.read_records(rows, None, None, out).map_err(err)?;
                }
                (ColumnReader::ByteArrayColumnReader(mut r), ColumnData::Text(out)) => {
                    let mut values: Vec<ByteArray> = Vec::with_capacity(rows);
                    r.read_records(rows, Some(&mut levels), None, &mut values).map_err(err)?;
                    let texts: Vec<String> =
                        values.iter().map(|b| String::from_utf8_lossy(b.data()).into_owned()).collect();
                    if max == 0 {
                        out.extend(texts.into_iter().map(Some));
                    } else {
                        out.extend(spread(texts, &levels, max));
                    }
                }
                _ => {
                    return Err(ParquetError::Format {
                        source_name: source_name.to_string(),
                        message: "a column reader of another type than its schema".into(),
                    })
                }
            }
        }
    }
    Ok(Table { columns, metadata: metadata_of(&reader) })
}

/// `values` (the non-null ones) spread over the rows by their definition levels.
fn spread<T>(values: Vec<T>, levels: &[i16], max: i16) -> Vec<Option<T>> {
    let mut it = values.into_iter();
    levels.iter().map(|&l| if l == max { it.next() } else { None }).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_table_round_trips() {
        let table = Table {
            columns: vec![
                ("x".into(), ColumnData::F64(vec![Some(1.5), None, Some(f64::MIN_POSITIVE)])),
                ("n".into(), ColumnData::I64(vec![1, -2, 3])),
                ("k".into(), ColumnData::I32(vec![7, 8, 9])),
                ("b".into(), ColumnData::Bool(vec![true, false, true])),
                ("s".into(), ColumnData::Text(vec![Some("a".into()), None, Some("θ".into())])),
                ("t".into(), ColumnData::TimeMs(vec![0, 3_600_000, 1_600_000_000_000])),
            ],
            metadata: vec![("plan".into(), "abc".into())],
        };
        let dir = std::env::temp_dir().join(format!("stratotether-parquet-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.parquet");
        write_table(std::fs::File::create(&path).unwrap(), &table, "t.parquet").unwrap();
        let back = read_table(std::fs::File::open(&path).unwrap(), "t.parquet").unwrap();
        assert_eq!(back, table);
        assert_eq!(read_metadata(std::fs::File::open(&path).unwrap(), "t").unwrap(), table.metadata);
        std::fs::write(&path, b"not parquet").unwrap();
        let bad = read_table(std::fs::File::open(&path).unwrap(), "t.parquet").unwrap_err();
        assert!(bad.to_string().starts_with("t.parquet: Parquet:"), "{bad}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
