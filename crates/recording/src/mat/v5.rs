//! MAT-file version 5 (MATLAB's `-v6`/`-v7` format, "MAT-File Format", MathWorks), written and
//! read by hand: the few array kinds a recording needs, and nothing that can panic.
//!
//! Why not a crate: `matfile` only reads, and only numeric arrays (no structs, cells or char
//! arrays). `matrw` reads and writes all of them, but it stamps the header with
//! `chrono::Local::now()` (a clock, which wasm32-unknown-unknown does not have without extra
//! features), pulls in binrw, chrono, flate2, indexmap and paste (weight for the page's
//! module), and its parser unwraps its way through input (hundreds of `unwrap`s), where this
//! reader must refuse any bytes with a message. What is needed here is about 500 lines.
//!
//! The layout, as far as it is used:
//!
//! - A 128-byte header: 116 bytes of text, 8 bytes of subsystem offset, the version `0x0100`
//!   and the endian indicator `IM` as the writer's u16 reads it (`IM` in the file: little
//!   endian; `MI`: big endian).
//! - Then data elements: a tag (`u32` type, `u32` byte count) and the data, padded to 8 bytes.
//!   A "small" element packs a count of at most 4 bytes into the tag's upper half and its data
//!   into the tag's second word. `miCOMPRESSED` (15) holds a zlib stream of further elements.
//! - A variable is an `miMATRIX` (14) element of subelements: array flags (`miUINT32` ×2:
//!   class in the low byte, the complex/global/logical flags in the next), dimensions
//!   (`miINT32`), the name (`miINT8`), then by class:
//!   - numeric (double, single, integers): the real part, of any numeric data type, then the
//!     imaginary part when complex;
//!   - char: the characters, UTF-16 (`miUINT16`, as MATLAB writes them) or UTF-8 (`miUTF8`,
//!     as scipy writes them), column-major;
//!   - cell: one `miMATRIX` per element, column-major, each with an empty name;
//!   - struct: the field-name length (`miINT32`), the names (`miINT8`, each padded with NULs to
//!     that length), then for every element (column-major) one `miMATRIX` per field.
//!
//! The writer writes doubles as `miDOUBLE`, and char arrays as UTF-16 with dimensions in
//! UTF-16 units (MATLAB's `char`): `miUINT16` when every character is ASCII, as MATLAB writes
//! them, and `miUTF16` otherwise, as Octave writes them. Not `miUINT16` for other characters:
//! scipy's reader takes the low byte of each unit and garbles them. Not `miUTF8` (scipy's own
//! writer's choice): MATLAB cannot read multi-byte UTF-8 there and Octave cuts the text short
//! (scipy issue #4431, checked here with Octave 7.3). scipy reads `miUTF16` only for
//! characters of the Basic Multilingual Plane: a text with an emoji loads in MATLAB and Octave,
//! and in scipy only with `uint16_codec='utf-16-le'`. The reader takes every numeric type and
//! every character encoding, compressed variables (MATLAB's default `save`) and either byte
//! order.

use crate::error::Error;

const MI_INT8: u32 = 1;
const MI_UINT8: u32 = 2;
const MI_INT16: u32 = 3;
const MI_UINT16: u32 = 4;
const MI_INT32: u32 = 5;
const MI_UINT32: u32 = 6;
const MI_SINGLE: u32 = 7;
const MI_DOUBLE: u32 = 9;
const MI_INT64: u32 = 12;
const MI_UINT64: u32 = 13;
const MI_MATRIX: u32 = 14;
const MI_COMPRESSED: u32 = 15;
const MI_UTF8: u32 = 16;
const MI_UTF16: u32 = 17;

const MX_CELL: u8 = 1;
const MX_STRUCT: u8 = 2;
const MX_OBJECT: u8 = 3;
const MX_CHAR: u8 = 4;
const MX_SPARSE: u8 = 5;
const MX_DOUBLE: u8 = 6;

