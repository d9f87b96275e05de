//! `PartWriter`: the encoded parts of a cube written at their offsets in its file by a thread
//! of the cube's own.
//!
//! The render's workers encode a strip's parts (lines for BIL and BIP, groups of band planes
//! for BSQ) and hand each one over here instead of writing it themselves, then go back to
//! shading while the kernel copies the bytes into the file. Writing from the workers made them
//! wait for the copy, and, with two of them writing one file, for each other: the kernel holds
//! the file's lock for the whole copy of a part (the page allocation included, which on some
//! virtual machines costs as much as the copy), and a waiting writer spins on that lock
//! instead of doing anything useful. One thread a file writes its parts one after the other,
//! and the cubes of a render (separate files, separate locks) are written side by side.
//!
//! Memory is bounded: at most `budget` bytes are handed over and not yet written (a worker
//! that would go past it waits — the back-pressure that keeps memory independent of the image
//! size), and the written buffers come back to the workers for the next parts (a fresh
//! megabyte buffer would be page-faulted in every time).

use std::fs::File;
use std::io;
use std::os::unix::fs::FileExt;
use std::sync::mpsc::{Sender, channel};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;

/// One handed-over part: its bytes and where its pieces go, `(file offset, length)` for
/// consecutive stretches of `bytes`.
struct Job {
    bytes: Vec<u8>,
    pieces: Vec<(u64, usize)>,
}

/// What the workers and the writing thread share.
#[derive(Default)]
struct Shared {
    state: Mutex<State>,
    /// Signalled whenever a part has been written (bytes in flight went down, or an error).
    written: Condvar,
    /// Buffers already written, for the next parts.
    spares: Mutex<Vec<Vec<u8>>>,
}

#[derive(Default)]
struct State {
    /// Bytes handed over and not yet written.
    in_flight: usize,
    /// The first write that failed; every later part is then dropped unwritten.
    error: Option<io::Error>,
}

/// A lock that a panicking holder cannot make unusable (every update here is one assignment,
/// so the state is consistent whatever panicked).
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// A copy of an error to hand to every caller that asks (the first error stays recorded).
fn again(e: &io::Error) -> io::Error {
    io::Error::new(e.kind(), e.to_string())
}

/// One part's end on the writing thread: its bytes leave the budget, its error (if any) is
/// recorded and the senders are woken — on drop, so that a panic does it too (a sender
/// waiting on the budget would otherwise wait for ever).
struct Written<'a> {
    shared: &'a Shared,
    bytes: usize,
    result: io::Result<()>,
}

impl Drop for Written<'_> {
    fn drop(&mut self) {
        let mut state = lock(&self.shared.state);
        state.in_flight -= self.bytes;
        if let Err(e) = std::mem::replace(&mut self.result, Ok(())) {
            state.error.get_or_insert(e);
        }
        drop(state);
        self.shared.written.notify_all();
    }
}

/// Write `job` into `file` unless an earlier part failed.
fn write_job(file: &File, shared: &Shared, job: &Job) -> io::Result<()> {
    if lock(&shared.state).error.is_some() {
        return Ok(()); // the file is lost already; the error is recorded
    }
    let mut at = 0;
    for &(offset, len) in &job.pieces {
        file.write_all_at(&job.bytes[at..at + len], offset)?;
        at += len;
    }
    Ok(())
}

/// The writing thread of one file (see the module documentation).
pub(crate) struct PartWriter {
    jobs: Option<Sender<Job>>,
    shared: Arc<Shared>,
    thread: Option<JoinHandle<()>>,
    budget: usize,
}

impl PartWriter {
    /// Start writing parts into `file` (a handle of its own, e.g. from `File::try_clone`), with
    /// at most `budget` bytes waiting (a part larger than that still goes, alone).
    pub(crate) fn new(file: File, budget: usize) -> io::Result<PartWriter> {
        let (jobs, queue) = channel::<Job>();
        let shared = Arc::new(Shared::default());
        let theirs = Arc::clone(&shared);
        let thread = std::thread::Builder::new()
            .name("mottle-cube-writer".into())
            .spawn(move || {
                for job in queue {
                    let mut done = Written {
                        shared: &theirs,
                        bytes: job.bytes.len(),
                        result: Err(io::Error::other("the cube's writing thread panicked")),
                    };
                    done.result = write_job(&file, &theirs, &job);
                    drop(done);
                    lock(&theirs.spares).push(job.bytes);
                }
            })?;
        Ok(PartWriter {
            jobs: Some(jobs),
            shared,
            thread: Some(thread),
            budget,
        })
    }

