//! Numbers as people read them in messages and tables: fixed decimals with thousands separators
//! (33502.71 → "33,502.7"), and "—" for a value that does not exist (NaN or infinite).

/// `value` with `decimals` decimals and thousands separators: 33502.71 → "33,502.7".
pub fn grouped(value: f64, decimals: usize) -> String {
    if !value.is_finite() {
        return "—".into();
    }
    let text = format!("{:.*}", decimals, value.abs());
    let (int, frac) = text.split_once('.').map_or((text.as_str(), None), |(i, f)| (i, Some(f)));
    let mut digits = String::new();
    push_grouped_digits(int, &mut digits);
    let sign = if value < 0.0 && text.chars().any(|c| c.is_ascii_digit() && c != '0') { "-" } else { "" };
    match frac {
        Some(f) => format!("{sign}{digits}.{f}"),
        None => format!("{sign}{digits}"),
    }
}

/// Appends the decimal digits `digits` to `out` with a comma between each group of three
/// (`30000` → `30,000`).
pub(crate) fn push_grouped_digits(digits: &str, out: &mut String) {
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_group_thousands() {
        assert_eq!(grouped(33502.71, 1), "33,502.7");
        assert_eq!(grouped(-1234567.0, 0), "-1,234,567");
        assert_eq!(grouped(12.5, 2), "12.50");
        assert_eq!(grouped(-0.01, 1), "0.0");
        assert_eq!(grouped(f64::NAN, 1), "—");
    }
}
