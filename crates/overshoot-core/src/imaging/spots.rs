//! Spot segmentation and sub-pixel centroids.
//!
//! Method (two resolutions, so that a 1280×1024 frame costs about one read of
//! its pixels):
//!
//! 1. Noise σ [DN] from horizontal pixel differences on every
//!    `noise_row_step`-th row: σ = 1.4826 · median|I(x+1,y) − I(x,y)| / √2
//!    (robust to spots and edges).
//! 2. Coarse pass: block maxima over `block_px`×`block_px` pixels; background
//!    per tile of `tile_blocks`×`tile_blocks` blocks = median of the block
//!    maxima; a block is a candidate when it exceeds its tile background by
//!    max(`k_sigma`·σ, `min_contrast`·full scale). Candidate blocks are joined
//!    (8-connected) and each group gives a window, widened by `margin_px`;
//!    overlapping windows are merged.
//! 3. Full resolution, per window: local background b = median of the window's
//!    border pixels; pixels above b + max(`k_sigma`·σ, contrast) are labelled
//!    (4-connected) into blobs; each blob's centroid uses the weights
//!    w = max(I − L, 0) with the level L = b + max(k_sigma·σ, contrast,
//!    `level_frac`·(peak − b)). Subtracting the level makes the weights fall
//!    continuously to zero at the blob edge, which removes most of the
//!    pixel-locking bias of a hard-threshold centroid; symmetric spots
//!    (Gaussian, top-hat, annular, saturated) stay unbiased. Parts of a blob
//!    that separate at level L become separate spots. The centre is then
//!    refined by iterating the centroid with the weights multiplied by a
//!    Gaussian window exp(−|x − c|²/2σ_w²) centred on the current estimate
//!    (σ_w = `window_scale` × the spot's RMS radius per axis): the fixed point
//!    stays at a symmetric spot's centre while a touching neighbour's wing is
//!    damped.
//! 4. Dim, compact spots (`background_weights`): when the detection contrast
//!    rather than `level_frac` set L (L − b > `wide_level_ratio` ·
//!    (L' − b) with L' = b + `level_frac`·(peak − b), and RMS radius ≤
//!    `wide_max_rms_px`), the refinement takes every pixel of the part's
//!    bounding box grown by ⌈σ_w⌉ that is above L' and belongs to no other
//!    blob or part, weighted by (I − L')·exp(−|x − c|²/2σ_w²). On the traced
//!    frames P4 peaks at ≈ 12 DN over the background, so L cuts it at ≈ 45 %
//!    of its peak and the plain centroid sees only its top; the wings cut the
//!    P4 spot error by about a third (issue 5: nominal RMS Δx 1.08 → 0.88 µm).
//!    Bright spots keep step 3 unchanged (there L = L').
//! 5. Saturated spots (`saturated_fit`): when at least
//!    `saturated_min_clipped_frac` of a part's pixels are at full scale, its
//!    centre comes from a censored fit ([`super::saturated`]): a
//!    pixel-integrated elliptical Gaussian plus a background gradient, fitted
//!    to the part's bounding box grown by `saturated_margin_px` (other spots'
//!    pixels excluded), the clipped pixels entering only as "model ≥ full
//!    scale". P1 of the traced frames (6× full scale, ≈ 1 px wide) is a
//!    plateau of 4–6 clipped pixels whose centroid locks to the pixel grid;
//!    the fit reads the centre from the rim. Measured (`overshoot-cli bench
//!    video-accuracy --renderer optics --frames 100`, nominal row, 2026-12-15):
//!    P1 x error per spot 0.071 → 0.013 px RMS, Δx 0.875 → 0.745 µm RMS;
//!    unit tests: a noise-free P1-like spot over a 6×6 grid of sub-pixel
//!    offsets 0.096 px (centroid) → 0.001 px (fit). A spot clipped only at
//!    its tip (below the share) keeps the centroid, which is already good
//!    there and less noisy than a fit (the test renderer's P4 at 1.1× full
//!    scale got worse with the fit). Cost: ≈ 0.08 ms of CPU per frame with 7
//!    saturated spots.
//!
//! Units: positions in pixels (`_px`, pixel centres at integers), intensities
//! in digital numbers (DN) above the local background.

use super::frame::{Frame, Pixels};
use super::levels::{SampleLayout, depth_is_stated};
use super::rank::{RankScratch, kth_smallest_u16};
use super::saturated::{CensoredFitParams, FitPixel, fit_censored_gaussian};
use serde::{Deserialize, Serialize};

