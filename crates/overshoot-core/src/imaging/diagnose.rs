//! Why a recording's frames were rejected, in terms a user can act on.
//!
//! When most frames give no Δx, the stage that failed most is named — no
//! readable frame, too few spots (no P1), spots but no ring, a ring found
//! only with a radius outside `rings.r_min_px..r_max_px`, the P1 pattern but
//! no P4, a fit too uncertain — with the numbers seen in a few of the
//! rejected frames (spots found, detection threshold, noise, clip level,
//! brightest pixel, ring radii and peaks), and the parameter that would
//! help, as a `--params` JSON fragment. The frames are re-detected here
//! with the same parameters, plus one relaxed ring search (radius 3…2000 px,
//! twice the inlier tolerance, three times the flux gate) that finds
//! patterns the normal search was told not to look for.

use super::detect::{DetectParams, FrameDetection, Rejection};
use super::frame::Frame;
use super::rings::{RingFit, RingParams, find_rings};
use super::source::FrameSource;
use super::spots::{Spot, find_spots};
use serde::{Deserialize, Serialize};

/// Rejected frames re-examined.
pub const DIAGNOSE_SAMPLE_FRAMES: usize = 4;

/// The stage at which most rejected frames failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailedStage {
    /// Frames could not be read.
    Read,
    /// Fewer spots than a ring needs: no P1.
    NoP1Spots,
    /// Enough spots, but no ring among them within the radius window.
    NoP1Ring,
    /// A ring exists only outside `rings.r_min_px..r_max_px`.
    RadiusOutsideWindow,
    /// The P1 pattern, but no ring qualifies as P4.
    P1ButNoP4,
    /// Both rings, but σ_Δx above `max_sigma_dx_px`.
    PoorFit,
}

/// Counts of frames per outcome.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct OutcomeCounts {
    pub used: usize,
    pub read_error: usize,
    pub no_ring: usize,
    pub no_p4: usize,
    pub poor_fit: usize,
}

impl OutcomeCounts {
    pub fn of(dets: &[FrameDetection]) -> Self {
        let mut c = OutcomeCounts::default();
        for d in dets {
            match &d.rejection {
                None => c.used += 1,
                Some(Rejection::ReadError(_)) => c.read_error += 1,
                Some(Rejection::NoRing) => c.no_ring += 1,
                Some(Rejection::NoP4) => c.no_p4 += 1,
                Some(Rejection::PoorFit { .. }) => c.poor_fit += 1,
            }
        }
        c
    }

    pub fn total(&self) -> usize {
        self.used + self.read_error + self.no_ring + self.no_p4 + self.poor_fit
    }
}

/// What went wrong and what to try.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Diagnosis {
    pub counts: OutcomeCounts,
    /// The dominant failure, when at least half of the frames are rejected.
    pub stage: Option<FailedStage>,
    /// The numbers seen, one sentence each.
    pub findings: Vec<String>,
    /// Options that would help, each with its `--params` JSON fragment.
    pub suggestions: Vec<String>,
}

/// Numbers of one re-examined frame.
struct Seen {
    spots: Vec<Spot>,
    noise_dn: f64,
    contrast_dn: f64,
    clip_dn: u32,
    max_dn: u32,
    p1: Option<RingFit>,
    /// A ring of the relaxed search among the spots not in P1.
    relaxed: Option<RingFit>,
    others: usize,
}

fn relaxed(p: &RingParams) -> RingParams {
    RingParams {
        r_min_px: 3.0,
        r_max_px: 2000.0,
        inlier_tol_px: 2.0 * p.inlier_tol_px,
        flux_gate_ln: 3.0 * p.flux_gate_ln,
        flux_spread_ln: 3.0 * p.flux_spread_ln,
        led_step_deg: 0.0,
        max_rings: 1,
        ..p.clone()
    }
}

