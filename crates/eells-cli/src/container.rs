//! The `.eells` container of `eells compress` (version 1): full S and V channels plus a
//! sparse set of hue samples.
//!
//! All integers are little-endian. Layout:
//!
//! | offset | size | content |
//! | --- | --- | --- |
//! | 0 | 8 | magic bytes `EELLSHSV` |
//! | 8 | 2 | format version, 1 |
//! | 10 | 2 | reserved, 0 |
//! | 12 | 4 | width w (pixels) |
//! | 16 | 4 | height h |
//! | 20 | 4 | number n of hue samples (1 ..= w·h) |
//! | 24 | 8 | seed that chose the samples (informational) |
//! | 32 | 4 | length A of the S/V section |
//! | 36 | 4 | length B of the hue section |
//! | 40 | 4 | CRC-32 (IEEE) of the S/V section |
//! | 44 | 4 | CRC-32 of the hue section |
//! | 48 | 4 | CRC-32 of bytes 0..48 (the header) |
//! | 52 | A | S/V section: a PNG, 8-bit grey + alpha, w × h; grey = V, alpha = S (both ×255) |
//! | 52 + A | B | hue section: a zlib stream of n LEB128 varints — the row-major pixel index k = x + w·y of the first sample, then the differences to the previous one (samples strictly ascending) — followed by n u16 hues round(65536·H) mod 65536 |
//!
//! The file ends exactly after the hue section. Every inconsistency (wrong magic, other
//! version, a checksum mismatch, truncation, trailing bytes, indices out of range) is an
//! error that says what is wrong.

use std::io::{Read, Write};

/// Magic bytes.
pub const MAGIC: &[u8; 8] = b"EELLSHSV";
/// Format version written and read.
pub const VERSION: u16 = 1;
/// Header length.
pub const HEADER: usize = 52;

/// The decoded content.
#[derive(Debug, Clone, PartialEq)]
pub struct Compressed {
    pub width: usize,
    pub height: usize,
    pub seed: u64,
    /// V per pixel, row-major, 0..=255.
    pub v: Vec<u8>,
    /// S per pixel, 0..=255.
    pub s: Vec<u8>,
    /// Sample pixel indices, strictly ascending.
    pub index: Vec<u32>,
    /// Hue of each sample, H·65536.
    pub hue: Vec<u16>,
}

impl Compressed {
    /// Encode as container bytes.
    pub fn encode(&self) -> Vec<u8> {
        let (w, h) = (self.width as u32, self.height as u32);
        let mut la = Vec::with_capacity(2 * self.v.len());
        for (v, s) in self.v.iter().zip(&self.s) {
            la.push(*v);
            la.push(*s);
        }
        let mut png = Vec::new();
        {
            use image::codecs::png::{CompressionType, FilterType, PngEncoder};
            use image::ImageEncoder;
            PngEncoder::new_with_quality(&mut png, CompressionType::Best, FilterType::Adaptive)
                .write_image(&la, w, h, image::ExtendedColorType::La8)
                .expect("PNG encoding into memory cannot fail");
        }
        let mut raw = Vec::new();
        let mut prev = 0u32;
        for (i, &k) in self.index.iter().enumerate() {
            let d = if i == 0 { k } else { k - prev };
            prev = k;
            let mut d = d;
            loop {
                let b = (d & 0x7f) as u8;
                d >>= 7;
                if d == 0 {
                    raw.push(b);
                    break;
                }
                raw.push(b | 0x80);
            }
        }
        for &hv in &self.hue {
            raw.extend_from_slice(&hv.to_le_bytes());
        }
        let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::best());
        z.write_all(&raw).expect("in-memory write");
        let hue = z.finish().expect("in-memory write");