/// How deep structs and cells may nest in a file that is read.
const MAX_DEPTH: usize = 32;
/// The most bytes the compressed variables of one file may inflate to.
const MAX_INFLATED: usize = 1 << 29;

/// An array to write.
#[derive(Debug, Clone)]
pub(crate) enum Out {
    /// `rows × cols` doubles, column-major.
    Double { rows: usize, cols: usize, data: Vec<f64> },
    /// A row of characters (`''` when empty).
    Text(String),
    /// A 1×n cell array.
    Cell(Vec<Out>),
    /// A 1×1 struct.
    Struct(Vec<(String, Out)>),
}

fn pad8(n: usize) -> usize {
    n.div_ceil(8) * 8
}

/// The error for an array or file too large for the format's 32-bit sizes.
fn too_large() -> Error {
    Error::new(
        "the recording is too large for a MAT-file (a variable must stay below 4 GiB); save it as CSV",
    )
}

fn u32_of(n: usize) -> Result<u32, Error> {
    u32::try_from(n).map_err(|_| too_large())
}

/// An element: a small one when its data fits in 4 bytes.
fn element(out: &mut Vec<u8>, ty: u32, data: &[u8]) -> Result<(), Error> {
    if data.len() <= 4 {
        let n = u32_of(data.len())?;
        out.extend_from_slice(&(ty | (n << 16)).to_le_bytes());
        out.extend_from_slice(data);
        out.resize(out.len() + 4 - data.len(), 0);
    } else {
        out.extend_from_slice(&ty.to_le_bytes());
        out.extend_from_slice(&u32_of(data.len())?.to_le_bytes());
        out.extend_from_slice(data);
        out.resize(out.len() + pad8(data.len()) - data.len(), 0);
    }
    Ok(())
}

fn matrix(out: &mut Vec<u8>, name: &str, array: &Out) -> Result<(), Error> {
    let mut body = Vec::new();
    let (class, dims): (u8, [usize; 2]) = match array {
        Out::Double { rows, cols, .. } => (MX_DOUBLE, [*rows, *cols]),
        Out::Text(s) if s.is_empty() => (MX_CHAR, [0, 0]),
        Out::Text(s) => (MX_CHAR, [1, s.encode_utf16().count()]),
        Out::Cell(items) => (MX_CELL, [1, items.len()]),
        Out::Struct(_) => (MX_STRUCT, [1, 1]),
    };
    let mut flags = Vec::with_capacity(8);
    flags.extend_from_slice(&u32::from(class).to_le_bytes());
    flags.extend_from_slice(&0u32.to_le_bytes());
    element(&mut body, MI_UINT32, &flags)?;
    let mut d = Vec::with_capacity(8);
    for n in dims {
        d.extend_from_slice(&i32::try_from(n).map_err(|_| too_large())?.to_le_bytes());
    }
    element(&mut body, MI_INT32, &d)?;
    element(&mut body, MI_INT8, name.as_bytes())?;
    match array {
        Out::Double { data, .. } => {
            let bytes: Vec<u8> = data.iter().flat_map(|x| x.to_le_bytes()).collect();
            element(&mut body, MI_DOUBLE, &bytes)?;
        }
        Out::Text(s) => {
            let bytes: Vec<u8> = s.encode_utf16().flat_map(u16::to_le_bytes).collect();
            element(&mut body, if s.is_ascii() { MI_UINT16 } else { MI_UTF16 }, &bytes)?;
        }
        Out::Cell(items) => {
            for item in items {
                matrix(&mut body, "", item)?;
            }
        }
        Out::Struct(fields) => {
            let len = fields.iter().map(|(n, _)| n.len()).max().unwrap_or(0) + 1;
            let len = if len <= 32 { 32 } else { 64 };
            element(&mut body, MI_INT32, &u32_of(len)?.to_le_bytes())?;
            let mut names = Vec::with_capacity(len * fields.len());
            for (n, _) in fields {
                let b = n.as_bytes();
                names.extend_from_slice(b.get(..len - 1).unwrap_or(b));
                names.resize(names.len() + len - b.len().min(len - 1), 0);
            }
            element(&mut body, MI_INT8, &names)?;
            for (_, v) in fields {
                matrix(&mut body, "", v)?;
            }
        }
    }
    out.extend_from_slice(&MI_MATRIX.to_le_bytes());
    out.extend_from_slice(&u32_of(body.len())?.to_le_bytes());
    out.extend_from_slice(&body);
    Ok(())
}

