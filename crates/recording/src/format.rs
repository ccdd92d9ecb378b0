//! The three formats by name, and reading or writing any of them.

use std::fmt;

use crate::error::Error;
use crate::model::Recording;

/// A file format of recordings.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Format {
    Csv,
    Json,
    Mat,
}

impl Format {
    pub const ALL: [Format; 3] = [Format::Csv, Format::Json, Format::Mat];

    /// The extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Csv => "csv",
            Format::Json => "json",
            Format::Mat => "mat",
        }
    }

    /// The format of a file by its name's extension (any case).
    ///
    /// ```
    /// use loopbook_recording::Format;
    /// assert_eq!(Format::from_name("runs/Step.MAT").unwrap(), Format::Mat);
    /// assert_eq!(
    ///     Format::from_name("run.txt").unwrap_err().to_string(),
    ///     "`run.txt` has the extension .txt; a recording is a .csv, .json or .mat file"
    /// );
    /// ```
    pub fn from_name(name: &str) -> Result<Format, Error> {
        let file = name.rsplit(['/', '\\']).next().unwrap_or(name);
        let ext = file.rsplit_once('.').map(|(_, e)| e.to_ascii_lowercase());
        match ext.as_deref() {
            Some("csv") => Ok(Format::Csv),
            Some("json") => Ok(Format::Json),
            Some("mat") => Ok(Format::Mat),
            Some(e) => Err(Error::new(format!(
                "`{name}` has the extension .{e}; a recording is a .csv, .json or .mat file"
            ))),
            None => Err(Error::new(format!(
                "`{name}` has no extension; name the file .csv, .json or .mat for its format"
            ))),
        }
    }

    /// Reads a recording in this format.
    pub fn read(self, bytes: &[u8]) -> Result<Recording, Error> {
        match self {
            Format::Csv => crate::csv::from_csv(bytes),
            Format::Json => crate::json::from_json(bytes),
            Format::Mat => crate::mat::from_mat(bytes),
        }
    }

    /// Writes a recording in this format.
    pub fn write(self, rec: &Recording) -> Result<Vec<u8>, Error> {
        match self {
            Format::Csv => Ok(crate::csv::to_csv(rec).into_bytes()),
            Format::Json => Ok(crate::json::to_json(rec).into_bytes()),
            Format::Mat => crate::mat::to_mat(rec),
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.extension())
    }
}
