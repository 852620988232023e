//! Signal levels of a frame read from its data, not from its container:
//! the quantisation step, the clip (saturation) level and the signal range
//! that the detection thresholds are fractions of.
//!
//! A 16-bit container says little about the data: cameras and converters
//! write 10-, 12- or 14-bit samples into 16-bit PNG/TIFF words either in the
//! low bits (values 0…2^b − 1, "LSB-aligned") or shifted up by 16 − b
//! (values multiples of 2^(16−b), "MSB-aligned"). Taking 65535 as full scale
//! for LSB-aligned 12-bit data puts every contrast threshold 16× too high
//! (issue 17: P4 at ≈ 200 DN under a 1310 DN threshold, every frame `no_p4`)
//! and never sees P1's clipped plateau at 4095.
//!
//! Model: the data have `b` significant bits stored with a left shift `s`,
//! so every value is a multiple of 2^s and the clip level is
//! F = (2^b − 1)·2^s. When the depth is stated (sidecar `significant_bits`,
//! an MRAW header's effective bit depth, a frame whose `bit_depth` is below
//! its 16-bit storage, any 8-bit frame), F follows from it. Otherwise
//! (16-bit storage with `bit_depth` 16 and nothing stated) it is inferred:
//!
//! - s = the number of trailing zero bits common to the sampled values
//!   (the bitwise OR of the values, the frame's largest value included, so
//!   that a flat background of even values cannot fake a shift);
//! - b = the smallest standard depth of [`STANDARD_DEPTHS`] with
//!   M ≤ (2^b − 1)·2^s, M the largest value seen.
//!
//! For a whole recording the same rule runs over a sample of frames
//! ([`super::depth`]), so that every frame gets the same levels; a single
//! frame (the GUI's frame view) infers from itself. A frame whose brightest
//! pixel stays below 2^10 in a 12-bit recording is then read as 10-bit: its
//! thresholds are 4× lower, and no pixel reaches the clip level, so nothing
//! is taken as saturated by mistake.

use serde::{Deserialize, Serialize};

/// Bit depths a camera delivers; an inferred depth is rounded up to one.
pub const STANDARD_DEPTHS: [u8; 5] = [8, 10, 12, 14, 16];

/// How the data of a frame fill their words.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct SampleLayout {
    /// Significant bits per sample.
    pub significant_bits: u8,
    /// Left shift of the samples in their words (0 = LSB-aligned).
    pub shift_bits: u8,
}

impl SampleLayout {
    /// Largest value the data can hold: the clip level [DN].
    pub fn clip_dn(&self) -> u32 {
        ((1u32 << self.significant_bits) - 1) << self.shift_bits
    }

    /// Smallest step between two values [DN].
    pub fn step_dn(&self) -> u32 {
        1u32 << self.shift_bits
    }

    /// The layout of data whose values OR to `or_bits` and whose largest
    /// value is `max_dn`, stored in `container_bits`-bit words.
    pub fn infer(max_dn: u32, or_bits: u32, container_bits: u8) -> SampleLayout {
        let container_bits = container_bits.clamp(8, 16);
        let or_bits = or_bits | max_dn;
        let shift = if or_bits == 0 {
            0
        } else {
            or_bits.trailing_zeros().min(container_bits as u32 - 8)
        } as u8;
        let significant_bits = STANDARD_DEPTHS
            .iter()
            .copied()
            .filter(|&b| b + shift <= container_bits)
            .find(|&b| max_dn <= ((1u32 << b) - 1) << shift)
            .unwrap_or(container_bits - shift);
        SampleLayout {
            significant_bits,
            shift_bits: shift,
        }
    }

    /// `bits` significant bits, LSB-aligned.
    pub fn stated(bits: u8) -> SampleLayout {
        SampleLayout {
            significant_bits: bits.clamp(1, 16),
            shift_bits: 0,
        }
    }
}

/// Whether a frame's own `bit_depth` states its significant bits (8-bit
/// storage, or 16-bit storage with a `bit_depth` below 16), as opposed to
/// naming only its 16-bit container.
pub fn depth_is_stated(bit_depth: u8, sixteen_bit_storage: bool) -> bool {
    !sixteen_bit_storage || bit_depth < 16
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn twelve_bit_data_in_sixteen_bit_words_are_read_as_twelve_bit() {
        // LSB-aligned: P1 clipped at 4095.
        let l = SampleLayout::infer(4095, 0b1011, 16);
        assert_eq!(
            (l.significant_bits, l.shift_bits, l.clip_dn()),
            (12, 0, 4095)
        );
        // Brightest pixel 3000: still 12-bit (above 1023).
        assert_eq!(SampleLayout::infer(3000, 7, 16).clip_dn(), 4095);
        // MSB-aligned: every value a multiple of 16, clip at 65520.
        let l = SampleLayout::infer(4095 << 4, 0x30 | 0x10, 16);
        assert_eq!(
            (l.significant_bits, l.shift_bits, l.clip_dn()),
            (12, 4, 65520)
        );
        assert_eq!(l.step_dn(), 16);
        // Genuine 16-bit data.
        assert_eq!(SampleLayout::infer(65535, 1, 16).clip_dn(), 65535);
        assert_eq!(SampleLayout::infer(30001, 1, 16).clip_dn(), 65535);
        // 8-bit data in 16-bit words.
        assert_eq!(SampleLayout::infer(255, 1, 16).clip_dn(), 255);
        assert_eq!(SampleLayout::infer(200, 3, 16).clip_dn(), 255);
    }

    #[test]
    fn an_even_background_cannot_fake_a_shift() {
        // Sampled rows all even, but the brightest value is odd.
        assert_eq!(SampleLayout::infer(4095, 12 | 8, 16).shift_bits, 0);
        // Nothing but zeros: no shift, 8-bit.
        let l = SampleLayout::infer(0, 0, 16);
        assert_eq!((l.significant_bits, l.shift_bits), (8, 0));
    }
}
