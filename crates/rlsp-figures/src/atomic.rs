//! Files that appear whole or not at all: each output is written under a
//! hidden temporary name in its own directory and renamed into place when
//! complete (a rename within one directory is atomic), so a run killed
//! midway never leaves a truncated CSV, figure or report that looks
//! finished.

use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

/// The temporary name of `path`: `.<name>.<pid>.tmp.<ext>` beside it (the
/// extension kept, since plotters picks the image format by it).
pub fn temporary(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let (stem, ext) = match name.rsplit_once('.') {
        Some((s, e)) => (s.to_string(), format!(".{e}")),
        None => (name.clone(), String::new()),
    };
    path.with_file_name(format!(".{stem}.{}.tmp{ext}", std::process::id()))
}

/// Writes `bytes` to `path` atomically.
pub fn write(path: &Path, bytes: impl AsRef<[u8]>) -> Result<()> {
    write_with(path, |temp| {
        std::fs::write(temp, bytes).with_context(|| format!("writing {}", temp.display()))
    })
}

/// Calls `make` to write the temporary file of `path`, then moves it into
/// place; on an error the temporary file is removed.
pub fn write_with(path: &Path, make: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    let temp = temporary(path);
    match make(&temp) {
        Ok(()) => {
            std::fs::rename(&temp, path).with_context(|| format!("writing {}", path.display()))
        }
        Err(e) => {
            let _ = std::fs::remove_file(&temp);
            Err(e)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temporary_names_are_hidden_and_keep_the_extension() {
        let t = temporary(Path::new("out/table1/table1.png"));
        let name = t.file_name().unwrap().to_string_lossy().into_owned();
        assert!(
            name.starts_with(".table1.") && name.ends_with(".tmp.png"),
            "{name}"
        );
        assert_eq!(t.parent(), Some(Path::new("out/table1")));
    }

    #[test]
    fn a_failed_write_leaves_nothing() {
        let dir = std::env::temp_dir().join(format!("rlsp-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("x.csv");
        let r = write_with(&path, |t| {
            std::fs::write(t, "half")?;
            anyhow::bail!("cut short")
        });
        assert!(r.is_err());
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
        write(&path, "whole").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "whole");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
