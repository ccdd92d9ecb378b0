//! Splitting a file into records and fields, with the line of each record.
//!
//! Quoted fields (`"1,5"`, `""` for a quote, a line break inside quotes) are split by
//! `csv-core`, the state machine under the `csv` crate. By hand, and only around it:
//!
//! - blank lines (also lines of spaces and tabs) and `#` comment lines are skipped before each
//!   record, so that the line of every record is known (`csv-core` counts `\n` only after the
//!   fact, and ignores blank lines silently);
//! - columns separated by runs of spaces have no quoting to honour (`csv-core` splits on one
//!   byte), so such a line is split on ASCII white space directly.
//!
//! Lines end with `\n`, `\r\n` or a lone `\r`; line numbers start at 1.

use csv_core::{ReadRecordResult, Reader, ReaderBuilder};

use crate::dialect::Separator;

/// A reader of records, one at a time into reused buffers (no allocation per row).
pub(crate) struct Records<'a> {
    data: &'a [u8],
    /// Where the next record (or blank line) starts.
    pos: usize,
    /// The line of `data[pos]`.
    next_line: u64,
    separator: Separator,
    /// Whether the data holds a `\r` at all (lone ones are line breaks `csv-core` does not
    /// count).
    crs: bool,
    csv: Reader,
    /// The current record's fields, unquoted, one after the other.
    buf: Vec<u8>,
    /// The end of each field in `buf`.
    ends: Vec<usize>,
    fields: usize,
    /// The line where the current record starts.
    line: u64,
}

impl std::fmt::Debug for Records<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Records").field("pos", &self.pos).field("line", &self.next_line).finish()
    }
}

/// The number of lone `\r` line breaks (not followed by `\n`, which may lie beyond `to`) in
/// `data[from..to]`; `\n` is counted by `csv-core`.
fn lone_crs(data: &[u8], from: usize, to: usize) -> u64 {
    let part = data.get(from..to).unwrap_or(&[]);
    let mut n = 0;
    for (i, &b) in part.iter().enumerate() {
        if b == b'\r' && data.get(from + i + 1) != Some(&b'\n') {
            n += 1;
        }
    }
    n
}

