//! Launch: the quasi-static lift-off through one profile, the screening of launch windows
//! over a wind series, and that screen over the members of an ensemble.

pub mod ensemble;
pub mod liftoff;
pub mod observer;
pub mod screen;