/// A whole file: the header with `description`, then the variables, uncompressed (so that
/// every reader, also MATLAB's `-v6` and old Octave, takes it).
pub(crate) fn write(description: &str, vars: &[(&str, Out)]) -> Result<Vec<u8>, Error> {
    let mut out = Vec::new();
    let mut text: Vec<u8> = format!("MATLAB 5.0 MAT-file, {description}").into_bytes();
    text.truncate(116);
    text.resize(116, b' ');
    out.extend_from_slice(&text);
    out.extend_from_slice(&[0u8; 8]);
    out.extend_from_slice(&0x0100u16.to_le_bytes());
    out.extend_from_slice(b"IM");
    for (name, v) in vars {
        matrix(&mut out, name, v)?;
    }
    Ok(out)
}

/// An array that was read.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Array {
    pub dims: Vec<usize>,
    pub value: Value,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Value {
    /// Any numeric or logical class, as doubles, column-major; `complex` when there was an
    /// imaginary part (not kept).
    Numeric {
        data: Vec<f64>,
        complex: bool,
    },
    /// The characters, column-major.
    Char(Vec<char>),
    Cell(Vec<Array>),
    /// The field names, and for every element (column-major) one array per field.
    Struct {
        fields: Vec<String>,
        elements: Vec<Vec<Array>>,
    },
    /// A class this reader does not take apart (sparse, object, function handle, …).
    Other(&'static str),
}

impl Array {
    /// A char array as one text: a row (or column) as it is; rows of a matrix joined by line
    /// breaks.
    pub fn text(&self) -> Option<String> {
        match &self.value {
            Value::Char(c) => match self.dims.as_slice() {
                [r, n] if *r > 1 && *n > 1 && r * n == c.len() => {
                    Some(self.rows().unwrap_or_default().join("\n"))
                }
                _ => Some(c.iter().collect()),
            },
            _ => None,
        }
    }

    /// A char matrix as its rows, trailing spaces removed (how MATLAB pads a list of names).
    pub fn rows(&self) -> Option<Vec<String>> {
        let Value::Char(c) = &self.value else { return None };
        let [r, n] = *self.dims.as_slice() else { return None };
        if r * n != c.len() {
            return None;
        }
        Some(
            (0..r)
                .map(|i| {
                    let s: String = (0..n).filter_map(|j| c.get(j * r + i)).collect();
                    s.trim_end_matches(' ').to_string()
                })
                .collect(),
        )
    }

    /// A field of a 1×1 struct.
    pub fn field(&self, name: &str) -> Option<&Array> {
        match &self.value {
            Value::Struct { fields, elements } if elements.len() == 1 => {
                let i = fields.iter().position(|f| f == name)?;
                elements.first()?.get(i)
            }
            _ => None,
        }
    }

    /// What the array is, for messages: `a 3×1 cell array`.
    pub fn describe(&self) -> String {
        let dims: Vec<String> = self.dims.iter().map(ToString::to_string).collect();
        let what = match &self.value {
            Value::Numeric { .. } => "numeric array",
            Value::Char(_) => "char array",
            Value::Cell(_) => "cell array",
            Value::Struct { .. } => "struct",
            Value::Other(w) => w,
        };
        format!("a {} {what}", dims.join("×"))
    }
}

/// Reads little- or big-endian words from a slice, refusing to read past its end.
#[derive(Clone, Copy)]
struct Bytes<'a> {
    data: &'a [u8],
    big: bool,
    /// Where `data` starts in the file, for messages (for inflated data: the compressed
    /// element's offset).
    base: usize,
    /// Whether `data` is inflated from `base` (offsets inside it are not the file's).
    inflated: bool,
}

