//! `loopbook recording convert | info`: recordings of bench runs through loopbook-recording,
//! the formats chosen by the files' extensions.

use std::path::Path;

use loopbook_recording::{Format, Recording, Summary};
use serde::Serialize;

use crate::args::{ConvertArgs, InfoArgs};

fn format_of(path: &Path) -> Result<Format, String> {
    Format::from_name(&path.display().to_string()).map_err(|e| e.to_string())
}

/// Reads the recording in `path`, in the format of its extension.
fn read(path: &Path) -> Result<(Format, Recording), String> {
    let shown = path.display().to_string();
    let format = format_of(path)?;
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read {shown}: {e}"))?;
    let rec = format.read(&bytes).map_err(|e| e.in_file(&shown))?;
    Ok((format, rec))
}

#[derive(Serialize)]
pub struct Converted {
    input: String,
    output: String,
    format: FormatName,
    rows: usize,
    columns: Vec<String>,
}

pub fn convert(a: &ConvertArgs) -> Result<Converted, String> {
    // The output's format first, so that a wrong name costs no reading.
    let to = format_of(&a.output)?;
    let (_, rec) = read(&a.input)?;
    let shown = a.output.display().to_string();
    let bytes = to.write(&rec).map_err(|e| e.in_file(&shown))?;
    std::fs::write(&a.output, bytes).map_err(|e| format!("cannot write {shown}: {e}"))?;
    Ok(Converted {
        input: a.input.display().to_string(),
        output: shown,
        format: FormatName(to),
        rows: rec.rows(),
        columns: rec.columns().iter().map(|c| c.name.clone()).collect(),
    })
}

#[derive(Serialize)]
pub struct Info {
    file: String,
    format: FormatName,
    #[serde(flatten)]
    summary: Summary,
}

/// A format as its extension in the output.
struct FormatName(Format);

impl Serialize for FormatName {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.0.extension())
    }
}

pub fn info(a: &InfoArgs) -> Result<Info, String> {
    let (format, rec) = read(&a.file)?;
    Ok(Info {
        file: a.file.display().to_string(),
        format: FormatName(format),
        summary: rec.summary(),
    })
}
