//! The C3D reader: a marker capture from the bytes of a C3D file (512-byte blocks: a header
//! block, the parameter section of groups and parameters, the data section of 3D points and
//! analog samples), in any of the three processor types (Intel, DEC, MIPS) and in integer or
//! float storage. The markers, their labels, rate and unit are read; the residuals mark the
//! frames where a marker was not seen; the analog samples are skipped.

use nalgebra::Vector3;

use crate::capture::LengthUnit;
use crate::error::RetargetError;
use crate::markers::Markers;

/// The bytes of a block.
const BLOCK: usize = 512;
/// The header's second byte, the format's key.
const KEY: u8 = 0x50;
/// The processor types of the parameter section's fourth byte.
const INTEL: u8 = 84;
const DEC: u8 = 85;
const MIPS: u8 = 86;

/// How the numbers of a file are stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Processor {
    /// Little-endian integers, IEEE floats.
    Intel,
    /// Little-endian integers, VAX F floats.
    Dec,
    /// Big-endian integers and IEEE floats.
    Mips,
}

/// A bounds-checked reader of the file's bytes; every error names the byte offset.
struct Bytes<'a> {
    data: &'a [u8],
    processor: Processor,
    file: &'a str,
}

impl Bytes<'_> {
    fn error(&self, offset: usize, reason: impl Into<String>, help: &str) -> RetargetError {
        RetargetError::Binary {
            file: self.file.to_string(),
            offset,
            reason: reason.into(),
            help: help.to_string(),
        }
    }

    fn slice(&self, offset: usize, len: usize, what: &str) -> Result<&[u8], RetargetError> {
        offset
            .checked_add(len)
            .and_then(|end| self.data.get(offset..end))
            .ok_or_else(|| {
                self.error(
                    offset.min(self.data.len()),
                    format!(
                        "the file ends at byte {} inside {what}, which needs {len} bytes from byte {offset}",
                        self.data.len()
                    ),
                    "the file is truncated: export the capture again",
                )
            })
    }

    fn u8(&self, offset: usize, what: &str) -> Result<u8, RetargetError> {
        Ok(self.slice(offset, 1, what)?[0])
    }

    fn i16(&self, offset: usize, what: &str) -> Result<i16, RetargetError> {
        let b = self.slice(offset, 2, what)?;
        Ok(match self.processor {
            Processor::Mips => i16::from_be_bytes([b[0], b[1]]),
            _ => i16::from_le_bytes([b[0], b[1]]),
        })
    }

    fn u16(&self, offset: usize, what: &str) -> Result<u16, RetargetError> {
        Ok(self.i16(offset, what)? as u16)
    }

    fn f32(&self, offset: usize, what: &str) -> Result<f32, RetargetError> {
        let b = self.slice(offset, 4, what)?;
        Ok(match self.processor {
            Processor::Intel => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
            Processor::Mips => f32::from_be_bytes([b[0], b[1], b[2], b[3]]),
            // A VAX F float is an IEEE single with its two 16-bit words swapped, its exponent
            // biased by one more and its mantissa read as 0.1f instead of 1.f: a factor 4.
            Processor::Dec => f32::from_le_bytes([b[2], b[3], b[0], b[1]]) / 4.0,
        })
    }
}

/// A parameter's value, as stored.
#[derive(Clone, Debug, PartialEq)]
enum Value {
    /// Characters, (dims); the first dimension is a string's length.
    Chars(Vec<u8>),
    /// Bytes.
    Bytes(Vec<u8>),
    /// 16-bit integers.
    Ints(Vec<i16>),
    /// Floats.
    Floats(Vec<f32>),
}

/// A parameter: its group, name, dimensions and value.
#[derive(Clone, Debug)]
struct Parameter {
    group: String,
    name: String,
    dims: Vec<usize>,
    value: Value,
    /// Where its record starts.
    offset: usize,
}

impl Parameter {
    fn number(&self) -> Option<f64> {
        match &self.value {
            Value::Ints(v) => v.first().map(|&x| f64::from(x)),
            Value::Floats(v) => v.first().map(|&x| f64::from(x)),
            Value::Bytes(v) => v.first().map(|&x| f64::from(x)),
            Value::Chars(_) => None,
        }
    }

    /// The strings of a character array, trimmed.
    fn strings(&self) -> Option<Vec<String>> {
        let Value::Chars(bytes) = &self.value else {
            return None;
        };
        let width = self.dims.first().copied().unwrap_or(bytes.len()).max(1);
        Some(
            bytes
                .chunks(width)
                .map(|c| {
                    String::from_utf8_lossy(c)
                        .trim_matches(|ch: char| ch == '\0' || ch.is_whitespace())
                        .to_string()
                })
                .collect(),
        )
    }
}

