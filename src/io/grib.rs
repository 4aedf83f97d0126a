//! GRIB editions 1 and 2, as the CDS delivers ERA5 pressure levels (its default format; ERA5
//! comes as GRIB edition 1), decoded in pure Rust and read at one site into the same site columns
//! as the NetCDF reader (`crate::io::era5::SiteColumns`), so that the same data give the same
//! series.
//!
//! What is decoded: regular latitude/longitude grids (GRIB1 data representation 0, GRIB2 grid
//! template 3.0) with grid-point simple packing (GRIB1 BDS simple, GRIB2 data template 5.0),
//! with or without a bitmap; every scanning direction. A value is Y = (R + X·2^E)·10^−D with R
//! the reference value (IBM float in GRIB1, IEEE in GRIB2), X the packed integer, E the binary and
//! D the decimal scale factor. Only the grid points the site needs are unpacked.
//!
//! Parameters are matched by their ECMWF codes (table 128: u 131, v 132, z 129, t 130; WMO table 2
//! 33, 34, 6, 11 in GRIB1; discipline 0 category/number 2/2, 2/3, 3/4, 0/0 in GRIB2); levels are
//! isobaric in hPa (GRIB1 level type 100, GRIB2 surface type 100 in Pa); the valid time is the
//! reference time plus the forecast step; ensemble members come from the ECMWF local definitions
//! (GRIB1) or product template 4.1 (GRIB2). Messages may come in any order, and one file may hold
//! several files' worth of fields (concatenated GRIB files). Other parameters and levels are
//! skipped; other grids and packings are refused by name.

use super::era5::{build_series, site_weights, Era5Error, Era5Options, Era5Site, SiteColumns, SiteRead, WindFileInfo};
use chrono::{DateTime, NaiveDate, TimeDelta, Utc};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use thiserror::Error;

/// A GRIB file that cannot be used.
#[derive(Debug, Error)]
pub enum GribError {
    /// The file cannot be read.
    #[error("{source_name}: cannot read: {message}")]
    Open {
        /// The file.
        source_name: String,
        /// The system's message.
        message: String,
    },
    /// Bytes that are not a well-formed GRIB message.
    #[error("{source_name}: GRIB message {message_number} at byte {offset}: {message}")]
    Malformed {
        /// The file.
        source_name: String,
        /// 1-based message number.
        message_number: usize,
        /// Byte offset of the message.
        offset: usize,
        /// What is wrong.
        message: String,
    },
    /// A grid, packing or product this reader does not decode.
    #[error("{source_name}: GRIB message {message_number} ({what}): {message}")]
    Unsupported {
        /// The file.
        source_name: String,
        /// 1-based message number.
        message_number: usize,
        /// Parameter and level of the message.
        what: String,
        /// What is not supported.
        message: String,
    },
    /// The site reader's error (grid, geopotential, missing values, members).
    #[error(transparent)]
    Site(#[from] Era5Error),
}

/// The ERA5 parameters a replay needs, by ECMWF code.
const PARAMETERS: [(u16, &str); 4] = [(131, "u"), (132, "v"), (129, "z"), (130, "t")];

/// A regular latitude/longitude grid: the axes, and how the values run.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LatLonGrid {
    /// Latitudes of the rows, degrees north, in scanning order.
    pub latitudes_deg: Vec<f64>,
    /// Longitudes of the columns, degrees east, in scanning order.
    pub longitudes_deg: Vec<f64>,
    /// Whether adjacent values run along latitude (scanning mode bit 3).
    pub j_consecutive: bool,
}

impl LatLonGrid {
    fn index(&self, i_lat: usize, j_lon: usize) -> usize {
        if self.j_consecutive {
            j_lon * self.latitudes_deg.len() + i_lat
        } else {
            i_lat * self.longitudes_deg.len() + j_lon
        }
    }
}

/// One decoded GRIB field header, with its packed values.
#[derive(Debug, Clone)]
pub(crate) struct GribField<'a> {
    /// GRIB edition, 1 or 2.
    pub edition: u8,
    /// ECMWF parameter code (131 u, 132 v, 129 z, 130 t), or 0 for others.
    pub parameter: u16,
    /// Isobaric level, hPa (None for other level types).
    pub level_hpa: Option<f64>,
    /// Valid time: reference time plus step.
    pub valid_time: DateTime<Utc>,
    /// Ensemble member (perturbation number), if any.
    pub member: Option<i64>,
    /// The grid.
    pub grid: LatLonGrid,
    packing: Packing<'a>,
}

