//! The CPU time of the calling thread: what a worker spent computing, as opposed to wall time,
//! which also counts the time the thread waited for a core (on a loaded machine, much more).

/// Seconds of CPU time the calling thread has used so far (user + system), from the POSIX
/// per-thread clock `CLOCK_THREAD_CPUTIME_ID`. Differences of two readings on the same thread
/// time a piece of work.
#[cfg(unix)]
pub fn thread_cpu_seconds() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; the clock id is a constant POSIX defines.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    if rc != 0 {
        return f64::NAN;
    }
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// Without a per-thread CPU clock the time is not known (NaN): reported as unknown, not made up.
#[cfg(not(unix))]
pub fn thread_cpu_seconds() -> f64 {
    f64::NAN
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn busy_work_uses_cpu_time_and_sleep_does_not() {
        let t0 = thread_cpu_seconds();
        let mut x = 1u64;
        for i in 0..20_000_000u64 {
            x = std::hint::black_box(x.wrapping_mul(6364136223846793005).wrapping_add(i));
        }
        let t1 = thread_cpu_seconds();
        std::thread::sleep(std::time::Duration::from_millis(200));
        let t2 = thread_cpu_seconds();
        assert!(t1 > t0, "{t0} → {t1}");
        assert!(t2 - t1 < 0.05, "sleeping 0.2 s used {} s of CPU", t2 - t1);
    }
}
