//! Ctrl-C (SIGINT) and SIGTERM ask the running command to stop: the bench
//! ends its loop and reports, `wbc run` stops its runs at the next step and
//! finishes their logs. A second signal ends the process at once (the logs are
//! then still readable up to their last flush).

use std::sync::atomic::{AtomicBool, Ordering};

static STOP: AtomicBool = AtomicBool::new(false);

extern "C" fn on_signal(_: libc::c_int) {
    STOP.store(true, Ordering::SeqCst);
}

/// The flag the handlers set.
pub fn stop_flag() -> &'static AtomicBool {
    &STOP
}

/// Installs the handlers (once per process is enough; again is harmless).
pub fn install() {
    for signal in [libc::SIGINT, libc::SIGTERM] {
        // SAFETY: a zeroed sigaction is valid; the handler only stores to an
        // atomic, which is async-signal-safe; SA_RESETHAND restores the
        // default action, so a second signal terminates.
        unsafe {
            let mut action: libc::sigaction = std::mem::zeroed();
            action.sa_sigaction = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
            action.sa_flags = libc::SA_RESETHAND;
            libc::sigemptyset(&mut action.sa_mask);
            libc::sigaction(signal, &action, std::ptr::null_mut());
        }
    }
}
