//! Balloon design: the constant-K_SF method of the paper's §4 and max K_SF.

pub mod method;
