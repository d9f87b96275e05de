//! Atomic output files: write under a temporary name in the destination folder, rename on success.
//!
//! A reader never sees a half-written file under its final name: if the process fails, only a
//! `.name.mottle-tmp-PID` file exists while it writes, and it is removed when the writer is
//! dropped without [`AtomicFile::commit`]. A process killed outright (SIGKILL) leaves that file
//! behind; [`remove_stale_temps`] recognises such leftovers by their name and removes those
//! whose process is gone. Several files that belong together (an ENVI header and its data) are
//! committed data first, header last, so a header never points at missing data; a whole set of
//! files can be written first and renamed together later with [`AtomicFile::stage`].

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// A file being written under a temporary name next to its final `path`.
pub struct AtomicFile {
    path: PathBuf,
    tmp: PathBuf,
    writer: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Create the temporary file. Fails (naming the folder) when the destination folder is missing.
    pub fn create(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref().to_path_buf();
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        if !dir.is_dir() {
            return Err(Error::invalid(format!(
                "cannot write {}: the folder {} does not exist",
                path.display(),
                dir.display()
            )));
        }
        let name = path
            .file_name()
            .ok_or_else(|| Error::invalid(format!("{} is not a file name", path.display())))?;
        let tmp = dir.join(temp_name(&name.to_string_lossy(), std::process::id()));
        let file = File::create(&tmp).map_err(|e| Error::io(&tmp, e))?;
        Ok(AtomicFile {
            path,
            tmp,
            writer: Some(BufWriter::with_capacity(1 << 20, file)),
        })
    }

    /// The final path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The buffered writer of the temporary file.
    pub fn writer(&mut self) -> &mut BufWriter<File> {
        self.writer.as_mut().expect("writer present until commit")
    }

    /// Write all of `bytes`, naming the final path on failure.
    pub fn write_all(&mut self, bytes: &[u8]) -> Result<()> {
        let path = self.path.clone();
        self.writer()
            .write_all(bytes)
            .map_err(|e| Error::io(&path, e))
    }

    /// Flush, sync and rename onto the final name.
    pub fn commit(self) -> Result<()> {
        self.stage()?.commit()
    }