/// Parameters of spot detection (defaults suit 1280×1024 frames with spots of
/// σ ≈ 1–4 px).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SpotParams {
    /// Coarse block size [px]. Default 4.
    pub block_px: usize,
    /// Background tile size in blocks. Default 16 (64 px).
    pub tile_blocks: usize,
    /// Detection threshold in noise σ. Default 6.
    pub k_sigma: f64,
    /// Minimal contrast as a fraction of the data's full scale (the clip
    /// level of their significant bits, stated or inferred:
    /// [`super::levels`]), never of a wider container's. Default 0.02.
    pub min_contrast: f64,
    /// Centroid level as a fraction of the spot's peak above background. Default 0.15.
    pub level_frac: f64,
    /// Window margin around a candidate group [px]. Default 6.
    pub margin_px: usize,
    /// Smallest blob kept [pixels above the detection level]. Default 3.
    pub min_area_px: usize,
    /// Largest blob kept [pixels]; bigger ones (diffuse glare) are dropped. Default 4000.
    pub max_area_px: usize,
    /// Row step of the noise estimate. Default 16.
    pub noise_row_step: usize,
    /// Gaussian window σ_w of the centroid refinement, in units of the spot's
    /// RMS radius per axis. Default 1.5.
    pub window_scale: f64,
    /// Iterations of the windowed refinement (0 = plain level centroid). Default 8.
    pub window_iterations: usize,
    /// Weights of the windowed refinement: `I − b` over every pixel within
    /// 3σ_w of the estimate that belongs to no other spot (true), or `I − L`
    /// over the spot's pixels above the centroid level (false). Default true.
    pub background_weights: bool,
    /// Largest RMS radius (above the level) of a spot given the wider
    /// neighbourhood [px]. Default 2.5.
    pub wide_max_rms_px: f64,
    /// The wider neighbourhood is used when the centroid level L stands more
    /// than this many times as far above the background as L' (the
    /// detection contrast, not `level_frac`, cut the spot). Default 2.
    pub wide_level_ratio: f64,
    /// Centre of a spot with clipped pixels from a censored Gaussian fit of
    /// its unclipped wings (step 5; [`super::saturated`]) instead of the
    /// centroid of its plateau. Default true.
    pub saturated_fit: bool,
    /// Pixels around a saturated part's bounding box given to the fit [px].
    /// Default 1 (2 and 3 measured no better on the traced frames).
    pub saturated_margin_px: usize,
    /// Smallest share of a part's pixels (above its centroid level) that
    /// must be clipped for the fit to replace the centroid. Default 0.2.
    pub saturated_min_clipped_frac: f64,
    /// The fit also takes a background gradient (a dim neighbour's wing,
    /// e.g. P2 3.3 px beside P1). Default true.
    pub saturated_fit_gradient: bool,
    /// How the samples of 16-bit frames whose `bit_depth` says 16 fill their
    /// words (significant bits, shift); `None` = inferred from each frame
    /// ([`super::levels`]). [`super::analyze_source`] sets it once per
    /// recording ([`super::depth`]) so that every frame gets the same
    /// levels. Frames that state their depth (8-bit, or `bit_depth` < 16)
    /// ignore it. Default `None`.
    pub sample_layout: Option<SampleLayout>,
}

impl Default for SpotParams {
    fn default() -> Self {
        SpotParams {
            block_px: 4,
            tile_blocks: 16,
            k_sigma: 6.0,
            min_contrast: 0.02,
            level_frac: 0.15,
            margin_px: 6,
            min_area_px: 3,
            max_area_px: 4000,
            noise_row_step: 16,
            window_scale: 1.5,
            window_iterations: 8,
            background_weights: true,
            wide_max_rms_px: 2.5,
            wide_level_ratio: 2.0,
            saturated_fit: true,
            saturated_margin_px: 1,
            saturated_min_clipped_frac: 0.2,
            saturated_fit_gradient: true,
            sample_layout: None,
        }
    }
}

/// A detected spot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Spot {
    pub x_px: f64,
    pub y_px: f64,
    /// Sum of (I − background) over the blob [DN·px].
    pub flux: f64,
    /// Peak above background [DN].
    pub peak: f64,
    /// Pixels in the blob.
    pub area_px: usize,
    /// RMS radius of the weighted blob [px].
    pub rms_radius_px: f64,
    /// True if any pixel is at full scale.
    pub saturated: bool,
}

/// Statistics of one frame's spot search.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SpotStats {
    /// Noise σ [DN].
    pub noise_dn: f64,
    /// Windows examined at full resolution.
    pub windows: usize,
    /// Clip level used [DN] (the data's full scale, [`super::levels`]).
    #[serde(default)]
    pub clip_dn: u32,
    /// Detection contrast above the local background [DN]:
    /// max(`k_sigma`·σ, `min_contrast`·clip level).
    #[serde(default)]
    pub contrast_dn: f64,
    /// Largest pixel value of the frame [DN].
    #[serde(default)]
    pub max_dn: u32,
}

/// Find spots in a frame.
pub fn find_spots(frame: &Frame, p: &SpotParams) -> (Vec<Spot>, SpotStats) {
    match &frame.pixels {
        Pixels::U8(d) => find_spots_in(d, frame, p),
        Pixels::U16(d) => find_spots_in(d, frame, p),
    }
}

/// Integer pixel types.
trait Px: Copy + Ord + Into<u32> + Sync {}
impl Px for u8 {}
impl Px for u16 {}