impl<'a> Records<'a> {
    /// Records of `data`; `crs` tells whether `data` holds a `\r` (`data.contains(&b'\r')`,
    /// asked once by the caller for every reader of the same data).
    pub(crate) fn new(data: &'a [u8], separator: Separator, crs: bool) -> Records<'a> {
        let csv = ReaderBuilder::new().delimiter(separator.byte()).build();
        Records {
            data,
            pos: 0,
            next_line: 1,
            separator,
            crs,
            csv,
            buf: vec![0; 256],
            ends: vec![0; 16],
            fields: 0,
            line: 0,
        }
    }

    /// The line of the current record (where it starts).
    pub(crate) fn line(&self) -> u64 {
        self.line
    }

    /// The number of fields of the current record.
    pub(crate) fn len(&self) -> usize {
        self.fields
    }

    /// Field `k` (0-based) of the current record, unquoted, not trimmed.
    pub(crate) fn field(&self, k: usize) -> &[u8] {
        let end = self.ends.get(k).copied().unwrap_or(0);
        let start = match k.checked_sub(1) {
            Some(j) => self.ends.get(j).copied().unwrap_or(0),
            None => 0,
        };
        self.buf.get(start..end).unwrap_or(&[])
    }

    /// The fields of the current record.
    pub(crate) fn fields(&self) -> impl Iterator<Item = &[u8]> {
        (0..self.fields).map(|k| self.field(k))
    }

    /// Skips the rest of the line at `pos`, its line break included.
    fn skip_line(&mut self) {
        let rest = self.data.get(self.pos..).unwrap_or(&[]);
        match rest.iter().position(|&b| b == b'\n' || b == b'\r') {
            Some(i) => {
                let crlf = rest.get(i) == Some(&b'\r') && rest.get(i + 1) == Some(&b'\n');
                self.pos += i + if crlf { 2 } else { 1 };
                self.next_line += 1;
            }
            None => self.pos = self.data.len(),
        }
    }

    /// Moves to the next record; false at the end of the data.
    pub(crate) fn advance(&mut self) -> bool {
        loop {
            let rest = self.data.get(self.pos..).unwrap_or(&[]);
            let blank = rest.iter().take_while(|&&b| b == b' ' || b == b'\t').count();
            match rest.get(blank) {
                None => {
                    self.pos = self.data.len();
                    self.fields = 0;
                    return false;
                }
                Some(b'\n' | b'\r' | b'#') => self.skip_line(),
                Some(_) => break,
            }
        }
        self.line = self.next_line;
        match self.separator {
            Separator::Spaces => self.split_on_spaces(),
            _ => self.read_quoted(),
        }
        true
    }

    fn split_on_spaces(&mut self) {
        let start = self.pos;
        self.skip_line();
        let line = self.data.get(start..self.pos).unwrap_or(&[]);
        self.buf.clear();
        self.ends.clear();
        for word in line.split(u8::is_ascii_whitespace).filter(|w| !w.is_empty()) {
            self.buf.extend_from_slice(word);
            self.ends.push(self.buf.len());
        }
        self.fields = self.ends.len();
    }

    fn read_quoted(&mut self) {
        let (mut nout, mut nend) = (0, 0);
        loop {
            let input = self.data.get(self.pos..).unwrap_or(&[]);
            let out = self.buf.get_mut(nout..).unwrap_or(&mut []);
            let ends = self.ends.get_mut(nend..).unwrap_or(&mut []);
            let before = self.csv.line();
            let (res, nin, o, e) = self.csv.read_record(input, out, ends);
            // Field ends count from the start of the record, across calls.
            self.next_line += self.csv.line() - before;
            if self.crs {
                self.next_line += lone_crs(self.data, self.pos, self.pos + nin);
            }
            self.pos += nin;
            nout += o;
            nend += e;
            match res {
                // The whole input was consumed: the next call, with an empty input, ends the
                // record.
                ReadRecordResult::InputEmpty => {}
                ReadRecordResult::OutputFull => {
                    let n = self.buf.len() * 2;
                    self.buf.resize(n, 0);
                }
                ReadRecordResult::OutputEndsFull => {
                    let n = self.ends.len() * 2;
                    self.ends.resize(n, 0);
                }
                ReadRecordResult::Record | ReadRecordResult::End => break,
            }
        }
        self.fields = nend;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all(text: &str, sep: Separator) -> Vec<(u64, Vec<String>)> {
        let mut r = Records::new(text.as_bytes(), sep, text.contains('\r'));
        let mut out = Vec::new();
        while r.advance() {
            let f = r.fields().map(|f| String::from_utf8_lossy(f).into_owned()).collect();
            out.push((r.line(), f));
        }
        out
    }

    fn row(line: u64, f: &[&str]) -> (u64, Vec<String>) {
        (line, f.iter().map(|s| s.to_string()).collect())
    }

    #[test]
    fn lines_are_counted_across_blank_comment_and_quoted_lines() {
        let text = "# note\n\na,b\r\n  \n\"x\ny\",2\n3,\"4\"\"\"\r5,6";
        assert_eq!(
            all(text, Separator::Comma),
            vec![
                row(3, &["a", "b"]),
                row(5, &["x\ny", "2"]),
                row(7, &["3", "4\""]),
                row(8, &["5", "6"])
            ]
        );
    }

    #[test]
    fn runs_of_spaces_split_a_line() {
        let text = "   0.0   1.5\n\t1\t 2  \n";
        assert_eq!(
            all(text, Separator::Spaces),
            vec![row(1, &["0.0", "1.5"]), row(2, &["1", "2"])]
        );
    }

    #[test]
    fn long_records_grow_the_buffers() {
        let cells: Vec<String> = (0..100).map(|k| format!("{k}.{}", "5".repeat(20))).collect();
        let text = cells.join(";");
        let rows = all(&text, Separator::Semicolon);
        assert_eq!(rows.len(), 1);
        assert_eq!(rows.first().map(|r| r.1.clone()), Some(cells));
    }
}
