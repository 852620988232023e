//! Pixel packing of MRAW frames: 12-bit (two pixels in three bytes, most
//! significant nibble first) and little-endian 16-bit words.

/// Unpack `src` (3 bytes per 2 pixels) into `dst` (`dst.len() = 2·src.len()/3`).
/// Four pixels (6 bytes) per step from one 8-byte big-endian load while 8
/// bytes remain, then two pixels per 3 bytes.
pub fn unpack12(src: &[u8], dst: &mut [u16]) {
    debug_assert_eq!(src.len() / 3 * 2, dst.len());
    let quads = dst.len() / 4;
    // Quads whose 8-byte load stays inside `src`.
    let fast = quads.min(src.len().saturating_sub(2) / 6);
    for (q, d) in dst.chunks_exact_mut(4).take(fast).enumerate() {
        let b: [u8; 8] = src[6 * q..6 * q + 8].try_into().unwrap_or([0; 8]);
        let v = u64::from_be_bytes(b) >> 16;
        d[0] = ((v >> 36) & 0xFFF) as u16;
        d[1] = ((v >> 24) & 0xFFF) as u16;
        d[2] = ((v >> 12) & 0xFFF) as u16;
        d[3] = (v & 0xFFF) as u16;
    }
    let (s, d) = (&src[6 * fast..], &mut dst[4 * fast..]);
    for (s, d) in s.chunks_exact(3).zip(d.chunks_exact_mut(2)) {
        let (b0, b1, b2) = (s[0] as u16, s[1] as u16, s[2] as u16);
        d[0] = (b0 << 4) | (b1 >> 4);
        d[1] = ((b1 & 0x0F) << 8) | b2;
    }
}

/// Unpack little-endian 16-bit words (`dst.len() = src.len()/2`): each value
/// is shifted right by `shift` and masked with `mask` (the `EffectiveBit`
/// depth on the lower or higher side of the word).
pub fn unpack16_le(src: &[u8], shift: u32, mask: u16, dst: &mut [u16]) {
    debug_assert_eq!(src.len() / 2, dst.len());
    for (s, d) in src.chunks_exact(2).zip(dst.iter_mut()) {
        *d = (u16::from_le_bytes([s[0], s[1]]) >> shift) & mask;
    }
}

/// Pack 12-bit values (`src.len()` even; values above 4095 are masked).
pub fn pack12(src: &[u16], dst: &mut Vec<u8>) {
    debug_assert_eq!(src.len() % 2, 0);
    dst.reserve(src.len() / 2 * 3);
    for p in src.chunks_exact(2) {
        let (a, b) = (p[0] & 0x0FFF, p[1] & 0x0FFF);
        dst.push((a >> 4) as u8);
        dst.push((((a & 0x0F) << 4) | (b >> 8)) as u8);
        dst.push((b & 0xFF) as u8);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_bytes_unpack_to_known_pixels() {
        // p0 = 0xABC, p1 = 0x123 → AB C1 23
        let mut d = [0u16; 2];
        unpack12(&[0xAB, 0xC1, 0x23], &mut d);
        assert_eq!(d, [0xABC, 0x123]);
    }

    #[test]
    fn pack_unpack_round_trip_all_values() {
        let src: Vec<u16> = (0..4096u16).collect();
        let mut packed = Vec::new();
        pack12(&src, &mut packed);
        assert_eq!(packed.len(), 4096 / 2 * 3);
        let mut back = vec![0u16; 4096];
        unpack12(&packed, &mut back);
        assert_eq!(back, src);
        // Every length from 1 to 9 pixel pairs (fast and tail paths).
        for pairs in 1..10 {
            let src: Vec<u16> = (0..2 * pairs as u16)
                .map(|v| (v * 397 + 11) % 4096)
                .collect();
            let mut packed = Vec::new();
            pack12(&src, &mut packed);
            let mut back = vec![0u16; src.len()];
            unpack12(&packed, &mut back);
            assert_eq!(back, src, "{pairs} pairs");
        }
    }
}