fn find_spots_in<T: Px>(data: &[T], frame: &Frame, p: &SpotParams) -> (Vec<Spot>, SpotStats) {
    let (w, h) = (frame.width_px as usize, frame.height_px as usize);
    let b = p.block_px.max(1);
    let (noise, or_bits) = noise_sigma(data, w, h, p.noise_row_step.max(1), frame.max_value());
    let (cw, ch) = (w.div_ceil(b), h.div_ceil(b));
    let coarse = block_max(data, w, h, b);
    let max_dn = coarse.iter().copied().max().unwrap_or(0) as u32;
    let layout = frame_layout(frame, p, max_dn, or_bits);
    // Clip level and thresholds from the data's significant bits, and a
    // noise floor of half a quantisation step (MSB-aligned data step by 2^s).
    let full = layout.clip_dn();
    let noise = noise.max(0.5 * layout.step_dn() as f64);
    let contrast = (p.min_contrast * full as f64).max(p.k_sigma * noise);
    let bg = tile_background(&coarse, cw, ch, p.tile_blocks.max(1));
    let tb = p.tile_blocks.max(1);
    let mut mask = vec![false; cw * ch];
    let tw = cw.div_ceil(tb);
    let mut thr_row = vec![0u16; cw];
    for cy in 0..ch {
        if cy % tb == 0 {
            for (cx, t) in thr_row.iter_mut().enumerate() {
                // Strictly above bg + contrast, in integer DN.
                *t = (bg[(cy / tb) * tw + cx / tb] + contrast)
                    .floor()
                    .min(65535.0) as u16;
            }
        }
        let (crow, mrow) = (
            &coarse[cy * cw..(cy + 1) * cw],
            &mut mask[cy * cw..(cy + 1) * cw],
        );
        for ((m, &c), &t) in mrow.iter_mut().zip(crow).zip(&thr_row) {
            *m = c > t;
        }
    }
    let mut rects: Vec<Rect> = label_boxes(&mask, cw, ch)
        .into_iter()
        .map(|(x0, y0, x1, y1)| Rect {
            x0: (x0 * b).saturating_sub(p.margin_px),
            y0: (y0 * b).saturating_sub(p.margin_px),
            x1: ((x1 + 1) * b + p.margin_px).min(w),
            y1: ((y1 + 1) * b + p.margin_px).min(h),
        })
        .collect();
    merge_rects(&mut rects);
    let mut spots = Vec::new();
    for r in &rects {
        window_spots(data, w, r, noise, contrast, full, p, &mut spots);
    }
    (
        spots,
        SpotStats {
            noise_dn: noise,
            windows: rects.len(),
            clip_dn: full,
            contrast_dn: contrast,
            max_dn,
        },
    )
}

/// How the frame's samples fill their words: stated by the frame (8-bit, or
/// `bit_depth` < 16), by the parameters, or inferred from its largest value
/// `max_dn` and the OR of its sampled values.
pub(crate) fn frame_layout(
    frame: &Frame,
    p: &SpotParams,
    max_dn: u32,
    or_bits: u32,
) -> SampleLayout {
    let sixteen = matches!(frame.pixels, Pixels::U16(_));
    if depth_is_stated(frame.bit_depth, sixteen) {
        return SampleLayout::stated(frame.bit_depth);
    }
    p.sample_layout
        .unwrap_or_else(|| SampleLayout::infer(max_dn, or_bits, frame.bit_depth))
}

/// Robust noise σ from horizontal differences (histogram median,
/// interpolated), and the bitwise OR of the values visited (for the
/// quantisation step, [`super::levels`]).
fn noise_sigma<T: Px>(data: &[T], w: usize, h: usize, step: usize, full: u32) -> (f64, u32) {
    let nb = (full as usize + 1).min(4096);
    // Four interleaved counters per bin: consecutive differences, mostly in
    // the same few bins, then do not wait on each other's increments.
    let mut lanes = vec![[0u32; 4]; nb];
    let mut n = 0u64;
    let mut or_bits = 0u32;
    for y in (0..h).step_by(step) {
        let row = &data[y * w..(y + 1) * w];
        or_bits |= row.iter().fold(0u32, |a, &v| a | v.into());
        for (j, pair) in row.windows(2).enumerate() {
            let d = (pair[1].into() as i64 - pair[0].into() as i64).unsigned_abs() as usize;
            lanes[d.min(nb - 1)][j & 3] += 1;
        }
        n += w.saturating_sub(1) as u64;
    }
    if n == 0 {
        return (0.5, or_bits);
    }
    let hist: Vec<u32> = lanes.iter().map(|l| l.iter().sum()).collect();
    let half = n as f64 / 2.0;
    let mut acc = 0.0;
    let mut med = 0.0;
    for (v, &c) in hist.iter().enumerate() {
        let c = c as f64;
        if acc + c >= half {
            // |d| of an integer v spans [v − 0.5, v + 0.5] (v = 0 spans [0, 0.5]).
            let lo = if v == 0 { 0.0 } else { v as f64 - 0.5 };
            let width = if v == 0 { 0.5 } else { 1.0 };
            med = lo + width * (half - acc) / c.max(1.0);
            break;
        }
        acc += c;
    }
    ((1.4826 * med / std::f64::consts::SQRT_2).max(0.5), or_bits)
}