struct Fail {
    at: usize,
    what: String,
}

type R<T> = Result<T, Fail>;

impl<'a> Bytes<'a> {
    fn fail<T>(&self, at: usize, what: impl Into<String>) -> R<T> {
        Err(Fail { at: if self.inflated { self.base } else { self.base + at }, what: what.into() })
    }

    fn get(&self, at: usize, n: usize) -> R<&'a [u8]> {
        match at.checked_add(n).and_then(|end| self.data.get(at..end)) {
            Some(s) => Ok(s),
            None => self.fail(
                at,
                "the file ends in the middle of a variable; it may have been cut off while copying",
            ),
        }
    }

    fn u32(&self, at: usize) -> R<u32> {
        let b = self.get(at, 4)?;
        let w = [b.first(), b.get(1), b.get(2), b.get(3)];
        let w = w.map(|x| x.copied().unwrap_or(0));
        Ok(if self.big { u32::from_be_bytes(w) } else { u32::from_le_bytes(w) })
    }

    /// The element at `at`: its type, its data, and where the next one starts.
    fn element(&self, at: usize) -> R<(u32, &'a [u8], usize)> {
        let first = self.u32(at)?;
        if first >> 16 != 0 {
            // A small element: the count in the upper half, the data in the next 4 bytes.
            let n = (first >> 16) as usize;
            if n > 4 {
                return self.fail(at, "a small data element says it holds more than 4 bytes");
            }
            let data = self.get(at + 4, n)?;
            return Ok((first & 0xFFFF, data, at + 8));
        }
        let n = self.u32(at + 4)? as usize;
        let data = self.get(at + 8, n)?;
        let next = at + 8 + if first == MI_COMPRESSED { n } else { pad8(n) };
        Ok((first, data, next))
    }

    fn sub(&self, data: &'a [u8], at: usize) -> Bytes<'a> {
        Bytes {
            data,
            big: self.big,
            base: if self.inflated { self.base } else { self.base + at },
            inflated: self.inflated,
        }
    }
}

/// Numbers of the data type `ty` as doubles.
fn numbers(b: &Bytes<'_>, at: usize, ty: u32, data: &[u8]) -> R<Vec<f64>> {
    let size = match ty {
        MI_INT8 | MI_UINT8 => 1,
        MI_INT16 | MI_UINT16 => 2,
        MI_INT32 | MI_UINT32 | MI_SINGLE => 4,
        MI_DOUBLE | MI_INT64 | MI_UINT64 => 8,
        _ => {
            return b
                .fail(at, format!("numbers of data type {ty}, which a MAT-file does not have"));
        }
    };
    if !data.len().is_multiple_of(size) {
        return b.fail(at, "numbers whose bytes do not fill the last one");
    }
    let big = b.big;
    let word = |c: &[u8]| -> [u8; 8] {
        let mut w = [0u8; 8];
        for (d, s) in w.iter_mut().zip(c) {
            *d = *s;
        }
        if big && let Some(x) = w.get_mut(..c.len()) {
            x.reverse();
        }
        w
    };
    #[allow(clippy::cast_precision_loss)]
    let out = data
        .chunks_exact(size)
        .map(|c| {
            let w = word(c);
            let [a, b2, c2, d, e, f, g, h] = w;
            match ty {
                MI_INT8 => f64::from(a as i8),
                MI_UINT8 => f64::from(a),
                MI_INT16 => f64::from(i16::from_le_bytes([a, b2])),
                MI_UINT16 => f64::from(u16::from_le_bytes([a, b2])),
                MI_INT32 => f64::from(i32::from_le_bytes([a, b2, c2, d])),
                MI_UINT32 => f64::from(u32::from_le_bytes([a, b2, c2, d])),
                MI_SINGLE => f64::from(f32::from_le_bytes([a, b2, c2, d])),
                MI_INT64 => i64::from_le_bytes(w) as f64,
                MI_UINT64 => u64::from_le_bytes(w) as f64,
                _ => f64::from_le_bytes([a, b2, c2, d, e, f, g, h]),
            }
        })
        .collect();
    Ok(out)
}

