//! ERA5 pressure levels handed over as arrays — an `xarray.Dataset` a user opened from a CDS
//! file, a Zarr store's chunk — read at a site by the same weights (`site_weights`) and the same
//! profile building (`build_series`) as the NetCDF and GRIB readers, so that the series equals
//! the one the file's reader gives.

use super::era5::{build_series, site_weights, Era5Error, Era5Options, Era5Site, SiteColumns};
use crate::weather::series::WindSeries;
use chrono::{DateTime, Utc};

/// ERA5 fields on pressure levels over a latitude × longitude grid, each row-major
/// `[time][level][latitude][longitude]`.
#[derive(Debug, Clone, Copy)]
pub struct Era5Grid<'a> {
    /// Valid times, increasing.
    pub times: &'a [DateTime<Utc>],
    /// Pressure levels, hPa.
    pub levels_hpa: &'a [f64],
    /// Grid latitudes, degrees north.
    pub latitudes_deg: &'a [f64],
    /// Grid longitudes, degrees east.
    pub longitudes_deg: &'a [f64],
    /// Eastward wind `u`, m/s.
    pub u_m_s: &'a [f64],
    /// Northward wind `v`, m/s.
    pub v_m_s: &'a [f64],
    /// Temperature `t`, K, if given.
    pub temperature_k: Option<&'a [f64]>,
    /// Geopotential `z`, m²/s², if given.
    pub geopotential_m2_s2: Option<&'a [f64]>,
}

/// The series of `grid` at `site`, with the notices the readers give (a single grid point,
/// altitudes from pressure, no temperature); `source_name` names the data in errors.
pub fn read_era5_grid(
    grid: &Era5Grid<'_>,
    site: &Era5Site,
    options: &Era5Options,
    source_name: &str,
) -> Result<(WindSeries, Vec<String>), Era5Error> {
    let (nt, nl, ny, nx) =
        (grid.times.len(), grid.levels_hpa.len(), grid.latitudes_deg.len(), grid.longitudes_deg.len());
    let size = nt * nl * ny * nx;
    for (name, field) in
        [("u", Some(grid.u_m_s)), ("v", Some(grid.v_m_s)), ("t", grid.temperature_k), ("z", grid.geopotential_m2_s2)]
    {
        if let Some(f) = field.filter(|f| f.len() != size) {
            return Err(Era5Error::Invalid {
                source_name: source_name.to_string(),
                message: format!(
                    "`{name}` has {} values, not time × level × latitude × longitude = {nt} × {nl} × {ny} × {nx}",
                    f.len()
                ),
            });
        }
    }
    let (lat_w, lon_w, _cell, mut notices) =
        site_weights(grid.latitudes_deg, grid.longitudes_deg, site, options, source_name)?;
    // The same sum, in the same order, as the NetCDF reader's.
    let at_site = |field: &[f64]| -> Vec<Vec<f64>> {
        (0..nt)
            .map(|t| {
                (0..nl)
                    .map(|l| {
                        let mut sum = 0.0;
                        for &(i, wi) in &lat_w {
                            for &(j, wj) in &lon_w {
                                let w = wi * wj;
                                if w != 0.0 {
                                    sum += w * field[((t * nl + l) * ny + i) * nx + j];
                                }
                            }
                        }
                        sum
                    })
                    .collect()
            })
            .collect()
    };
    let columns = SiteColumns {
        times: grid.times.to_vec(),
        levels_hpa: grid.levels_hpa.to_vec(),
        u: at_site(grid.u_m_s),
        v: at_site(grid.v_m_s),
        z: grid.geopotential_m2_s2.map(at_site),
        t: grid.temperature_k.map(at_site),
    };
    let (series, more) = build_series(&columns, site, options, source_name, "time")?;
    notices.extend(more);
    Ok((series, notices))
}