/// Simple packing: Y = (R + X·2^E)·10^−D, X of `bits` bits; a bitmap marks present points.
#[derive(Debug, Clone)]
struct Packing<'a> {
    reference: f64,
    binary_scale: i32,
    decimal_scale: i32,
    bits: usize,
    data: &'a [u8],
    bitmap: Option<&'a [u8]>,
}

impl Packing<'_> {
    /// The value at grid index `k` (NaN where the bitmap says missing).
    fn value(&self, k: usize) -> f64 {
        let position = match self.bitmap {
            Some(map) => {
                let bit = |n: usize| map.get(n / 8).is_some_and(|b| b & (0x80 >> (n % 8)) != 0);
                if !bit(k) {
                    return f64::NAN;
                }
                (0..k).filter(|&n| bit(n)).count()
            }
            None => k,
        };
        let x = if self.bits == 0 { Some(0) } else { read_bits(self.data, position * self.bits, self.bits) };
        match x {
            Some(x) => (self.reference + x as f64 * 2f64.powi(self.binary_scale)) * 10f64.powi(-self.decimal_scale),
            None => f64::NAN,
        }
    }
}

/// `n` bits (≤ 64) at bit offset `at`, big-endian; None past the end.
fn read_bits(data: &[u8], at: usize, n: usize) -> Option<u64> {
    let mut x = 0u64;
    for b in at..at + n {
        let byte = *data.get(b / 8)?;
        x = (x << 1) | u64::from((byte >> (7 - b % 8)) & 1);
    }
    Some(x)
}

fn uint(b: &[u8]) -> u64 {
    b.iter().fold(0, |a, &x| (a << 8) | u64::from(x))
}

/// Sign-and-magnitude integer (GRIB's signed representation).
fn signed(b: &[u8]) -> i64 {
    let magnitude = uint(b) & !(1u64 << (8 * b.len() - 1));
    if b[0] & 0x80 != 0 {
        -(magnitude as i64)
    } else {
        magnitude as i64
    }
}

/// IBM single-precision float (GRIB1 reference value).
fn ibm_float(b: &[u8]) -> f64 {
    let sign = if b[0] & 0x80 != 0 { -1.0 } else { 1.0 };
    let exponent = i32::from(b[0] & 0x7f) - 64;
    let mantissa = uint(&b[1..4]) as f64 / 16_777_216.0;
    sign * mantissa * 16f64.powi(exponent)
}

/// Milliseconds of `n` time units of GRIB code `unit` (edition 1 or 2), if known.
fn step_ms(edition: u8, unit: u8, n: i64) -> Option<i64> {
    let per = match (edition, unit) {
        (_, 0) => 60_000,
        (_, 1) => 3_600_000,
        (_, 2) => 86_400_000,
        (_, 10) => 3 * 3_600_000,
        (_, 11) => 6 * 3_600_000,
        (_, 12) => 12 * 3_600_000,
        (1, 13) => 15 * 60_000,
        (1, 14) => 30 * 60_000,
        (1, 254) | (2, 13) => 1_000,
        _ => return None,
    };
    Some(per * n)
}

fn time(year: i32, month: u32, day: u32, hour: u32, minute: u32, second: u32) -> Option<DateTime<Utc>> {
    Some(NaiveDate::from_ymd_opt(year, month, day)?.and_hms_opt(hour, minute, second)?.and_utc())
}

/// Axis of `n` points from `first` to `last` (degrees).
fn axis(first: f64, last: f64, n: usize) -> Vec<f64> {
    if n == 1 {
        return vec![first];
    }
    let step = (last - first) / (n - 1) as f64;
    (0..n).map(|k| ((first + step * k as f64) * 1e6).round() / 1e6).collect()
}

/// The longitude axis: eastward (`i_negative` false) or westward from `first` to `last`.
fn longitude_axis(first: f64, mut last: f64, n: usize, i_negative: bool) -> Vec<f64> {
    if !i_negative && last < first {
        last += 360.0;
    } else if i_negative && last > first {
        last -= 360.0;
    }
    axis(first, last, n)
}

struct Cursor<'s> {
    source_name: &'s str,
    number: usize,
    offset: usize,
}

