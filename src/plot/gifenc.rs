//! A small GIF89a writer for animations on one fixed palette.
//!
//! Frames come in as palette indices of the whole image. Each is written
//! as only the rectangle that changed since the previous frame, with the
//! unchanged pixels inside it transparent, over the previous frame (the
//! "do not dispose" method): a robot moving over a still map costs a few
//! hundred bytes a frame. The image data is LZW-compressed as the GIF
//! format asks (variable code width from 9 to 12 bits, a clear code when
//! the table is full).

/// The palette index that means "as in the previous frame".
pub(crate) const TRANSPARENT: u8 = 255;

/// An animated GIF being written.
pub(crate) struct GifWriter {
    out: Vec<u8>,
    width: u16,
    height: u16,
    /// The image as the previous frames left it (palette indices).
    shown: Vec<u8>,
    frames: usize,
    lzw: Lzw,
}

impl GifWriter {
    /// A GIF of `width` × `height` pixels on `palette` (at most 255
    /// colours: index 255 is kept for transparency) that loops forever.
    pub fn new(width: u16, height: u16, palette: &[[u8; 3]]) -> GifWriter {
        assert!(palette.len() <= 255, "at most 255 colours");
        let mut out = Vec::with_capacity(1 << 16);
        out.extend_from_slice(b"GIF89a");
        out.extend_from_slice(&width.to_le_bytes());
        out.extend_from_slice(&height.to_le_bytes());
        // A global colour table of 256 entries, 8 bits of colour resolution.
        out.extend_from_slice(&[0xF7, 0, 0]);
        for k in 0..256 {
            let c = palette.get(k).copied().unwrap_or([255, 255, 255]);
            out.extend_from_slice(&c);
        }
        // Loop forever (the NETSCAPE2.0 extension, loop count 0).
        out.extend_from_slice(&[0x21, 0xFF, 0x0B]);
        out.extend_from_slice(b"NETSCAPE2.0");
        out.extend_from_slice(&[0x03, 0x01, 0x00, 0x00, 0x00]);
        GifWriter {
            out,
            width,
            height,
            shown: vec![TRANSPARENT; width as usize * height as usize],
            frames: 0,
            lzw: Lzw::new(),
        }
    }

    /// Adds a frame: `pixels` are the palette indices of the whole image
    /// (row by row), shown for `delay_cs` centiseconds.
    pub fn frame(&mut self, pixels: &[u8], delay_cs: u16) {
        let (w, h) = (self.width as usize, self.height as usize);
        assert_eq!(pixels.len(), w * h, "a frame is the whole image");
        // The rectangle that changed (all of it for the first frame).
        let (mut x0, mut y0, mut x1, mut y1) = (w, h, 0, 0);
        for y in 0..h {
            let row = &pixels[y * w..(y + 1) * w];
            let old = &self.shown[y * w..(y + 1) * w];
            if row == old {
                continue;
            }
            let first = row.iter().zip(old).position(|(a, b)| a != b).unwrap_or(0);
            let last = w
                - 1
                - row
                    .iter()
                    .rev()
                    .zip(old.iter().rev())
                    .position(|(a, b)| a != b)
                    .unwrap_or(0);
            x0 = x0.min(first);
            x1 = x1.max(last + 1);
            y0 = y0.min(y);
            y1 = y1.max(y + 1);
        }
        if x0 >= x1 {
            // Nothing changed: one transparent pixel carries the delay.
            (x0, y0, x1, y1) = (0, 0, 1, 1);
        }
        let first = self.frames == 0;
        let mut data = Vec::with_capacity((x1 - x0) * (y1 - y0));
        for y in y0..y1 {
            for x in x0..x1 {
                let i = y * w + x;
                let p = pixels[i];
                data.push(if !first && p == self.shown[i] {
                    TRANSPARENT
                } else {
                    p
                });
                self.shown[i] = p;
            }
        }
        // Graphic control: do not dispose, transparency on, the delay.
        let packed = (1 << 2) | u8::from(!first);
        self.out.extend_from_slice(&[0x21, 0xF9, 0x04, packed]);
        self.out.extend_from_slice(&delay_cs.to_le_bytes());
        self.out.extend_from_slice(&[TRANSPARENT, 0x00]);
        // Image descriptor: the rectangle, no local colour table.
        self.out.push(0x2C);
        for v in [x0, y0, x1 - x0, y1 - y0] {
            self.out.extend_from_slice(&(v as u16).to_le_bytes());
        }
        self.out.push(0x00);
        self.out.push(8);
        self.lzw.encode(&data, &mut self.out);
        self.frames += 1;
    }

    /// The finished file.
    pub fn finish(mut self) -> Vec<u8> {
        self.out.push(0x3B);
        self.out
    }
}

/// The LZW coder with its string table: (prefix code, next byte) → code,
/// by open addressing.
struct Lzw {
    keys: Vec<u32>,
    codes: Vec<u16>,
}

const CLEAR: u16 = 256;
const END: u16 = 257;
/// The largest code GIF allows, plus one.
const MAX_CODES: u16 = 4096;
const TABLE: usize = 8192;
const EMPTY: u32 = u32::MAX;

/// Codes packed least significant bit first into data sub-blocks of at most 255 bytes.
struct Bits<'a> {
    out: &'a mut Vec<u8>,
    acc: u32,
    n: u32,
    block: Vec<u8>,
}

