//! Writing a whole output directory atomically: every file goes into a fresh temporary
//! directory next to the destination, which is renamed into place only when all of them
//! have been written. A failure before that leaves no trace; an earlier output of the same
//! command at the destination is replaced (moved aside, then deleted), anything else there
//! is refused up front.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::commands::CliError;

/// A destination directory, checked before any work is done.
#[derive(Debug, Clone)]
pub struct OutputDir {
    path: PathBuf,
    parent: PathBuf,
    flag: &'static str,
}

impl OutputDir {
    /// Check that `path` can receive the output: its parent exists and `path` is absent, an
    /// empty directory, or a directory holding a `report.json` that contains `marker` (the
    /// output of an earlier run, which will be replaced).
    pub fn check(path: &Path, flag: &'static str, marker: &str) -> Result<OutputDir, CliError> {
        let shown = path.display();
        let parent = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        if !parent.is_dir() {
            return Err(CliError::new(
                flag,
                format!(
                    "{shown}: the parent directory {} does not exist",
                    parent.display()
                ),
            ));
        }
        if path.file_name().is_none() {
            return Err(CliError::new(
                flag,
                format!("{shown}: not a directory name"),
            ));
        }
        if let Ok(meta) = std::fs::symlink_metadata(path) {
            if !meta.is_dir() {
                return Err(CliError::new(
                    flag,
                    format!("{shown}: exists and is not a directory"),
                ));
            }
            let empty = std::fs::read_dir(path)
                .map_err(|e| CliError::new(flag, format!("{shown}: cannot read: {e}")))?
                .next()
                .is_none();
            let ours = std::fs::read_to_string(path.join("report.json"))
                .map(|t| t.contains(marker))
                .unwrap_or(false);
            if !empty && !ours {
                return Err(CliError::new(
                    flag,
                    format!("{shown}: exists and is not an earlier output of this command; remove it or choose another directory"),
                ));
            }
        }
        Ok(OutputDir {
            path: path.to_path_buf(),
            parent,
            flag,
        })
    }

    /// Write `files` (name, contents) and move the directory into place.
    pub fn write(&self, files: &[(String, Vec<u8>)]) -> Result<(), CliError> {
        let fail = |what: &str, e: std::io::Error| {
            CliError::new(self.flag, format!("{}: {what}: {e}", self.path.display()))
        };
        let tmp = tempfile::Builder::new()
            .prefix(".eells-out-")
            .tempdir_in(&self.parent)
            .map_err(|e| fail("cannot create a temporary directory", e))?;
        for (name, bytes) in files {
            let mut f = std::fs::File::create(tmp.path().join(name))
                .map_err(|e| fail(&format!("cannot write {name}"), e))?;
            f.write_all(bytes)
                .and_then(|()| f.sync_all())
                .map_err(|e| fail(&format!("cannot write {name}"), e))?;
        }
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(tmp.path(), std::fs::Permissions::from_mode(0o755))
                .map_err(|e| fail("cannot set permissions", e))?;
        }
        // an earlier output is moved aside first, so that the rename below cannot fail on a
        // non-empty directory, and deleted afterwards
        let old = if self.path.exists() {
            let aside = tempfile::Builder::new()
                .prefix(".eells-old-")
                .tempdir_in(&self.parent)
                .map_err(|e| fail("cannot create a temporary directory", e))?
                .keep();
            std::fs::remove_dir(&aside).map_err(|e| fail("cannot move the old output aside", e))?;
            std::fs::rename(&self.path, &aside)
                .map_err(|e| fail("cannot move the old output aside", e))?;
            Some(aside)
        } else {
            None
        };
        let staged = tmp.keep();
        if let Err(e) = std::fs::rename(&staged, &self.path) {
            // put the old output back; remove the staged copy
            if let Some(old) = &old {
                let _ = std::fs::rename(old, &self.path);
            }
            let _ = std::fs::remove_dir_all(&staged);
            return Err(fail("cannot move the output into place", e));
        }
        if let Some(old) = old {
            let _ = std::fs::remove_dir_all(old);
        }
        Ok(())
    }
}