impl Cursor<'_> {
    fn malformed(&self, message: impl Into<String>) -> GribError {
        GribError::Malformed {
            source_name: self.source_name.to_string(),
            message_number: self.number,
            offset: self.offset,
            message: message.into(),
        }
    }

    fn unsupported(&self, what: String, message: impl Into<String>) -> GribError {
        GribError::Unsupported {
            source_name: self.source_name.to_string(),
            message_number: self.number,
            what,
            message: message.into(),
        }
    }
}

fn describe(parameter: u16, level_hpa: Option<f64>) -> String {
    let name = PARAMETERS.iter().find(|p| p.0 == parameter).map_or("other parameter", |p| p.1);
    match level_hpa {
        Some(l) => format!("{name}, {l} hPa"),
        None => format!("{name}, not a pressure level"),
    }
}

/// Decodes the headers of every field of every message in `bytes` (GRIB editions 1 and 2).
pub(crate) fn decode_fields<'a>(bytes: &'a [u8], source_name: &str) -> Result<Vec<GribField<'a>>, GribError> {
    let mut fields = Vec::new();
    let mut c = Cursor { source_name, number: 0, offset: 0 };
    let mut at = 0;
    while let Some(start) = bytes[at..].windows(4).position(|w| w == b"GRIB").map(|p| p + at) {
        c.number += 1;
        c.offset = start;
        let head = bytes.get(start..start + 16).ok_or_else(|| c.malformed("truncated indicator section"))?;
        let (edition, length) = match head[7] {
            1 => (1, uint(&head[4..7]) as usize),
            2 => (2, uint(&head[8..16]) as usize),
            e => return Err(c.malformed(format!("GRIB edition {e} (only editions 1 and 2 are read)"))),
        };
        let message = bytes
            .get(start..start + length)
            .ok_or_else(|| c.malformed(format!("the message is {length} bytes long but the file ends first")))?;
        if !message.ends_with(b"7777") {
            return Err(c.malformed("the message does not end with `7777`"));
        }
        if edition == 1 {
            fields.push(decode_grib1(message, &c)?);
        } else {
            decode_grib2(message, &c, &mut fields)?;
        }
        at = start + length;
    }
    if c.number == 0 {
        return Err(c.malformed("no GRIB message in the file"));
    }
    Ok(fields)
}

fn section<'a>(
    message: &'a [u8],
    at: usize,
    len_bytes: usize,
    c: &Cursor<'_>,
    name: &str,
) -> Result<&'a [u8], GribError> {
    let len =
        message.get(at..at + len_bytes).map(uint).ok_or_else(|| c.malformed(format!("truncated {name}")))? as usize;
    message.get(at..at + len).filter(|s| s.len() > len_bytes).ok_or_else(|| c.malformed(format!("truncated {name}")))
}

/// The ECMWF local definitions (octet 41 of a GRIB1 product definition section from centre 98)
/// whose MARS key `number` (the ensemble member, perturbation number) is octet 50, in one octet:
/// every definition ecCodes 2.50 gives a `number` there, found by setting it on its `GRIB1` sample
/// (`tools/era5_grib_local_definitions_fixture.py` writes 1, 15, 26, 30 and 36). 1 is the
/// ensemble definition of the operational EPS and of the first ERA5 EDA files, 36 the MARS
/// labelling ERA5's ensemble comes with from the CDS today, 26 and 30 the monthly and the
/// extended-range forecasts.
const MEMBER_IN_OCTET_50: [u8; 24] =
    [1, 2, 5, 7, 10, 13, 14, 17, 18, 19, 25, 26, 27, 28, 29, 30, 31, 32, 36, 37, 39, 40, 49, 50];
/// The ECMWF local definitions whose `number` takes octets 50–51 (15: the seasonal forecast).
const MEMBER_IN_OCTETS_50_51: [u8; 4] = [12, 15, 16, 23];

/// The ensemble member of a GRIB1 field from ECMWF (centre 98), read from its local definition
/// (octet 41 of `pds`), if that definition carries one.
fn ecmwf_local_member(pds: &[u8]) -> Option<i64> {
    let definition = *pds.get(40)?;
    if MEMBER_IN_OCTET_50.contains(&definition) {
        pds.get(49).map(|&n| i64::from(n))
    } else if MEMBER_IN_OCTETS_50_51.contains(&definition) {
        pds.get(49..51).map(|n| uint(n) as i64)
    } else {
        None
    }
}

