//! Balloon design: the constant-K_SF method of the paper's §4, max K_SF, the sensitivity sweeps
//! and the paper's Table 4 measured on the model.

pub mod method;
pub mod sweep;
pub mod table4;
