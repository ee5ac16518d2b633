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

/// Overrun policy of every periodic loop: `next` is the deadline of the loop's next period and
/// `now` the clock after its last one. A deadline passed by less than a period still runs (late,
/// at once); deadlines passed by a whole period or more are skipped, not replayed back to back:
/// a replayed period would act on an input that is no longer the newest and push every later
/// period off its grid. Returns the deadline to sleep until and how many periods were skipped.
pub fn skip_missed(next: u64, period_ns: u64, now: u64) -> (u64, u64) {
    let late = now.saturating_sub(next);
    if period_ns == 0 || late < period_ns {
        return (next, 0);
    }
    let missed = late / period_ns;
    (next + missed * period_ns, missed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn on_time_and_slightly_late_periods_run_whole_missed_periods_are_skipped() {
        let t = 1_000_000;
        // Ahead of the deadline, or late by less than a period: nothing skipped.
        assert_eq!(skip_missed(10 * t, t, 9 * t), (10 * t, 0));
        assert_eq!(skip_missed(10 * t, t, 10 * t + t - 1), (10 * t, 0));
        // One whole period late: that deadline is gone, the next one is 1 ns away.
        assert_eq!(skip_missed(10 * t, t, 11 * t), (11 * t, 1));
        // A 100 ms stall of a 1 kHz loop: 100 periods skipped, the grid kept.
        let (next, skipped) = skip_missed(10 * t, t, 110 * t + t / 3);
        assert_eq!((next, skipped), (110 * t, 100));
        assert_eq!(next % t, 0);
    }
}
