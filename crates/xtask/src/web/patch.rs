//! A repair of what Debian's wasm-opt mis-writes in a module (see [`repair_table_exports`]).

/// A reader over the bytes of a wasm module, just enough to walk its sections.
struct WasmReader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl WasmReader<'_> {
    fn byte(&mut self) -> Result<u8, String> {
        let b = *self.bytes.get(self.pos).ok_or("the wasm file ends early")?;
        self.pos += 1;
        Ok(b)
    }

    fn leb(&mut self) -> Result<u64, String> {
        let mut value = 0u64;
        for shift in (0..64).step_by(7) {
            let b = self.byte()?;
            value |= u64::from(b & 0x7f) << shift;
            if b & 0x80 == 0 {
                return Ok(value);
            }
        }
        Err("a LEB128 number in the wasm file is too long".into())
    }

    fn skip(&mut self, n: u64) -> Result<(), String> {
        let n = usize::try_from(n).map_err(|_| "a length in the wasm file is too large")?;
        self.pos = self
            .pos
            .checked_add(n)
            .filter(|&p| p <= self.bytes.len())
            .ok_or("the wasm file ends early")?;
        Ok(())
    }

    fn limits(&mut self) -> Result<(), String> {
        let flags = self.byte()?;
        self.leb()?;
        if flags & 1 != 0 {
            self.leb()?;
        }
        Ok(())
    }
}

/// Debian's binaryen 108 writes the export of wasm-bindgen's externref table
/// (`__wbindgen_externrefs`) as an export of table 0, the function table, and the page then
/// fails with "function-typed object must be null". This finds that export and points it back
/// at the externref table. Returns whether anything was changed.
pub(super) fn repair_table_exports(bytes: &mut [u8]) -> Result<bool, String> {
    const EXTERNREF: u8 = 0x6f;
    if bytes.get(..4) != Some(b"\0asm".as_slice()) {
        return Err("not a wasm file".into());
    }
    let mut tables: Vec<u8> = Vec::new();
    let mut patch: Option<(usize, u64)> = None;
    let mut r = WasmReader { bytes, pos: 8 };
    while r.pos < r.bytes.len() {
        let id = r.byte()?;
        let len = r.leb()?;
        let start = r.pos;
        match id {
            2 => {
                for _ in 0..r.leb()? {
                    let m = r.leb()?;
                    r.skip(m)?;
                    let f = r.leb()?;
                    r.skip(f)?;
                    match r.byte()? {
                        0x00 => {
                            r.leb()?;
                        }
                        0x01 => {
                            tables.push(r.byte()?);
                            r.limits()?;
                        }
                        0x02 => r.limits()?,
                        0x03 => {
                            r.byte()?;
                            r.byte()?;
                        }
                        0x04 => {
                            r.byte()?;
                            r.leb()?;
                        }
                        k => return Err(format!("unknown import kind {k} in the wasm file")),
                    }
                }
            }
            4 => {
                for _ in 0..r.leb()? {
                    tables.push(r.byte()?);
                    r.limits()?;
                }
            }
            7 => {
                for _ in 0..r.leb()? {
                    let n = r.leb()?;
                    let name_start = r.pos;
                    r.skip(n)?;
                    let name = r.bytes.get(name_start..r.pos).unwrap_or_default();
                    let kind = r.byte()?;
                    let at = r.pos;
                    let index = r.leb()?;
                    if kind == 0x01 && name == b"__wbindgen_externrefs" {
                        patch = Some((at, index));
                    }
                }
            }
            _ => {}
        }
        r.pos = start;
        r.skip(len)?;
    }
    let Some((at, index)) = patch else { return Ok(false) };
    let current = usize::try_from(index).ok().and_then(|i| tables.get(i)).copied();
    if current == Some(EXTERNREF) {
        return Ok(false);
    }
    let externref: Vec<usize> =
        tables.iter().enumerate().filter(|(_, t)| **t == EXTERNREF).map(|(i, _)| i).collect();
    match (externref.as_slice(), u8::try_from(index)) {
        ([only], Ok(i)) if i < 0x80 && *only < 0x80 => {
            let slot = bytes.get_mut(at).ok_or("the wasm file ends early")?;
            *slot = u8::try_from(*only).map_err(|_| "table index too large")?;
            Ok(true)
        }
        _ => Err("the externref table export is wrong and cannot be repaired; \
                  rerun with --no-wasm-opt"
            .into()),
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]
    use super::*;

    /// A module with a function table, an externref table, and the externref table's export
    /// pointing at `index` (hand-assembled from the wasm binary format).
    fn module(index: u8) -> Vec<u8> {
        let mut m = b"\0asm\x01\0\0\0".to_vec();
        m.extend_from_slice(&[4, 7, 2, 0x70, 0, 1, 0x6f, 0, 4]);
        let name = b"__wbindgen_externrefs";
        let mut export = vec![1, name.len() as u8];
        export.extend_from_slice(name);
        export.extend_from_slice(&[1, index]);
        m.push(7);
        m.push(export.len() as u8);
        m.extend_from_slice(&export);
        m
    }

    #[test]
    fn table_export_repair_points_at_the_externref_table() {
        let mut broken = module(0);
        assert!(repair_table_exports(&mut broken).unwrap());
        assert_eq!(broken, module(1));
        let mut fine = module(1);
        assert!(!repair_table_exports(&mut fine).unwrap());
        assert_eq!(fine, module(1));
        assert!(repair_table_exports(&mut b"not wasm".to_vec()).is_err());
        let mut truncated = module(0);
        truncated.truncate(20);
        assert!(repair_table_exports(&mut truncated).is_err());
    }
}