        let mut out = Vec::with_capacity(HEADER + png.len() + hue.len());
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&VERSION.to_le_bytes());
        out.extend_from_slice(&0u16.to_le_bytes());
        out.extend_from_slice(&w.to_le_bytes());
        out.extend_from_slice(&h.to_le_bytes());
        out.extend_from_slice(&(self.index.len() as u32).to_le_bytes());
        out.extend_from_slice(&self.seed.to_le_bytes());
        out.extend_from_slice(&(png.len() as u32).to_le_bytes());
        out.extend_from_slice(&(hue.len() as u32).to_le_bytes());
        out.extend_from_slice(&crc32fast::hash(&png).to_le_bytes());
        out.extend_from_slice(&crc32fast::hash(&hue).to_le_bytes());
        let crc = crc32fast::hash(&out);
        out.extend_from_slice(&crc.to_le_bytes());
        out.extend_from_slice(&png);
        out.extend_from_slice(&hue);
        out
    }

    /// Decode container bytes; the error says what is wrong (without the file name).
    pub fn decode(bytes: &[u8]) -> Result<Compressed, String> {
        let header = Header::read(bytes)?;
        let sv = &bytes[HEADER..HEADER + header.sv_len];
        let hue_bytes = &bytes[HEADER + header.sv_len..];
        if crc32fast::hash(sv) != header.sv_crc {
            return Err("corrupt S/V section (checksum mismatch)".into());
        }
        if crc32fast::hash(hue_bytes) != header.hue_crc {
            return Err("corrupt hue section (checksum mismatch)".into());
        }
        let (v, s) = decode_sv(sv, header.width, header.height)?;
        let (index, hue) = decode_hues(hue_bytes, header.samples, header.pixels)?;
        Ok(Compressed {
            width: header.width,
            height: header.height,
            seed: header.seed,
            v,
            s,
            index,
            hue,
        })
    }
}

/// The checked fixed-size header of a container.
struct Header {
    width: usize,
    height: usize,
    pixels: usize,
    samples: usize,
    seed: u64,
    sv_len: usize,
    sv_crc: u32,
    hue_crc: u32,
}

impl Header {
    /// The header of `bytes`, checked against the file's length.
    fn read(bytes: &[u8]) -> Result<Header, String> {
        if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
            return Err("not an eells container (the magic bytes EELLSHSV are missing)".into());
        }
        if bytes.len() < HEADER {
            return Err(format!(
                "truncated: the header needs {HEADER} bytes, the file has {}",
                bytes.len()
            ));
        }
        let u16_at = |o: usize| u16::from_le_bytes([bytes[o], bytes[o + 1]]);
        let u32_at =
            |o: usize| u32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]);
        let version = u16_at(8);
        if version != VERSION {
            return Err(format!(
                "unsupported format version {version} (this build reads version {VERSION})"
            ));
        }
        if crc32fast::hash(&bytes[..48]) != u32_at(48) {
            return Err("corrupt header (checksum mismatch)".into());
        }
        let (width, height) = (u32_at(12) as usize, u32_at(16) as usize);
        let n = u32_at(20) as usize;
        let seed = u64::from(u32_at(24)) | (u64::from(u32_at(28)) << 32);
        let (a, b) = (u32_at(32) as usize, u32_at(36) as usize);
        let pixels = width
            .checked_mul(height)
            .filter(|&p| p > 0 && p <= u32::MAX as usize)
            .ok_or_else(|| format!("invalid image size {width}×{height}"))?;
        if n == 0 || n > pixels {
            return Err(format!(
                "invalid number of hue samples {n} for {pixels} pixels"
            ));
        }
        let expected = HEADER as u64 + a as u64 + b as u64;
        if (bytes.len() as u64) < expected {
            return Err(format!(
                "truncated: expected {expected} bytes, the file has {}",
                bytes.len()
            ));
        }
        if (bytes.len() as u64) > expected {
            return Err(format!(
                "{} unexpected bytes after the end of the container",
                bytes.len() as u64 - expected
            ));
        }
        Ok(Header {
            width,
            height,
            pixels,
            samples: n,
            seed,
            sv_len: a,
            sv_crc: u32_at(40),
            hue_crc: u32_at(44),
        })
    }
}

/// The V and S channels of the S/V section, a grey + alpha PNG of `width` × `height`.
fn decode_sv(sv: &[u8], width: usize, height: usize) -> Result<(Vec<u8>, Vec<u8>), String> {
    let img = image::load_from_memory_with_format(sv, image::ImageFormat::Png)
        .map_err(|e| format!("S/V section: not a valid PNG: {e}"))?;
    if (img.width() as usize, img.height() as usize) != (width, height) {
        return Err(format!(
            "S/V section is {}×{}, the header says {width}×{height}",
            img.width(),
            img.height()
        ));
    }
    let la = img.to_luma_alpha8();
    let pixels = width * height;
    let (mut v, mut s) = (Vec::with_capacity(pixels), Vec::with_capacity(pixels));
    for p in la.pixels() {
        v.push(p.0[0]);
        s.push(p.0[1]);
    }
    Ok((v, s))
}

