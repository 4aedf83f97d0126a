//! The report a user sends to a colleague: figures like the paper's (SVG) and tables, assembled
//! into one self-contained XHTML file (inline SVG, no network, no JavaScript).

pub mod figures;
pub mod html;
