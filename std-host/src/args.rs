//! Value parsers the subcommands' flags share.

/// A probability or fraction in [0, 1].
pub fn parse_unit(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("{s:?} is not a number"))?;
    if (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{v} is not in [0, 1]"))
    }
}

/// [`parse_unit`] as f32.
pub fn parse_unit_f32(s: &str) -> Result<f32, String> {
    parse_unit(s).map(|v| v as f32)
}
