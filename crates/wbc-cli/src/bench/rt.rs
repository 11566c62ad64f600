//! Real-time setup of the bench thread: CPU pinning, locked memory,
//! SCHED_FIFO. Each one that the system refuses gives a warning naming what
//! is missing; none of them stops the bench.

use serde::Serialize;

/// What was asked and what was granted.
#[derive(Debug, Default, Clone, Serialize)]
pub struct RtReport {
    /// The CPU the thread runs on, if pinning succeeded.
    pub cpu: Option<usize>,
    /// Whether all memory is locked.
    pub mlock: bool,
    /// The SCHED_FIFO priority, if granted.
    pub fifo: Option<i32>,
    /// One line per refused request.
    pub warnings: Vec<String>,
}

fn last_os_error() -> std::io::Error {
    std::io::Error::last_os_error()
}

/// Sets the calling thread's timer slack to 1 ns, so that its sleeps end
/// when asked (the default slack of a normal thread is 50 us; real-time
/// threads have none). Needs no privilege.
pub fn tighten_timer_slack(report: &mut RtReport) {
    // SAFETY: PR_SET_TIMERSLACK takes one integer argument.
    let result = unsafe { libc::prctl(libc::PR_SET_TIMERSLACK, 1 as libc::c_ulong, 0, 0, 0) };
    if result != 0 {
        report.warnings.push(format!(
            "could not reduce the timer slack ({}); sleeps may end up to 50 us late",
            last_os_error()
        ));
    }
}

/// Pins the calling thread to `cpu`.
pub fn pin_to_cpu(cpu: usize, report: &mut RtReport) {
    let max = 8 * std::mem::size_of::<libc::cpu_set_t>();
    if cpu >= max {
        report
            .warnings
            .push(format!("--cpu {cpu}: CPU numbers go up to {}", max - 1));
        return;
    }
    // SAFETY: cpu_set_t is plain data; zeroed is the empty set, and `cpu` is
    // below the set's capacity (checked above).
    let result = unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        libc::CPU_SET(cpu, &mut set);
        libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set)
    };
    if result == 0 {
        report.cpu = Some(cpu);
    } else {
        let online = std::thread::available_parallelism().map_or(0, |n| n.get());
        report.warnings.push(format!(
            "--cpu {cpu}: could not pin the bench thread ({}); this machine lets it \
             run on {online} CPU(s), numbered from 0",
            last_os_error()
        ));
    }
}

/// Locks the process's current and future memory, then touches some stack
/// so that its pages are resident before the loop starts.
pub fn lock_memory(report: &mut RtReport) {
    // SAFETY: mlockall takes flags only.
    let result = unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) };
    if result == 0 {
        report.mlock = true;
        prefault_stack();
    } else {
        report.warnings.push(format!(
            "--mlock: mlockall refused ({}); it needs CAP_IPC_LOCK or a large enough \
             RLIMIT_MEMLOCK (ulimit -l); memory stays unlocked",
            last_os_error()
        ));
    }
}

#[inline(never)]
fn prefault_stack() {
    let mut buf = [0u8; 256 * 1024];
    std::hint::black_box(&mut buf);
}

/// Switches the calling thread to SCHED_FIFO at `priority` (1-99).
pub fn set_fifo(priority: i32, report: &mut RtReport) {
    let param = libc::sched_param {
        sched_priority: priority,
    };
    // SAFETY: `param` is a valid sched_param; pid 0 is the calling thread.
    let result = unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) };
    if result == 0 {
        report.fifo = Some(priority);
    } else {
        report.warnings.push(format!(
            "--fifo {priority}: SCHED_FIFO refused ({}); it needs CAP_SYS_NICE or an \
             rtprio limit of at least {priority} (ulimit -r); running with the normal scheduler",
            last_os_error()
        ));
    }
}