impl Bits<'_> {
    fn put(&mut self, code: u16, width: u32) {
        self.acc |= (code as u32) << self.n;
        self.n += width;
        while self.n >= 8 {
            self.byte(self.acc as u8);
            self.acc >>= 8;
            self.n -= 8;
        }
    }

    fn byte(&mut self, b: u8) {
        self.block.push(b);
        if self.block.len() == 255 {
            self.flush_block();
        }
    }

    fn flush_block(&mut self) {
        if !self.block.is_empty() {
            self.out.push(self.block.len() as u8);
            self.out.extend_from_slice(&self.block);
            self.block.clear();
        }
    }

    fn finish(mut self) {
        if self.n > 0 {
            self.byte(self.acc as u8);
        }
        self.flush_block();
        self.out.push(0);
    }
}

impl Lzw {
    fn new() -> Lzw {
        Lzw {
            keys: vec![EMPTY; TABLE],
            codes: vec![0; TABLE],
        }
    }

    fn clear(&mut self) {
        self.keys.fill(EMPTY);
    }

    fn slot(&self, key: u32) -> usize {
        let mut i = (key.wrapping_mul(0x9E37_79B1) >> 19) as usize & (TABLE - 1);
        while self.keys[i] != EMPTY && self.keys[i] != key {
            i = (i + 1) & (TABLE - 1);
        }
        i
    }

    /// `data` (8-bit indices) as GIF image data sub-blocks, appended to `out`.
    fn encode(&mut self, data: &[u8], out: &mut Vec<u8>) {
        let mut bits = Bits {
            out,
            acc: 0,
            n: 0,
            block: Vec::with_capacity(255),
        };
        self.clear();
        let mut width = 9u32;
        let mut next = END + 1;
        bits.put(CLEAR, width);
        let Some((&first, rest)) = data.split_first() else {
            bits.put(END, width);
            bits.finish();
            return;
        };
        let mut prefix = first as u16;
        for &b in rest {
            let key = (prefix as u32) << 8 | b as u32;
            let i = self.slot(key);
            if self.keys[i] == key {
                prefix = self.codes[i];
                continue;
            }
            bits.put(prefix, width);
            // The decoder, one code behind, widens once it has this many.
            if next >= (1 << width) && width < 12 {
                width += 1;
            }
            if next < MAX_CODES - 1 {
                self.keys[i] = key;
                self.codes[i] = next;
                next += 1;
            } else {
                bits.put(CLEAR, width);
                self.clear();
                width = 9;
                next = END + 1;
            }
            prefix = b as u16;
        }
        bits.put(prefix, width);
        if next >= (1 << width) && width < 12 {
            width += 1;
        }
        bits.put(END, width);
        bits.finish();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::AnimationDecoder;

    fn decode(gif: &[u8]) -> Vec<(Vec<[u8; 4]>, u32)> {
        let d = image::codecs::gif::GifDecoder::new(std::io::Cursor::new(gif)).unwrap();
        d.into_frames()
            .map(|f| {
                let f = f.unwrap();
                let (n, den) = f.delay().numer_denom_ms();
                let px = f.buffer().pixels().map(|p| p.0).collect();
                (px, n / den)
            })
            .collect()
    }

    /// A deterministic mess of pixels: runs, noise, all 255 colours.
    fn pixels(w: usize, h: usize, seed: u32) -> Vec<u8> {
        let mut x = seed.wrapping_mul(2_654_435_761).wrapping_add(1);
        (0..w * h)
            .map(|i| {
                x ^= x << 13;
                x ^= x >> 17;
                x ^= x << 5;
                if (i / 97) % 3 == 0 {
                    (x % 255) as u8
                } else {
                    ((i / 40) % 7) as u8
                }
            })
            .collect()
    }

    #[test]
    fn frames_decode_to_what_was_written() {
        let palette: Vec<[u8; 3]> = (0..255u32)
            .map(|k| [k as u8, (k * 7 % 256) as u8, (255 - k) as u8])
            .collect();
        let (w, h) = (173usize, 91usize);
        let mut g = GifWriter::new(w as u16, h as u16, &palette);
        let mut frames = vec![pixels(w, h, 1)];
        // A small change, no change, a large change, a change in one corner pixel.
        let mut f = frames[0].clone();
        for y in 20..40 {
            for x in 50..70 {
                f[y * w + x] = 3;
            }
        }
        frames.push(f.clone());
        frames.push(f.clone());
        frames.push(pixels(w, h, 2));
        let mut f = frames[3].clone();
        f[w * h - 1] = f[w * h - 1].wrapping_add(1) % 255;
        frames.push(f);
        for (k, f) in frames.iter().enumerate() {
            g.frame(f, 10 + k as u16);
        }
        let gif = g.finish();
        assert_eq!(&gif[..6], b"GIF89a");
        let decoded = decode(&gif);
        assert_eq!(decoded.len(), frames.len());
        for (k, (f, (px, delay_ms))) in frames.iter().zip(&decoded).enumerate() {
            assert_eq!(*delay_ms, 100 + 10 * k as u32);
            for (i, (&idx, p)) in f.iter().zip(px).enumerate() {
                let c = palette[idx as usize];
                assert_eq!([c[0], c[1], c[2], 255], *p, "frame {k} pixel {i}");
            }
        }
    }

    #[test]
    fn long_uniform_and_random_data_round_trip() {
        // Enough data to fill the code table many times over, both ways.
        let palette: Vec<[u8; 3]> = (0..255u32).map(|k| [k as u8, 0, 0]).collect();
        for (w, h, seed) in [(1000, 700, 0), (640, 480, 7)] {
            let data = if seed == 0 {
                vec![5u8; w * h]
            } else {
                pixels(w, h, seed)
            };
            let mut g = GifWriter::new(w as u16, h as u16, &palette);
            g.frame(&data, 10);
            let decoded = decode(&g.finish());
            assert!(data
                .iter()
                .zip(&decoded[0].0)
                .all(|(&i, p)| p[0] == i && p[3] == 255));
        }
    }
}
