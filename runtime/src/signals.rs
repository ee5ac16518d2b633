//! SIGINT and SIGTERM: the process keeps running and remembers which one came first, so that
//! the run can finish its files, say in `summary.json` what stopped it, and exit with 130 or
//! 143 (`sim::exit_status`).

use std::sync::atomic::{AtomicI32, Ordering};

/// The first stop signal received (0: none).
static SIGNAL: AtomicI32 = AtomicI32::new(0);

extern "C" fn on_signal(sig: libc::c_int) {
    // An atomic compare-exchange is async-signal-safe; the first signal wins.
    let _ = SIGNAL.compare_exchange(0, sig, Ordering::SeqCst, Ordering::SeqCst);
}

/// Installs the handler for SIGINT and SIGTERM (system calls restart after it).
pub fn install() -> std::io::Result<()> {
    for sig in [libc::SIGINT, libc::SIGTERM] {
        // SAFETY: a zeroed sigaction is valid; the handler only touches an atomic.
        unsafe {
            let mut act: libc::sigaction = std::mem::zeroed();
            act.sa_sigaction = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
            act.sa_flags = libc::SA_RESTART;
            libc::sigemptyset(&mut act.sa_mask);
            if libc::sigaction(sig, &act, std::ptr::null_mut()) != 0 {
                return Err(std::io::Error::last_os_error());
            }
        }
    }
    Ok(())
}

/// The first stop signal received, if any.
pub fn received() -> Option<i32> {
    match SIGNAL.load(Ordering::Relaxed) {
        0 => None,
        s => Some(s),
    }
}

/// Whether a stop signal came.
pub fn stopped() -> bool {
    SIGNAL.load(Ordering::Relaxed) != 0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_signal_is_kept_and_the_process_lives_on() {
        install().expect("handlers");
        assert_eq!(received(), None);
        // SAFETY: raise(3) on this process, whose handler was just installed.
        unsafe { libc::raise(libc::SIGTERM) };
        unsafe { libc::raise(libc::SIGINT) };
        assert_eq!(received(), Some(libc::SIGTERM));
        assert!(stopped());
    }
}
