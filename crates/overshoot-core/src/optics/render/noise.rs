//! Sensor noise: a small deterministic generator (SplitMix64) and fast
//! approximately normal deviates.
//!
//! A deviate is the Irwin–Hall sum of four 16-bit uniforms of one 64-bit draw,
//! centred and scaled to unit variance: `z = (Σ uᵢ − 2)·√3`. It is exactly
//! zero-mean and unit-variance, with tails cut at ±2√3 ≈ ±3.46σ — adequate for
//! shot and read noise of an 8–16 bit camera, and ≈ 10× cheaper than Box–Muller.

/// SplitMix64 (Steele, Lea, Flood 2014): a 64-bit generator with good mixing.
#[derive(Clone, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Approximately standard-normal deviate (see the module doc).
    #[inline]
    pub fn normal(&mut self) -> f32 {
        let r = self.next_u64();
        let sum = (r & 0xFFFF) + ((r >> 16) & 0xFFFF) + ((r >> 32) & 0xFFFF) + (r >> 48);
        // Each uniform is (k + 0.5)/65536, k in 0..65536.
        let s = (sum as f32 + 2.0) * (1.0 / 65536.0);
        (s - 2.0) * 1.732_050_8
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_deviates_have_zero_mean_and_unit_variance() {
        let mut g = SplitMix64::new(7);
        let n = 200_000;
        let (mut s1, mut s2) = (0.0f64, 0.0f64);
        for _ in 0..n {
            let z = g.normal() as f64;
            s1 += z;
            s2 += z * z;
        }
        let mean = s1 / n as f64;
        let var = s2 / n as f64 - mean * mean;
        assert!(mean.abs() < 0.01, "{mean}");
        assert!((var - 1.0).abs() < 0.01, "{var}");
    }

    #[test]
    fn same_seed_same_sequence() {
        let (mut a, mut b) = (SplitMix64::new(3), SplitMix64::new(3));
        assert!((0..100).all(|_| a.next_u64() == b.next_u64()));
    }
}
