//! The crate's single error type.
//!
//! Every variant names the file involved; CSV problems also carry the 1-based
//! line number (the header is line 1) and the column name, so a broken
//! recording can be located without opening a debugger.

use std::path::PathBuf;

/// Everything that can go wrong while reading a recording or drawing a figure.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The file could not be opened, read or created. (The cause is the `source`, not part
    /// of the message: a reporter that prints the chain would print it twice.)
    #[error("{}", .path.display())]
    Io {
        /// File being read or written.
        path: PathBuf,
        /// Underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The recording has no header row at all.
    #[error("no header row in {}", .path.display())]
    NoHeader {
        /// The recording.
        path: PathBuf,
    },
    /// A column the figures need is absent from the header.
    #[error("missing column `{column}` in {}", .path.display())]
    MissingColumn {
        /// The recording.
        path: PathBuf,
        /// Header name that was looked for.
        column: String,
    },
    /// A field that should hold a number does not parse as `f64`.
    #[error("bad number {value:?} at line {line} column `{column}` in {}", .path.display())]
    BadNumber {
        /// The recording.
        path: PathBuf,
        /// 1-based line number (header = line 1).
        line: u64,
        /// Header name of the field.
        column: String,
        /// The offending text (trimmed).
        value: String,
    },
    /// A data row ends before a needed column.
    #[error("line {line} ends before column `{column}` in {}", .path.display())]
    ShortRow {
        /// The recording.
        path: PathBuf,
        /// 1-based line number (header = line 1).
        line: u64,
        /// First needed column that is missing on that line.
        column: String,
    },
    /// A data row has more or fewer fields than the header, or the file ends inside a row:
    /// the recording was cut short (its writer was killed) or edited.
    #[error(
        "line {line} of {} has {found} fields where the header has {expected}{}: the recording is truncated or damaged",
        .path.display(),
        if *.unterminated { " and no line end" } else { "" }
    )]
    Truncated {
        /// The recording.
        path: PathBuf,
        /// 1-based line number (header = line 1).
        line: u64,
        found: usize,
        expected: usize,
        /// The file ends without a line end.
        unterminated: bool,
    },
    /// The recording has a header and no data row.
    #[error("{} has a header and no data rows: nothing was recorded", .path.display())]
    NoRows {
        /// The recording.
        path: PathBuf,
    },
    /// The sweep grid is inconsistent (sizes, ordering, non-finite axis values).
    #[error("invalid sweep grid for {}: {reason}", .path.display())]
    InvalidGrid {
        /// The PNG that was to be written.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The embedded font could not be registered with plotters.
    #[error("the embedded font could not be loaded")]
    Font,
    /// plotters failed while drawing or encoding the PNG.
    #[error("drawing {} failed: {message}", .path.display())]
    Draw {
        /// The PNG being drawn.
        path: PathBuf,
        /// plotters' error text.
        message: String,
    },
}
