//! Numbers for people: fixed decimals without a sign on a rounded zero ("0.0", not "-0.0").

/// `x` with `decimals` decimals; a value that rounds to zero is written without a sign.
pub fn fixed(x: f64, decimals: usize) -> String {
    let s = format!("{x:.decimals$}");
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => s,
    }
}
