//! Stopping a render cleanly: a [`StopFlag`] that a signal handler (or any other thread) sets,
//! and that the renderer checks between pixels, strips and output files. A stopped render
//! returns [`Error::Interrupted`]; its temporary files are removed as their writers drop, and
//! nothing under a final name has changed.
//!
//! The flag also guards the one moment a stop must not cut short: the burst of renames that
//! puts a finished render's files onto their final names ([`StopFlag::commit`]). A watchdog that
//! wants to end the process itself (the CLI does, when a phase it cannot interrupt — the scene
//! load, the BVH build, a large `fsync` — runs past its deadline) first calls
//! [`StopFlag::abandon`], which waits for a burst in progress and forbids a later one.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};

use crate::error::{Error, Result};

/// Where the set of outputs stands with respect to its final rename burst.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CommitState {
    /// Nothing renamed yet: a stop changes nothing under a final name.
    Pending,
    /// Every output is on its final name.
    Committed,
    /// A watchdog gave up on this render; it will never commit.
    Abandoned,
}

/// A shared stop request. Cloning shares the flag.
#[derive(Debug, Clone)]
pub struct StopFlag {
    /// 0 = keep going; otherwise the signal number that asked to stop (any non-zero value when
    /// the request did not come from a signal).
    signal: Arc<AtomicUsize>,
    commit: Arc<Mutex<CommitState>>,
}

impl Default for StopFlag {
    fn default() -> Self {
        StopFlag {
            signal: Arc::new(AtomicUsize::new(0)),
            commit: Arc::new(Mutex::new(CommitState::Pending)),
        }
    }
}

/// The usual name of a signal number, for messages.
pub fn signal_name(signal: i32) -> String {
    match signal {
        1 => "SIGHUP".into(),
        2 => "SIGINT".into(),
        3 => "SIGQUIT".into(),
        15 => "SIGTERM".into(),
        n => format!("signal {n}"),
    }
}

impl StopFlag {
    pub fn new() -> Self {
        Self::default()
    }

    /// The atomic a signal handler stores the signal number into
    /// (`signal_hook::flag::register_usize(SIGINT, flag.atomic(), SIGINT as usize)`).
    pub fn atomic(&self) -> Arc<AtomicUsize> {
        Arc::clone(&self.signal)
    }

    /// Ask the render to stop (`signal` names the cause in the message; must be non-zero).
    pub fn request(&self, signal: i32) {
        self.signal.store(signal.max(1) as usize, Ordering::SeqCst);
    }

    /// The signal that asked to stop, if any.
    #[inline]
    pub fn requested(&self) -> Option<i32> {
        match self.signal.load(Ordering::Relaxed) {
            0 => None,
            s => Some(s as i32),
        }
    }

    /// `Err(Interrupted)` once a stop was requested.
    #[inline]
    pub fn check(&self) -> Result<()> {
        match self.requested() {
            None => Ok(()),
            Some(s) => Err(interrupted(s)),
        }
    }

    /// Run the final rename burst `burst` unless a stop came first; a stop that arrives during
    /// the burst waits for it (it takes microseconds) and then finds the outputs committed.
    pub fn commit(&self, burst: impl FnOnce() -> Result<()>) -> Result<()> {
        let mut state = self.lock();
        if *state == CommitState::Abandoned {
            return Err(interrupted(self.requested().unwrap_or(0)));
        }
        self.check()?;
        let result = burst();
        if result.is_ok() {
            *state = CommitState::Committed;
        }
        result
    }

    /// Forbid any later commit (waiting for a burst in progress) and say where the outputs
    /// stand: [`CommitState::Committed`] if the render finished first.
    pub fn abandon(&self) -> CommitState {
        let mut state = self.lock();
        if *state == CommitState::Pending {
            *state = CommitState::Abandoned;
            return CommitState::Pending;
        }
        *state
    }

    fn lock(&self) -> MutexGuard<'_, CommitState> {
        self.commit.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

/// The error of a stopped render.
fn interrupted(signal: i32) -> Error {
    Error::Interrupted {
        signal,
        msg: format!(
            "interrupted by {}: no outputs were written or changed (temporary files removed)",
            signal_name(signal)
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_request_stops_checks_and_commits() {
        let stop = StopFlag::new();
        assert!(stop.check().is_ok());
        stop.request(2);
        let e = stop.check().unwrap_err();
        assert!(matches!(e, Error::Interrupted { signal: 2, .. }));
        assert!(
            e.to_string()
                .starts_with("interrupted by SIGINT: no outputs")
        );
        let mut ran = false;
        assert!(
            stop.commit(|| {
                ran = true;
                Ok(())
            })
            .is_err()
        );
        assert!(!ran, "a stopped render must not rename anything");
    }

    #[test]
    fn abandon_forbids_a_later_commit_and_sees_an_earlier_one() {
        let stop = StopFlag::new();
        assert_eq!(stop.abandon(), CommitState::Pending);
        assert!(stop.commit(|| Ok(())).is_err());
        let done = StopFlag::new();
        done.commit(|| Ok(())).unwrap();
        assert_eq!(done.abandon(), CommitState::Committed);
    }
}
