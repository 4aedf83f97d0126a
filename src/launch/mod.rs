//! Launch: the quasi-static lift-off through one profile, and the screening of launch windows
//! over a wind series.

pub mod liftoff;
pub mod screen;
