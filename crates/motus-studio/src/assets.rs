//! The page and its libraries, embedded in the binary at build time (nothing is fetched at
//! run time): `assets/index.html`, `studio.js`, `studio.css`, and the vendored three.js and
//! uPlot (see `assets/vendor/README.md` for versions and licences).

/// Every asset: path under `/assets/`, bytes, MIME type.
const ASSETS: &[(&str, &[u8], &str)] = &[
    ("index.html", include_bytes!("../assets/index.html"), "text/html; charset=utf-8"),
    ("studio.js", include_bytes!("../assets/studio.js"), "text/javascript; charset=utf-8"),
    ("studio.css", include_bytes!("../assets/studio.css"), "text/css; charset=utf-8"),
    ("vendor/three-0.171.0/three.module.min.js", include_bytes!("../assets/vendor/three-0.171.0/three.module.min.js"), "text/javascript; charset=utf-8"),
    ("vendor/three-0.171.0/three.core.min.js", include_bytes!("../assets/vendor/three-0.171.0/three.core.min.js"), "text/javascript; charset=utf-8"),
    ("vendor/three-0.171.0/OrbitControls.js", include_bytes!("../assets/vendor/three-0.171.0/OrbitControls.js"), "text/javascript; charset=utf-8"),
    ("vendor/three-0.171.0/LICENSE", include_bytes!("../assets/vendor/three-0.171.0/LICENSE"), "text/plain; charset=utf-8"),
    ("vendor/uplot-1.6.31/uPlot.esm.js", include_bytes!("../assets/vendor/uplot-1.6.31/uPlot.esm.js"), "text/javascript; charset=utf-8"),
    ("vendor/uplot-1.6.31/uPlot.min.css", include_bytes!("../assets/vendor/uplot-1.6.31/uPlot.min.css"), "text/css; charset=utf-8"),
    ("vendor/uplot-1.6.31/LICENSE", include_bytes!("../assets/vendor/uplot-1.6.31/LICENSE"), "text/plain; charset=utf-8"),
];

/// The asset at `path` and its MIME type.
pub fn get(path: &str) -> Option<(&'static [u8], &'static str)> {
    ASSETS.iter().find(|(p, _, _)| *p == path).map(|(_, bytes, mime)| (*bytes, *mime))
}
