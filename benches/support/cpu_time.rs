//! A criterion [`Measurement`] of the benchmark thread's CPU time, which stays meaningful on a
//! machine shared with other jobs (wall time there also counts the waits for a core).

use criterion::measurement::{Measurement, ValueFormatter, WallTime};

/// CPU time of the calling thread in nanoseconds (POSIX `CLOCK_THREAD_CPUTIME_ID`, which
/// counts the running slice too, so short iterations are timed); wall time elsewhere.
pub struct CpuTime;

static WALL: WallTime = WallTime;

fn thread_cpu_ns() -> Option<u64> {
    let s = mottle::trace::thread_cpu_seconds();
    s.is_finite().then(|| (s * 1e9).round() as u64)
}

impl Measurement for CpuTime {
    type Intermediate = (Option<u64>, std::time::Instant);
    type Value = u64;
    fn start(&self) -> Self::Intermediate {
        (thread_cpu_ns(), std::time::Instant::now())
    }
    fn end(&self, (cpu, wall): Self::Intermediate) -> u64 {
        match (cpu, thread_cpu_ns()) {
            (Some(a), Some(b)) => b - a,
            _ => wall.elapsed().as_nanos() as u64,
        }
    }
    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }
    fn zero(&self) -> u64 {
        0
    }
    fn to_f64(&self, v: &u64) -> f64 {
        *v as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        WALL.formatter() // nanoseconds, like wall time
    }
}
