//! One monochrome video frame, 8- or 16-bit per pixel (a 12-bit recording is
//! held in 16-bit words with `bit_depth = 12`). Row-major, row 0 at the top;
//! x grows to the right, y downwards, pixel centres at integer coordinates.

use super::error::{ImagingError, Result};

/// Pixel storage of a frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Pixels {
    U8(Vec<u8>),
    U16(Vec<u16>),
}

/// A decoded frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Index of the frame in its recording (0-based).
    pub index: usize,
    pub width_px: u32,
    pub height_px: u32,
    /// Significant bits per pixel (8, 10, 12, 14 or 16).
    pub bit_depth: u8,
    pub pixels: Pixels,
}

impl Frame {
    /// A frame from 8-bit pixels; fails if the buffer length is not width·height.
    pub fn from_u8(index: usize, width_px: u32, height_px: u32, data: Vec<u8>) -> Result<Self> {
        check_len(width_px, height_px, data.len())?;
        Ok(Frame {
            index,
            width_px,
            height_px,
            bit_depth: 8,
            pixels: Pixels::U8(data),
        })
    }

    /// A frame from 16-bit words carrying `bit_depth` significant bits.
    pub fn from_u16(
        index: usize,
        width_px: u32,
        height_px: u32,
        bit_depth: u8,
        data: Vec<u16>,
    ) -> Result<Self> {
        check_len(width_px, height_px, data.len())?;
        if !(9..=16).contains(&bit_depth) {
            return Err(ImagingError::InvalidParameter {
                field: "bit_depth",
                message: format!("{bit_depth} is not in 9..=16 for 16-bit storage"),
            });
        }
        Ok(Frame {
            index,
            width_px,
            height_px,
            bit_depth,
            pixels: Pixels::U16(data),
        })
    }

    /// A 0×0 placeholder, to be filled by
    /// [`super::FrameSource::read_frame_into`] (its buffer then grows once and
    /// is reused).
    pub fn empty() -> Self {
        Frame {
            index: 0,
            width_px: 0,
            height_px: 0,
            bit_depth: 8,
            pixels: Pixels::U8(Vec::new()),
        }
    }

    /// Become a copy of `other`, reusing this frame's pixel buffer when the
    /// storage type matches (the derived `clone_from` would reallocate).
    pub fn copy_from(&mut self, other: &Frame) {
        self.index = other.index;
        self.width_px = other.width_px;
        self.height_px = other.height_px;
        self.bit_depth = other.bit_depth;
        match (&mut self.pixels, &other.pixels) {
            (Pixels::U8(d), Pixels::U8(s)) => {
                d.clear();
                d.extend_from_slice(s);
            }
            (Pixels::U16(d), Pixels::U16(s)) => {
                d.clear();
                d.extend_from_slice(s);
            }
            (d, s) => *d = s.clone(),
        }
    }

    /// Take the pixel buffer out as 8-bit storage (an empty vector if it
    /// was 16-bit), to refill it and put it back as `Pixels::U8`; the frame
    /// is left with no pixels meanwhile.
    pub fn take_u8_buffer(&mut self) -> Vec<u8> {
        match std::mem::replace(&mut self.pixels, Pixels::U8(Vec::new())) {
            Pixels::U8(v) => v,
            Pixels::U16(_) => Vec::new(),
        }
    }

    /// As [`Frame::take_u8_buffer`], for 16-bit storage.
    pub fn take_u16_buffer(&mut self) -> Vec<u16> {
        match std::mem::replace(&mut self.pixels, Pixels::U8(Vec::new())) {
            Pixels::U16(v) => v,
            Pixels::U8(_) => Vec::new(),
        }
    }

    /// Largest representable value (saturation level), 2^bit_depth − 1.
    pub fn max_value(&self) -> u32 {
        (1u32 << self.bit_depth) - 1
    }

    /// Pixel value at (x, y); panics only on out-of-range coordinates
    /// (callers index inside the frame).
    pub fn get(&self, x: usize, y: usize) -> u32 {
        let i = y * self.width_px as usize + x;
        match &self.pixels {
            Pixels::U8(d) => d[i] as u32,
            Pixels::U16(d) => d[i] as u32,
        }
    }

    /// Bytes held by the pixel buffer.
    pub fn byte_len(&self) -> usize {
        match &self.pixels {
            Pixels::U8(d) => d.len(),
            Pixels::U16(d) => d.len() * 2,
        }
    }
}

fn check_len(width_px: u32, height_px: u32, len: usize) -> Result<()> {
    let want = width_px as usize * height_px as usize;
    if want == 0 || len != want {
        return Err(ImagingError::InvalidParameter {
            field: "pixels",
            message: format!("{len} values for a {width_px}×{height_px} frame (need {want})"),
        });
    }
    Ok(())
}