    /// Flush and sync, but keep the temporary name: the file is complete and waits for
    /// [`Staged::commit`] (it is removed if the [`Staged`] is dropped instead).
    pub fn stage(mut self) -> Result<Staged> {
        let w = self.writer.take().expect("writer present until commit");
        let staged = Staged {
            path: std::mem::take(&mut self.path),
            tmp: std::mem::take(&mut self.tmp),
            committed: false,
        };
        let file = w
            .into_inner()
            .map_err(|e| Error::io(&staged.path, e.into_error()))?;
        file.sync_all().map_err(|e| Error::io(&staged.path, e))?;
        Ok(staged)
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.writer.is_some() {
            self.writer = None;
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// A complete file under its temporary name, waiting to be renamed onto its final name.
#[derive(Debug)]
pub struct Staged {
    path: PathBuf,
    tmp: PathBuf,
    committed: bool,
}

impl Staged {
    /// The final path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Rename onto the final name (atomic: a reader sees the old file or the new one).
    pub fn commit(mut self) -> Result<()> {
        std::fs::rename(&self.tmp, &self.path).map_err(|e| Error::io(&self.path, e))?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// What marks a temporary file of mottle: `.NAME.mottle-tmp-PID`.
const TEMP_MARK: &str = ".mottle-tmp-";

/// The temporary name of `name` written by process `pid`.
pub fn temp_name(name: &str, pid: u32) -> String {
    format!(".{name}{TEMP_MARK}{pid}")
}

/// The final name and process id of a temporary name made by [`temp_name`].
pub fn parse_temp_name(temp: &str) -> Option<(&str, u32)> {
    let (name, pid) = temp.strip_prefix('.')?.rsplit_once(TEMP_MARK)?;
    let pid = pid.parse().ok().filter(|p| *p > 0)?;
    (!name.is_empty()).then_some((name, pid))
}

/// Whether process `pid` is known to be gone. Answers only where `/proc` lists processes
/// (Linux); elsewhere nothing is known gone and no temporary file is ever removed. A process id
/// reused by an unrelated process keeps the file (the safe side).
fn process_gone(pid: u32) -> bool {
    Path::new("/proc/self").exists() && !Path::new(&format!("/proc/{pid}")).exists()
}

/// Remove from `dir` the temporary files of mottle left by a killed run: names made by
/// [`temp_name`] for a final name `is_ours` accepts, whose process is gone (see
/// [`process_gone`]), and `also_pid`'s own when given (a process cleaning up after itself).
/// Returns the names removed. Nothing else is touched; an unreadable folder removes nothing.
pub fn remove_stale_temps(
    dir: &Path,
    is_ours: impl Fn(&str) -> bool,
    also_pid: Option<u32>,
) -> Vec<String> {
    let mut removed = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return removed;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some((target, pid)) = name.to_str().and_then(parse_temp_name) else {
            continue;
        };
        let stale = also_pid == Some(pid) || (pid != std::process::id() && process_gone(pid));
        if is_ours(target)
            && stale
            && entry.file_type().is_ok_and(|t| t.is_file())
            && std::fs::remove_file(entry.path()).is_ok()
        {
            removed.push(name.to_string_lossy().into_owned());
        }
    }
    removed.sort();
    removed
}

/// Write a whole small file atomically.
pub fn write_atomic(path: impl AsRef<Path>, bytes: &[u8]) -> Result<()> {
    stage_atomic(path, bytes)?.commit()
}

/// Write a whole small file under its temporary name, staged for a later
/// [`Staged::commit`] (see [`AtomicFile::stage`]).
pub fn stage_atomic(path: impl AsRef<Path>, bytes: &[u8]) -> Result<Staged> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes)?;
    f.stage()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dropped_writer_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.bin");
        {
            let mut f = AtomicFile::create(&p).unwrap();
            f.write_all(b"partial").unwrap();
        }
        assert!(!p.exists());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn committed_file_appears_whole() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.bin");
        write_atomic(&p, b"hello").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"hello");
    }

    #[test]
    fn staged_files_wait_for_their_commit() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.bin");
        let mut f = AtomicFile::create(&p).unwrap();
        f.write_all(b"new").unwrap();
        let staged = f.stage().unwrap();
        assert!(!p.exists());
        staged.commit().unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"new");
        let mut g = AtomicFile::create(&p).unwrap();
        g.write_all(b"newer").unwrap();
        drop(g.stage().unwrap());
        assert_eq!(std::fs::read(&p).unwrap(), b"new");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn temp_names_round_trip_and_only_dead_owners_are_swept() {
        assert_eq!(temp_name("report.json", 42), ".report.json.mottle-tmp-42");
        assert_eq!(
            parse_temp_name(".report.json.mottle-tmp-42"),
            Some(("report.json", 42))
        );
        assert_eq!(parse_temp_name(".report.json.tmp-42"), None);
        assert_eq!(parse_temp_name("report.json.mottle-tmp-42"), None);
        let dir = tempfile::tempdir().unwrap();
        let me = std::process::id();
        // A pid above the kernel's pid_max (4194304 at most) cannot be running.
        let dead = 4_194_305;
        for n in [
            temp_name("a.bil", dead),
            temp_name("a.bil", me),
            temp_name("notes.txt", dead),
            "keep.txt".to_string(),
        ] {
            std::fs::write(dir.path().join(n), b"x").unwrap();
        }
        let removed = remove_stale_temps(dir.path(), |n| n == "a.bil", None);
        assert_eq!(removed, vec![temp_name("a.bil", dead)]);
        let removed = remove_stale_temps(dir.path(), |n| n == "a.bil", Some(me));
        assert_eq!(removed, vec![temp_name("a.bil", me)]);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
    }

    #[test]
    fn missing_folder_is_named() {
        let e = AtomicFile::create("/nonexistent-dir-xyz/out.bin")
            .err()
            .unwrap();
        assert!(e.to_string().contains("/nonexistent-dir-xyz"));
    }
}