fn decode_grib1<'a>(message: &'a [u8], c: &Cursor<'_>) -> Result<GribField<'a>, GribError> {
    let pds = section(message, 8, 3, c, "product definition section")?;
    if pds.len() < 28 {
        return Err(c.malformed("product definition section shorter than 28 octets"));
    }
    let (table, centre, flags, code, level_type) = (pds[3], pds[4], pds[7], pds[8], pds[9]);
    let parameter = match (table, code) {
        (128, 131) | (1..=3, 33) => 131,
        (128, 132) | (1..=3, 34) => 132,
        (128, 129) | (1..=3, 6) => 129,
        (128, 130) | (1..=3, 11) => 130,
        _ => 0,
    };
    let level_hpa = (level_type == 100).then(|| uint(&pds[10..12]) as f64);
    let what = describe(parameter, level_hpa);
    let year = (i32::from(pds[24]) - 1) * 100 + i32::from(pds[12]);
    let reference = time(year, pds[13].into(), pds[14].into(), pds[15].into(), pds[16].into(), 0)
        .ok_or_else(|| c.malformed("invalid reference time"))?;
    let step = match pds[20] {
        0 | 1 => i64::from(pds[18]),
        10 => uint(&pds[18..20]) as i64,
        r => {
            return Err(
                c.unsupported(what, format!("time range indicator {r} (only 0, 1 and 10: instantaneous fields)"))
            )
        }
    };
    let step =
        step_ms(1, pds[17], step).ok_or_else(|| c.unsupported(what.clone(), format!("time unit {}", pds[17])))?;
    let member = if centre == 98 { ecmwf_local_member(pds) } else { None };
    let decimal_scale = signed(&pds[26..28]) as i32;
    let mut at = 8 + pds.len();
    if flags & 0x80 == 0 {
        return Err(c.unsupported(what, "no grid description section (predefined grids are not read)"));
    }
    let gds = section(message, at, 3, c, "grid description section")?;
    at += gds.len();
    if gds.len() < 28 {
        return Err(c.malformed("grid description section shorter than 28 octets"));
    }
    if gds[5] != 0 {
        return Err(c.unsupported(what, format!("grid type {} (only regular latitude/longitude, type 0)", gds[5])));
    }
    let (ni, nj) = (uint(&gds[6..8]) as usize, uint(&gds[8..10]) as usize);
    let (la1, lo1) = (signed(&gds[10..13]) as f64 / 1e3, signed(&gds[13..16]) as f64 / 1e3);
    let (la2, lo2) = (signed(&gds[17..20]) as f64 / 1e3, signed(&gds[20..23]) as f64 / 1e3);
    let scan = gds[27];
    let grid = LatLonGrid {
        latitudes_deg: axis(la1, la2, nj),
        longitudes_deg: longitude_axis(lo1, lo2, ni, scan & 0x80 != 0),
        j_consecutive: scan & 0x20 != 0,
    };
    let bitmap = if flags & 0x40 != 0 {
        let bms = section(message, at, 3, c, "bitmap section")?;
        at += bms.len();
        if uint(&bms[4..6]) != 0 {
            return Err(c.unsupported(what, "a predefined bitmap"));
        }
        Some(&bms[6..])
    } else {
        None
    };
    let bds = section(message, at, 3, c, "binary data section")?;
    if bds.len() < 11 {
        return Err(c.malformed("binary data section shorter than 11 octets"));
    }
    if bds[3] & 0xf0 != 0 {
        return Err(c.unsupported(
            what,
            format!("packing flags {:#x} (only grid-point simple packing is read; ask the CDS for simple packing or convert with `grib_set -r -s packingType=grid_simple`)", bds[3] >> 4),
        ));
    }
    let packing = Packing {
        reference: ibm_float(&bds[6..10]),
        binary_scale: signed(&bds[4..6]) as i32,
        decimal_scale,
        bits: bds[10].into(),
        data: &bds[11..],
        bitmap,
    };
    Ok(GribField {
        edition: 1,
        parameter,
        level_hpa,
        valid_time: reference + TimeDelta::milliseconds(step),
        member,
        grid,
        packing,
    })
}

