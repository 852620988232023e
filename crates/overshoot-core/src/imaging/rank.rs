//! Exact order statistics of 16-bit samples by counting (two radix-256
//! passes): the k-th smallest value, the same value `select_nth_unstable`
//! gives, in O(n + 512) (one pass when every value is below 256). The tile
//! backgrounds and window borders of [`super::spots`] take their medians
//! here (issue 5, throughput: the comparison-based select was ≈ 15 % of the
//! detection time).

/// Interleaved counters per bin: runs of equal values (a flat background)
/// then do not wait on each other's increments.
const LANES: usize = 4;

/// Reused counters of [`kth_smallest_u16`] (all zero between calls).
pub struct RankScratch {
    counts: [[u32; LANES]; 256],
}

impl Default for RankScratch {
    fn default() -> Self {
        RankScratch {
            counts: [[0; LANES]; 256],
        }
    }
}

/// The `k`-th smallest of `values` (0-based), `None` if `k ≥ values.len()`.
pub fn kth_smallest_u16(values: &[u16], k: usize, s: &mut RankScratch) -> Option<u16> {
    if k >= values.len() {
        return None;
    }
    // One pass when every value is below 256 (e.g. 8-bit pixels).
    if values.iter().copied().max().unwrap_or(0) < 256 {
        return Some(s.select_byte(values.iter().copied(), k).0);
    }
    // Pass 1: the high byte of the k-th value and the rank left within it;
    // pass 2: the low byte among the values of that high byte.
    let (hi, k) = s.select_byte(values.iter().map(|&v| v >> 8), k);
    let in_hi = values.iter().filter(|&&v| v >> 8 == hi);
    let (lo, _) = s.select_byte(in_hi.map(|&v| v & 0xFF), k);
    Some((hi << 8) | lo)
}

impl RankScratch {
    /// Count `bytes` (each < 256) and return the byte holding rank `k` and
    /// the rank within it; the counters are zeroed on the way out.
    fn select_byte(&mut self, bytes: impl Iterator<Item = u16>, mut k: usize) -> (u16, usize) {
        for (i, b) in bytes.enumerate() {
            self.counts[b as usize & 0xFF][i % LANES] += 1;
        }
        // k is below the number of bytes counted, so the loop finds the
        // bucket; the last bucket is the safe answer otherwise.
        let mut found = (255, 0);
        for (b, c) in self.counts.iter().enumerate() {
            let c = c.iter().sum::<u32>() as usize;
            if k < c {
                found = (b as u16, k);
                break;
            }
            k -= c;
        }
        self.counts = [[0; LANES]; 256];
        found
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::imaging::rng::Rng;

    #[test]
    fn matches_select_nth_on_random_and_edge_cases() {
        let mut rng = Rng::new(7);
        let mut s = RankScratch::default();
        for (n, max) in [
            (1, 1),
            (2, 255),
            (257, 255),
            (256, 4095),
            (1000, 65535),
            (9, 0),
        ] {
            let v: Vec<u16> = (0..n)
                .map(|_| (rng.next_u64() % (max as u64 + 1)) as u16)
                .collect();
            for k in [0, n / 2, n - 1] {
                let mut c = v.clone();
                let want = *c.select_nth_unstable(k).1;
                assert_eq!(kth_smallest_u16(&v, k, &mut s), Some(want), "n {n} k {k}");
            }
            assert_eq!(kth_smallest_u16(&v, n, &mut s), None);
        }
    }
}
