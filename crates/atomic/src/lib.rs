//! Files written whole or not at all: the one crash-safe writer behind every file dastar writes
//! (maps, tables, pictures, MCAP logs).
//!
//! Every file first goes to a temporary file beside its target, in the same directory so the
//! final rename never crosses file systems, and is renamed into place only once complete
//! (`tempfile`'s `persist`). An interrupted run leaves at most a hidden temporary file
//! (`.<name>.XXXXXX.tmp…`), never a half-written file under the final name; a failed write, or a
//! [`PendingFile`] dropped uncommitted, removes its temporary file.
//!
//! - [`write_atomically`] for a writer that takes bytes: `dastar_grid`'s map and table writers.
//! - [`PendingFile`] for a writer that needs a path or a file of its own: an image encoder that
//!   picks its format from the extension, or `dastar_quadsim::McapLog`, which streams an MCAP
//!   file and commits it when finished.
//!
//! ```
//! use std::io::Write;
//! let dir = std::env::temp_dir().join(format!("dastar-atomic-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir)?;
//! let path = dir.join("table.csv");
//! dastar_atomic::write_atomically(&path, |out| out.write_all(b"a,b\n1,2\n"))?;
//! assert_eq!(std::fs::read(&path)?, b"a,b\n1,2\n");
//! # std::fs::remove_dir_all(&dir)?;
//! # Ok::<(), std::io::Error>(())
//! ```
#![warn(missing_docs)]

use std::ffi::OsString;
use std::fs::{File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// Writes the file `path` through `write`, atomically: the bytes go to a temporary file beside
/// `path`, which replaces `path` only after `write` returned `Ok` and the data were flushed.
///
/// # Errors
/// The first error of creating the temporary file, of `write`, of flushing or of the rename;
/// the temporary file is removed and `path` is left as it was.
pub fn write_atomically<F>(path: impl AsRef<Path>, write: F) -> io::Result<()>
where
    F: FnOnce(&mut dyn Write) -> io::Result<()>,
{
    let pending = PendingFile::beside(path.as_ref())?;
    {
        let mut out = BufWriter::new(pending.open()?);
        write(&mut out)?;
        out.into_inner()
            .map_err(io::IntoInnerError::into_error)?
            .sync_all()?;
    }
    pending.commit()
}

/// A temporary file beside a target path, for writers that need a path of their own (an image
/// encoder that picks its format from the extension, say). The temporary name keeps the
/// target's extension. [`PendingFile::commit`] renames it into place; dropping it uncommitted
/// deletes it.
#[derive(Debug)]
pub struct PendingFile {
    temp: tempfile::TempPath,
    target: PathBuf,
}

impl PendingFile {
    /// An empty temporary file in the directory of `target`, named `.<name>.XXXXXX.tmp.<ext>`.
    ///
    /// # Errors
    /// [`io::ErrorKind::InvalidInput`] when `target` has no file name; any error creating the file
    /// (a missing directory, no permission).
    pub fn beside(target: &Path) -> io::Result<Self> {
        let Some(name) = target.file_name() else {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("{} has no file name", target.display()),
            ));
        };
        let dir = match target.parent() {
            Some(dir) if !dir.as_os_str().is_empty() => dir,
            _ => Path::new("."),
        };
        let mut prefix = OsString::from(".");
        prefix.push(name);
        prefix.push(".");
        let suffix = match target.extension() {
            Some(ext) => {
                let mut s = OsString::from(".tmp.");
                s.push(ext);
                s
            }
            None => OsString::from(".tmp"),
        };
        let mut builder = tempfile::Builder::new();
        builder.prefix(&prefix).suffix(&suffix);
        // Temporary files are created private; a written map or table gets what `File::create`
        // gives under the usual umask 022.
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(std::fs::Permissions::from_mode(0o644));
        }
        let file = builder.tempfile_in(dir)?;
        Ok(Self {
            temp: file.into_temp_path(),
            target: target.to_path_buf(),
        })
    }

    /// Where to write the data.
    pub fn path(&self) -> &Path {
        &self.temp
    }

    /// The temporary file, opened for writing (it starts empty). Sync it before
    /// [`commit`](Self::commit) for the data to reach the disk before they become visible.
    ///
    /// # Errors
    /// Any error opening the file (it was removed by someone else, say).
    pub fn open(&self) -> io::Result<File> {
        OpenOptions::new().write(true).open(&self.temp)
    }

    /// The path the file is committed to.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Renames the temporary file onto the target, replacing any file there.
    ///
    /// # Errors
    /// The rename's error; the temporary file is then removed.
    pub fn commit(self) -> io::Result<()> {
        self.temp.persist(&self.target).map_err(|e| e.error)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("dastar-atomic-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn entries(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn a_failed_write_leaves_the_old_file_and_no_temporary() {
        let dir = scratch("fail");
        let path = dir.join("map.3dmap");
        std::fs::write(&path, b"old").unwrap();
        let err = write_atomically(&path, |out| {
            out.write_all(b"half of the new conte")?;
            Err(io::Error::other("interrupted"))
        })
        .unwrap_err();
        assert_eq!(err.to_string(), "interrupted");
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        assert_eq!(entries(&dir), ["map.3dmap"]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_write_replaces_the_file_whole() {
        let dir = scratch("ok");
        let path = dir.join("table.csv");
        std::fs::write(&path, b"old").unwrap();
        write_atomically(&path, |out| out.write_all(b"new")).unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new");
        assert_eq!(entries(&dir), ["table.csv"]);
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let mode = std::fs::metadata(&path).unwrap().permissions().mode() & 0o777;
            assert_eq!(mode, 0o644);
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_pending_file_keeps_the_extension_and_vanishes_uncommitted() {
        let dir = scratch("pending");
        let pending = PendingFile::beside(&dir.join("flight.png")).unwrap();
        let name = pending
            .path()
            .file_name()
            .unwrap()
            .to_string_lossy()
            .into_owned();
        assert!(
            name.starts_with(".flight.png.") && name.ends_with(".tmp.png"),
            "{name}"
        );
        drop(pending);
        assert!(entries(&dir).is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn missing_directories_and_nameless_paths_are_errors() {
        let dir = scratch("missing");
        let err = write_atomically(dir.join("no/such/dir/x.csv"), |_| Ok(())).unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::NotFound);
        let err = write_atomically("/", |_| Ok(())).unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::InvalidInput);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
