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
    motus_core::format::fixed(y, 2)
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// A `<text>` element that fits in `room` pixels: squeezed (SVG `textLength`) when the
/// estimated width of `text` at `size` px is larger.
fn fitted_text(x: f64, y: f64, size: f64, room: f64, anchor: &str, text: &str) -> String {
    let estimate = 0.58 * size * text.chars().count() as f64;
    let fit = if estimate > room { format!(r#" textLength="{room:.0}" lengthAdjust="spacingAndGlyphs""#) } else { String::new() };
    format!(r#"<text x="{x:.1}" y="{y:.1}" font-size="{size}" text-anchor="{anchor}"{fit}>{}</text>"#, escape(text))
}

/// An SVG document with `panels` in a grid of `columns`, x axis labelled `x_label` (with its
/// unit, e.g. "time (s)"), y axis spanning 0 and every value of each panel; panel titles
/// carry the y unit. Nothing is clipped: tick labels have room for their sign, and titles
/// and legends are squeezed to fit.
pub fn svg(title: &str, x_label: &str, panels: &[Panel], columns: usize) -> String {
    let (w, h) = (if panels.len() == 1 { 640.0 } else { 340.0 }, 210.0);
    let (left, right, top, bottom) = (62.0, 12.0, 36.0, 38.0);
    let columns = columns.max(1).min(panels.len().max(1));
    let rows = panels.len().div_ceil(columns);
    let (width, height) = (columns as f64 * w, rows as f64 * h + 40.0);
    let mut out = String::new();
    let _ = writeln!(out, r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}" font-family="sans-serif" font-size="11">"#);
    let _ = writeln!(out, r#"<rect width="100%" height="100%" fill="white"/>{}"#, fitted_text(10.0, 24.0, 15.0, width - 20.0, "start", title));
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
        let (pw, ph) = (w - left - right, h - top - bottom);
        let (bx, by) = (ox + left, oy + top);
        let px = |x: f64| bx + (x - x0) / (x1 - x0) * pw;
        let py = |y: f64| by + ph - (y - y0) / (y1 - y0) * ph;
        let _ = writeln!(out, "{}", fitted_text(bx, by - 8.0, 11.0, pw, "start", &p.title));
        let _ = writeln!(out, r#"<rect x="{bx}" y="{by}" width="{pw}" height="{ph}" fill="none" stroke="gray"/>"#);
        let _ = writeln!(out, r#"<text x="{}" y="{}" text-anchor="end">{}</text><text x="{}" y="{}" text-anchor="end">{}</text>"#, bx - 4.0, by + 8.0, tick(y1), bx - 4.0, by + ph, tick(y0));
        if y0 < 0.0 && y1 > 0.0 {
            let _ = writeln!(out, r#"<line x1="{bx}" y1="{0:.1}" x2="{1}" y2="{0:.1}" stroke="lightgray" stroke-dasharray="3,3"/><text x="{2}" y="{3:.1}" text-anchor="end">0</text>"#, py(0.0), bx + pw, bx - 4.0, py(0.0) + 4.0);
        }
        let _ = writeln!(out, r#"<text x="{bx}" y="{0}">{1}</text><text x="{2}" y="{0}" text-anchor="end">{3}</text>"#, by + ph + 13.0, tick(x0), bx + pw, tick(x1));
        let _ = writeln!(out, r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#, bx + 0.5 * pw, by + ph + 27.0, escape(x_label));
        for (i, (label, colour, data)) in p.curves.iter().enumerate() {
            let path: Vec<String> = data.iter().filter(|(x, y)| x.is_finite() && y.is_finite()).map(|&(x, y)| format!("{:.1},{:.1}", px(x), py(y))).collect();
            let _ = writeln!(out, r#"<polyline fill="none" stroke="{colour}" stroke-width="1.3" points="{}"/>"#, path.join(" "));
            let legend = fitted_text(bx + pw - 4.0, by + 12.0 + 12.0 * i as f64, 10.0, 0.6 * pw, "end", label);
            let _ = writeln!(out, "{}", legend.replacen("<text ", &format!(r#"<text fill="{colour}" "#), 1));
        }
    }
    out.push_str("</svg>\n");
    out
}

/// A picture series of a motion (as in Roller et al.'s figure 5): one panel per frame, each
/// body's origin (its joint) joined to its parent's (ground at the world origin) and to its
/// centre of mass (a dot), projected on the two world axes along which the bodies spread
/// most (the one gravity points along drawn upward), all panels at one scale. Every panel's
/// projected points are embedded as JSON (`<script type="application/json" class="frames">`:
/// time, the two axes, the body origins then the centres of mass) so that readers can check
/// them.
pub fn picture_series(title: &str, model: &motus_core::Model, frames: &[(f64, Vec<f64>)]) -> String {
    let mut data = motus_core::Data::<f64>::new(model);
    let world: Vec<Vec<[f64; 3]>> = frames
        .iter()
        .map(|(_, q)| {
            motus_core::forward_kinematics_position(model, &mut data, q);
            let origins = data.world_from_body.iter().map(|p| [p.translation.x, p.translation.y, p.translation.z]);
            let coms = data.world_from_body.iter().zip(&model.bodies).map(|(p, b)| {
                let c = p.transform_point(&b.com);
                [c.x, c.y, c.z]
            });
            origins.chain(coms).collect()
        })
        .collect();
    let spread = |a: usize| {
        let values = world.iter().flatten().map(|p| p[a]).chain(std::iter::once(0.0));
        let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| (lo.min(x), hi.max(x)));
        hi - lo
    };
    let mut axes = [0usize, 1, 2];
    axes.sort_by(|&a, &b| spread(b).total_cmp(&spread(a)));
    let (ax, ay) = if axes[0] < axes[1] { (axes[0], axes[1]) } else { (axes[1], axes[0]) };
    // the vertical axis of the picture is the one gravity points along, when it is shown
    let up = (0..3).max_by(|&a, &b| model.gravity[a].abs().total_cmp(&model.gravity[b].abs())).unwrap_or(2);
    let (ax, ay) = if ax == up { (ay, ax) } else { (ax, ay) };
    let sign = if model.gravity[ay] > 0.0 { -1.0 } else { 1.0 };
    let points: Vec<Vec<(f64, f64)>> = world.iter().map(|f| f.iter().map(|p| (p[ax], sign * p[ay])).collect()).collect();
    let all = points.iter().flatten().copied().chain(std::iter::once((0.0, 0.0)));
    let (x0, x1, y0, y1) = all.fold((f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY), |(a, b, c, d), (x, y)| (a.min(x), b.max(x), c.min(y), d.max(y)));
    let span = (x1 - x0).max(y1 - y0).max(1e-6);
    let (size, pad, columns) = (150.0, 12.0, frames.len().clamp(1, 6));
    let rows = frames.len().div_ceil(columns).max(1);
    let (w, h) = (columns as f64 * size, rows as f64 * (size + 18.0) + 30.0);
    let names = ["x", "y", "z"];
    let mut s = format!(r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.0} {h:.0}" font-family="sans-serif">"#);
    let _ = write!(s, r#"<text x="6" y="18" font-size="13">{} (world {} across, {} up; one scale)</text>"#, escape(title), names[ax], names[ay]);
    let mut json = Vec::new();
    for (k, ((t, _), pts)) in frames.iter().zip(&points).enumerate() {
        let (cx, cy) = ((k % columns) as f64 * size, 30.0 + (k / columns) as f64 * (size + 18.0));
        let map = |(x, y): (f64, f64)| (cx + pad + (x - x0) / span * (size - 2.0 * pad), cy + size - pad - (y - y0) / span * (size - 2.0 * pad));
        let _ = write!(s, r##"<g class="frame"><rect x="{:.1}" y="{cy:.1}" width="{:.1}" height="{size:.1}" fill="none" stroke="#ddd"/>"##, cx + 1.0, size - 2.0);
        let nb = model.bodies.len();
        for (i, body) in model.bodies.iter().enumerate() {
            let from = body.parent.map_or((0.0, 0.0), |p| pts[p]);
            let ((xa, ya), (xb, yb)) = (map(from), map(pts[i]));
            let _ = write!(s, r##"<line x1="{xa:.1}" y1="{ya:.1}" x2="{xb:.1}" y2="{yb:.1}" stroke="#1f77b4" stroke-width="2"/>"##);
            if !body.massless {
                let (xc, yc) = map(pts[nb + i]);
                let _ = write!(s, r##"<line x1="{xb:.1}" y1="{yb:.1}" x2="{xc:.1}" y2="{yc:.1}" stroke="#1f77b4" stroke-width="2"/><circle cx="{xc:.1}" cy="{yc:.1}" r="2.5" fill="#d62728"/>"##);
            }
        }
        let _ = write!(s, r#"<text x="{:.1}" y="{:.1}" font-size="11" text-anchor="middle">t = {} s</text></g>"#, cx + size / 2.0, cy + size + 13.0, motus_core::format::fixed(*t, 3));
        json.push(format!("{{\"time\":{t},\"points\":[{}]}}", pts.iter().map(|(x, y)| format!("[{x},{y}]")).collect::<Vec<_>>().join(",")));
    }
    let _ = write!(s, r#"<script type="application/json" class="frames">{{"axes":["{}","{}"],"frames":[{}]}}</script></svg>"#, names[ax], names[ay], json.join(","));
    s
}
