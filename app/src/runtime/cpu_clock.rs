//! CPU time spent by the calling thread: what a step costs, apart from the
//! time it waited for a core (wall clocks include preemption, which on a
//! shared 2-core machine dominates a p99). And the thread's priority, so
//! that helper threads can yield the cores to the work being timed.

/// The calling thread's CPU time so far, ns (`CLOCK_THREAD_CPUTIME_ID`).
pub fn thread_cpu_ns() -> u64 {
    let mut now = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: `now` is a live timespec for the call to fill.
    let ok = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &raw mut now) } == 0;
    if !ok {
        return 0;
    }
    u64::try_from(now.tv_sec)
        .unwrap_or(0)
        .saturating_mul(1_000_000_000)
        .saturating_add(u64::try_from(now.tv_nsec).unwrap_or(0))
}

/// The calling thread's CPU time so far, s.
pub fn thread_cpu_s() -> f64 {
    thread_cpu_ns() as f64 / 1e9
}

/// Lowers the calling thread's priority to `niceness` (Linux threads each
/// have their own; 0 is the default, 19 the lowest). Raising it back needs
/// privileges, so this is one-way. Returns whether the kernel took it.
pub fn lower_thread_priority(niceness: i32) -> bool {
    // SAFETY: plain syscalls on this thread's own id; no memory is passed.
    unsafe {
        let tid = libc::gettid();
        libc::setpriority(libc::PRIO_PROCESS, tid as libc::id_t, niceness) == 0
    }
}

/// Runs `step` and returns its output and the CPU µs this thread spent on it.
pub fn cpu_timed<R>(step: impl FnOnce() -> R) -> (R, f64) {
    let start = thread_cpu_ns();
    let out = step();
    (out, thread_cpu_ns().saturating_sub(start) as f64 / 1e3)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_thread_lowers_only_its_own_priority() {
        let niceness = |tid: libc::pid_t| {
            let stat = std::fs::read_to_string(format!("/proc/self/task/{tid}/stat")).unwrap();
            let after_name = stat.rsplit_once(')').unwrap().1.to_string();
            after_name.split_whitespace().nth(16).unwrap().parse::<i32>().unwrap()
        };
        // SAFETY: reads this thread's id.
        let main = unsafe { libc::gettid() };
        let before = niceness(main);
        let lower = (before + 5).min(19);
        let helper = std::thread::spawn(move || {
            assert!(lower_thread_priority(lower));
            // SAFETY: as above.
            niceness(unsafe { libc::gettid() })
        })
        .join()
        .unwrap();
        assert_eq!(helper, lower);
        assert_eq!(niceness(main), before, "the caller's thread keeps its priority");
    }

    #[test]
    fn busy_work_costs_cpu_and_sleeping_costs_almost_none() {
        let (sum, busy_us) = cpu_timed(|| (0..3_000_000u64).fold(0u64, |a, x| a.wrapping_add(x * x)));
        assert!(sum > 0);
        assert!(busy_us > 100.0, "{busy_us} µs");
        let ((), asleep_us) = cpu_timed(|| std::thread::sleep(std::time::Duration::from_millis(50)));
        assert!(asleep_us < 25_000.0, "a 50 ms sleep cost {asleep_us} µs of CPU");
    }
}
