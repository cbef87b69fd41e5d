//! PyCBC's `template_hash`, and the BLAKE2b it is built on.
//!
//! PyCBC (`pycbc/waveform/bank.py`, `TemplateBank.ensure_hash` and `tuple_to_hash`) hashes, for each
//! template, the tuple of its values of `mass1, mass2, inclination, spin1x, spin1y, spin1z, spin2x,
//! spin2y, spin2z` — those of these fields the table has, in this order — as
//! `hashlib.blake2b(np.array(tuple).tobytes('C'), digest_size=8)`, read back as a little-endian
//! int64 (`np.frombuffer(digest, dtype=int)[0]`). For fitfactor's banks the fields are mass1, mass2,
//! spin1z, spin2z as float64, so the hashed bytes are those four doubles, little-endian.
//!
//! BLAKE2b is implemented here from RFC 7693 (unkeyed, any digest length 1–64), tested against the
//! RFC's "abc" vector and Python's `hashlib`.

use super::Template;

const IV: [u64; 8] = [
    0x6a09_e667_f3bc_c908,
    0xbb67_ae85_84ca_a73b,
    0x3c6e_f372_fe94_f82b,
    0xa54f_f53a_5f1d_36f1,
    0x510e_527f_ade6_82d1,
    0x9b05_688c_2b3e_6c1f,
    0x1f83_d9ab_fb41_bd6b,
    0x5be0_cd19_137e_2179,
];

const SIGMA: [[usize; 16]; 10] = [
    [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15],
    [14, 10, 4, 8, 9, 15, 13, 6, 1, 12, 0, 2, 11, 7, 5, 3],
    [11, 8, 12, 0, 5, 2, 15, 13, 10, 14, 3, 6, 7, 1, 9, 4],
    [7, 9, 3, 1, 13, 12, 11, 14, 2, 6, 5, 10, 4, 0, 15, 8],
    [9, 0, 5, 7, 2, 4, 10, 15, 14, 1, 11, 12, 6, 8, 3, 13],
    [2, 12, 6, 10, 0, 11, 8, 3, 4, 13, 7, 5, 15, 14, 1, 9],
    [12, 5, 1, 15, 14, 13, 4, 10, 0, 7, 6, 3, 9, 2, 8, 11],
    [13, 11, 7, 14, 12, 1, 3, 9, 5, 0, 15, 4, 8, 6, 2, 10],
    [6, 15, 14, 9, 11, 3, 0, 8, 12, 2, 13, 7, 1, 4, 10, 5],
    [10, 2, 8, 4, 7, 6, 1, 5, 15, 11, 9, 14, 3, 12, 13, 0],
];

#[inline(always)]
fn g(v: &mut [u64; 16], a: usize, b: usize, c: usize, d: usize, x: u64, y: u64) {
    v[a] = v[a].wrapping_add(v[b]).wrapping_add(x);
    v[d] = (v[d] ^ v[a]).rotate_right(32);
    v[c] = v[c].wrapping_add(v[d]);
    v[b] = (v[b] ^ v[c]).rotate_right(24);
    v[a] = v[a].wrapping_add(v[b]).wrapping_add(y);
    v[d] = (v[d] ^ v[a]).rotate_right(16);
    v[c] = v[c].wrapping_add(v[d]);
    v[b] = (v[b] ^ v[c]).rotate_right(63);
}

