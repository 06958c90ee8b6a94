//! Small SVG line plots: one panel per series pair, for results people look at rather than
//! read (EMG envelopes against estimated activations).

use std::fmt::Write;

/// A curve: legend label, SVG colour, samples `(x, y)`.
pub type Curve = (String, &'static str, Vec<(f64, f64)>);

/// One panel: a title and its curves.
pub struct Panel {
    /// Panel title.
    pub title: String,
    /// Curves drawn in the panel.
    pub curves: Vec<Curve>,
}

/// An axis value with two decimals, without a sign on a rounded zero.
fn tick(y: f64) -> String {
    let s = format!("{y:.2}");
    if s == "-0.00" { "0.00".into() } else { s }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// An SVG document with `panels` in a grid of `columns`, x axis labelled `x_label`, y axis
/// spanning 0 and every value of each panel.
pub fn svg(title: &str, x_label: &str, panels: &[Panel], columns: usize) -> String {
    let (w, h, margin) = (320.0, 200.0, 40.0);
    let columns = columns.max(1);
    let rows = panels.len().div_ceil(columns);
    let (width, height) = (columns as f64 * w, rows as f64 * h + 40.0);
    let mut out = String::new();
    let _ = writeln!(out, r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" font-family="sans-serif" font-size="11">"#);
    let _ = writeln!(out, r#"<rect width="100%" height="100%" fill="white"/><text x="10" y="22" font-size="15">{}</text>"#, escape(title));
    for (k, p) in panels.iter().enumerate() {
        let (ox, oy) = ((k % columns) as f64 * w, 40.0 + (k / columns) as f64 * h);
        let points = p.curves.iter().flat_map(|c| c.2.iter());
        let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64, 0.0f64);
        for &(x, y) in points {
            if x.is_finite() && y.is_finite() {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
        if x1.is_nan() || x0.is_nan() || x1 <= x0 {
            continue;
        }
        let y0 = if y0 > -1e-6 * y1.abs().max(1.0) { 0.0 } else { y0 };
        let y1 = if y1 > y0 { y1 } else { y0 + 1.0 };
        let (pw, ph) = (w - 1.5 * margin, h - 2.0 * margin);
        let px = |x: f64| ox + margin + (x - x0) / (x1 - x0) * pw;
        let py = |y: f64| oy + margin + ph - (y - y0) / (y1 - y0) * ph;
        let _ = writeln!(out, r#"<text x="{}" y="{}">{}</text>"#, ox + margin, oy + margin - 8.0, escape(&p.title));
        let _ = writeln!(out, r#"<rect x="{}" y="{}" width="{pw}" height="{ph}" fill="none" stroke="gray"/>"#, ox + margin, oy + margin);
        let _ = writeln!(out, r#"<text x="{}" y="{}" text-anchor="end">{}</text><text x="{}" y="{}" text-anchor="end">{}</text>"#, ox + margin - 3.0, oy + margin + 8.0, tick(y1), ox + margin - 3.0, oy + margin + ph, tick(y0));
        if y0 < 0.0 && y1 > 0.0 {
            let _ = writeln!(out, r#"<line x1="{}" y1="{2:.1}" x2="{}" y2="{2:.1}" stroke="lightgray" stroke-dasharray="3,3"/>"#, ox + margin, ox + margin + pw, py(0.0));
        }
        let _ = writeln!(out, r#"<text x="{}" y="{}">{x0:.2}</text><text x="{}" y="{}" text-anchor="end">{x1:.2} {}</text>"#, ox + margin, oy + margin + ph + 13.0, ox + margin + pw, oy + margin + ph + 13.0, escape(x_label));
        for (i, (label, colour, data)) in p.curves.iter().enumerate() {
            let path: Vec<String> = data.iter().filter(|(x, y)| x.is_finite() && y.is_finite()).map(|&(x, y)| format!("{:.1},{:.1}", px(x), py(y))).collect();
            let _ = writeln!(out, r#"<polyline fill="none" stroke="{colour}" stroke-width="1.3" points="{}"/>"#, path.join(" "));
            let _ = writeln!(out, r#"<text x="{}" y="{}" fill="{colour}">{}</text>"#, ox + margin + pw - 90.0, oy + margin + 12.0 + 12.0 * i as f64, escape(label));
        }
    }
    out.push_str("</svg>\n");
    out
}
