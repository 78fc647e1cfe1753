//! Text for messages: user input clipped, numbers printed compactly.

/// Shortens a user-supplied text for an error message: at most `max` characters.
pub fn clip(s: &str, max: usize) -> String {
    if s.chars().count() <= max {
        s.to_string()
    } else {
        let head: String = s.chars().take(max).collect();
        format!("{head}… ({} bytes)", s.len())
    }
}

/// A number for a message, compactly: `0.25`, `1e300`, `1e-9`, `inf`, `NaN` (never
/// hundreds of digits).
pub fn num(v: f64) -> String {
    let a = v.abs();
    if !v.is_finite() || v == 0.0 || (1e-4..1e7).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}
