//! The last stage: with anti-aliasing, each block of linear samples becomes one pixel, and
//! only then is it encoded (sRGB averages light, not encoded values).

use crate::color::Encoding;
use crate::output::{reuse_buffer, Image};
use rayon::prelude::*;

/// Each `k x k` block of `samples` to one pixel of `out`: the mean of its linear 8-bit
/// values, rounded (or, for sRGB, the mean encoded), rows in parallel.
pub(crate) fn downsample(samples: &Image, k: u32, encoding: Encoding, out: &mut Image) {
    let (k, sw) = (k as usize, samples.width as usize);
    let (width, height) = (samples.width / k as u32, samples.height / k as u32);
    let w = width as usize;
    let n = (k * k) as u32;
    let mut data = reuse_buffer(out, w * height as usize * 3);
    data.par_chunks_mut(w * 3).enumerate().for_each(|(y, row)| {
        let mut sums = vec![0u32; w * 3];
        for sy in y * k..(y + 1) * k {
            let src = &samples.data[sy * sw * 3..(sy + 1) * sw * 3];
            for (x, sum) in sums.chunks_exact_mut(3).enumerate() {
                for px in src[x * k * 3..(x + 1) * k * 3].chunks_exact(3) {
                    sum[0] += u32::from(px[0]);
                    sum[1] += u32::from(px[1]);
                    sum[2] += u32::from(px[2]);
                }
            }
        }
        for (out, sum) in row.chunks_exact_mut(3).zip(sums.chunks_exact(3)) {
            let rgb = match encoding {
                Encoding::Linear => [0, 1, 2].map(|i| ((sum[i] + n / 2) / n) as u8),
                Encoding::Srgb => {
                    let mean = |i: usize| sum[i] as f32 / (255 * n) as f32;
                    encoding.encode(glam::Vec3::new(mean(0), mean(1), mean(2)))
                }
            };
            out.copy_from_slice(&rgb);
        }
    });
    *out = Image { width, height, data };
}