/// Maxima over b×b blocks (edge blocks may be partial). Each block row is
/// first merged vertically into one row buffer (element-wise maxima of
/// contiguous rows, which vectorise), then reduced horizontally in
/// fixed-width chunks (b = 4) once per block row.
fn block_max<T: Px>(data: &[T], w: usize, h: usize, b: usize) -> Vec<u16> {
    let cw = w.div_ceil(b);
    let ch = h.div_ceil(b);
    let mut out = vec![0u16; cw * ch];
    let full = w / b;
    let mut vmax: Vec<T> = Vec::with_capacity(w);
    for (by, orow) in out.chunks_exact_mut(cw).enumerate() {
        let y0 = by * b;
        vmax.clear();
        vmax.extend_from_slice(&data[y0 * w..(y0 + 1) * w]);
        for y in y0 + 1..(y0 + b).min(h) {
            for (m, &v) in vmax.iter_mut().zip(&data[y * w..(y + 1) * w]) {
                *m = (*m).max(v);
            }
        }
        let row = &vmax[..];
        if b == 4 {
            for (o, c) in orow[..full].iter_mut().zip(row.chunks_exact(4)) {
                let m: u32 = c[0].max(c[1]).max(c[2].max(c[3])).into();
                *o = m as u16;
            }
        } else {
            for (o, c) in orow[..full].iter_mut().zip(row.chunks_exact(b)) {
                let m: u32 = c.iter().copied().max().map(Into::into).unwrap_or(0);
                *o = m as u16;
            }
        }
        if full < cw {
            let m: u32 = row[full * b..]
                .iter()
                .copied()
                .max()
                .map(Into::into)
                .unwrap_or(0);
            orow[full] = m as u16;
        }
    }
    out
}

/// Median of block maxima per tile.
fn tile_background(coarse: &[u16], cw: usize, ch: usize, tb: usize) -> Vec<f64> {
    let (tw, th) = (cw.div_ceil(tb), ch.div_ceil(tb));
    let mut out = vec![0.0; tw * th];
    let mut buf = Vec::with_capacity(tb * tb);
    let mut rank = RankScratch::default();
    for ty in 0..th {
        for tx in 0..tw {
            buf.clear();
            for cy in ty * tb..((ty + 1) * tb).min(ch) {
                buf.extend_from_slice(
                    &coarse[cy * cw + tx * tb..cy * cw + ((tx + 1) * tb).min(cw)],
                );
            }
            let m = kth_smallest_u16(&buf, buf.len() / 2, &mut rank).unwrap_or(0);
            out[ty * tw + tx] = m as f64;
        }
    }
    out
}

/// Bounding boxes (x0, y0, x1, y1 inclusive) of 8-connected true regions.
fn label_boxes(mask: &[bool], w: usize, h: usize) -> Vec<(usize, usize, usize, usize)> {
    let mut seen = vec![false; mask.len()];
    let mut out = Vec::new();
    let mut stack = Vec::new();
    for start in 0..mask.len() {
        if !mask[start] || seen[start] {
            continue;
        }
        seen[start] = true;
        stack.push(start);
        let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
        while let Some(i) = stack.pop() {
            let (x, y) = (i % w, i / w);
            x0 = x0.min(x);
            y0 = y0.min(y);
            x1 = x1.max(x);
            y1 = y1.max(y);
            for dy in -1i64..=1 {
                for dx in -1i64..=1 {
                    let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                    if nx < 0 || ny < 0 || nx >= w as i64 || ny >= h as i64 {
                        continue;
                    }
                    let j = ny as usize * w + nx as usize;
                    if mask[j] && !seen[j] {
                        seen[j] = true;
                        stack.push(j);
                    }
                }
            }
        }
        out.push((x0, y0, x1, y1));
    }
    out
}

/// Half-open pixel rectangle.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Rect {
    x0: usize,
    y0: usize,
    x1: usize,
    y1: usize,
}

