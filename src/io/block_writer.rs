//! Streamed curve files: curves drawn, encoded and written in blocks, the writing on a second
//! thread.
//!
//! [`write_curve_blocks`] is the loop of the curve-major writers (`.sli`, `.ems`): for each block
//! of curves, tasks of [`TASK_CURVES`] curves run in parallel, each filling its curves' values and
//! encoding them at once (while they are in cache), and the encoded block goes to a
//! [`BlockWriter`]. The kernel's copy of block k into the file (340 MB of text for 10 000 `.ems`
//! curves of 2151 bands) then overlaps the drawing and encoding of block k + 1 instead of leaving
//! the drawing threads idle.
//!
//! Blocks are written in the order they are sent, so the bytes are those of writing them one
//! after the other. At most [`IN_FLIGHT`] blocks wait, so memory stays a few blocks whatever the
//! file's size; their buffers come back through [`BlockWriter::spare`] for reuse.
//!
//! The pieces of a block go to the file with `write_vectored` (one system call for many pieces,
//! no copy through the [`AtomicFile`]'s buffer).

use std::io::{IoSlice, Write};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;

use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::io::atomic::AtomicFile;

/// Blocks sent but not yet written, at most.
const IN_FLIGHT: usize = 2;

/// A block: pieces written one after the other.
pub(crate) type Block<T> = Vec<T>;

/// An [`AtomicFile`] written block after block by a thread of its own.
pub(crate) struct BlockWriter<T: AsRef<[u8]> + Send + 'static> {
    to_writer: Option<SyncSender<Block<T>>>,
    spares: Receiver<Block<T>>,
    thread: Option<JoinHandle<Result<AtomicFile>>>,
}

impl<T: AsRef<[u8]> + Send + 'static> BlockWriter<T> {
    /// Start writing `file` (what was written to it already stays first).
    pub(crate) fn new(mut file: AtomicFile) -> Self {
        let (to_writer, blocks) = sync_channel::<Block<T>>(IN_FLIGHT);
        let (give_back, spares) = sync_channel::<Block<T>>(IN_FLIGHT + 2);
        let thread = std::thread::spawn(move || -> Result<AtomicFile> {
            let path = file.path().to_path_buf();
            let io = |e| Error::io(&path, e);
            file.writer().flush().map_err(io)?;
            for block in blocks {
                write_pieces(file.writer().get_mut(), &block).map_err(io)?;
                // A full return channel only means the producer has spares enough.
                let _ = give_back.try_send(block);
            }
            Ok(file)
        });
        BlockWriter {
            to_writer: Some(to_writer),
            spares,
            thread: Some(thread),
        }
    }

    /// A block the writer has finished with (its pieces keep their buffers), if one is back.
    pub(crate) fn spare(&self) -> Option<Block<T>> {
        self.spares.try_recv().ok()
    }

    /// Queue a block; waits while [`IN_FLIGHT`] blocks are queued. A failed write is reported
    /// here (or by [`BlockWriter::finish`]).
    pub(crate) fn send(&mut self, block: Block<T>) -> Result<()> {
        let sent = self
            .to_writer
            .as_ref()
            .expect("sender present until finish")
            .send(block);
        match sent {
            Ok(()) => Ok(()),
            // The writer stopped: only after an error.
            Err(_) => self.join().map(|_| ()),
        }
    }

    /// Wait for every queued block to be written; the file, ready to commit.
    pub(crate) fn finish(mut self) -> Result<AtomicFile> {
        self.join()
    }

    fn join(&mut self) -> Result<AtomicFile> {
        self.to_writer = None;
        let thread = self.thread.take().expect("joined once");
        match thread.join() {
            Ok(result) => result,
            Err(panic) => std::panic::resume_unwind(panic),
        }
    }
}