/// Reads the parameter section that starts at block `first` (1-based).
fn parameters(bytes: &Bytes, start: usize) -> Result<Vec<Parameter>, RetargetError> {
    let nblocks = usize::from(bytes.u8(start + 2, "the parameter section's header")?);
    let end = start + nblocks.max(1) * BLOCK;
    let mut groups: Vec<(i8, String)> = Vec::new();
    let mut records: Vec<(i8, Parameter)> = Vec::new();
    let mut at = start + 4;
    while at + 2 <= end.min(bytes.data.len()) {
        let length = bytes.u8(at, "a parameter record")? as i8;
        let id = bytes.u8(at + 1, "a parameter record")? as i8;
        let nchars = usize::from(length.unsigned_abs());
        if nchars == 0 || id == 0 {
            break;
        }
        let name = String::from_utf8_lossy(bytes.slice(at + 2, nchars, "a parameter's name")?)
            .trim()
            .to_uppercase();
        let link = at + 2 + nchars;
        let next = bytes.i16(link, "a parameter record's link")?;
        let body = link + 2;
        if id < 0 {
            groups.push((-id, name));
        } else {
            let kind = bytes.u8(body, "a parameter's type")? as i8;
            let ndims = usize::from(bytes.u8(body + 1, "a parameter's dimensions")?);
            let dims: Vec<usize> = bytes
                .slice(body + 2, ndims, "a parameter's dimensions")?
                .iter()
                .map(|&d| usize::from(d))
                .collect();
            let Some(count) = dims.iter().try_fold(1usize, |n, &d| n.checked_mul(d)) else {
                return Err(bytes.error(
                    body + 1,
                    format!("the dimensions of the parameter `{name}` overflow"),
                    "the parameter section is damaged: export the capture again",
                ));
            };
            let data = body + 2 + ndims;
            let what = "a parameter's data";
            let value = match kind {
                -1 => Value::Chars(bytes.slice(data, count, what)?.to_vec()),
                1 => Value::Bytes(bytes.slice(data, count, what)?.to_vec()),
                2 => Value::Ints(
                    (0..count)
                        .map(|k| bytes.i16(data + 2 * k, what))
                        .collect::<Result<_, _>>()?,
                ),
                4 => Value::Floats(
                    (0..count)
                        .map(|k| bytes.f32(data + 4 * k, what))
                        .collect::<Result<_, _>>()?,
                ),
                other => {
                    return Err(bytes.error(
                        body,
                        format!("the parameter `{name}` has the type {other}, not -1, 1, 2 or 4"),
                        "the parameter section is damaged: export the capture again",
                    ))
                }
            };
            records.push((
                id,
                Parameter {
                    group: String::new(),
                    name,
                    dims,
                    value,
                    offset: at,
                },
            ));
        }
        if next <= 0 {
            break;
        }
        at = link + next as usize;
    }
    Ok(records
        .into_iter()
        .map(|(id, mut p)| {
            p.group = groups
                .iter()
                .find(|(g, _)| *g == id)
                .map_or_else(String::new, |(_, n)| n.clone());
            p
        })
        .collect())
}