/// The hue section: `n` pixel positions (LEB128 deltas, increasing, below `pixels`) and their
/// 16-bit hues, zlib-compressed.
fn decode_hues(hue_bytes: &[u8], n: usize, pixels: usize) -> Result<(Vec<u32>, Vec<u16>), String> {
    let mut raw = Vec::new();
    flate2::read::ZlibDecoder::new(hue_bytes)
        .take(10 * n as u64 + 16)
        .read_to_end(&mut raw)
        .map_err(|e| format!("hue section: invalid zlib data: {e}"))?;
    let mut pos = 0usize;
    let mut index = Vec::with_capacity(n);
    let mut prev = 0u64;
    for i in 0..n {
        let d = read_leb128(&raw, &mut pos, i)?;
        if i > 0 && d == 0 {
            return Err(format!(
                "hue section: sample {i} repeats the previous pixel"
            ));
        }
        let k = if i == 0 { d } else { prev + d };
        if k >= pixels as u64 {
            return Err(format!(
                "hue section: sample {i} is at pixel {k}, beyond the {pixels} pixels"
            ));
        }
        index.push(k as u32);
        prev = k;
    }
    if raw.len() != pos + 2 * n {
        return Err(format!(
            "hue section: expected {} bytes of hues, found {}",
            2 * n,
            raw.len().saturating_sub(pos)
        ));
    }
    let hue = raw[pos..]
        .chunks(2)
        .map(|c| u16::from_le_bytes([c[0], c[1]]))
        .collect();
    Ok((index, hue))
}

/// The LEB128 number at `raw[*pos..]` (sample `i`'s position delta), advancing `pos`.
fn read_leb128(raw: &[u8], pos: &mut usize, i: usize) -> Result<u64, String> {
    let mut d = 0u64;
    let mut shift = 0;
    loop {
        let byte = *raw
            .get(*pos)
            .ok_or_else(|| format!("hue section ends inside sample {i}'s position"))?;
        *pos += 1;
        if shift > 35 {
            return Err(format!("hue section: sample {i}'s position is too long"));
        }
        d |= ((byte & 0x7f) as u64) << shift;
        shift += 7;
        if byte & 0x80 == 0 {
            return Ok(d);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Compressed {
        Compressed {
            width: 5,
            height: 3,
            seed: 7,
            v: (0..15).map(|k| (k * 17) as u8).collect(),
            s: (0..15).map(|k| (255 - k * 3) as u8).collect(),
            index: vec![0, 3, 4, 200 % 15, 14],
            hue: vec![0, 1, 65535, 30000, 12345],
        }
    }

    #[test]
    fn round_trip() {
        let mut c = sample();
        c.index = vec![0, 3, 4, 5, 14];
        let bytes = c.encode();
        assert_eq!(&bytes[..8], MAGIC);
        assert_eq!(Compressed::decode(&bytes).unwrap(), c);
    }

    #[test]
    fn damage_is_reported() {
        let mut c = sample();
        c.index = vec![0, 3, 4, 5, 14];
        let bytes = c.encode();
        let err = |b: &[u8]| Compressed::decode(b).unwrap_err();
        assert!(err(&bytes[..30]).starts_with("truncated: the header"));
        assert!(err(&bytes[..bytes.len() - 1]).starts_with("truncated: expected"));
        assert!(err(b"PNG").contains("magic"));
        let mut extra = bytes.clone();
        extra.push(0);
        assert!(err(&extra).contains("unexpected bytes"));
        let mut v = bytes.clone();
        v[8] = 9;
        assert!(err(&v).contains("version 9"));
        let mut h = bytes.clone();
        h[13] ^= 1;
        assert!(err(&h).contains("corrupt header"));
        let mut s = bytes.clone();
        s[HEADER + 10] ^= 0x40;
        assert!(err(&s).contains("corrupt S/V section"));
        let mut u = bytes.clone();
        let last = u.len() - 2;
        u[last] ^= 0x40;
        assert!(err(&u).contains("corrupt hue section"));
    }
}
