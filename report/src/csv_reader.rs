//! Streaming reader for the simulator's `recording.csv`.
//!
//! Recordings reach a few hundred thousand rows, so the file is read line by
//! line through one reused buffer and only the requested columns are parsed;
//! columns are found by header name, so their order and any extra columns do
//! not matter.

use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::Path;

use crate::error::ReportError;

/// Reads the named `columns` of the CSV file at `path`, calling `on_row` once per
/// data row with the values in the order of `columns`.
///
/// Fields are parsed with Rust's `f64` parser after trimming spaces, so `NaN`,
/// `inf` and `-inf` are accepted and passed through unchanged. Blank lines are
/// skipped. Returns the number of data rows.
///
/// # Errors
/// [`ReportError::Io`], [`ReportError::NoHeader`], [`ReportError::MissingColumn`]
/// (first missing name), [`ReportError::BadNumber`], [`ReportError::ShortRow`] and
/// [`ReportError::Truncated`] with the 1-based line number (the header is line 1).
pub fn read_columns<F>(path: &Path, columns: &[&str], mut on_row: F) -> Result<u64, ReportError>
where
    F: FnMut(&[f64]),
{
    let io_err = |source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = File::open(path).map_err(io_err)?;
    let mut reader = BufReader::with_capacity(1 << 16, file);
    let mut line = String::new();

    if reader.read_line(&mut line).map_err(io_err)? == 0 {
        return Err(ReportError::NoHeader {
            path: path.to_path_buf(),
        });
    }
    let (header_len, slot_of_field) = header_slots(path, &line, columns)?;
    let mut values = vec![f64::NAN; columns.len()];
    let mut line_no: u64 = 1;
    let mut rows: u64 = 0;
    loop {
        line.clear();
        if reader.read_line(&mut line).map_err(io_err)? == 0 {
            break;
        }
        line_no += 1;
        let unterminated = !line.ends_with('\n');
        let text = line.trim_end_matches(['\r', '\n']);
        if text.trim().is_empty() {
            continue;
        }
        // Every row has the header's fields and a line end; anything else is a recording cut
        // short (or edited), refused rather than drawn in part.
        let found = text.bytes().filter(|&b| b == b',').count() + 1;
        if found != header_len || unterminated {
            return Err(ReportError::Truncated {
                path: path.to_path_buf(),
                line: line_no,
                found,
                expected: header_len,
                unterminated,
            });
        }
        let row = Row {
            path,
            text,
            line: line_no,
            columns,
        };
        row.parse(&slot_of_field, &mut values)?;
        on_row(&values);
        rows += 1;
    }
    Ok(rows)
}

/// The header's field count, and for each header field up to the last one requested, the
/// position in `columns` it fills (`None`: not requested).
fn header_slots(
    path: &Path,
    line: &str,
    columns: &[&str],
) -> Result<(usize, Vec<Option<usize>>), ReportError> {
    let header: Vec<&str> = line
        .trim_start_matches('\u{feff}')
        .trim_end_matches(['\r', '\n'])
        .split(',')
        .map(str::trim)
        .collect();
    let mut field_of_slot = Vec::with_capacity(columns.len());
    for &name in columns {
        let idx =
            header
                .iter()
                .position(|&h| h == name)
                .ok_or_else(|| ReportError::MissingColumn {
                    path: path.to_path_buf(),
                    column: name.to_string(),
                })?;
        field_of_slot.push(idx);
    }
    let n_fields_needed = field_of_slot.iter().map(|&i| i + 1).max().unwrap_or(0);
    let mut slot_of_field: Vec<Option<usize>> = vec![None; n_fields_needed];
    for (slot, &field) in field_of_slot.iter().enumerate() {
        slot_of_field[field] = Some(slot);
    }
    Ok((header.len(), slot_of_field))
}

/// One data line of the file, for its errors.
struct Row<'a> {
    path: &'a Path,
    text: &'a str,
    line: u64,
    columns: &'a [&'a str],
}

impl Row<'_> {
    /// Parses the requested fields into `values`. One pass over the line: commas are ASCII, so
    /// every byte index found is a char boundary; only requested fields are parsed.
    fn parse(
        &self,
        slot_of_field: &[Option<usize>],
        values: &mut [f64],
    ) -> Result<(), ReportError> {
        let (text, needed) = (self.text, slot_of_field.len());
        let mut field = 0;
        let mut start = 0;
        while field < needed {
            let end = find_comma(&text.as_bytes()[start..]).map_or(text.len(), |off| start + off);
            if let Some(slot) = slot_of_field[field] {
                let raw = text[start..end].trim();
                values[slot] = raw.parse::<f64>().map_err(|_| ReportError::BadNumber {
                    path: self.path.to_path_buf(),
                    line: self.line,
                    column: self.columns[slot].to_string(),
                    value: raw.to_string(),
                })?;
            }
            field += 1;
            if end == text.len() {
                break;
            }
            start = end + 1;
        }
        if field < needed {
            let column = slot_of_field[field..]
                .iter()
                .flatten()
                .next()
                .map_or_else(String::new, |&slot| self.columns[slot].to_string());
            return Err(ReportError::ShortRow {
                path: self.path.to_path_buf(),
                line: self.line,
                column,
            });
        }
        Ok(())
    }
}

