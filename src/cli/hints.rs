//! What the user can do about an error, in the command line's own terms: the library's errors
//! name the domain (an ensemble member, altitudes from the pressure levels); the flags and
//! scenario keys that supply it are added here.

use stratotether::io::era5::Era5Error;
use stratotether::io::grib::GribError;
use stratotether::io::wind_file::WindFileError;
use stratotether::plan::PlanError;

/// The reader's site error inside a wind file's error.
fn era5(error: &WindFileError) -> Option<&Era5Error> {
    match error {
        WindFileError::Era5(e) | WindFileError::Grib(GribError::Site(e)) => Some(e),
        _ => None,
    }
}

/// The hint for `error`, if the command line has one.
pub fn hint(error: &anyhow::Error) -> Option<&'static str> {
    let era5 = error.chain().find_map(|e| {
        e.downcast_ref::<Era5Error>()
            .or_else(|| era5(e.downcast_ref::<WindFileError>()?))
            .or_else(|| era5(e.downcast_ref::<PlanError>()?.wind_file_error()?))
    })?;
    match era5 {
        Era5Error::MemberNeeded { .. } => {
            Some("choose one with --member N or `[wind] member = N`, or replay them all with --members all")
        }
        Era5Error::NoGeopotential { .. } => {
            Some("pass --altitude-from-pressure or set `[wind] altitude_from_pressure = true` to compute them")
        }
        _ => None,
    }
}