/// Characters of the data type `ty`.
fn chars(b: &Bytes<'_>, at: usize, ty: u32, data: &[u8]) -> R<Vec<char>> {
    match ty {
        MI_UINT16 | MI_UTF16 => {
            if !data.len().is_multiple_of(2) {
                return b.fail(at, "UTF-16 text with an odd number of bytes");
            }
            let units = data.chunks_exact(2).map(|c| match c {
                [x, y] if b.big => u16::from_be_bytes([*x, *y]),
                [x, y] => u16::from_le_bytes([*x, *y]),
                _ => 0,
            });
            Ok(char::decode_utf16(units)
                .map(|c| c.unwrap_or(char::REPLACEMENT_CHARACTER))
                .collect())
        }
        MI_UTF8 => Ok(String::from_utf8_lossy(data).chars().collect()),
        MI_INT8 | MI_UINT8 => Ok(data.iter().map(|&c| char::from(c)).collect()),
        _ => b.fail(at, format!("text of data type {ty}, which MATLAB does not write")),
    }
}

/// The variable (`miMATRIX`) whose data is `data`, at `at` in `b`.
fn array(b: &Bytes<'_>, data: &[u8], at: usize, depth: usize) -> R<(String, Array)> {
    if depth > MAX_DEPTH {
        return b.fail(at, "structs or cells nested more than 32 deep");
    }
    if data.is_empty() {
        // MATLAB writes `[]` in a struct field or a cell as an empty element.
        return Ok((
            String::new(),
            Array { dims: vec![0, 0], value: Value::Numeric { data: Vec::new(), complex: false } },
        ));
    }
    let s = b.sub(data, at + 8);
    let (ty, flags, next) = s.element(0)?;
    if ty != MI_UINT32 || flags.len() != 8 {
        return s.fail(0, "a variable without its array flags");
    }
    let word = Bytes { data: flags, ..s }.u32(0)?;
    let class = (word & 0xFF) as u8;
    let complex = word & 0x0800 != 0;
    let (ty, dims_bytes, next2) = s.element(next)?;
    if ty != MI_INT32 || dims_bytes.len() % 4 != 0 || dims_bytes.len() < 8 {
        return s.fail(next, "a variable without its dimensions");
    }
    let d = Bytes { data: dims_bytes, ..s };
    let mut dims = Vec::with_capacity(dims_bytes.len() / 4);
    for i in 0..dims_bytes.len() / 4 {
        let v = d.u32(4 * i)? as i32;
        let Ok(v) = usize::try_from(v) else {
            return s.fail(next, "a negative dimension");
        };
        dims.push(v);
    }
    let count = dims.iter().try_fold(1usize, |a, &d| a.checked_mul(d));
    let Some(count) = count else { return s.fail(next, "dimensions too large") };
    let (ty, name, mut pos) = s.element(next2)?;
    if ty != MI_INT8 && ty != MI_UTF8 {
        return s.fail(next2, "a variable without its name");
    }
    let name = String::from_utf8_lossy(name).into_owned();
    let value = match class {
        MX_CHAR => {
            let (ty, text, _) = s.element(pos)?;
            Value::Char(chars(&s, pos, ty, text)?)
        }
        MX_CELL => {
            // Every element takes at least a tag.
            if count > data.len() / 8 {
                return s.fail(pos, "a cell array with more elements than the file has room for");
            }
            let mut items = Vec::with_capacity(count);
            for _ in 0..count {
                let (ty, inner, n) = s.element(pos)?;
                if ty != MI_MATRIX {
                    return s.fail(pos, "a cell that is not an array");
                }
                items.push(array(&s, inner, pos, depth + 1)?.1);
                pos = n;
            }
            Value::Cell(items)
        }
        MX_STRUCT | MX_OBJECT => {
            if class == MX_OBJECT {
                // The class name comes first.
                pos = s.element(pos)?.2;
            }
            let (ty, len, n) = s.element(pos)?;
            if ty != MI_INT32 || len.len() != 4 {
                return s.fail(pos, "a struct without the length of its field names");
            }
            let len = Bytes { data: len, ..s }.u32(0)? as usize;
            let (ty, names, n2) = s.element(n)?;
            if (ty != MI_INT8 && ty != MI_UTF8) || len == 0 || names.len() % len != 0 {
                return s.fail(n, "a struct without its field names");
            }
            let fields: Vec<String> = names
                .chunks(len)
                .map(|c| {
                    let end = c.iter().position(|&x| x == 0).unwrap_or(c.len());
                    String::from_utf8_lossy(c.get(..end).unwrap_or(c)).into_owned()
                })
                .collect();
            pos = n2;
            let total = count.saturating_mul(fields.len());
            if total > data.len() / 8 {
                return s.fail(pos, "a struct with more fields than the file has room for");
            }
            let mut elements = Vec::with_capacity(count);
            for _ in 0..count {
                let mut values = Vec::with_capacity(fields.len());
                for _ in &fields {
                    let (ty, inner, n) = s.element(pos)?;
                    if ty != MI_MATRIX {
                        return s.fail(pos, "a struct field that is not an array");
                    }
                    values.push(array(&s, inner, pos, depth + 1)?.1);
                    pos = n;
                }
                elements.push(values);
            }
            if class == MX_OBJECT {
                Value::Other("object")
            } else {
                Value::Struct { fields, elements }
            }
        }
        MX_SPARSE => Value::Other("sparse array"),
        6..=15 => {
            let (ty, re, n) = s.element(pos)?;
            let data = numbers(&s, pos, ty, re)?;
            if data.len() != count {
                return s
                    .fail(pos, format!("{} numbers where the dimensions say {count}", data.len()));
            }
            if complex {
                let (ty, im, _) = s.element(n)?;
                numbers(&s, n, ty, im)?;
            }
            Value::Numeric { data, complex }
        }
        _ => Value::Other(
            "array of a kind this reader does not take (a function handle or an object)",
        ),
    };
    Ok((name, Array { dims, value }))
}

