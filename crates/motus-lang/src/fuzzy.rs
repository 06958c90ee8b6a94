//! Fuzzy qualifiers (Multon et al. 1997 §4, figure 6): each term is a triangular membership function on
//! a normalized universe; the qualifiers of an order are combined (maximum of the clipped
//! memberships) and defuzzified by the centroid, `x* = ∫x μ(x)dx / ∫μ(x)dx`.

/// A fuzzy term: a triangle `(left foot, peak, right foot)` on `[0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Term {
    /// Triangle corners.
    pub triangle: [f64; 3],
}

impl Term {
    /// Membership `μ(x)`.
    pub fn membership(&self, x: f64) -> f64 {
        let [a, b, c] = self.triangle;
        if x <= a || x >= c {
            if (x - b).abs() < 1e-12 { 1.0 } else { 0.0 }
        } else if x <= b {
            if b > a { (x - a) / (b - a) } else { 1.0 }
        } else if c > b {
            (c - x) / (c - b)
        } else {
            1.0
        }
    }
}

/// A set of terms on one universe and its physical range.
#[derive(Debug, Clone, PartialEq)]
pub struct Fuzzy {
    /// Named terms.
    pub terms: Vec<(&'static str, Term)>,
    /// The term used when an order has no qualifier.
    pub default: &'static str,
}

impl Fuzzy {
    /// Amplitude as a fraction of the way from the current position to the range limit:
    /// slightly, moderately, strongly, completely.
    pub fn amplitude() -> Self {
        Self {
            terms: vec![
                ("slightly", Term { triangle: [0.0, 0.15, 0.35] }),
                ("moderately", Term { triangle: [0.2, 0.45, 0.7] }),
                ("strongly", Term { triangle: [0.5, 0.75, 0.95] }),
                ("completely", Term { triangle: [0.85, 1.0, 1.0] }),
            ],
            default: "moderately",
        }
    }

    /// Speed as a fraction of a speed range (0 slowest, 1 fastest): slowly, normally, rapidly.
    pub fn speed() -> Self {
        Self {
            terms: vec![
                ("slowly", Term { triangle: [0.0, 0.1, 0.4] }),
                ("normally", Term { triangle: [0.25, 0.5, 0.75] }),
                ("rapidly", Term { triangle: [0.6, 0.9, 1.0] }),
            ],
            default: "normally",
        }
    }

    /// The term called `name`.
    pub fn term(&self, name: &str) -> Option<Term> {
        self.terms.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
    }

    /// Centroid of the union of the named terms (each with full strength), on 2001 samples.
    /// A name "very TERM" is Zadeh's concentration of TERM, `μ²`, which moves the centroid
    /// toward the term's peak; "very" of a term at the end of the universe goes further out.
    pub fn defuzzify(&self, names: &[&str]) -> f64 {
        let resolved: Vec<(Term, bool)> = if names.is_empty() {
            self.term(self.default).into_iter().map(|t| (t, false)).collect()
        } else {
            names.iter().filter_map(|n| match n.strip_prefix("very ") { Some(base) => self.term(base).map(|t| (t, true)), None => self.term(n).map(|t| (t, false)) }).collect()
        };
        let (mut num, mut den) = (0.0, 0.0);
        for k in 0..=2000 {
            let x = k as f64 / 2000.0;
            let mu = resolved.iter().map(|(t, very)| if *very { t.membership(x).powi(2) } else { t.membership(x) }).fold(0.0, f64::max);
            num += x * mu;
            den += mu;
        }
        if den > 0.0 { num / den } else { 0.5 }
    }
}
