//! Texture images, PNG (the `png` crate) and JPEG (`zune-jpeg`, with the `formats` feature),
//! decoded to 8-bit RGB. Alpha is dropped (phong draws opaque surfaces), 16-bit channels
//! keep their high byte, grey and palette images become RGB. The size is checked from the
//! header before any texel is decoded, so a hostile 65535 x 65535 header costs nothing.

use crate::texture::{Texture, MAX_SIDE, MAX_TEXELS};

/// The most texels all the images of one model may have together: a file naming a thousand
/// large images is refused image by image once they are spent (256 MB of level 0).
pub(crate) const MODEL_TEXELS: u64 = MAX_TEXELS;

/// Whether a side pair fits a texture ([`Texture::from_rgb8`]'s limits) and what is left of
/// the model's `budget` of texels, asked before decoding; it takes them from the budget.
fn check_size(width: u32, height: u32, budget: &mut u64) -> Result<(), String> {
    if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE {
        return Err(format!("an image of {width} x {height}; a texture is 1 to {MAX_SIDE} on a side"));
    }
    let texels = u64::from(width) * u64::from(height);
    if texels > MAX_TEXELS {
        return Err(format!("an image of {width} x {height}, over {MAX_TEXELS} texels"));
    }
    if texels > *budget {
        return Err(format!(
            "an image of {width} x {height}, past the model's budget of {MODEL_TEXELS} texels for all its images"
        ));
    }
    *budget -= texels;
    Ok(())
}

/// The texture in `bytes`, a PNG or JPEG file by its signature; `name` names it. Its texels
/// come out of `budget` (the model's, [`MODEL_TEXELS`] at first).
///
/// # Errors
/// What is wrong, in words: not PNG or JPEG, too large, or malformed.
pub(crate) fn decode(bytes: &[u8], name: &str, budget: &mut u64) -> Result<Texture, String> {
    let (width, height, rgb) = if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        decode_png(bytes, budget)?
    } else if bytes.starts_with(&[0xFF, 0xD8, 0xFF]) {
        decode_jpeg(bytes, budget)?
    } else {
        return Err("not a PNG or JPEG image".into());
    };
    Texture::from_rgb8(name, width, height, &rgb).map_err(|e| e.0)
}

fn decode_png(bytes: &[u8], budget: &mut u64) -> Result<(u32, u32, Vec<u8>), String> {
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    // Palette to RGB, grey below 8 bits to 8, 16 bits to 8.
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    decoder.set_limits(png::Limits { bytes: 4 * MAX_TEXELS as usize + (1 << 20) });
    let mut reader = decoder.read_info().map_err(|e| format!("a PNG image: {e}"))?;
    let (width, height) = (reader.info().width, reader.info().height);
    check_size(width, height, budget)?;
    let size = reader.output_buffer_size().ok_or("a PNG image too large to decode")?;
    let mut buf = vec![0u8; size];
    let frame = reader.next_frame(&mut buf).map_err(|e| format!("a PNG image: {e}"))?;
    let (color, depth) = reader.output_color_type();
    if depth != png::BitDepth::Eight {
        return Err(format!("a PNG image of {depth:?}-bit samples after expansion"));
    }
    let data = &buf[..frame.buffer_size()];
    let stride = frame.line_size;
    let channels = match color {
        png::ColorType::Grayscale => 1,
        png::ColorType::GrayscaleAlpha => 2,
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        png::ColorType::Indexed => return Err("a PNG palette image that did not expand".into()),
    };
    let mut rgb = Vec::with_capacity(3 * width as usize * height as usize);
    for row in data.chunks(stride).take(height as usize) {
        for px in row.chunks_exact(channels).take(width as usize) {
            match channels {
                1 | 2 => rgb.extend_from_slice(&[px[0]; 3]),
                _ => rgb.extend_from_slice(&px[..3]),
            }
        }
    }
    Ok((width, height, rgb))
}