/// Every variable of the elements in `b` from `at`; `inflated` counts what compressed ones
/// have inflated to so far.
fn variables(
    b: &Bytes<'_>,
    mut at: usize,
    depth: usize,
    inflated: &mut usize,
    out: &mut Vec<(String, Array)>,
) -> R<()> {
    while at < b.data.len() {
        // Padding at the end of a file or a stream.
        if b.data.get(at..).is_some_and(|rest| rest.iter().all(|&x| x == 0)) {
            break;
        }
        let (ty, data, next) = b.element(at)?;
        match ty {
            MI_MATRIX => out.push(array(b, data, at, 0)?),
            MI_COMPRESSED if depth == 0 => {
                let limit = MAX_INFLATED.saturating_sub(*inflated);
                let plain = miniz_oxide::inflate::decompress_to_vec_zlib_with_limit(data, limit)
                    .map_err(|e| Fail {
                        at: b.base + at,
                        what: if matches!(
                            e.status,
                            miniz_oxide::inflate::TINFLStatus::HasMoreOutput
                        ) {
                            "a compressed variable larger than 512 MiB".into()
                        } else {
                            "a compressed variable that does not inflate; the file is damaged"
                                .into()
                        },
                    })?;
                *inflated += plain.len();
                let inner = Bytes { data: &plain, big: b.big, base: b.base + at, inflated: true };
                variables(&inner, 0, depth + 1, inflated, out)?;
            }
            _ => {
                return b
                    .fail(at, format!("an element of type {ty} where a variable should start"));
            }
        }
        at = next;
    }
    Ok(())
}

