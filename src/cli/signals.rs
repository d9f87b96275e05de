//! SIGINT and SIGTERM: the first one sets the render's [`StopFlag`] (the renderer stops at the
//! next pixel, removes its temporary files and the command exits with 128 + the signal number:
//! 130 for SIGINT, 143 for SIGTERM); a second one ends the process at once (signal-hook's
//! conditional shutdown). A [`Watchdog`] covers the phases that do not look at the flag (the
//! scene load and BVH build, a long `fsync` of a large cube): if the command is still running
//! [`GRACE`] after the first signal, it removes this process's temporary files from the output
//! folder and exits itself — unless the final renames already happened.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use mottle::render::{CommitState, StopFlag, remove_stale_temps, signal_name};
use signal_hook::consts::{SIGINT, SIGTERM};

/// How long after a stop request the command may take to end on its own.
pub const GRACE: Duration = Duration::from_millis(400);
/// How often the watchdog looks at the flag.
const POLL: Duration = Duration::from_millis(20);

static STOP: OnceLock<StopFlag> = OnceLock::new();

/// The process's stop flag, with the signal handlers installed on first use.
pub fn stop_flag() -> StopFlag {
    STOP.get_or_init(|| {
        let stop = StopFlag::new();
        let armed = Arc::new(AtomicBool::new(false));
        for sig in [SIGINT, SIGTERM] {
            // Order matters: the shutdown is registered first, so it sees `armed` as the
            // previous signal left it (signal-hook's double Ctrl-C recipe).
            let installed = signal_hook::flag::register_conditional_shutdown(
                sig,
                128 + sig,
                Arc::clone(&armed),
            )
            .and_then(|_| signal_hook::flag::register(sig, Arc::clone(&armed)))
            .and_then(|_| signal_hook::flag::register_usize(sig, stop.atomic(), sig as usize));
            if let Err(e) = installed {
                eprintln!("warning: cannot handle {}: {e}", signal_name(sig));
            }
        }
        stop
    })
    .clone()
}

/// The exit code of a command stopped by `signal`.
pub fn exit_code(signal: i32) -> u8 {
    (128 + signal).clamp(1, 255) as u8
}

/// Ends the process [`GRACE`] after a stop request if the command has not ended by then.
pub struct Watchdog {
    done: Arc<AtomicBool>,
}

impl Watchdog {
    /// Watch `stop` for a command writing into `out_dir`.
    pub fn start(stop: StopFlag, out_dir: PathBuf) -> Watchdog {
        let done = Arc::new(AtomicBool::new(false));
        let finished = Arc::clone(&done);
        std::thread::spawn(move || {
            let signal = loop {
                if finished.load(Ordering::Relaxed) {
                    return;
                }
                if let Some(s) = stop.requested() {
                    break s;
                }
                std::thread::sleep(POLL);
            };
            std::thread::sleep(GRACE);
            if finished.load(Ordering::Relaxed) || stop.abandon() == CommitState::Committed {
                return;
            }
            remove_stale_temps(&out_dir, Some(std::process::id()));
            eprintln!(
                "error: interrupted by {}: no outputs were written or changed in {}",
                signal_name(signal),
                out_dir.display()
            );
            std::process::exit(exit_code(signal) as i32);
        });
        Watchdog { done }
    }
}

impl Drop for Watchdog {
    fn drop(&mut self) {
        self.done.store(true, Ordering::Relaxed);
    }
}
