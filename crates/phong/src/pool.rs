//! The frame's threads: while a frame is drawn, the pool's other threads keep looking for its
//! work instead of sleeping between its stages.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Keeps the pool's other threads awake and looking for the frame's work until `done`.
///
/// A rayon thread with nothing to do sleeps after some 30 rounds of looking (tens of us),
/// and a frame has gaps that long: between its stages, and where one thread finishes its
/// share before the other. Each sleep costs a wake-up when work comes (a system call and
/// the wake-up's delay, in these VMs tens of us). Here each other thread runs one job that
/// takes the frame's work as it comes (`rayon::yield_now`) and otherwise spins
/// (docs/perf-notes.md, "Keeping the threads awake").
///
/// When frames are drawn in parallel (a batch of files, a contact sheet's cells), the
/// keepers take the other frames' work too. A keeper gives up after 1 ms with nothing to
/// take, so that no nesting of frames can hold a thread in it for long.
pub(crate) fn keep_awake<'s>(s: &rayon::Scope<'s>, done: &'s AtomicBool) {
    let here = rayon::current_thread_index();
    s.spawn_broadcast(move |_, thread| {
        if Some(thread.index()) == here {
            return;
        }
        let mut idle_since: Option<Instant> = None;
        while !done.load(Ordering::Acquire) {
            if rayon::yield_now() == Some(rayon::Yield::Executed) {
                idle_since = None;
            } else if idle_since.get_or_insert_with(Instant::now).elapsed() > KEEP_AWAKE_IDLE {
                return;
            } else {
                std::hint::spin_loop();
            }
        }
    });
}

/// How long [`keep_awake`]'s threads wait with nothing to take before they give up.
const KEEP_AWAKE_IDLE: Duration = Duration::from_millis(1);