/// Reads a C3D file's bytes (`file` names it in errors) into its markers.
pub fn read(data: &[u8], file: &str) -> Result<Markers, RetargetError> {
    let probe = Bytes {
        data,
        processor: Processor::Intel,
        file,
    };
    let first = probe.u8(0, "the header")?;
    let key = probe.u8(1, "the header")?;
    if key != KEY {
        return Err(probe.error(
            1,
            format!("the second byte is {key:#04x}, not the C3D key 0x50"),
            "give a C3D file (or a BVH or marker CSV file by its extension)",
        ));
    }
    if first == 0 {
        return Err(probe.error(
            0,
            "the parameter section's block is 0",
            "the header is damaged: export the capture again",
        ));
    }
    let start = (usize::from(first) - 1) * BLOCK;
    let processor = match probe.u8(start + 3, "the parameter section's header")? {
        INTEL => Processor::Intel,
        DEC => Processor::Dec,
        MIPS => Processor::Mips,
        other => {
            return Err(probe.error(
                start + 3,
                format!("the processor type is {other}, not 84 (Intel), 85 (DEC) or 86 (MIPS)"),
                "the parameter section is damaged: export the capture again",
            ))
        }
    };
    let bytes = Bytes {
        data,
        processor,
        file,
    };
    let params = parameters(&bytes, start)?;
    let find = |group: &str, name: &str| params.iter().find(|p| p.group == group && p.name == name);
    let header_points = bytes.u16(2, "the header")?;
    let analog_per_frame = usize::from(bytes.u16(4, "the header")?);
    let first_frame = usize::from(bytes.u16(6, "the header")?);
    let last_frame = usize::from(bytes.u16(8, "the header")?);
    let header_scale = f64::from(bytes.f32(12, "the header")?);
    let header_start = usize::from(bytes.u16(16, "the header")?);
    let header_rate = f64::from(bytes.f32(20, "the header")?);

    let npoints = find("POINT", "USED")
        .and_then(Parameter::number)
        // The count is a 16-bit word in every writer; a larger value is a damaged section.
        .map_or(usize::from(header_points), |n| {
            n.clamp(0.0, f64::from(u16::MAX)) as usize
        });
    let scale = find("POINT", "SCALE")
        .and_then(Parameter::number)
        .unwrap_or(header_scale);
    let rate = find("POINT", "RATE")
        .and_then(Parameter::number)
        .unwrap_or(header_rate);
    if !(rate.is_finite() && rate > 0.0) {
        let at = find("POINT", "RATE").map_or(20, |p| p.offset);
        return Err(bytes.error(
            at,
            format!("the point rate is {rate}, not a positive number of frames per second"),
            "set `POINT:RATE` in the exporter",
        ));
    }
    let data_start = find("POINT", "DATA_START")
        .and_then(Parameter::number)
        .map_or(header_start, |n| (n as i64 as u16) as usize);
    if data_start == 0 {
        return Err(bytes.error(
            16,
            "the data section's block is 0",
            "the header is damaged: export the capture again",
        ));
    }
    let nframes = (last_frame + 1).saturating_sub(first_frame.max(1));
    let mut names: Vec<String> = Vec::new();
    for label in ["LABELS", "LABELS2", "LABELS3", "LABELS4"] {
        if let Some(strings) = find("POINT", label).and_then(Parameter::strings) {
            names.extend(strings);
        }
    }
    names.truncate(npoints);
    while names.len() < npoints {
        names.push(format!("M{:03}", names.len() + 1));
    }
    let unit_text = find("POINT", "UNITS")
        .and_then(Parameter::strings)
        .and_then(|s| s.first().cloned());
    let unit = match unit_text.as_deref().map(str::trim) {
        None | Some("") => None,
        Some("mm") => Some(LengthUnit::Millimetre),
        Some("cm") => Some(LengthUnit::Centimetre),
        Some("m") => Some(LengthUnit::Metre),
        Some("in") | Some("inch") | Some("inches") => Some(LengthUnit::Inch),
        Some(other) => {
            let at = find("POINT", "UNITS").map_or(0, |p| p.offset);
            return Err(bytes.error(
                at,
                format!("`POINT:UNITS` is `{other}`, not `mm`, `cm`, `m` or `in`"),
                "give the unit with `--unit`",
            ));
        }
    };

    // The data: per frame, X Y Z and a residual word per point, then the analog samples.
    let float = scale < 0.0;
    let word = if float { 4 } else { 2 };
    let frame_bytes = (npoints * 4 + analog_per_frame) * word;
    let begin = (data_start - 1) * BLOCK;
    let needed = frame_bytes.checked_mul(nframes);
    let available = data.len().saturating_sub(begin);
    match needed {
        Some(n) if n <= available => {}
        _ => {
            return Err(bytes.error(
                data.len().min(begin + available),
                format!(
                    "the data section from byte {begin} holds {available} bytes, not the {} of {nframes} frames of {npoints} points and {analog_per_frame} analog samples",
                    needed.map_or_else(|| "overflowing count".to_string(), |n| n.to_string())
                ),
                "the file is truncated or its header's frame range is wrong: export the capture again",
            ))
        }
    }
    let factor = scale.abs();
    let mut p = Vec::with_capacity(nframes * npoints);
    for f in 0..nframes {
        let row = begin + f * frame_bytes;
        for m in 0..npoints {
            let at = row + m * 4 * word;
            let what = "a point";
            let (x, y, z, residual) = if float {
                (
                    f64::from(bytes.f32(at, what)?),
                    f64::from(bytes.f32(at + 4, what)?),
                    f64::from(bytes.f32(at + 8, what)?),
                    f64::from(bytes.f32(at + 12, what)?),
                )
            } else {
                (
                    f64::from(bytes.i16(at, what)?) * factor,
                    f64::from(bytes.i16(at + 2, what)?) * factor,
                    f64::from(bytes.i16(at + 4, what)?) * factor,
                    f64::from(bytes.i16(at + 6, what)?),
                )
            };
            let point = Vector3::new(x, y, z);
            if residual < 0.0 || !point.iter().all(|v| v.is_finite()) {
                p.push(Vector3::repeat(f64::NAN));
            } else {
                p.push(point);
            }
        }
    }
    Ok(Markers {
        names,
        frame_time: 1.0 / rate,
        unit,
        p,
    })
}