impl<T: AsRef<[u8]> + Send + 'static> Drop for BlockWriter<T> {
    /// Dropped without [`BlockWriter::finish`] (the producer failed): wait for the thread, so
    /// the temporary file is removed before the error is reported.
    fn drop(&mut self) {
        self.to_writer = None;
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// Curves one parallel task fills and encodes: few enough that their values (16 × 2151 bands of
/// `f64`, 275 KB) stay in the core's cache between the two steps.
pub(crate) const TASK_CURVES: usize = 16;

/// `fill(first, values)` of [`CurveBlocks`].
pub(crate) type FillCurves<'a> = &'a (dyn Fn(usize, &mut [f64]) -> Result<()> + Sync);
/// `encode(index, values, piece)` of [`CurveBlocks`].
pub(crate) type EncodeCurve<'a, T> = &'a (dyn Fn(usize, &[f64], &mut T) -> Result<()> + Sync);

/// How [`write_curve_blocks`] makes a curve-major file's body.
pub(crate) struct CurveBlocks<'a, T> {
    /// Values per curve.
    pub bands: usize,
    /// Number of curves.
    pub curves: usize,
    /// Curves per block sent to the writer thread (memory: a few blocks of encoded curves).
    pub per_block: usize,
    /// `fill(first, values)`: the values of curves `first, first + 1, …` (curve after curve,
    /// `bands` each). Called from any thread, for tasks of at most [`TASK_CURVES`] curves.
    pub fill: FillCurves<'a>,
    /// `encode(index, values, piece)`: curve `index`'s bytes into `piece` (a buffer reused from
    /// block to block). Called from any thread.
    pub encode: EncodeCurve<'a, T>,
}

/// Append the curves of `blocks` to `file` (after what was written to it already), one piece
/// per curve, in curve order; the file, ready to commit. The bytes do not depend on the number
/// of threads or the block size. A failure of `fill` or `encode` is reported for the first
/// curve that failed (in curve order, whatever thread met it).
pub(crate) fn write_curve_blocks<T>(
    file: AtomicFile,
    blocks: CurveBlocks<'_, T>,
) -> Result<AtomicFile>
where
    T: AsRef<[u8]> + Default + Send + 'static,
{
    let CurveBlocks {
        bands,
        curves,
        per_block,
        fill,
        encode,
    } = blocks;
    let per_block = per_block.max(1);
    let mut writer = BlockWriter::<T>::new(file);
    let mut first = 0;
    while first < curves {
        let n = per_block.min(curves - first);
        let mut pieces = writer.spare().unwrap_or_default();
        pieces.resize_with(n, T::default);
        let outcomes: Vec<Result<()>> = pieces
            .par_chunks_mut(TASK_CURVES)
            .enumerate()
            .map_init(Vec::new, |values: &mut Vec<f64>, (k, task)| {
                let start = first + k * TASK_CURVES;
                values.resize(task.len() * bands, 0.0);
                fill(start, values)?;
                for (i, (piece, curve)) in task
                    .iter_mut()
                    .zip(values.chunks_exact(bands.max(1)))
                    .enumerate()
                {
                    encode(start + i, curve, piece)?;
                }
                Ok(())
            })
            .collect();
        outcomes.into_iter().collect::<Result<()>>()?;
        writer.send(pieces)?;
        first += n;
    }
    writer.finish()
}

/// Write every piece of a block, in order, with as few system calls as the kernel allows.
fn write_pieces<T: AsRef<[u8]>>(file: &mut std::fs::File, block: &[T]) -> std::io::Result<()> {
    // IOV_MAX is 1024 on Linux; batches of 512 stay below every platform's limit.
    for batch in block.chunks(512) {
        let mut slices: Vec<IoSlice> = batch
            .iter()
            .map(|p| IoSlice::new(p.as_ref()))
            .filter(|s| !s.is_empty())
            .collect();
        let mut rest = &mut slices[..];
        while !rest.is_empty() {
            let n = file.write_vectored(rest)?;
            if n == 0 {
                return Err(std::io::ErrorKind::WriteZero.into());
            }
            IoSlice::advance_slices(&mut rest, n);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_are_written_in_order_after_what_came_first() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.bin");
        let mut file = AtomicFile::create(&path).unwrap();
        file.write_all(b"head:").unwrap();
        let mut w = BlockWriter::new(file);
        let mut expected = b"head:".to_vec();
        for k in 0..50u32 {
            let mut block = w.spare().unwrap_or_default();
            block.clear();
            // Pieces of uneven sizes, some empty, some large.
            for p in 0..(k % 7) {
                let piece: Vec<u8> = (0..(p * 40_000 + k) as usize)
                    .map(|i| (i + p as usize) as u8)
                    .collect();
                expected.extend_from_slice(&piece);
                block.push(piece);
            }
            block.push(Vec::new());
            w.send(block).unwrap();
        }
        w.finish().unwrap().commit().unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), expected);
    }

    #[test]
    fn a_writer_dropped_without_finish_leaves_no_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.bin");
        let mut w = BlockWriter::new(AtomicFile::create(&path).unwrap());
        w.send(vec![vec![1u8; 1000]]).unwrap();
        drop(w);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}
