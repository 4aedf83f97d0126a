//! Output helpers: aligned tables, number formatting, JSON, and stdout writes that report errors.
//!
//! Everything on stdout goes through [`outln!`]: a closed pipe (`| head`) or a full disk
//! (`> /dev/full`) becomes an `io::Error` that `main` turns into a quiet exit 0 (broken pipe) or
//! an error exit 2, never a panic. Everything on stderr goes through [`errln!`] the same way (a
//! full stderr is exit 2).

use serde::Serialize;

/// The context of a failed write to stdout: `main` ends quietly when its cause is a closed pipe
/// (a closed FIFO or pipe given as an output file is an error, not this).
#[derive(Debug, Clone, Copy)]
pub struct StdoutError;

impl std::fmt::Display for StdoutError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "cannot write to stdout")
    }
}

/// `println!` on stdout that returns the write error with `?` instead of panicking.
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout().lock(), $($arg)*)
            .map_err(|e| anyhow::Error::from(e).context($crate::cli::output::StdoutError))?
    }};
}
pub(crate) use outln;

/// `eprintln!` on stderr that returns the write error with `?` instead of panicking: a full or
/// closed stderr (`2>/dev/full`) ends the command with status 2, never a panic.
macro_rules! errln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stderr().lock(), $($arg)*)
            .map_err(|e| anyhow::Error::from(e).context("cannot write to stderr"))?
    }};
}
pub(crate) use errln;

/// Prints `value` as one pretty JSON object on stdout.
pub fn print_json(value: &impl Serialize) -> anyhow::Result<()> {
    outln!("{}", serde_json::to_string_pretty(value)?);
    Ok(())
}

/// `value` with `decimals` decimals and thousands separators: 33502.71 → "33,502.7".
pub fn num(value: f64, decimals: usize) -> String {
    stratotether::plan::grouped(value, decimals)
}

/// A table with a header row; the first column is left-aligned, the others right-aligned.
pub struct Table {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
    left_columns: usize,
}

impl Table {
    pub fn new(header: &[&str]) -> Self {
        Self { header: header.iter().map(|s| s.to_string()).collect(), rows: Vec::new(), left_columns: 1 }
    }

    /// Left-aligns the first `n` columns (text), instead of only the first.
    pub fn left(mut self, n: usize) -> Self {
        self.left_columns = n;
        self
    }

    pub fn row(&mut self, cells: Vec<String>) {
        self.rows.push(cells);
    }

    pub fn render(&self) -> String {
        let columns = self.header.len();
        let width = |i: usize| {
            std::iter::once(&self.header)
                .chain(&self.rows)
                .map(|r| r.get(i).map_or(0, |c| c.chars().count()))
                .max()
                .unwrap_or(0)
        };
        let widths: Vec<usize> = (0..columns).map(width).collect();
        let line = |cells: &[String]| {
            let mut out = String::new();
            for (i, w) in widths.iter().enumerate() {
                let cell = cells.get(i).map_or("", String::as_str);
                let pad = w - cell.chars().count();
                if i > 0 && i < self.left_columns {
                    out.push_str("  ");
                }
                if i < self.left_columns {
                    out.push_str(cell);
                    out.push_str(&" ".repeat(pad));
                } else {
                    out.push_str("  ");
                    out.push_str(&" ".repeat(pad));
                    out.push_str(cell);
                }
            }
            out.trim_end().to_string()
        };
        let mut out = line(&self.header);
        out.push('\n');
        out.push_str(
            &widths
                .iter()
                .enumerate()
                .map(|(i, w)| if i == 0 { "-".repeat(*w) } else { format!("  {}", "-".repeat(*w)) })
                .collect::<String>(),
        );
        for row in &self.rows {
            out.push('\n');
            out.push_str(&line(row));
        }
        out
    }
}

/// Key/value lines with aligned values.
pub fn key_values(pairs: &[(&str, String)]) -> String {
    let width = pairs.iter().map(|(k, _)| k.chars().count()).max().unwrap_or(0);
    pairs
        .iter()
        .map(|(k, v)| format!("{k}{}  {v}", " ".repeat(width - k.chars().count())))
        .collect::<Vec<_>>()
        .join("\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_group_thousands() {
        assert_eq!(num(33502.71, 1), "33,502.7");
        assert_eq!(num(-1234567.0, 0), "-1,234,567");
        assert_eq!(num(12.5, 2), "12.50");
        assert_eq!(num(-0.01, 1), "0.0");
        assert_eq!(num(f64::NAN, 1), "—");
    }
}
