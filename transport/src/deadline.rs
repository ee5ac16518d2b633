//! Absolute deadlines on the monotonic clock.
//!
//! A loop that sleeps for "1 ms" after its work drifts by its work and its wake-up latency every
//! period; one that sleeps until `start + k T` does not. `clock_nanosleep` with `TIMER_ABSTIME`
//! holds 1000.0 Hz here, where epoll-based waits round up to whole milliseconds.

/// Monotonic time in nanoseconds.
pub fn now_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; CLOCK_MONOTONIC always exists on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// Sleeps until the monotonic clock reads `deadline_ns` (returns at once if it has passed).
pub fn sleep_until(deadline_ns: u64) {
    let ts = libc::timespec {
        tv_sec: (deadline_ns / 1_000_000_000) as libc::time_t,
        tv_nsec: (deadline_ns % 1_000_000_000) as libc::c_long,
    };
    loop {
        // SAFETY: `ts` is a valid timespec; a null remainder is allowed with TIMER_ABSTIME.
        let r = unsafe {
            libc::clock_nanosleep(
                libc::CLOCK_MONOTONIC,
                libc::TIMER_ABSTIME,
                &ts,
                std::ptr::null_mut(),
            )
        };
        if r != libc::EINTR {
            break;
        }
    }
}

/// Asks for 1 ns timer slack (the default 50 us would be added to every wake-up).
pub fn tighten_timer_slack() {
    // SAFETY: PR_SET_TIMERSLACK takes a plain integer; failure only leaves the default.
    unsafe { libc::prctl(libc::PR_SET_TIMERSLACK, 1 as libc::c_ulong, 0, 0, 0) };
}

/// The first deadline of a loop: the next multiple of `period_ns` of the monotonic clock (one
/// full period ahead), plus `phase_ns`. The monotonic clock is the same for every process, so
/// loops started this way share one grid: the plant at phase 0, the controllers a fixed fraction
/// of a period later, without any message synchronising them.
pub fn aligned_start(period_ns: u64, phase_ns: u64) -> u64 {
    let now = now_ns();
    (now / period_ns + 2) * period_ns + phase_ns
}