fn compress(h: &mut [u64; 8], block: &[u8; 128], t: u128, last: bool) {
    let mut m = [0u64; 16];
    for (i, w) in m.iter_mut().enumerate() {
        *w = u64::from_le_bytes(block[8 * i..8 * i + 8].try_into().expect("8 bytes"));
    }
    let mut v = [0u64; 16];
    v[..8].copy_from_slice(h);
    v[8..].copy_from_slice(&IV);
    v[12] ^= t as u64;
    v[13] ^= (t >> 64) as u64;
    if last {
        v[14] = !v[14];
    }
    for round in 0..12 {
        let s = &SIGMA[round % 10];
        g(&mut v, 0, 4, 8, 12, m[s[0]], m[s[1]]);
        g(&mut v, 1, 5, 9, 13, m[s[2]], m[s[3]]);
        g(&mut v, 2, 6, 10, 14, m[s[4]], m[s[5]]);
        g(&mut v, 3, 7, 11, 15, m[s[6]], m[s[7]]);
        g(&mut v, 0, 5, 10, 15, m[s[8]], m[s[9]]);
        g(&mut v, 1, 6, 11, 12, m[s[10]], m[s[11]]);
        g(&mut v, 2, 7, 8, 13, m[s[12]], m[s[13]]);
        g(&mut v, 3, 4, 9, 14, m[s[14]], m[s[15]]);
    }
    for i in 0..8 {
        h[i] ^= v[i] ^ v[i + 8];
    }
}

/// Unkeyed BLAKE2b of `data` with a digest of `out_len` bytes (1–64), RFC 7693.
pub fn blake2b(data: &[u8], out_len: usize) -> Vec<u8> {
    assert!((1..=64).contains(&out_len), "BLAKE2b digest length must be 1..=64");
    let mut h = IV;
    h[0] ^= 0x0101_0000 ^ out_len as u64;
    let mut t: u128 = 0;
    let mut block = [0u8; 128];
    if data.is_empty() {
        compress(&mut h, &block, 0, true);
    } else {
        let n_blocks = data.len().div_ceil(128);
        for (i, chunk) in data.chunks(128).enumerate() {
            block = [0u8; 128];
            block[..chunk.len()].copy_from_slice(chunk);
            t += chunk.len() as u128;
            compress(&mut h, &block, t, i + 1 == n_blocks);
        }
    }
    h.iter().flat_map(|w| w.to_le_bytes()).take(out_len).collect()
}

/// PyCBC's `tuple_to_hash` of float64 values: BLAKE2b-64 of their little-endian bytes, as an int64.
pub fn pycbc_tuple_hash(values: &[f64]) -> i64 {
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    let d = blake2b(&bytes, 8);
    i64::from_le_bytes(d.try_into().expect("8 bytes"))
}

/// PyCBC's `template_hash` of a template of an aligned-spin bank whose table has mass1, mass2,
/// spin1z and spin2z as float64.
pub fn template_hash(t: &Template) -> i64 {
    pycbc_tuple_hash(&[t.mass1, t.mass2, t.spin1z, t.spin2z])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hex(b: &[u8]) -> String {
        b.iter().map(|x| format!("{x:02x}")).collect()
    }

    #[test]
    fn rfc7693_and_hashlib_vectors() {
        assert_eq!(
            hex(&blake2b(b"abc", 64)),
            "ba80a53f981c4d0d6a2797b69f12f6e94c212f14685ac4b74b12bb6fdbffa2d1\
             7d87c5392aab792dc252d5de4533cc9518d38aa8dbf1925ab92386edd4009923"
        );
        // Python: hashlib.blake2b(b'', digest_size=8), hashlib.blake2b(bytes(range(256))*3, digest_size=8)
        assert_eq!(hex(&blake2b(b"", 8)), "e4a6a0577479b2b4");
        let long: Vec<u8> = (0..3).flat_map(|_| 0..=255u8).collect();
        assert_eq!(hex(&blake2b(&long, 8)), "6cdb98d18e1d1970");
    }

    #[test]
    fn pycbc_template_hash() {
        // np.frombuffer(hashlib.blake2b(np.array(t).tobytes('C'), digest_size=8).digest(), dtype=int)[0]
        assert_eq!(template_hash(&Template::new(10.0, 5.0, 0.1, -0.2)), 4358528068526755430);
        assert_eq!(template_hash(&Template::new(1.4, 1.3, 0.0, 0.0)), -2093156104169958048);
    }
}
