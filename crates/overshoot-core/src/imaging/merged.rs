//! Ring members merged with a foreign spot, found by their flux and size
//! against the rest of their ring and left out of its circle fit.
//!
//! The spots of one ring are images of the same LEDs through the same
//! surfaces, so they share a size and (up to the LEDs' spread) a flux. A
//! foreign spot — P2 or P3, a stray — close enough to merge with a member
//! at the centroid level adds its light to it: the member's flux and RMS
//! radius grow, and its centroid moves towards the foreign spot. The
//! circle fit does not see that shift in its residuals when the member is
//! an end spot (±90° from the arc's middle): it takes it up into the
//! centre. Measured on the condition matrix (`bench video-accuracy
//! --matrix`; BENCHMARKS.md, "Video robustness"): P4 end spots 1.5–7 px
//! from a P2 spot of ≈ 40 % of P4's peak carried +20…+30 % flux and
//! +15…+45 % RMS radius and sat 0.2–0.7 px off, which biased Δx by
//! ≈ −1 µm; without them the circle fit was unbiased.
//!
//! The same test catches foreign members: a spot of another image that
//! happens to lie on the ring's circle and angle grid (P2's arc crosses
//! P4's circle when Δx is small; with P1 at 6× full scale P2's spots are
//! as bright as P4's and pass the flux gate) has its own size (measured:
//! RMS radius 1.65 px among P4 spots of 2.15 px).
//!
//! Test per member i, with m the ring's median and s = 1.4826·MAD its
//! robust spread — flux one-sided (merging adds light; a dimmer member may
//! be a dimmer LED), size both ways:
//!
//! ```text
//! ln Fᵢ − m(ln F) > max(k·s(ln F), merged_flux_excess_ln)      or
//! |rᵢ − m(r)|     > max(k·s(r),    merged_rms_excess_frac·m(r))
//! ```
//!
//! (F flux, r RMS radius, k = `merged_k`): the robust spread follows how
//! much a recording's LEDs differ, the floors keep a ring of near-identical
//! spots from losing members to noise. At most `n − min_spots` members are
//! left out, the most anomalous first, so a ring is never lost to the test.
//!
//! Weaker merges, below the floors, are not left out but re-centred
//! after the ring search by [`super::deblend`] (a fit of the ring's clean
//! members' template plus a Gaussian neighbour).
//!
//! Units: pixels, DN·px.

use super::rings::RingParams;
use super::spots::Spot;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    match n {
        0 => f64::NAN,
        _ if n % 2 == 1 => v[n / 2],
        _ => 0.5 * (v[n / 2 - 1] + v[n / 2]),
    }
}

/// Excess of each value over the median in units of its threshold
/// max(k·1.4826·MAD, `floor`) (> 1 = anomalous).
fn excess(values: &[f64], k: f64, floor: f64) -> Vec<f64> {
    let m = median(values.to_vec());
    let mad = median(values.iter().map(|v| (v - m).abs()).collect());
    let thr = (k * 1.4826 * mad).max(floor).max(1e-12);
    values.iter().map(|v| (v - m) / thr).collect()
}

/// The members of a ring (indices into `spots`) that look merged with a
/// foreign spot, most anomalous first; never more than
/// `members.len() − min_spots`. Empty when the test is off
/// (`merged_k` ≤ 0).
pub(super) fn merged_members(spots: &[Spot], members: &[usize], p: &RingParams) -> Vec<usize> {
    if p.merged_k <= 0.0 || members.len() <= p.min_spots {
        return Vec::new();
    }
    let ln_flux: Vec<f64> = members
        .iter()
        .map(|&i| spots[i].flux.max(1e-9).ln())
        .collect();
    let rms: Vec<f64> = members.iter().map(|&i| spots[i].rms_radius_px).collect();
    let rms_floor = p.merged_rms_excess_frac * median(rms.clone());
    let ef = excess(&ln_flux, p.merged_k, p.merged_flux_excess_ln);
    // Size both ways: a smaller member is another surface's image (P2's
    // spots lying on P4's circle), a larger one a merged spot.
    let er: Vec<f64> = excess(&rms, p.merged_k, rms_floor)
        .into_iter()
        .map(f64::abs)
        .collect();
    let mut flagged: Vec<(f64, usize)> = members
        .iter()
        .zip(ef.iter().zip(&er))
        .map(|(&i, (a, b))| (a.max(*b), i))
        .filter(|(score, _)| *score > 1.0)
        .collect();
    flagged.sort_by(|a, b| b.0.total_cmp(&a.0));
    flagged.truncate(members.len() - p.min_spots);
    flagged.into_iter().map(|(_, i)| i).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spot(flux: f64, rms_radius_px: f64) -> Spot {
        Spot {
            x_px: 0.0,
            y_px: 0.0,
            flux,
            peak: 1.0,
            area_px: 50,
            rms_radius_px,
            saturated: false,
        }
    }

    #[test]
    fn a_brighter_or_wider_member_is_flagged_and_a_uniform_ring_kept() {
        let p = RingParams::default();
        let mut s: Vec<Spot> = (0..7)
            .map(|k| spot(1000.0 * (1.0 + 0.01 * k as f64), 2.15 + 0.005 * k as f64))
            .collect();
        let all: Vec<usize> = (0..7).collect();
        assert!(merged_members(&s, &all, &p).is_empty());
        s[0] = spot(1250.0, 2.16); // a foreign spot on top of it: flux only
        s[6] = spot(1020.0, 2.9); // one beside it: wider
        s[3] = spot(800.0, 1.65); // another image on the circle: smaller
        assert_eq!(merged_members(&s, &all, &p), vec![6, 3, 0]);
        // Never below `min_spots`.
        let four = [0, 1, 2, 6];
        assert!(merged_members(&s, &four, &p).is_empty());
        let off = RingParams {
            merged_k: 0.0,
            ..p.clone()
        };
        assert!(merged_members(&s, &all, &off).is_empty());
    }

    #[test]
    fn the_threshold_follows_the_rings_own_spread() {
        // LEDs that differ by ±30 %: a member 25 % above the median is one
        // of them, not a merged spot.
        let p = RingParams::default();
        let f = [700.0, 1300.0, 850.0, 1250.0, 1000.0, 1150.0, 760.0];
        let s: Vec<Spot> = f.iter().map(|&v| spot(v, 2.15)).collect();
        let all: Vec<usize> = (0..7).collect();
        assert!(merged_members(&s, &all, &p).is_empty());
    }
}
