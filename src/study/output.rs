//! Result files: CSV (the `csv` crate), a JSON schema beside it, and Parquet (feature
//! `parquet`).
//!
//! The columns are `case`, the parameters, the outputs, `error` and `t_reached [s]`; a parameter
//! or output column is headed `name [unit]`. A failed case has empty output cells (NaN in pandas,
//! null in Polars and DuckDB), its message under `error` and the time it reached under
//! `t_reached [s]`; a case that succeeded has those two empty. The numbers are written in the
//! shortest form that reads back to the same `f64` ([`format_f64`]), so a file read back
//! is the same bits, which is what lets [`merge`](super::merge) reproduce a single-process run
//! exactly.
//!
//! ```python
//! import pandas as pd                      # or polars.read_csv, duckdb.read_csv
//! df = pd.read_csv("pile_press.csv")
//! ok = df[df["error"].isna()]
//! ```

use super::{CaseError, Column, Design, Row, Shard, StudyResults, Timing};
use crate::Error;
use std::path::Path;

/// A results file to merge that cannot be read: an input of the study, as a parameter file is.
fn read_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Study {
        location: format!("results file {}", path.display()),
        message: format!("cannot read the results file: {e}"),
    }
}

fn io_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::OutputFile {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// The shortest text that parses back to the same `f64`: plain for magnitudes in
/// `[1e-4, 1e15)` and zero, exponent form otherwise (both of Rust's float formats round-trip),
/// with `.0` after a whole number so that a reader guessing types (DuckDB, Polars) takes the
/// column as floating point. The solution CSV of `lagrangian::output` writes the same.
pub fn format_f64(v: f64) -> String {
    crate::error::round_trip(v)
}

/// The header of the result files.
pub fn headers(params: &[Column], outputs: &[Column]) -> Vec<String> {
    let mut h = vec!["case".to_string()];
    h.extend(params.iter().chain(outputs).map(Column::header));
    h.push("error".into());
    h.push("t_reached [s]".into());
    h
}

/// Writes the rows as CSV.
///
/// # Errors
/// [`Error::OutputFile`] naming `path` if it cannot be written.
pub fn write_csv(results: &StudyResults, path: &Path) -> Result<(), Error> {
    let mut w = csv::Writer::from_path(path).map_err(|e| io_err(path, e))?;
    w.write_record(headers(&results.params, &results.outputs))
        .map_err(|e| io_err(path, e))?;
    let n_out = results.outputs.len();
    let mut rec: Vec<String> = Vec::new();
    for r in &results.rows {
        rec.clear();
        rec.push(r.case.to_string());
        rec.extend(r.params.iter().map(|&v| format_f64(v)));
        match &r.outcome {
            Ok(v) => {
                rec.extend(v.iter().map(|&x| format_f64(x)));
                rec.push(String::new());
                rec.push(String::new());
            }
            Err(e) => {
                rec.extend(std::iter::repeat_n(String::new(), n_out));
                rec.push(e.message.clone());
                rec.push(e.t_reached.map(format_f64).unwrap_or_default());
            }
        }
        w.write_record(&rec).map_err(|e| io_err(path, e))?;
    }
    w.flush().map_err(|e| io_err(path, e))
}

/// Reads a CSV written by [`write_csv`] for a study of `design` with these `outputs`, checking
/// the header and that every row's parameter values are the design's for its case, bit for bit
/// (so a shard file from another study, or an edited one, is refused). `shard` is recorded in
/// the result.
///
/// # Errors
/// [`Error::Study`] if the file cannot be read, or naming the file and line for a header that
/// is not this study's, a malformed row, a case index beyond the design or parameter values
/// that are not the design's.
pub fn read_csv(
    path: &Path,
    design: &Design,
    outputs: &[Column],
    shard: Shard,
) -> Result<StudyResults, Error> {
    let bad = |line: u64, message: String| Error::Study {
        location: format!("results file {}:{line}", path.display()),
        message,
    };
    let mut rd = csv::Reader::from_path(path).map_err(|e| read_err(path, e))?;
    let want = headers(design.params(), outputs);
    let got: Vec<String> = rd
        .headers()
        .map_err(|e| read_err(path, e))?
        .iter()
        .map(str::to_string)
        .collect();
    if got != want {
        return Err(bad(
            1,
            format!(
                "the header is not this study's: expected `{}`, found `{}`",
                want.join(","),
                got.join(",")
            ),
        ));
    }
    let p = design.params().len();
    let n_out = outputs.len();
    let num = |s: &str, line: u64, what: &str| -> Result<f64, Error> {
        s.parse::<f64>()
            .map_err(|_| bad(line, format!("{what}: `{s}` is not a number")))
    };
    let mut rows = Vec::new();
    for (k, rec) in rd.records().enumerate() {
        let line = k as u64 + 2;
        let rec = rec.map_err(|e| bad(line, e.to_string()))?;
        let case: usize = rec[0]
            .parse()
            .map_err(|_| bad(line, format!("case `{}` is not an index", &rec[0])))?;
        if case >= design.len() {
            return Err(bad(
                line,
                format!("case {case} is beyond the design's {} cases", design.len()),
            ));
        }
        let params = (0..p)
            .map(|j| num(&rec[1 + j], line, "parameter"))
            .collect::<Result<Vec<f64>, Error>>()?;
        let same = params
            .iter()
            .zip(design.case(case))
            .all(|(a, b)| a.to_bits() == b.to_bits());
        if !same {
            return Err(bad(
                line,
                format!(
                    "the parameters of case {case} are not the design's ({:?} in the design): \
                     the file is of another study",
                    design.case(case)
                ),
            ));
        }
        let error = &rec[1 + p + n_out];
        let outcome = if error.is_empty() {
            Ok((0..n_out)
                .map(|j| num(&rec[1 + p + j], line, "output"))
                .collect::<Result<Vec<f64>, Error>>()?)
        } else {
            let t = &rec[2 + p + n_out];
            let t_reached = if t.is_empty() {
                None
            } else {
                Some(num(t, line, "t_reached")?)
            };
            Err(CaseError::new(error, t_reached))
        };
        rows.push(Row {
            case,
            params,
            outcome,
        });
    }
    Ok(StudyResults {
        params: design.params().to_vec(),
        outputs: outputs.to_vec(),
        total_cases: design.len(),
        shard,
        rows,
        timing: Timing::default(),
    })
}

fn json_str(s: &str) -> String {
    let mut o = String::with_capacity(s.len() + 2);
    o.push('"');
    for c in s.chars() {
        match c {
            '"' => o.push_str("\\\""),
            '\\' => o.push_str("\\\\"),
            c if (c as u32) < 0x20 => o.push_str(&format!("\\u{:04x}", c as u32)),
            c => o.push(c),
        }
    }
    o.push('"');
    o
}

/// The sidecar schema of a result file, as JSON: every column's header, name, unit and role
/// (`meta`, `parameter`, `output`), the design's sampling, the number of cases and the shard.
pub fn schema_json(results: &StudyResults, study: &str, sampling: &str) -> String {
    let mut cols = vec![
        r#"    {"header": "case", "name": "case", "unit": "-", "role": "meta", "type": "int64"}"#
            .to_string(),
    ];
    let col = |c: &Column, role: &str| {
        format!(
            r#"    {{"header": {}, "name": {}, "unit": {}, "role": "{role}", "type": "float64"}}"#,
            json_str(&c.header()),
            json_str(&c.name),
            json_str(&c.unit)
        )
    };
    cols.extend(results.params.iter().map(|c| col(c, "parameter")));
    cols.extend(results.outputs.iter().map(|c| col(c, "output")));
    cols.push(r#"    {"header": "error", "name": "error", "unit": "-", "role": "meta", "type": "string"}"#.into());
    cols.push(r#"    {"header": "t_reached [s]", "name": "t_reached", "unit": "s", "role": "meta", "type": "float64"}"#.into());
    format!(
        "{{\n  \"study\": {},\n  \"sampling\": {},\n  \"total_cases\": {},\n  \"shard\": \"{}\",\n  \
         \"rows\": {},\n  \"failures\": {},\n  \"columns\": [\n{}\n  ]\n}}\n",
        json_str(study),
        json_str(sampling),
        results.total_cases,
        results.shard,
        results.rows.len(),
        results.failures(),
        cols.join(",\n")
    )
}

/// Writes the rows as Parquet (feature `parquet`): `case` INT64, the parameters DOUBLE, the
/// outputs DOUBLE (null for a failed case), `error` UTF-8 string and `t_reached [s]` DOUBLE
/// (null for a case that succeeded), uncompressed, one row group; the column names are the
/// CSV's headers, and the file's key-value metadata holds each column's unit under
/// `unit:<header>`.
///
/// # Errors
/// [`Error::OutputFile`] naming `path` if it cannot be written.
#[cfg(feature = "parquet")]
#[cfg_attr(docsrs, doc(cfg(feature = "parquet")))]
pub fn write_parquet(results: &StudyResults, path: &Path) -> Result<(), Error> {
    use parquet::basic::{ConvertedType, LogicalType, Repetition, Type as Physical};
    use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
    use parquet::file::metadata::KeyValue;
    use parquet::file::properties::WriterProperties;
    use parquet::file::writer::SerializedFileWriter;
    use parquet::schema::types::Type;
    use std::sync::Arc;

    let err = |e: parquet::errors::ParquetError| io_err(path, e);
    let prim = |name: &str, t: Physical, rep: Repetition| {
        Type::primitive_type_builder(name, t)
            .with_repetition(rep)
            .build()
            .map(Arc::new)
    };
    let mut fields = vec![prim("case", Physical::INT64, Repetition::REQUIRED).map_err(err)?];
    for c in &results.params {
        fields.push(prim(&c.header(), Physical::DOUBLE, Repetition::REQUIRED).map_err(err)?);
    }
    for c in &results.outputs {
        fields.push(prim(&c.header(), Physical::DOUBLE, Repetition::OPTIONAL).map_err(err)?);
    }
    fields.push(Arc::new(
        Type::primitive_type_builder("error", Physical::BYTE_ARRAY)
            .with_repetition(Repetition::OPTIONAL)
            .with_logical_type(Some(LogicalType::String))
            .with_converted_type(ConvertedType::UTF8)
            .build()
            .map_err(err)?,
    ));
    fields.push(prim("t_reached [s]", Physical::DOUBLE, Repetition::OPTIONAL).map_err(err)?);
    let schema = Arc::new(
        Type::group_type_builder("study")
            .with_fields(fields)
            .build()
            .map_err(err)?,
    );
    let mut kv: Vec<KeyValue> = results
        .params
        .iter()
        .chain(&results.outputs)
        .map(|c| KeyValue::new(format!("unit:{}", c.header()), c.unit.clone()))
        .collect();
    kv.push(KeyValue::new(
        "total_cases".into(),
        results.total_cases.to_string(),
    ));
    kv.push(KeyValue::new("shard".into(), results.shard.to_string()));
    let props = Arc::new(
        WriterProperties::builder()
            .set_key_value_metadata(Some(kv))
            .build(),
    );
    let file = std::fs::File::create(path).map_err(|e| io_err(path, e))?;
    let mut writer = SerializedFileWriter::new(file, schema, props).map_err(err)?;
    let mut group = writer.next_row_group().map_err(err)?;
    let rows = &results.rows;
    let ok_def: Vec<i16> = rows.iter().map(|r| r.outcome.is_ok() as i16).collect();
    let err_def: Vec<i16> = ok_def.iter().map(|d| 1 - d).collect();
    let mut col = 0usize;
    while let Some(mut cw) = group.next_column().map_err(err)? {
        if col == 0 {
            let v: Vec<i64> = rows.iter().map(|r| r.case as i64).collect();
            cw.typed::<Int64Type>()
                .write_batch(&v, None, None)
                .map_err(err)?;
        } else if col <= results.params.len() {
            let v: Vec<f64> = rows.iter().map(|r| r.params[col - 1]).collect();
            cw.typed::<DoubleType>()
                .write_batch(&v, None, None)
                .map_err(err)?;
        } else if col <= results.params.len() + results.outputs.len() {
            let j = col - 1 - results.params.len();
            let v: Vec<f64> = rows
                .iter()
                .filter_map(|r| r.outcome.as_ref().ok().map(|o| o[j]))
                .collect();
            cw.typed::<DoubleType>()
                .write_batch(&v, Some(&ok_def), None)
                .map_err(err)?;
        } else if col == results.params.len() + results.outputs.len() + 1 {
            let v: Vec<ByteArray> = rows
                .iter()
                .filter_map(|r| r.outcome.as_ref().err())
                .map(|e| ByteArray::from(e.message.as_str()))
                .collect();
            cw.typed::<ByteArrayType>()
                .write_batch(&v, Some(&err_def), None)
                .map_err(err)?;
        } else {
            let (v, def): (Vec<f64>, Vec<i16>) = rows
                .iter()
                .map(|r| match &r.outcome {
                    Err(CaseError {
                        t_reached: Some(t), ..
                    }) => (Some(*t), 1),
                    _ => (None, 0),
                })
                .fold((Vec::new(), Vec::new()), |(mut v, mut d), (t, k)| {
                    v.extend(t);
                    d.push(k);
                    (v, d)
                });
            cw.typed::<DoubleType>()
                .write_batch(&v, Some(&def), None)
                .map_err(err)?;
        }
        cw.close().map_err(err)?;
        col += 1;
    }
    group.close().map_err(err)?;
    writer.close().map_err(err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::format_f64;

    #[test]
    fn numbers_round_trip_bit_for_bit() {
        let mut g = super::super::SplitMix64::new(9);
        for _ in 0..20_000 {
            let v = f64::from_bits(g.next_u64());
            if v.is_nan() {
                continue;
            }
            let s = format_f64(v);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{s}");
        }
        for v in [
            0.0,
            -0.0,
            1e-4,
            9.99e14,
            1e15,
            0.1,
            5e-324,
            f64::MAX,
            f64::INFINITY,
        ] {
            assert_eq!(format_f64(v).parse::<f64>().unwrap().to_bits(), v.to_bits());
        }
        assert_eq!(format_f64(0.25), "0.25");
        assert_eq!(format_f64(100.0), "100.0");
        assert_eq!(format_f64(-0.0), "-0.0");
        assert_eq!(format_f64(1.5e-7), "1.5e-7");
    }
}