fn merge_rects(rects: &mut Vec<Rect>) {
    let mut merged = true;
    while merged {
        merged = false;
        'outer: for i in 0..rects.len() {
            for j in i + 1..rects.len() {
                let (a, b) = (rects[i], rects[j]);
                if a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1 {
                    rects[i] = Rect {
                        x0: a.x0.min(b.x0),
                        y0: a.y0.min(b.y0),
                        x1: a.x1.max(b.x1),
                        y1: a.y1.max(b.y1),
                    };
                    rects.swap_remove(j);
                    merged = true;
                    break 'outer;
                }
            }
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn window_spots<T: Px>(
    data: &[T],
    w: usize,
    r: &Rect,
    noise: f64,
    contrast: f64,
    full: u32,
    p: &SpotParams,
    out: &mut Vec<Spot>,
) {
    let (ww, wh) = (r.x1 - r.x0, r.y1 - r.y0);
    if ww < 3 || wh < 3 {
        return;
    }
    let at = |x: usize, y: usize| -> u32 { data[(r.y0 + y) * w + r.x0 + x].into() };
    // Local background: median of the border pixels.
    // Pixels are u8 or u16, so the narrowing is exact.
    let at16 = |x: usize, y: usize| at(x, y) as u16;
    let mut border: Vec<u16> = Vec::with_capacity(2 * (ww + wh));
    for x in 0..ww {
        border.push(at16(x, 0));
        border.push(at16(x, wh - 1));
    }
    for y in 1..wh - 1 {
        border.push(at16(0, y));
        border.push(at16(ww - 1, y));
    }
    let mid = border.len() / 2;
    let bg = kth_smallest_u16(&border, mid, &mut RankScratch::default()).unwrap_or(0) as f64;
    let det = bg + contrast.max(p.k_sigma * noise);
    // Label blobs above the detection level (4-connected).
    let mut label = vec![0u32; ww * wh];
    let mut next = 0u32;
    let mut stack = Vec::new();
    let mut members: Vec<usize> = Vec::new();
    let starts = (0..wh).flat_map(|y| (0..ww).map(move |x| (x, y)));
    for (x, y) in starts {
        let start = y * ww + x;
        if label[start] != 0 || (at(x, y) as f64) <= det {
            continue;
        }
        next += 1;
        label[start] = next;
        stack.push(start);
        members.clear();
        let mut peak = 0u32;
        while let Some(i) = stack.pop() {
            members.push(i);
            let (x, y) = (i % ww, i / ww);
            peak = peak.max(at(x, y));
            let mut visit = |nx: usize, ny: usize| {
                let j = ny * ww + nx;
                if label[j] == 0 && (at(nx, ny) as f64) > det {
                    label[j] = next;
                    stack.push(j);
                }
            };
            if x > 0 {
                visit(x - 1, y);
            }
            if x + 1 < ww {
                visit(x + 1, y);
            }
            if y > 0 {
                visit(x, y - 1);
            }
            if y + 1 < wh {
                visit(x, y + 1);
            }
        }
        if members.len() < p.min_area_px || members.len() > p.max_area_px {
            continue;
        }
        let level = det.max(bg + p.level_frac * (peak as f64 - bg));
        let blob = Blob {
            members: &members,
            label: &label,
            id: next,
        };
        split_and_measure(&blob, ww, wh, r, &at, bg, level, full, p, out);
    }
}

/// One blob of a window: its pixels, and the window's blob labels (to keep
/// other blobs out of the centroid's neighbourhood).
struct Blob<'a> {
    members: &'a [usize],
    label: &'a [u32],
    id: u32,
}

/// Split a blob's pixels above `level` into 4-connected parts and measure each.
#[allow(clippy::too_many_arguments)]
fn split_and_measure(
    blob: &Blob,
    ww: usize,
    wh: usize,
    r: &Rect,
    at: &dyn Fn(usize, usize) -> u32,
    bg: f64,
    level: f64,
    full: u32,
    p: &SpotParams,
    out: &mut Vec<Spot>,
) {
    // Owner per window pixel: 0 = none, 1 = above the level (unvisited),
    // 2 + k = part k.
    let mut owner = vec![0u32; ww * wh];
    for &i in blob.members {
        if at(i % ww, i / ww) as f64 > level {
            owner[i] = 1;
        }
    }
    let mut stack = Vec::new();
    let mut parts: Vec<Vec<usize>> = Vec::new();
    for &s in blob.members {
        if owner[s] != 1 {
            continue;
        }
        let id = 2 + parts.len() as u32;
        owner[s] = id;
        stack.push(s);
        let mut part = Vec::new();
        while let Some(i) = stack.pop() {
            part.push(i);
            let (x, y) = (i % ww, i / ww);
            let mut nb = [usize::MAX; 4];
            if x > 0 {
                nb[0] = i - 1;
            }
            if x + 1 < ww {
                nb[1] = i + 1;
            }
            if y > 0 {
                nb[2] = i - ww;
            }
            if y + 1 < wh {
                nb[3] = i + ww;
            }
            for j in nb {
                if j != usize::MAX && owner[j] == 1 {
                    owner[j] = id;
                    stack.push(j);
                }
            }
        }
        parts.push(part);
    }
    for (k, part) in parts.iter().enumerate() {
        if part.len() < p.min_area_px {
            continue;
        }
        let id = 2 + k as u32;
        let (mut sw, mut sx, mut sy, mut sxx, mut flux) = (0.0, 0.0, 0.0, 0.0, 0.0);
        let mut peak = 0u32;
        for &i in part {
            let (x, y) = (i % ww, i / ww);
            let v = at(x, y);
            peak = peak.max(v);
            let wgt = v as f64 - level;
            let (gx, gy) = ((r.x0 + x) as f64, (r.y0 + y) as f64);
            sw += wgt;
            sx += wgt * gx;
            sy += wgt * gy;
            sxx += wgt * (gx * gx + gy * gy);
            flux += v as f64 - bg;
        }
        if sw <= 0.0 {
            continue;
        }
        let (mut cx, mut cy) = (sx / sw, sy / sw);
        let var = (sxx / sw - cx * cx - cy * cy).max(0.0);
        // Gaussian-windowed refinement: a symmetric window centred on the
        // estimate keeps the fixed point at a symmetric spot's centre and
        // damps a neighbour's wing (e.g. P2 beside P4) by exp(−d²/2σ_w²).
        let sigma_w = (var / 2.0).max(1.0).sqrt() * p.window_scale;
        let sw2 = 2.0 * sigma_w * sigma_w;
        let reach = (3.0 * sigma_w).ceil() as i64;
        let rel_level = bg + p.level_frac * (peak as f64 - bg);
        // Only dim spots, where the detection contrast (not `level_frac`)
        // set the centroid level L, take the wider neighbourhood; bright
        // spots keep the part's pixels above L (the same as L' for them).
        // Compact ones only (RMS radius ≤ `wide_max_rms_px`): a broad,
        // blurred spot already has many pixels above L, and its wider
        // neighbourhood would mostly add neighbours' wings.
        let wide = p.background_weights
            && level - bg > p.wide_level_ratio * (rel_level - bg)
            && var.sqrt() <= p.wide_max_rms_px;
        // The part's bounding box grown by ⌈σ_w⌉ (inclusive, window pixels):
        // the wings around the part, not whatever else the window holds.
        let part_box = part.iter().fold(
            (i64::MAX, i64::MAX, i64::MIN, i64::MIN),
            |(x0, y0, x1, y1), &i| {
                let (x, y) = ((i % ww) as i64, (i / ww) as i64);
                (x0.min(x), y0.min(y), x1.max(x), y1.max(y))
            },
        );
        let grown = |g: i64| {
            (
                (part_box.0 - g).max(0),
                (part_box.1 - g).max(0),
                (part_box.2 + g).min(ww as i64 - 1),
                (part_box.3 + g).min(wh as i64 - 1),
            )
        };
        let bbox = grown(sigma_w.ceil() as i64);
        let foreign = |j: usize| {
            let o = owner[j];
            (o >= 2 && o != id) || (blob.label[j] != 0 && blob.label[j] != blob.id)
        };
        for _ in 0..p.window_iterations {
            let (mut tw, mut tx, mut ty) = (0.0, 0.0, 0.0);
            let mut add = |x: usize, y: usize, wgt: f64| {
                let (gx, gy) = ((r.x0 + x) as f64, (r.y0 + y) as f64);
                let g = (-((gx - cx).powi(2) + (gy - cy).powi(2)) / sw2).exp();
                tw += wgt * g;
                tx += wgt * g * gx;
                ty += wgt * g * gy;
            };
            if wide {
                // Every pixel of the neighbourhood above the relative level
                // L' = b + level_frac·(peak − b), weighted by I − L', except
                // pixels of other blobs or parts. For bright spots L' is the
                // centroid level (same pixels as the part); for a dim spot
                // (P4 ≈ 12 DN, where the detection contrast puts L at ≈ 45 %
                // of the peak) it keeps the wings that carry most of the
                // position information.
                let (lx, ly) = (
                    (cx - r.x0 as f64).round() as i64,
                    (cy - r.y0 as f64).round() as i64,
                );
                let (ya, yb) = ((ly - reach).max(bbox.1), (ly + reach).min(bbox.3));
                let (xa, xb) = ((lx - reach).max(bbox.0), (lx + reach).min(bbox.2));
                for y in ya..=yb {
                    for x in xa..=xb {
                        let (x, y) = (x as usize, y as usize);
                        let v = at(x, y) as f64;
                        if v > rel_level && !foreign(y * ww + x) {
                            add(x, y, v - rel_level);
                        }
                    }
                }
            } else {
                for &i in part {
                    let (x, y) = (i % ww, i / ww);
                    add(x, y, at(x, y) as f64 - level);
                }
            }
            if tw <= 0.0 {
                break;
            }
            let (nx, ny) = (tx / tw, ty / tw);
            let moved = (nx - cx).abs() + (ny - cy).abs();
            cx = nx;
            cy = ny;
            if moved < 1e-4 {
                break;
            }
        }
        let clipped = part.iter().filter(|&&i| at(i % ww, i / ww) >= full).count();
        if p.saturated_fit
            && clipped > 0
            && clipped as f64 >= p.saturated_min_clipped_frac * part.len() as f64
        {
            // Step 5: the plateau carries no position; fit the wings with
            // the clipped pixels as "≥ full scale" constraints.
            let fb = grown(p.saturated_margin_px as i64);
            let mut pixels = Vec::with_capacity(((fb.2 - fb.0 + 1) * (fb.3 - fb.1 + 1)) as usize);
            for y in fb.1..=fb.3 {
                for x in fb.0..=fb.2 {
                    let (x, y) = (x as usize, y as usize);
                    if foreign(y * ww + x) {
                        continue;
                    }
                    let v = at(x, y);
                    pixels.push(FitPixel {
                        x: (r.x0 + x) as i64,
                        y: (r.y0 + y) as i64,
                        value: v as f64,
                        clipped: v >= full,
                    });
                }
            }
            let fp = CensoredFitParams {
                max_iterations: 20,
                max_shift_px: 1.0,
                min_wing_pixels: 4,
                wing_floor_dn: p.min_contrast * full as f64,
                tolerance_px: 1e-3,
                fit_gradient: p.saturated_fit_gradient,
            };
            let sigma0 = (var / 2.0).sqrt().max(0.5);
            if let Some(f) = fit_censored_gaussian(&pixels, bg, full as f64, (cx, cy), sigma0, &fp)
            {
                cx = f.x_px;
                cy = f.y_px;
            }
        }
        out.push(Spot {
            x_px: cx,
            y_px: cy,
            flux,
            peak: peak as f64 - bg,
            area_px: part.len(),
            rms_radius_px: var.sqrt(),
            saturated: peak >= full,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::imaging::testrender::erf;

    /// Pixel-integrated Gaussian spot (peak `amp_dn` before integration, σ
    /// `sigma_px`) at (`x0`, `y0`) on a flat background, 8-bit, no noise.
    fn dim_spot_frame(x0: f64, y0: f64, amp_dn: f64, sigma_px: f64, bg_dn: f64) -> Frame {
        spot_frame(x0, y0, amp_dn, sigma_px, bg_dn, None)
    }

    /// The same with read noise `read_dn` [DN RMS] and shot noise of
    /// variance `shot_gain`·signal [DN²] drawn from `noise`, if given.
    fn spot_frame(
        x0: f64,
        y0: f64,
        amp_dn: f64,
        sigma_px: f64,
        bg_dn: f64,
        mut noise: Option<(&mut crate::imaging::rng::Rng, f64, f64)>,
    ) -> Frame {
        let (w, h) = (32usize, 32usize);
        // ∫ over a pixel of exp(−t²/2σ²) dt, per axis.
        let cdf = |t: f64| 0.5 * (1.0 + erf(t / (sigma_px * std::f64::consts::SQRT_2)));
        let band = |c: f64, p: usize| {
            let (a, b) = (p as f64 - 0.5 - c, p as f64 + 0.5 - c);
            (cdf(b) - cdf(a)) * sigma_px * (2.0 * std::f64::consts::PI).sqrt()
        };
        let mut data = vec![0u8; w * h];
        for y in 0..h {
            for x in 0..w {
                let signal = amp_dn * band(x0, x) * band(y0, y);
                let mut v = bg_dn + signal;
                if let Some((rng, read_dn, shot_gain)) = noise.as_mut() {
                    v += (*read_dn * *read_dn + *shot_gain * signal).sqrt() * rng.normal();
                }
                data[y * w + x] = v.round().clamp(0.0, 255.0) as u8;
            }
        }
        Frame::from_u8(0, w as u32, h as u32, data).unwrap()
    }

    fn rms_error(params: &SpotParams) -> f64 {
        let mut sum = 0.0;
        let mut n = 0;
        for i in 0..6 {
            for j in 0..6 {
                let (x0, y0) = (15.0 + i as f64 / 6.0, 16.0 + j as f64 / 6.0);
                let (spots, _) = find_spots(&dim_spot_frame(x0, y0, 12.0, 1.3, 8.0), params);
                assert_eq!(spots.len(), 1, "({x0}, {y0}): {spots:?}");
                sum += (spots[0].x_px - x0).powi(2) + (spots[0].y_px - y0).powi(2);
                n += 1;
            }
        }
        (sum / n as f64).sqrt()
    }

    /// RMS and largest centre error over a 6×6 grid of sub-pixel offsets of
    /// a spot of peak `amp_dn` (before pixel integration) and σ `sigma_px`
    /// over 8 DN, 8-bit.
    fn grid_errors(params: &SpotParams, amp_dn: f64, sigma_px: f64) -> (f64, f64) {
        let (mut sum, mut worst, mut n) = (0.0, 0.0f64, 0);
        for i in 0..6 {
            for j in 0..6 {
                let (x0, y0) = (15.0 + i as f64 / 6.0, 16.0 + j as f64 / 6.0);
                let frame = dim_spot_frame(x0, y0, amp_dn, sigma_px, 8.0);
                let (spots, _) = find_spots(&frame, params);
                assert_eq!(spots.len(), 1, "({x0}, {y0}): {spots:?}");
                let e2 = (spots[0].x_px - x0).powi(2) + (spots[0].y_px - y0).powi(2);
                sum += e2;
                worst = worst.max(e2.sqrt());
                n += 1;
            }
        }
        ((sum / n as f64).sqrt(), worst)
    }

    #[test]
    fn saturated_spot_centre_from_its_unclipped_wings() {
        // P1 of the traced frames: ≈ 6× full scale, σ ≈ 0.7 px, 2×3 clipped
        // pixels; and a broader spot at 2.5× full scale.
        let plain = SpotParams {
            saturated_fit: false,
            ..SpotParams::default()
        };
        // Measured (noise-free, 8-bit): fit 0.0011 / 0.0004 px RMS, plateau
        // centroid 0.096 / 0.0073 px.
        for (amp, sigma, want) in [(6.0 * 247.0, 0.7, 0.005), (2.5 * 247.0, 2.0, 0.002)] {
            let (fit, fit_max) = grid_errors(&SpotParams::default(), amp, sigma);
            let (cen, cen_max) = grid_errors(&plain, amp, sigma);
            eprintln!(
                "saturated spot peak {amp} DN σ {sigma} px: fit RMS {fit:.4} (max {fit_max:.4}) px, \
                 centroid RMS {cen:.4} (max {cen_max:.4}) px"
            );
            assert!(fit < want, "fit RMS {fit} px");
            assert!(fit < 0.5 * cen, "fit {fit} vs centroid {cen}");
        }
    }

    #[test]
    fn saturated_spot_with_noise_still_beats_the_plateau_centroid() {
        // P1-like (6× full scale, σ 0.7 px) with 0.3 DN read noise and shot
        // noise of variance 0.05·signal, four noise draws per offset.
        let plain = SpotParams {
            saturated_fit: false,
            ..SpotParams::default()
        };
        let mut rng = crate::imaging::rng::Rng::new(7);
        let (mut fit, mut cen, mut n) = (0.0, 0.0, 0);
        for i in 0..6 {
            for j in 0..6 {
                let (x0, y0) = (15.0 + i as f64 / 6.0, 16.0 + j as f64 / 6.0);
                for _ in 0..4 {
                    let frame = spot_frame(x0, y0, 1482.0, 0.7, 8.0, Some((&mut rng, 0.3, 0.05)));
                    let err = |p: &SpotParams| {
                        let (spots, _) = find_spots(&frame, p);
                        assert_eq!(spots.len(), 1, "({x0}, {y0}): {spots:?}");
                        (spots[0].x_px - x0).powi(2) + (spots[0].y_px - y0).powi(2)
                    };
                    fit += err(&SpotParams::default());
                    cen += err(&plain);
                    n += 1;
                }
            }
        }
        let (fit, cen) = ((fit / n as f64).sqrt(), (cen / n as f64).sqrt());
        eprintln!("noisy saturated spot: fit RMS {fit:.4} px, centroid RMS {cen:.4} px");
        // Measured: fit 0.0064 px, centroid 0.096 px.
        assert!(
            fit < 0.015 && fit < 0.25 * cen,
            "fit {fit} vs centroid {cen}"
        );
    }

    #[test]
    fn saturated_fit_with_a_dim_neighbour_takes_its_wing_as_a_gradient() {
        // P1 with a P2-like neighbour 3.3 px to its left (σ 1.2 px, 8 DN):
        // the neighbour's wing tilts the background under P1's wing pixels.
        let no_gradient = SpotParams {
            saturated_fit_gradient: false,
            ..SpotParams::default()
        };
        let plain = SpotParams {
            saturated_fit: false,
            ..SpotParams::default()
        };
        let (mut with, mut without, mut cen, mut n) = (0.0, 0.0, 0.0, 0);
        for i in 0..6 {
            for j in 0..6 {
                let (x0, y0) = (15.0 + i as f64 / 6.0, 16.0 + j as f64 / 6.0);
                let a = spot_frame(x0, y0, 1482.0, 0.7, 8.0, None);
                let b = spot_frame(x0 - 3.3, y0, 8.0 * 2.0, 1.2, 0.0, None);
                let (Pixels::U8(da), Pixels::U8(db)) = (&a.pixels, &b.pixels) else {
                    unreachable!()
                };
                let data = da
                    .iter()
                    .zip(db)
                    .map(|(p, q)| p.saturating_add(*q))
                    .collect();
                let frame = Frame::from_u8(0, 32, 32, data).unwrap();
                let err = |p: &SpotParams| {
                    let (spots, _) = find_spots(&frame, p);
                    let s = spots
                        .iter()
                        .find(|s| s.saturated)
                        .unwrap_or_else(|| panic!("{spots:?}"));
                    (s.x_px - x0).powi(2) + (s.y_px - y0).powi(2)
                };
                with += err(&SpotParams::default());
                without += err(&no_gradient);
                cen += err(&plain);
                n += 1;
            }
        }
        let rms = |v: f64| (v / n as f64).sqrt();
        let (with, without, cen) = (rms(with), rms(without), rms(cen));
        eprintln!(
            "saturated spot + neighbour: fit with gradient {with:.4} px, without {without:.4} px, \
             centroid {cen:.4} px"
        );
        assert!(
            with < without && with < 0.5 * cen,
            "{with} / {without} / {cen}"
        );
    }

    #[test]
    fn spot_clipped_only_at_its_tip_keeps_the_centroid() {
        // 1.05× full scale, σ 2 px: a handful of clipped pixels, under the
        // `saturated_min_clipped_frac` share, so the centroid stays.
        let frame = dim_spot_frame(15.3, 16.7, 1.05 * 247.0 * 1.1, 2.0, 8.0);
        let (spots, _) = find_spots(&frame, &SpotParams::default());
        assert!(spots[0].saturated, "{spots:?}");
        let off = SpotParams {
            saturated_fit: false,
            ..SpotParams::default()
        };
        assert_eq!(spots, find_spots(&frame, &off).0);
    }

    #[test]
    fn unsaturated_spots_keep_the_centroid() {
        // No clipped pixel: the fit must not run, results bit-identical.
        let off = SpotParams {
            saturated_fit: false,
            ..SpotParams::default()
        };
        for (amp, sigma) in [(200.0, 1.0), (60.0, 2.0), (12.0, 1.3)] {
            let frame = dim_spot_frame(15.3, 16.7, amp, sigma, 8.0);
            assert_eq!(
                find_spots(&frame, &SpotParams::default()),
                find_spots(&frame, &off)
            );
        }
    }

    #[test]
    fn dim_spot_centroid_uses_its_wings() {
        // A P4-like spot: 12 DN peak over 8 DN in 8 bit, where the detection
        // contrast (2 % of full scale ≈ 5 DN) cuts it at ≈ 45 % of its peak.
        let wide = rms_error(&SpotParams::default());
        let narrow = rms_error(&SpotParams {
            background_weights: false,
            ..SpotParams::default()
        });
        eprintln!("dim spot RMS error: wide {wide:.4} px, part only {narrow:.4} px");
        // Measured: 0.030 px with the wings, 0.043 px without.
        assert!(wide < 0.8 * narrow, "wide {wide} vs part only {narrow}");
        assert!(wide < 0.035, "{wide}");
    }
}
