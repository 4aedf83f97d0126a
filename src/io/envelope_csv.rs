//! Envelope CSV.