#[cfg(feature = "formats")]
fn decode_jpeg(bytes: &[u8], budget: &mut u64) -> Result<(u32, u32, Vec<u8>), String> {
    use zune_jpeg::zune_core::{bytestream::ZCursor, colorspace::ColorSpace, options::DecoderOptions};
    let options = DecoderOptions::default()
        .set_max_width(MAX_SIDE as usize)
        .set_max_height(MAX_SIDE as usize)
        .jpeg_set_out_colorspace(ColorSpace::RGB);
    let mut decoder = zune_jpeg::JpegDecoder::new_with_options(ZCursor::new(bytes), options);
    decoder.decode_headers().map_err(|e| format!("a JPEG image: {e}"))?;
    let info = decoder.info().ok_or("a JPEG image without a frame header")?;
    let (width, height) = (u32::from(info.width), u32::from(info.height));
    check_size(width, height, budget)?;
    let rgb = decoder.decode().map_err(|e| format!("a JPEG image: {e}"))?;
    if rgb.len() != 3 * width as usize * height as usize {
        return Err(format!("a JPEG image that decoded to {} bytes for {width} x {height}", rgb.len()));
    }
    Ok((width, height, rgb))
}

#[cfg(not(feature = "formats"))]
fn decode_jpeg(_: &[u8], _: &mut u64) -> Result<(u32, u32, Vec<u8>), String> {
    Err("a JPEG image, which this build reads only with the `formats` feature".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A whole model's budget of texels.
    fn budget() -> u64 {
        MODEL_TEXELS
    }

    /// A PNG of `w x h` pixels of `color` type, each pixel's bytes `f(x, y)`.
    pub(crate) fn png(w: u32, h: u32, color: png::ColorType, f: impl Fn(u32, u32) -> Vec<u8>) -> Vec<u8> {
        let mut out = Vec::new();
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(color);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().unwrap();
        let pixels: Vec<u8> = (0..h).flat_map(|y| (0..w).flat_map(|x| f(x, y)).collect::<Vec<u8>>()).collect();
        writer.write_image_data(&pixels).unwrap();
        drop(writer);
        out
    }

    #[test]
    fn png_colour_types_become_rgb() {
        let grey = png(3, 2, png::ColorType::Grayscale, |x, y| vec![(10 * x + 100 * y) as u8]);
        let t = decode(&grey, "grey", &mut budget()).unwrap();
        assert_eq!(t.size(), (3, 2));
        let rgba = png(2, 2, png::ColorType::Rgba, |x, y| vec![x as u8 * 200, y as u8 * 100, 7, 0]);
        let t = decode(&rgba, "rgba", &mut budget()).unwrap();
        assert_eq!(t.size(), (2, 2));
        let s = t.sampler(crate::Encoding::Linear);
        // Texel (1, 1), alpha 0 and all: its colour as stored.
        let c = s.sample(glam::Vec2::new(0.75, 0.75), glam::Vec2::ZERO, glam::Vec2::ZERO);
        assert_eq!(c, glam::Vec3::new(200.0, 100.0, 7.0) / 255.0);
    }

    #[cfg(feature = "formats")]
    #[test]
    fn a_jpeg_decodes_to_its_colour() {
        // 16 x 8 of (200, 120, 40), written by Pillow at quality 95.
        let t = decode(include_bytes!("../../tests/data/solid.jpg"), "solid.jpg", &mut budget()).unwrap();
        assert_eq!(t.size(), (16, 8));
        let c = t.mean(crate::Encoding::Linear) * 255.0;
        assert!((c - glam::Vec3::new(200.0, 120.0, 40.0)).abs().max_element() <= 3.0, "{c}");
    }

    #[test]
    fn broken_and_hostile_images_are_errors() {
        assert!(decode(b"GIF89a", "x", &mut budget()).unwrap_err().contains("not a PNG or JPEG"));
        let good = png(4, 4, png::ColorType::Rgb, |_, _| vec![1, 2, 3]);
        for cut in [8, 20, 40, good.len() - 13] {
            assert!(decode(&good[..cut], "cut", &mut budget()).is_err(), "cut at {cut}");
        }
        // A header claiming 20000 x 20000 is refused before decoding.
        let mut big = good.clone();
        big[16..20].copy_from_slice(&20000u32.to_be_bytes());
        big[20..24].copy_from_slice(&20000u32.to_be_bytes());
        assert!(decode(&big, "big", &mut budget()).is_err());
        assert!(decode(&[0xFF, 0xD8, 0xFF, 0xE0, 0, 16], "jpeg", &mut budget()).is_err());
        // The model's budget: a 4 x 4 image leaves 16 fewer texels; one past what is left
        // is refused before decoding.
        let mut budget = 20;
        assert!(decode(&good, "a", &mut budget).is_ok());
        assert_eq!(budget, 4);
        assert!(decode(&good, "b", &mut budget).unwrap_err().contains("budget"));
    }
}