/// Reads every variable of a MAT-file (version 5, 6 or 7). The error names the byte where
/// the file is damaged, or says what the file is instead.
pub(crate) fn read(bytes: &[u8]) -> Result<Vec<(String, Array)>, Error> {
    let header = bytes.get(..128);
    let text = bytes.get(..116).map(String::from_utf8_lossy).unwrap_or_default();
    if text.starts_with("MATLAB 7.3") || bytes.get(512..520) == Some(b"\x89HDF\r\n\x1a\n") {
        return Err(Error::new(
            "this is a MAT-file of version 7.3 (HDF5), which Loopbook does not read; in MATLAB save it again with save('run.mat', '-v7')",
        ));
    }
    let big = match header.and_then(|h| h.get(126..128)) {
        Some(b"IM") => false,
        Some(b"MI") => true,
        _ => {
            let looks_text = bytes
                .iter()
                .take(256)
                .all(|&b| b == b'\t' || b == b'\n' || b == b'\r' || b >= 0x20);
            return Err(Error::new(if bytes.len() < 128 {
                "this is not a MAT-file: it is shorter than a MAT-file's header (128 bytes)"
                    .to_string()
            } else if looks_text {
                "this is not a MAT-file but text; give the file the extension of its format (.csv or .json)".to_string()
            } else {
                "this is not a MAT-file of MATLAB 5 or later (its header has no `IM` or `MI` at byte 126)".to_string()
            }));
        }
    };
    let b = Bytes { data: bytes, big, base: 0, inflated: false };
    let mut out = Vec::new();
    let mut inflated = 0;
    variables(&b, 128, 0, &mut inflated, &mut out).map_err(|f| {
        Error::at(format!("byte {}", f.at), format!("{}; save the recording again", f.what))
    })?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_is_128_bytes_and_little_endian() {
        let f = write("written by a test", &[]).unwrap();
        assert_eq!(f.len(), 128);
        assert!(f.starts_with(b"MATLAB 5.0 MAT-file, written by a test   "));
        assert_eq!(&f[124..128], b"\x00\x01IM");
        assert!(read(&f).unwrap().is_empty());
    }

    #[test]
    fn arrays_read_back() {
        let s = Out::Struct(vec![
            ("x".into(), Out::Double { rows: 2, cols: 1, data: vec![1.5, -0.0] }),
            ("name".into(), Out::Text("µs and ✓".into())),
            ("ascii".into(), Out::Text("abc".into())),
            ("empty".into(), Out::Text(String::new())),
            ("list".into(), Out::Cell(vec![Out::Text("u_V".into()), Out::Text("count".into())])),
        ]);
        let f = write("t", &[("v", s)]).unwrap();
        let vars = read(&f).unwrap();
        let (name, v) = &vars[0];
        assert_eq!(name, "v");
        assert_eq!(
            v.field("x").unwrap().value,
            Value::Numeric { data: vec![1.5, -0.0], complex: false }
        );
        assert_eq!(v.field("x").unwrap().dims, [2, 1]);
        assert_eq!(v.field("name").unwrap().text().unwrap(), "µs and ✓");
        assert_eq!(v.field("ascii").unwrap().text().unwrap(), "abc");
        assert_eq!(v.field("empty").unwrap().text().unwrap(), "");
        let Value::Cell(items) = &v.field("list").unwrap().value else { panic!() };
        assert_eq!(items[1].text().unwrap(), "count");
    }

    #[test]
    fn damage_is_named_by_byte() {
        let f = write("t", &[("v", Out::Double { rows: 1, cols: 3, data: vec![1.0, 2.0, 3.0] })])
            .unwrap();
        let e = read(&f[..f.len() - 3]).unwrap_err().to_string();
        assert!(e.starts_with("byte "), "{e}");
        assert!(e.contains("cut off"), "{e}");
        assert!(read(b"t_s,u_V\n0,1\n").unwrap_err().to_string().contains("shorter"));
    }
}
