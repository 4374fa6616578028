//! The marker CSV reader (`docs/retarget.md`): `#` comment lines, then a header of `time` and
//! three columns per marker (`LASI_x,LASI_y,LASI_z`; the axis after `_`, `.`, `:` or a space,
//! and an optional unit in brackets, `LASI_x [mm]`), then one row per frame, evenly spaced in
//! time; an empty cell or `NaN` is a marker not seen.

use nalgebra::Vector3;

use crate::capture::LengthUnit;
use crate::error::RetargetError;
use crate::markers::Markers;

/// How far a row's time step may stray from the mean step, as a share of it: exporters round
/// times to a few digits, so 1 % is rounding and more is a dropped or repeated frame.
const STEP_TOLERANCE: f64 = 0.01;

/// A marker column's name split into the marker, the axis (0, 1, 2) and the unit written.
fn column(name: &str) -> Option<(String, usize, Option<String>)> {
    let name = name.trim();
    let (name, unit) = match name.find(['[', '(']) {
        Some(open) => {
            let unit = name[open + 1..].trim_end_matches([']', ')']).trim();
            (name[..open].trim(), Some(unit.to_string()))
        }
        None => (name, None),
    };
    let axis = match name.chars().last()? {
        'x' | 'X' => 0,
        'y' | 'Y' => 1,
        'z' | 'Z' => 2,
        _ => return None,
    };
    let stem = &name[..name.len() - 1];
    let marker = stem.strip_suffix(['_', '.', ':', ' '])?;
    (!marker.is_empty()).then(|| (marker.to_string(), axis, unit))
}

/// Reads a marker CSV file's text (`file` names it in errors).
pub fn read(text: &str, file: &str) -> Result<Markers, RetargetError> {
    let error = |line: usize, reason: String, help: &str| RetargetError::Capture {
        file: file.to_string(),
        line,
        reason,
        help: help.to_string(),
    };
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim_end_matches('\r')))
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let Some((header_line, header)) = lines.next() else {
        return Err(error(
            0,
            "the file has no header".to_string(),
            "start with `time,LASI_x,LASI_y,LASI_z,...`: a time column and three per marker",
        ));
    };
    let cells: Vec<&str> = header.split(',').map(str::trim).collect();
    if !cells[0].eq_ignore_ascii_case("time") && !cells[0].to_ascii_lowercase().starts_with("time")
    {
        return Err(error(
            header_line,
            format!("the first column is `{}`, not `time`", cells[0]),
            "start the header with `time` (seconds), then three columns per marker",
        ));
    }
    let mut names = Vec::new();
    let mut unit: Option<String> = None;
    for (k, chunk) in cells[1..].chunks(3).enumerate() {
        let place = format!("columns {} to {}", 2 + 3 * k, 4 + 3 * k);
        let parsed: Vec<_> = chunk.iter().map(|c| column(c)).collect();
        match parsed.as_slice() {
            [Some((a, 0, ua)), Some((b, 1, ub)), Some((c, 2, uc))] if a == b && b == c => {
                for u in [ua, ub, uc].into_iter().flatten() {
                    match &unit {
                        Some(seen) if seen != u => {
                            return Err(error(
                                header_line,
                                format!("{place}: the unit `{u}` differs from `{seen}` before"),
                                "write every column in one unit",
                            ))
                        }
                        _ => unit = Some(u.clone()),
                    }
                }
                if names.contains(a) {
                    return Err(error(
                        header_line,
                        format!("{place}: the marker `{a}` is named twice"),
                        "give each marker one name",
                    ));
                }
                names.push(a.clone());
            }
            _ => {
                return Err(error(
                    header_line,
                    format!(
                        "{place} are `{}`, not the x, y and z of one marker",
                        chunk.join(",")
                    ),
                    "write three columns per marker: `LASI_x,LASI_y,LASI_z`",
                ))
            }
        }
    }
    if names.is_empty() {
        return Err(error(
            header_line,
            "the header names no marker".to_string(),
            "write three columns per marker after `time`: `LASI_x,LASI_y,LASI_z`",
        ));
    }
    let unit = match unit.as_deref() {
        None => None,
        Some(u) => Some(LengthUnit::parse(u).ok_or_else(|| {
            error(
                header_line,
                format!("the unit `{u}` is not `mm`, `cm`, `m` or `in`"),
                "write the columns' unit as `[mm]`, `[cm]`, `[m]` or `[in]`, or give `--unit`",
            )
        })?),
    };
    let width = 1 + 3 * names.len();
    let mut times = Vec::new();
    let mut p = Vec::new();
    for (line, row) in lines {
        let fields: Vec<&str> = row.split(',').map(str::trim).collect();
        if fields.len() != width {
            return Err(error(
                line,
                format!(
                    "the row has {} fields, not the header's {width}",
                    fields.len()
                ),
                "write one time and three coordinates per marker on each row",
            ));
        }
        let number = |k: usize| -> Result<f64, RetargetError> {
            let field = fields[k];
            if field.is_empty() || field.eq_ignore_ascii_case("nan") {
                return Ok(f64::NAN);
            }
            match field.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(error(
                    line,
                    format!("field {} is `{field}`, not a number", k + 1),
                    "write numbers, or leave the cell empty where the marker is not seen",
                )),
            }
        };
        let t = number(0)?;
        if t.is_nan() {
            return Err(error(
                line,
                "the row has no time".to_string(),
                "write the time in seconds in the first field",
            ));
        }
        if let Some(&before) = times.last() {
            if t <= before {
                return Err(error(
                    line,
                    format!("the time {t} does not follow {before}"),
                    "write the rows in increasing time",
                ));
            }
        }
        times.push(t);
        for m in 0..names.len() {
            let v = Vector3::new(number(1 + 3 * m)?, number(2 + 3 * m)?, number(3 + 3 * m)?);
            p.push(if v.iter().all(|x| x.is_finite()) {
                v
            } else {
                Vector3::repeat(f64::NAN)
            });
        }
    }
    if times.len() < 2 {
        return Err(error(
            0,
            format!("the file has {} row(s) of data", times.len()),
            "give at least two frames, one per row",
        ));
    }
    let step = (times[times.len() - 1] - times[0]) / (times.len() - 1) as f64;
    let data_lines: Vec<usize> = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .map(|(i, _)| i + 1)
        .skip(1)
        .collect();
    for (k, w) in times.windows(2).enumerate() {
        if ((w[1] - w[0]) - step).abs() > STEP_TOLERANCE * step {
            return Err(error(
                data_lines.get(k + 1).copied().unwrap_or(0),
                format!(
                    "the time step {:.6} s differs from the mean step {step:.6} s",
                    w[1] - w[0]
                ),
                "give evenly spaced frames; fill a dropped frame with empty cells",
            ));
        }
    }
    Ok(Markers {
        names,
        frame_time: step,
        unit,
        p,
    })
}