/// Index of the first `,` in `bytes`, eight bytes at a time (fields are short,
/// so a SIMD `memchr` call per field costs more than it saves).
fn find_comma(bytes: &[u8]) -> Option<usize> {
    const ONES: u64 = 0x0101_0101_0101_0101;
    const HIGH: u64 = 0x8080_8080_8080_8080;
    const COMMAS: u64 = ONES * b',' as u64;
    let mut chunks = bytes.chunks_exact(8);
    let mut offset = 0;
    for chunk in &mut chunks {
        let mut word = [0u8; 8];
        word.copy_from_slice(chunk);
        let x = u64::from_le_bytes(word) ^ COMMAS;
        // Exact for the lowest zero byte, which is the first comma.
        let zero = x.wrapping_sub(ONES) & !x & HIGH;
        if zero != 0 {
            return Some(offset + (zero.trailing_zeros() / 8) as usize);
        }
        offset += 8;
    }
    chunks
        .remainder()
        .iter()
        .position(|&b| b == b',')
        .map(|p| offset + p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    /// A recording in its own temp directory, removed on drop.
    struct TempCsv(PathBuf);

    impl Drop for TempCsv {
        fn drop(&mut self) {
            if let Some(dir) = self.0.parent() {
                let _ = std::fs::remove_dir_all(dir);
            }
        }
    }

    fn temp_file(name: &str, body: &str) -> TempCsv {
        let dir = std::env::temp_dir().join(format!(
            "report_csv_{}_{}_{name}",
            std::process::id(),
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map(|d| d.as_nanos())
                .unwrap_or(0)
        ));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("recording.csv");
        std::fs::write(&path, body).unwrap();
        TempCsv(path)
    }

    #[test]
    fn finds_commas() {
        for s in [
            "",
            ",",
            "abc",
            "abcdefgh,",
            "abcdefghijklmnop",
            "a,b",
            "abcdefghij,k,",
            "\u{e9}\u{e9}\u{e9}\u{e9},",
        ] {
            assert_eq!(find_comma(s.as_bytes()), s.find(','), "{s:?}");
        }
        let long: String = "x".repeat(37) + ",";
        assert_eq!(find_comma(long.as_bytes()), Some(37));
    }

    #[test]
    fn reads_by_name_with_extra_columns_and_specials() {
        let tmp = temp_file(
            "ok",
            "q_1,t_s,extra,b\r\n9,0,x,1.5\r\n\n9,0.001,y,NaN\r\n9,0.002,z,-inf\r\n",
        );
        let path = tmp.0.clone();
        let mut got = Vec::new();
        let n = read_columns(&path, &["b", "t_s"], |v| got.push((v[0], v[1]))).unwrap();
        assert_eq!(n, 3);
        assert_eq!(got[0], (1.5, 0.0));
        assert!(got[1].0.is_nan());
        assert_eq!(got[2].0, f64::NEG_INFINITY);
        assert_eq!(got[2].1, 0.002);
    }

    #[test]
    fn missing_column_names_it_and_the_file() {
        let tmp = temp_file("missing", "t_s,a\n0,1\n");
        let path = tmp.0.clone();
        let err = read_columns(&path, &["t_s", "e_obs_x_J"], |_| {}).unwrap_err();
        let msg = err.to_string();
        assert!(matches!(err, ReportError::MissingColumn { .. }));
        assert!(msg.contains("missing column `e_obs_x_J`"), "{msg}");
        assert!(msg.contains(&path.display().to_string()), "{msg}");
    }

    #[test]
    fn bad_number_names_line_and_column() {
        let mut body = String::from("t_s,a\n");
        for i in 0..15 {
            body.push_str(&format!("{i},1\n"));
        }
        body.push_str("oops,1\n"); // line 17
        let tmp = temp_file("bad", &body);
        let path = tmp.0.clone();
        let err = read_columns(&path, &["a", "t_s"], |_| {}).unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("at line 17 column `t_s`"), "{msg}");
        assert!(msg.contains("\"oops\""), "{msg}");
        assert!(msg.contains(&path.display().to_string()), "{msg}");
    }

    #[test]
    fn short_row_and_empty_file() {
        let tmp = temp_file("short", "t_s,a,b\n0,1,2\n0,1\n");
        let path = tmp.0.clone();
        let err = read_columns(&path, &["t_s", "b"], |_| {}).unwrap_err();
        assert!(
            err.to_string().contains("line 3 of")
                && err
                    .to_string()
                    .contains("has 2 fields where the header has 3"),
            "{err}"
        );
        // Cut inside the last row (a killed writer): refused, even where the needed fields
        // would parse.
        let tmp = temp_file("cut", "t_s,a,b\n0,1,2\n0.001,1,2");
        let err = read_columns(&tmp.0, &["t_s"], |_| {}).unwrap_err();
        assert!(
            matches!(
                err,
                ReportError::Truncated {
                    line: 3,
                    unterminated: true,
                    ..
                }
            ),
            "{err:?}"
        );
        assert!(err.to_string().contains("no line end"), "{err}");

        let tmp = temp_file("empty", "");
        let path = tmp.0.clone();
        let err = read_columns(&path, &["t_s"], |_| {}).unwrap_err();
        assert!(matches!(err, ReportError::NoHeader { .. }));
    }
}
