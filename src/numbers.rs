//! How the app writes numbers that may be missing.
//!
//! The core marks a value it could not compute with NaN (a detector's
//! confidence of a rejected frame, an interval end a profile did not
//! reach, χ²_red without degrees of freedom, a feature the trace does not
//! have). The user sees "—" instead of `NaN` or `inf`, and where the
//! reason is known the label's hover text says why ([`label`]). Every
//! panel that shows such a number writes it through these functions.

/// What a missing number is shown as.
pub const MISSING: &str = "—";

/// `v` with `decimals` decimals, or "—" when it is not finite.
pub fn fixed(v: f64, decimals: usize) -> String {
    if v.is_finite() {
        format!("{v:.decimals$}")
    } else {
        MISSING.to_string()
    }
}

/// As [`fixed`] with the sign always written (`+0.25`).
pub fn signed(v: f64, decimals: usize) -> String {
    if v.is_finite() {
        format!("{v:+.decimals$}")
    } else {
        MISSING.to_string()
    }
}

/// `v` in scientific notation (`9.5000e4`), or "—".
pub fn sci(v: f64, decimals: usize) -> String {
    if v.is_finite() {
        format!("{v:.decimals$e}")
    } else {
        MISSING.to_string()
    }
}

/// A written number followed by its unit; a missing one has no unit.
pub fn with_unit(text: String, unit: &str) -> String {
    if text == MISSING || unit.is_empty() {
        text
    } else {
        format!("{text} {unit}")
    }
}

/// An interval `[lo, hi]`, each end written by `write` ("—" where missing).
pub fn interval(lo: f64, hi: f64, write: impl Fn(f64) -> String) -> String {
    format!("[{}, {}]", write(lo), write(hi))
}

/// An optional number: `None` and NaN alike are "—".
pub fn optional(v: Option<f64>, write: impl FnOnce(f64) -> String) -> String {
    v.map_or_else(|| MISSING.to_string(), write)
}

/// The reasons of the values among `values` that are not finite, one per
/// line (empty when every value is there).
pub fn why_missing(values: &[(f64, &str)]) -> String {
    let mut lines: Vec<&str> = Vec::new();
    for (v, why) in values {
        if !v.is_finite() && !lines.contains(why) {
            lines.push(why);
        }
    }
    lines.join("\n")
}

/// A label whose text holds the numbers `values`: when one of them is
/// missing ("—" in the text), its reason is the hover text.
pub fn label(
    ui: &mut egui::Ui,
    text: impl Into<egui::WidgetText>,
    values: &[(f64, &str)],
) -> egui::Response {
    let response = ui.label(text);
    let why = why_missing(values);
    if why.is_empty() {
        response
    } else {
        response.on_hover_text(format!("— = not available: {why}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn missing_numbers_are_a_dash_and_present_ones_are_formatted() {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(fixed(bad, 2), "—");
            assert_eq!(signed(bad, 4), "—");
            assert_eq!(sci(bad, 3), "—");
            assert_eq!(with_unit(fixed(bad, 1), "mm"), "—");
        }
        assert_eq!(fixed(0.12345, 2), "0.12");
        assert_eq!(signed(0.25, 2), "+0.25");
        assert_eq!(signed(-0.25, 2), "-0.25");
        assert_eq!(sci(95000.0, 2), "9.50e4");
        assert_eq!(with_unit(fixed(1.5, 1), "mm"), "1.5 mm");
        assert_eq!(with_unit(fixed(1.5, 1), ""), "1.5");
        assert_eq!(interval(1.0, f64::NAN, |v| fixed(v, 1)), "[1.0, —]");
        assert_eq!(optional(None, |v| fixed(v, 1)), "—");
        assert_eq!(optional(Some(f64::NAN), |v| fixed(v, 1)), "—");
        assert_eq!(optional(Some(2.0), |v| fixed(v, 1)), "2.0");
    }

    #[test]
    fn the_reasons_name_only_the_missing_values_once() {
        assert_eq!(why_missing(&[(1.0, "a"), (2.0, "b")]), "");
        assert_eq!(
            why_missing(&[(f64::NAN, "no dof"), (1.0, "b"), (f64::NAN, "no dof")]),
            "no dof"
        );
        assert_eq!(
            why_missing(&[(f64::NAN, "x"), (f64::INFINITY, "y")]),
            "x\ny"
        );
    }
}
