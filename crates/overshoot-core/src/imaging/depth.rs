//! The significant bit depth of a whole recording: stated by the recording
//! (an MRAW header, a folder sidecar's `significant_bits`, 8-bit frames) or
//! inferred once from a sample of its frames, so that every frame of the
//! analysis gets the same clip level and thresholds ([`super::levels`] has
//! the rule: the largest value and the common trailing zero bits of the
//! sampled frames).
//!
//! The report says which it was, so that the user sees "16-bit container,
//! 12 significant bits inferred from the largest value 4095 in 8 frames"
//! and can state the depth when the inference is wrong (a 12-bit recording
//! that never exceeds 1023 reads as 10-bit).

use super::frame::{Frame, Pixels};
use super::levels::{SampleLayout, depth_is_stated};
use super::source::FrameSource;
use serde::{Deserialize, Serialize};

/// Frames read for the inference (evenly spaced over the recording).
pub const DEPTH_SAMPLE_FRAMES: usize = 8;

/// Where the significant bit depth came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DepthOrigin {
    /// The recording states it (header, sidecar, 8-bit or sub-16-bit frames).
    Stated,
    /// Inferred from the values of sampled frames.
    Inferred,
}

/// The recording's sample layout and how it was found.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DepthReport {
    /// Bits of the words the samples are stored in (8 or 16).
    pub container_bits: u8,
    pub layout: SampleLayout,
    pub origin: DepthOrigin,
    /// Largest value seen in the sampled frames [DN] (inferred only).
    pub max_dn: Option<u32>,
    /// Frames read for the inference.
    pub frames_sampled: usize,
}

impl DepthReport {
    /// One line for the user.
    pub fn describe(&self) -> String {
        let l = &self.layout;
        let shift = if l.shift_bits > 0 {
            format!(", shifted up by {} bits (MSB-aligned)", l.shift_bits)
        } else {
            String::new()
        };
        match self.origin {
            DepthOrigin::Stated => format!(
                "{}-bit samples{shift} (stated by the recording), clip level {} DN",
                l.significant_bits,
                l.clip_dn()
            ),
            DepthOrigin::Inferred => format!(
                "{}-bit container, {} significant bits{shift} inferred from the largest value {} DN \
                 in {} sampled frames (clip level {} DN); if wrong, state `significant_bits` in \
                 the folder's overshoot-video.json",
                self.container_bits,
                l.significant_bits,
                self.max_dn.unwrap_or(0),
                self.frames_sampled,
                l.clip_dn()
            ),
        }
    }
}

/// Largest value and bitwise OR of every value of a frame.
fn max_and_or(frame: &Frame) -> (u32, u32) {
    match &frame.pixels {
        Pixels::U8(d) => d
            .iter()
            .fold((0, 0), |(m, o), &v| (m.max(v as u32), o | v as u32)),
        Pixels::U16(d) => d
            .iter()
            .fold((0, 0), |(m, o), &v| (m.max(v as u32), o | v as u32)),
    }
}

/// The layout of `source`'s samples: stated, or inferred from up to
/// [`DEPTH_SAMPLE_FRAMES`] evenly spaced frames (unreadable ones skipped).
pub fn recording_depth(source: &mut dyn FrameSource) -> DepthReport {
    let meta_bits = source.metadata().bit_depth;
    let n = source.frame_count();
    let stated = |bits: u8, container_bits: u8| DepthReport {
        container_bits,
        layout: SampleLayout::stated(bits),
        origin: DepthOrigin::Stated,
        max_dn: None,
        frames_sampled: 0,
    };
    if source.depth_stated() || meta_bits < 16 {
        return stated(meta_bits, if meta_bits <= 8 { 8 } else { 16 });
    }
    let k = DEPTH_SAMPLE_FRAMES.min(n);
    let (mut max_dn, mut or_bits, mut sampled, mut sixteen) = (0u32, 0u32, 0usize, false);
    let mut frame = Frame::empty();
    for j in 0..k {
        let i = if k > 1 { j * (n - 1) / (k - 1) } else { 0 };
        if source.read_frame_into(i, &mut frame).is_err() {
            continue;
        }
        if depth_is_stated(frame.bit_depth, matches!(frame.pixels, Pixels::U16(_))) {
            return stated(frame.bit_depth, 16);
        }
        let (m, o) = max_and_or(&frame);
        max_dn = max_dn.max(m);
        or_bits |= o;
        sampled += 1;
        sixteen = true;
    }
    if !sixteen {
        // Nothing readable: keep the container's full scale.
        return stated(meta_bits, 16);
    }
    DepthReport {
        container_bits: 16,
        layout: SampleLayout::infer(max_dn, or_bits, 16),
        origin: DepthOrigin::Inferred,
        max_dn: Some(max_dn),
        frames_sampled: sampled,
    }
}