fn decode_grib2<'a>(message: &'a [u8], c: &Cursor<'_>, fields: &mut Vec<GribField<'a>>) -> Result<(), GribError> {
    let discipline = message[6];
    let mut at = 16;
    let (mut reference, mut grid, mut product, mut representation, mut bitmap) = (None, None, None, None, None);
    while at + 4 <= message.len() && &message[at..at + 4] != b"7777" {
        let s = section(message, at, 4, c, "section")?;
        if s.len() < 5 {
            return Err(c.malformed("section shorter than 5 octets"));
        }
        at += s.len();
        match s[4] {
            1 if s.len() >= 19 => {
                reference = Some(
                    time(uint(&s[12..14]) as i32, s[14].into(), s[15].into(), s[16].into(), s[17].into(), s[18].into())
                        .ok_or_else(|| c.malformed("invalid reference time"))?,
                )
            }
            2 => {}
            3 => grid = Some(s),
            4 => product = Some(s),
            5 => representation = Some(s),
            6 => {
                bitmap = match s[5] {
                    255 => None,
                    0 => Some(&s[6..]),
                    254 => bitmap,
                    n => return Err(c.unsupported("bitmap".into(), format!("predefined bitmap {n}"))),
                }
            }
            7 => {
                let (Some(reference), Some(g), Some(p), Some(r)) = (reference, grid, product, representation) else {
                    return Err(
                        c.malformed("data section before the identification, grid, product or representation section")
                    );
                };
                fields.push(grib2_field(discipline, reference, g, p, r, bitmap, &s[5..], c)?);
            }
            n => return Err(c.malformed(format!("unknown section {n}"))),
        }
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn grib2_field<'a>(
    discipline: u8,
    reference: DateTime<Utc>,
    g: &'a [u8],
    p: &'a [u8],
    r: &'a [u8],
    bitmap: Option<&'a [u8]>,
    data: &'a [u8],
    c: &Cursor<'_>,
) -> Result<GribField<'a>, GribError> {
    if p.len() < 34 {
        return Err(c.malformed("product definition section shorter than 34 octets"));
    }
    let template = uint(&p[7..9]);
    let parameter = match (discipline, p[9], p[10]) {
        (0, 2, 2) => 131,
        (0, 2, 3) => 132,
        (0, 3, 4) => 129,
        (0, 0, 0) => 130,
        _ => 0,
    };
    let level_hpa = (p[22] == 100).then(|| uint(&p[24..28]) as f64 * 10f64.powi(-i32::from(p[23] as i8)) / 100.0);
    let what = describe(parameter, level_hpa);
    if template != 0 && template != 1 {
        return Err(
            c.unsupported(what, format!("product template 4.{template} (only 4.0 and 4.1: instantaneous fields)"))
        );
    }
    let member = (template == 1 && p.len() >= 36).then(|| i64::from(p[35]));
    let step = step_ms(2, p[17], signed(&p[18..22]))
        .ok_or_else(|| c.unsupported(what.clone(), format!("time unit {}", p[17])))?;
    if g.len() < 72 || uint(&g[12..14]) != 0 {
        return Err(c.unsupported(
            what,
            format!("grid template 3.{} (only 3.0, regular latitude/longitude)", uint(&g[12..14])),
        ));
    }
    let (ni, nj) = (uint(&g[30..34]) as usize, uint(&g[34..38]) as usize);
    let (basic, subdivisions) = (uint(&g[38..42]), uint(&g[42..46]));
    let unit = if basic == 0 || basic == 0xffff_ffff || subdivisions == 0xffff_ffff {
        1e-6
    } else {
        basic as f64 / subdivisions as f64
    };
    let deg = |b: &[u8]| signed(b) as f64 * unit;
    let scan = g[71];
    let grid = LatLonGrid {
        latitudes_deg: axis(deg(&g[46..50]), deg(&g[55..59]), nj),
        longitudes_deg: longitude_axis(deg(&g[50..54]), deg(&g[59..63]), ni, scan & 0x80 != 0),
        j_consecutive: scan & 0x20 != 0,
    };
    if r.len() < 21 {
        return Err(c.malformed("data representation section shorter than 21 octets"));
    }
    let packing_template = uint(&r[9..11]);
    if packing_template != 0 {
        return Err(c.unsupported(
            what,
            format!("data template 5.{packing_template} (only 5.0, grid-point simple packing; convert with `grib_set -r -s packingType=grid_simple`)"),
        ));
    }
    let packing = Packing {
        reference: f64::from(f32::from_be_bytes([r[11], r[12], r[13], r[14]])),
        binary_scale: signed(&r[15..17]) as i32,
        decimal_scale: signed(&r[17..19]) as i32,
        bits: r[19].into(),
        data,
        bitmap,
    };
    Ok(GribField {
        edition: 2,
        parameter,
        level_hpa,
        valid_time: reference + TimeDelta::milliseconds(step),
        member,
        grid,
        packing,
    })
}

