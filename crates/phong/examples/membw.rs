//! Memory bandwidth of this machine, for the physical-limit estimate of a frame (issue 4):
//! the best of 5 fills (write) and copies (read + write) of 512 MiB, on 1 and 2 threads.
//! `cargo run --release --example membw`

use std::time::Instant;

fn main() {
    let n = 512 << 20; // 512 MiB per buffer
    for threads in [1usize, 2] {
        let mut src = vec![1u8; n];
        let mut dst = vec![0u8; n];
        let mut best_fill = f64::MAX;
        let mut best_copy = f64::MAX;
        for rep in 0..5 {
            let t = Instant::now();
            std::thread::scope(|s| {
                for chunk in dst.chunks_mut(n / threads) {
                    s.spawn(move || chunk.fill(rep as u8));
                }
            });
            best_fill = best_fill.min(t.elapsed().as_secs_f64());
            let t = Instant::now();
            std::thread::scope(|s| {
                for (d, sr) in dst.chunks_mut(n / threads).zip(src.chunks(n / threads)) {
                    s.spawn(move || d.copy_from_slice(sr));
                }
            });
            best_copy = best_copy.min(t.elapsed().as_secs_f64());
            src[rep] = rep as u8;
        }
        println!(
            "{threads} threads: fill (write) {:.1} GB/s, copy (read+write) {:.1} GB/s",
            n as f64 / best_fill / 1e9,
            2.0 * n as f64 / best_copy / 1e9
        );
        std::hint::black_box(&dst);
    }
}