fn examine(frame: &Frame, p: &DetectParams) -> Seen {
    let (spots, stats) = find_spots(frame, &p.spots);
    let rings = find_rings(&spots, &p.rings);
    let rest: Vec<Spot> = spots
        .iter()
        .enumerate()
        .filter(|(i, _)| !rings.p1.as_ref().is_some_and(|r| r.spots.contains(i)))
        .map(|(_, s)| s.clone())
        .collect();
    let relaxed = find_rings(&rest, &relaxed(&p.rings)).p1;
    Seen {
        noise_dn: stats.noise_dn,
        contrast_dn: stats.contrast_dn,
        clip_dn: stats.clip_dn,
        max_dn: stats.max_dn,
        p1: rings.p1,
        others: rings.others.len(),
        relaxed,
        spots,
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Diagnose `dets` (the analysis of `source` with `params`, whose spot
/// parameters should carry the recording's sample layout).
pub fn diagnose(
    source: &mut dyn FrameSource,
    dets: &[FrameDetection],
    params: &DetectParams,
) -> Diagnosis {
    let counts = OutcomeCounts::of(dets);
    let rejected = counts.total() - counts.used;
    let mut d = Diagnosis {
        counts: counts.clone(),
        stage: None,
        findings: Vec::new(),
        suggestions: Vec::new(),
    };
    if counts.total() == 0 || 2 * rejected < counts.total() {
        return d;
    }
    let worst = [
        (counts.read_error, 0),
        (counts.no_ring, 1),
        (counts.no_p4, 2),
        (counts.poor_fit, 3),
    ]
    .into_iter()
    .max_by_key(|c| c.0)
    .map_or(0, |c| c.1);
    let of_kind = |r: &Rejection| match r {
        Rejection::ReadError(_) => 0,
        Rejection::NoRing => 1,
        Rejection::NoP4 => 2,
        Rejection::PoorFit { .. } => 3,
    };
    let sample: Vec<&FrameDetection> = dets
        .iter()
        .filter(|x| x.rejection.as_ref().is_some_and(|r| of_kind(r) == worst))
        .take(DIAGNOSE_SAMPLE_FRAMES)
        .collect();
    if worst == 0 {
        d.stage = Some(FailedStage::Read);
        if let Some(Rejection::ReadError(m)) = sample.first().and_then(|x| x.rejection.as_ref()) {
            d.findings.push(format!(
                "{} frames unreadable; first: {m}",
                counts.read_error
            ));
        }
        return d;
    }
    if worst == 3 {
        d.stage = Some(FailedStage::PoorFit);
        let s: Vec<f64> = sample
            .iter()
            .filter_map(|x| match x.rejection {
                Some(Rejection::PoorFit { sigma_dx_px }) => Some(sigma_dx_px),
                _ => None,
            })
            .collect();
        let m = median(s);
        d.findings.push(format!(
            "both rings found but σ_Δx ≈ {m:.3} px > max_sigma_dx_px = {} px",
            params.max_sigma_dx_px
        ));
        if m.is_finite() {
            d.suggestions.push(format!(
                "accept noisier fits: {{\"max_sigma_dx_px\": {:.2}}} (frames keep their σ and confidence)",
                (1.5 * m).max(params.max_sigma_dx_px)
            ));
        } else {
            d.suggestions.push(
                "σ_Δx is unknown with only 3 spots per ring: fewer LEDs are seen than the circle fit needs"
                    .into(),
            );
        }
        return d;
    }
    let mut seen = Vec::new();
    let mut frame = Frame::empty();
    for x in &sample {
        if source.read_frame_into(x.index, &mut frame).is_ok() {
            seen.push(examine(&frame, params));
        }
    }
    let Some(first) = seen.first() else {
        d.stage = Some(FailedStage::Read);
        d.findings
            .push("the rejected frames cannot be re-read for a diagnosis".into());
        return d;
    };
    let med = |f: &dyn Fn(&Seen) -> f64| median(seen.iter().map(f).collect());
    let levels = format!(
        "detection threshold {:.1} DN above the local background (noise σ {:.2} DN × k_sigma {}, \
         or min_contrast {} × clip level {} DN), brightest pixel {} DN",
        first.contrast_dn,
        first.noise_dn,
        params.spots.k_sigma,
        params.spots.min_contrast,
        first.clip_dn,
        first.max_dn
    );
    let thresholds_hint = format!(
        "a lower threshold: {{\"spots\": {{\"k_sigma\": {:.1}, \"min_contrast\": {:.3}}}}}; if the \
         recording holds fewer significant bits than its container, state `significant_bits` in \
         its sidecar",
        (params.spots.k_sigma / 2.0).max(3.0),
        params.spots.min_contrast / 4.0
    );
    let n_spots = med(&|s| s.spots.len() as f64);
    let rp = &params.rings;
    let window_hint = |r: &RingFit| {
        let (lo, hi) = (
            (0.7 * r.radius_px).floor().min(rp.r_min_px),
            (1.3 * r.radius_px).ceil().max(rp.r_max_px),
        );
        format!(
            "widen the radius window: {{\"rings\": {{\"r_min_px\": {lo}, \"r_max_px\": {hi}}}}}"
        )
    };
    let outside = |r: &RingFit| r.radius_px < rp.r_min_px || r.radius_px > rp.r_max_px;
    let relaxed_found = |d: &mut Diagnosis, r: &RingFit, what: &str| {
        d.findings.push(format!(
            "a relaxed search finds {what}: {} spots on a circle of radius {:.1} px (median peak {:.1} DN, \
             RMS residual {:.2} px)",
            r.spots.len(),
            r.radius_px,
            r.median_peak,
            r.rms_residual_px
        ));
    };
    if worst == 1 {
        if n_spots < rp.min_spots as f64 {
            d.stage = Some(FailedStage::NoP1Spots);
            d.findings.push(format!(
                "no P1: a median of {n_spots:.0} spots per frame, fewer than the {} a ring needs; {levels}",
                rp.min_spots
            ));
            d.suggestions.push(thresholds_hint);
            return d;
        }
        d.findings.push(format!(
            "a median of {n_spots:.0} spots per frame, but no ring of ≥ {} spots with radius {}…{} px \
             within {} px; {levels}",
            rp.min_spots, rp.r_min_px, rp.r_max_px, rp.inlier_tol_px
        ));
        match seen.iter().find_map(|s| s.relaxed.clone()) {
            Some(r) if outside(&r) => {
                d.stage = Some(FailedStage::RadiusOutsideWindow);
                relaxed_found(&mut d, &r, "a ring outside the radius window");
                d.suggestions.push(window_hint(&r));
            }
            Some(r) => {
                d.stage = Some(FailedStage::NoP1Ring);
                relaxed_found(&mut d, &r, "a ring with looser tolerances");
                d.suggestions.push(format!(
                    "looser ring tolerances: {{\"rings\": {{\"inlier_tol_px\": {:.1}, \"flux_gate_ln\": {:.1}, \
                     \"angle_tol_deg\": {:.0}}}}}",
                    (2.0 * rp.inlier_tol_px).max(3.0 * r.rms_residual_px),
                    2.0 * rp.flux_gate_ln,
                    2.0 * rp.angle_tol_deg
                ));
            }
            None => {
                d.stage = Some(FailedStage::NoP1Ring);
                d.findings
                    .push("even a relaxed search finds no circle through ≥ 4 spots".into());
                d.suggestions.push(thresholds_hint);
            }
        }
        return d;
    }
    // worst == 2: P1, no P4.
    d.stage = Some(FailedStage::P1ButNoP4);
    if let Some(p1) = seen.iter().find_map(|s| s.p1.clone()) {
        let dimmest = p1
            .spots
            .iter()
            .filter_map(|&i| first.spots.get(i).map(|s| s.peak))
            .fold(f64::INFINITY, f64::min);
        d.findings.push(format!(
            "P1 pattern found ({} spots, radius {:.1} px, median peak {:.0} DN, dimmest {:.0} DN) but no \
             ring qualifies as P4; {:.0} spots besides P1, {:.0} other rings opening the same way as P1; \
             {levels}",
            p1.spots.len(),
            p1.radius_px,
            p1.median_peak,
            dimmest,
            n_spots - p1.spots.len() as f64,
            med(&|s| s.others as f64)
        ));
    }
    let others = med(&|s| s.others as f64);
    match seen.iter().find_map(|s| s.relaxed.clone()) {
        Some(r) if outside(&r) => {
            d.stage = Some(FailedStage::RadiusOutsideWindow);
            relaxed_found(&mut d, &r, "a second ring outside the radius window");
            d.suggestions.push(window_hint(&r));
        }
        _ if others >= 1.0 && rp.p4_inverted => {
            d.suggestions.push(
                "if P4 is not inverted in this setup, label the next brightest ring: \
                 {\"rings\": {\"p4_inverted\": false}}"
                    .into(),
            );
        }
        Some(r) => {
            relaxed_found(&mut d, &r, "a second ring with looser tolerances");
            d.suggestions.push(format!(
                "looser ring tolerances: {{\"rings\": {{\"inlier_tol_px\": {:.1}, \"flux_gate_ln\": {:.1}}}}}",
                (2.0 * rp.inlier_tol_px).max(3.0 * r.rms_residual_px),
                2.0 * rp.flux_gate_ln
            ));
        }
        None => d.suggestions.push(thresholds_hint),
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::imaging::source::MemorySource;
    use crate::imaging::testrender::{RenderSpec, render};
    use crate::imaging::{AnalyzeOptions, analyze_source};

    fn recording() -> MemorySource {
        let frames = (0..6)
            .map(|k| {
                let mut s = RenderSpec::nominal();
                s.width_px = 420;
                s.height_px = 420;
                s.strays.clear();
                s.seed = 3 + k as u64;
                s.place(205.3 + k as f64, 210.8, 11.7, 2.1);
                render(&s, k).0
            })
            .collect();
        MemorySource::new(frames, Some(640.0)).unwrap()
    }

    fn run(params: DetectParams) -> Diagnosis {
        let mut src = recording();
        let opts = AnalyzeOptions {
            params: params.clone(),
            ..AnalyzeOptions::default()
        };
        let dets = analyze_source(&mut src, &opts, &mut |_, _| {}, None);
        diagnose(&mut src, &dets, &params)
    }

    #[test]
    fn a_good_recording_has_no_diagnosis() {
        let d = run(DetectParams::default());
        assert_eq!((d.stage, d.counts.used), (None, 6), "{d:?}");
    }

    #[test]
    fn ring_radius_outside_the_window_is_named_with_the_radius_and_the_fix() {
        let mut p = DetectParams::default();
        p.rings.r_max_px = 40.0; // the P1 ring has 75 px, P4 60 px
        let d = run(p);
        assert_eq!(d.stage, Some(FailedStage::RadiusOutsideWindow), "{d:?}");
        let text = d.findings.join(" ");
        assert!(text.contains("outside the radius window"), "{text}");
        // The suggested window holds the P1 ring (75 px).
        let s = &d.suggestions[0];
        let hi: f64 = s
            .split("\"r_max_px\": ")
            .nth(1)
            .and_then(|t| t.split('}').next())
            .and_then(|t| t.trim().parse().ok())
            .unwrap_or_else(|| panic!("{s}"));
        assert!(hi > 80.0, "{s}");
    }

    #[test]
    fn too_high_a_threshold_is_no_p1_with_the_levels_seen() {
        let mut p = DetectParams::default();
        p.spots.k_sigma = 400.0;
        let d = run(p);
        assert_eq!(d.stage, Some(FailedStage::NoP1Spots), "{d:?}");
        let text = d.findings.join(" ");
        assert!(
            text.contains("detection threshold") && text.contains("noise σ"),
            "{text}"
        );
        assert!(d.suggestions[0].contains("k_sigma"), "{:?}", d.suggestions);
    }

    #[test]
    fn dim_p4_under_the_threshold_is_p1_but_no_p4() {
        let mut p = DetectParams::default();
        p.spots.min_contrast = 0.5; // 127 DN: P1 (200 DN) stays, P4 (90) goes
        let d = run(p);
        assert_eq!(d.stage, Some(FailedStage::P1ButNoP4), "{d:?}");
        let text = d.findings.join(" ");
        assert!(
            text.contains("P1 pattern found (7 spots, radius 75."),
            "{text}"
        );
        assert!(
            d.suggestions[0].contains("min_contrast"),
            "{:?}",
            d.suggestions
        );
    }
}