    /// Hand over the part in `bytes` — its pieces `(file offset, length)` are consecutive
    /// stretches covering it — leaving a written buffer (or an empty one) in its place. Waits
    /// while the budget is full. Fails with the first error of an earlier write.
    pub(crate) fn send(&self, bytes: &mut Vec<u8>, pieces: Vec<(u64, usize)>) -> io::Result<()> {
        let n = bytes.len();
        let covered: usize = pieces.iter().map(|p| p.1).sum();
        if covered != n {
            return Err(io::Error::other(format!(
                "a part of {n} bytes was handed over with pieces covering {covered}"
            )));
        }
        let mut state = lock(&self.shared.state);
        while state.error.is_none() && state.in_flight > 0 && state.in_flight + n > self.budget {
            state = self
                .shared
                .written
                .wait(state)
                .unwrap_or_else(PoisonError::into_inner);
        }
        if let Some(e) = &state.error {
            return Err(again(e));
        }
        state.in_flight += n;
        drop(state);
        let spare = lock(&self.shared.spares).pop().unwrap_or_default();
        let job = Job {
            bytes: std::mem::replace(bytes, spare),
            pieces,
        };
        let sent = self
            .jobs
            .as_ref()
            .is_some_and(|jobs| jobs.send(job).is_ok());
        if !sent {
            // The thread is gone (it panicked): the part's bytes leave the budget again.
            lock(&self.shared.state).in_flight -= n;
            self.shared.written.notify_all();
            return Err(io::Error::other("the cube's writing thread has stopped"));
        }
        Ok(())
    }

    /// The first error of the writes so far, if any (without waiting for the others).
    pub(crate) fn check(&self) -> io::Result<()> {
        match &lock(&self.shared.state).error {
            Some(e) => Err(again(e)),
            None => Ok(()),
        }
    }

    /// Wait until every part handed over is written; the first error, if any.
    pub(crate) fn finish(mut self) -> io::Result<()> {
        self.stop();
        match lock(&self.shared.state).error.take() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// Close the queue and wait for the thread to work through what is in it.
    fn stop(&mut self) {
        drop(self.jobs.take());
        if let Some(thread) = self.thread.take()
            && thread.join().is_err()
        {
            lock(&self.shared.state)
                .error
                .get_or_insert_with(|| io::Error::other("the cube's writing thread panicked"));
        }
    }
}

impl Drop for PartWriter {
    /// A writer dropped unfinished (a failed or stopped render) ends its thread before the
    /// file it writes is removed, without writing the parts still queued (they would go into a
    /// file about to be deleted).
    fn drop(&mut self) {
        if self.thread.is_some() {
            lock(&self.shared.state)
                .error
                .get_or_insert_with(|| io::Error::other("the cube was abandoned"));
        }
        self.stop();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parts_land_at_their_offsets_in_any_order_and_buffers_come_back() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("parts.bin");
        let file = File::create(&path).unwrap();
        file.set_len(12).unwrap();
        // A budget of 4 bytes: every part after the first waits for the one before.
        let w = PartWriter::new(file.try_clone().unwrap(), 4).unwrap();
        let mut bytes = b"EFGH".to_vec();
        w.send(&mut bytes, vec![(4, 4)]).unwrap();
        let mut bytes = b"IJKLAB".to_vec();
        w.send(&mut bytes, vec![(8, 4), (0, 2)]).unwrap();
        let mut bytes = b"CD".to_vec();
        w.send(&mut bytes, vec![(2, 2)]).unwrap();
        // The buffer left in place is a written one (or empty), never the part just sent.
        assert_ne!(bytes, b"CD");
        // Pieces that do not cover the part are refused, and nothing is written for them.
        let mut bytes = b"zz".to_vec();
        let e = w.send(&mut bytes, vec![(0, 1)]).unwrap_err();
        assert!(e.to_string().contains("2 bytes") && e.to_string().contains("covering 1"));
        w.finish().unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"ABCDEFGHIJKL");
    }

    #[test]
    fn a_failed_write_is_reported_to_the_next_sender_and_at_the_end() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("read-only.bin");
        std::fs::write(&path, b"x").unwrap();
        // A handle open for reading only: every write fails (EBADF). With a budget of 3 bytes
        // the second part waits until the first one's write has ended — failed — and is then
        // refused with that error.
        let w = PartWriter::new(File::open(&path).unwrap(), 3).unwrap();
        let mut bytes = b"abc".to_vec();
        w.send(&mut bytes, vec![(0, 3)]).unwrap();
        let mut bytes = b"def".to_vec();
        assert!(w.send(&mut bytes, vec![(3, 3)]).is_err());
        assert!(w.check().is_err());
        assert!(w.finish().is_err());
        assert_eq!(std::fs::read(&path).unwrap(), b"x");
    }
}