/// Reads the GRIB file at `path` at `site`.
pub fn read_grib_path(path: &Path, site: &Era5Site, options: &Era5Options) -> Result<SiteRead, GribError> {
    let source_name = path.display().to_string();
    let bytes = std::fs::read(path)
        .map_err(|e| GribError::Open { source_name: source_name.clone(), message: e.to_string() })?;
    read_grib_bytes(&bytes, &source_name, site, options)
}

/// The latitudes and longitudes of the GRIB file at `path`, degrees: its first message's grid.
pub fn read_grib_grid_axes(path: &Path) -> Result<(Vec<f64>, Vec<f64>), GribError> {
    let source_name = path.display().to_string();
    let bytes = std::fs::read(path)
        .map_err(|e| GribError::Open { source_name: source_name.clone(), message: e.to_string() })?;
    let fields = decode_fields(&bytes, &source_name)?;
    let first = fields
        .first()
        .ok_or_else(|| Era5Error::Invalid { source_name: source_name.clone(), message: "no GRIB messages".into() })?;
    Ok((first.grid.latitudes_deg.clone(), first.grid.longitudes_deg.clone()))
}

/// Reads GRIB contents `bytes` at `site`; `source_name` names them in errors.
pub fn read_grib_bytes(
    bytes: &[u8],
    source_name: &str,
    site: &Era5Site,
    options: &Era5Options,
) -> Result<SiteRead, GribError> {
    let all = decode_fields(bytes, source_name)?;
    let invalid = |message: String| Era5Error::Invalid { source_name: source_name.to_string(), message };
    let mut fields: Vec<&GribField<'_>> = all.iter().filter(|f| f.parameter != 0 && f.level_hpa.is_some()).collect();
    let Some(first) = fields.first() else {
        return Err(
            invalid(format!("none of the {} GRIB fields is u, v, z or t on a pressure level", all.len())).into()
        );
    };
    let grid = first.grid.clone();
    if let Some(other) = fields.iter().position(|f| f.grid != grid) {
        return Err(
            invalid(format!("GRIB fields on different grids (field {} differs from the first)", other + 1)).into()
        );
    }
    // Ensemble members.
    let members: Vec<i64> = fields.iter().filter_map(|f| f.member).collect::<BTreeSet<_>>().into_iter().collect();
    let member = match (options.member, members.len()) {
        (Some(m), _) if members.contains(&m) => Some(m),
        (Some(member), 0) => return Err(Era5Error::NoMembers { source_name: source_name.to_string(), member }.into()),
        (Some(m), _) => {
            return Err(invalid(format!("no ensemble member {m}: the file holds members {}", join(&members))).into())
        }
        (None, 0 | 1) => members.first().copied(),
        (None, _) if options.first_member => members.first().copied(),
        (None, _) => {
            return Err(
                Era5Error::MemberNeeded { source_name: source_name.to_string(), members: members.clone() }.into()
            )
        }
    };
    fields.retain(|f| f.member == member || (f.member.is_none() && members.len() <= 1));
    let (lat_w, lon_w, cell, mut notices) =
        site_weights(&grid.latitudes_deg, &grid.longitudes_deg, site, options, source_name)?;
    let times: Vec<DateTime<Utc>> = fields.iter().map(|f| f.valid_time).collect::<BTreeSet<_>>().into_iter().collect();
    let mut levels: Vec<f64> = Vec::new();
    for f in &fields {
        let l = f.level_hpa.unwrap_or(f64::NAN);
        if !levels.contains(&l) {
            levels.push(l);
        }
    }
    levels.sort_by(|a, b| b.total_cmp(a));
    // A file without wind is told so first (not as duplicates or missing altitudes).
    for (name, code) in [("u", 131), ("v", 132)] {
        if !fields.iter().any(|f| f.parameter == code) {
            let held: BTreeSet<&str> =
                fields.iter().filter_map(|f| PARAMETERS.iter().find(|p| p.0 == f.parameter).map(|p| p.1)).collect();
            let held = if held.is_empty() {
                "none of u, v, z, t".to_string()
            } else {
                held.into_iter().collect::<Vec<_>>().join(", ")
            };
            return Err(Era5Error::MissingVariable {
                source_name: source_name.to_string(),
                variable: name.to_string(),
                hint: format!(
                    "no wind: the file has no `{name}` fields (ERA5 short name `{name}`, GRIB parameter {code}), it holds {held}; add the u- and v-components of wind to the CDS request"
                ),
            }
            .into());
        }
    }
    let mut columns: BTreeMap<u16, Vec<Vec<f64>>> = BTreeMap::new();
    for f in &fields {
        let ti = times.binary_search(&f.valid_time).unwrap_or(0);
        let li = levels.iter().position(|&l| Some(l) == f.level_hpa).unwrap_or(0);
        let column = columns.entry(f.parameter).or_insert_with(|| vec![vec![f64::NAN; levels.len()]; times.len()]);
        if !column[ti][li].is_nan() {
            return Err(invalid(format!(
                "two GRIB fields of {} at {}",
                describe(f.parameter, f.level_hpa),
                f.valid_time.to_rfc3339()
            ))
            .into());
        }
        let mut sum = 0.0;
        for &(i, wi) in &lat_w {
            for &(j, wj) in &lon_w {
                if wi * wj != 0.0 {
                    sum += wi * wj * f.packing.value(grid.index(i, j));
                }
            }
        }
        column[ti][li] = sum;
    }
    let take = |code: u16| columns.get(&code).cloned();
    let missing = |name: &str, code: u16| Era5Error::MissingVariable {
        source_name: source_name.to_string(),
        variable: name.to_string(),
        hint: format!("ERA5 short name `{name}`, GRIB parameter {code}"),
    };
    let cols = SiteColumns {
        times: times.clone(),
        levels_hpa: levels.clone(),
        u: take(131).ok_or_else(|| missing("u", 131))?,
        v: take(132).ok_or_else(|| missing("v", 132))?,
        z: take(129),
        t: take(130),
    };
    let (series, more) = build_series(&cols, site, options, source_name, "GRIB valid times")?;
    notices.extend(more);
    let editions: BTreeSet<u8> = fields.iter().map(|f| f.edition).collect();
    let format = match editions.iter().collect::<Vec<_>>().as_slice() {
        [1] => "GRIB edition 1".to_string(),
        [2] => "GRIB edition 2".to_string(),
        _ => "GRIB editions 1 and 2".to_string(),
    };
    let (lats, lons) = (&grid.latitudes_deg, &grid.longitudes_deg);
    let info = WindFileInfo {
        format,
        layout: format!(
            "{} GRIB fields ({} read: {} valid times × {} levels; {} other fields skipped)",
            all.len(),
            fields.len(),
            times.len(),
            levels.len(),
            all.len() - all.iter().filter(|f| f.parameter != 0 && f.level_hpa.is_some()).count()
        ),
        variables: PARAMETERS.iter().filter(|p| columns.contains_key(&p.0)).map(|p| p.1.to_string()).collect(),
        levels_hpa: levels,
        members: members.clone(),
        member,
        latitudes_deg: (lats[0], lats[lats.len() - 1], lats.len()),
        longitudes_deg: (lons[0], lons[lons.len() - 1], lons.len()),
        cell,
    };
    Ok(SiteRead { series, notices, info })
}

fn join(values: &[i64]) -> String {
    values.iter().map(i64::to_string).collect::<Vec<_>>().join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn number_representations() {
        assert_eq!(signed(&[0x80, 0x00, 0x05]), -5);
        assert_eq!(signed(&[0x00, 0x9c, 0x40]), 40_000);
        // IBM float: 0x42 0x64 0x00 0x00 = 100.0 (0.390625 × 16²).
        assert_eq!(ibm_float(&[0x42, 0x64, 0x00, 0x00]), 100.0);
        assert_eq!(ibm_float(&[0xc1, 0x10, 0x00, 0x00]), -1.0);
        assert_eq!(read_bits(&[0b1010_1100, 0b0100_0000], 2, 6), Some(0b10_1100));
        assert_eq!(read_bits(&[0xff], 4, 8), None);
        assert_eq!(longitude_axis(351.0, 1.0, 3, false), vec![351.0, 356.0, 361.0]);
    }
}
