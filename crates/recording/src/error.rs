//! What can be wrong with a recording or a file of one, said for a student: where it is and
//! what to do about it.

use std::fmt;

/// A problem with a recording, or with the bytes of a file that should hold one. `Display`
/// says it without the file's name; [`Error::in_file`] names the file.
#[derive(Debug, Clone, PartialEq)]
pub struct Error {
    // Boxed: an `Err` stays one pointer wide.
    inner: Box<Inner>,
}

#[derive(Debug, Clone, PartialEq)]
enum Inner {
    /// The table of a CSV file, as loopbook-tabular reports it (it names rows, lines, columns).
    Table(loopbook_tabular::Error),
    /// `place` is where in the file (`row 3 (line 9), column 3 (`count`)`, `line 4`, `byte
    /// 1040`, `the metadata field `signal.final``), when there is one.
    Message { place: Option<String>, text: String },
}

impl Error {
    /// A problem with the whole file or recording.
    pub(crate) fn new(text: impl Into<String>) -> Error {
        Error { inner: Box::new(Inner::Message { place: None, text: text.into() }) }
    }

    /// A problem at a place of the file.
    pub(crate) fn at(place: impl Into<String>, text: impl Into<String>) -> Error {
        Error { inner: Box::new(Inner::Message { place: Some(place.into()), text: text.into() }) }
    }

    /// The place of the error, when it has one (not for errors of the table reader, whose
    /// place is in [`Error::table`]).
    pub fn place(&self) -> Option<&str> {
        match &*self.inner {
            Inner::Message { place, .. } => place.as_deref(),
            Inner::Table(_) => None,
        }
    }

    /// The table reader's error, when the table of a CSV file could not be read.
    pub fn table(&self) -> Option<&loopbook_tabular::Error> {
        match &*self.inner {
            Inner::Table(e) => Some(e),
            Inner::Message { .. } => None,
        }
    }

    /// The message with the file's name first: `run.mat: byte 1040: …`.
    pub fn in_file(&self, file: &str) -> String {
        match &*self.inner {
            Inner::Table(e) => e.in_file(file),
            Inner::Message { .. } => format!("{file}: {self}"),
        }
    }
}

impl From<loopbook_tabular::Error> for Error {
    fn from(e: loopbook_tabular::Error) -> Self {
        Error { inner: Box::new(Inner::Table(e)) }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &*self.inner {
            Inner::Table(e) => write!(f, "{e}"),
            Inner::Message { place: Some(p), text } => write!(f, "{p}: {text}"),
            Inner::Message { place: None, text } => f.write_str(text),
        }
    }
}

impl std::error::Error for Error {}
