//! Safe output files. Every file the CLI writes (`codegen -o`, `walk --out`, `study --out`, the
//! plots) goes through here:
//!
//! - **the target** must be a regular file or missing: a symbolic link, a FIFO, a device, a
//!   directory or a socket is refused (pdac never writes through a link or into a pipe), and so
//!   is a read-only file (its permissions say it must not be replaced);
//! - **the temporary file** beside it has an unpredictable name and is created exclusively
//!   (`O_CREAT | O_EXCL`, which never follows a symbolic link), so that a link planted there
//!   cannot redirect the write;
//! - it is flushed to disk and **renamed over the target**: a reader sees the old file or the
//!   new one, never half of one; an existing target's permissions are kept.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::CliError;

/// Why a path cannot be written.
fn refuse(path: &Path, why: &str) -> CliError {
    CliError::msg(format!("cannot write {}: {why}", path.display()))
}

/// Checks that `path` may be replaced: missing, or a regular file that is not read-only.
/// Returns the permissions to give the new file (the old file's).
pub fn check_target(path: &Path) -> Result<Option<std::fs::Permissions>, CliError> {
    let meta = match std::fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(refuse(path, &e.to_string())),
    };
    let kind = meta.file_type();
    if kind.is_symlink() {
        return Err(refuse(
            path,
            "it is a symbolic link (pdac replaces regular files only; remove the link or \
             write elsewhere)",
        ));
    }
    if kind.is_dir() {
        return Err(refuse(path, "it is a directory"));
    }
    if !kind.is_file() {
        return Err(refuse(
            path,
            "it is not a regular file (a FIFO, a device or a socket)",
        ));
    }
    if meta.permissions().readonly() {
        return Err(refuse(path, "it is read-only"));
    }
    Ok(Some(meta.permissions()))
}

/// Makes `dir` ready for the files `names`, before any is written, so that a run never leaves
/// the folder half old, half new: `dir` is created if missing and must be a folder (not a
/// symbolic link to one, not a file or a FIFO), and every file must pass [`check_target`].
pub fn prepare_dir(dir: &Path, names: &[&str]) -> Result<(), CliError> {
    let not_folder =
        |why: &str| CliError::msg(format!("cannot write into {}: {why}", dir.display()));
    match std::fs::symlink_metadata(dir) {
        Ok(m) if m.file_type().is_symlink() => {
            return Err(not_folder(
                "it is a symbolic link (pdac writes into real folders only; give the folder it \
                 points to)",
            ));
        }
        Ok(m) if !m.is_dir() => {
            return Err(not_folder(
                "it is not a folder (a file, a FIFO or a device is there)",
            ));
        }
        Ok(_) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            std::fs::create_dir_all(dir)
                .map_err(|e| not_folder(&format!("it cannot be created: {e}")))?;
        }
        Err(e) => return Err(not_folder(&e.to_string())),
    }
    for name in names {
        check_target(&dir.join(name))?;
    }
    Ok(())
}

/// A fresh temporary file beside `path`, created exclusively, with its path.
fn create_temporary(path: &Path) -> Result<(File, PathBuf), CliError> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| refuse(path, "not a file path"))?
        .to_string_lossy()
        .into_owned();
    let ext = path
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    let mut last = None;
    for _ in 0..16 {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos() as u64);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        // Unpredictable enough: the clock's nanoseconds, mixed with the process and a counter.
        let tag =
            nanos ^ (u64::from(std::process::id()) << 32) ^ n.wrapping_mul(0x9E37_79B9_7F4A_7C15);
        let tmp = dir.join(format!(".{name}.{tag:016x}.tmp{ext}"));
        match OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Ok(f) => return Ok((f, tmp)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => last = Some(e),
            Err(e) => return Err(refuse(path, &e.to_string())),
        }
    }
    Err(refuse(
        path,
        &format!(
            "no temporary file could be created beside it ({})",
            last.map_or_else(String::new, |e| e.to_string())
        ),
    ))
}

/// Renames the finished temporary `tmp` over `path`, with `permissions` if the target existed;
/// removes `tmp` on failure.
fn commit(
    tmp: &Path,
    path: &Path,
    permissions: Option<std::fs::Permissions>,
) -> Result<(), CliError> {
    let result = (|| -> std::io::Result<()> {
        if let Some(p) = permissions {
            std::fs::set_permissions(tmp, p)?;
        }
        // The target may have changed since it was checked: check again just before.
        check_target(path).map_err(|e| std::io::Error::other(e.to_string()))?;
        std::fs::rename(tmp, path)
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(tmp);
        refuse(path, &e.to_string())
    })
}

/// Write `bytes` to `path` atomically (see the module doc).
pub fn write(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    let permissions = check_target(path)?;
    let (mut f, tmp) = create_temporary(path)?;
    let written = f.write_all(bytes).and_then(|()| f.sync_all());
    drop(f);
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(refuse(path, &e.to_string()));
    }
    commit(&tmp, path, permissions)
}

/// Let `draw` write a file (a plot: the drawing library opens the path itself) at an exclusively
/// created temporary path beside `path`, then rename it over `path` (see the module doc).
pub fn write_with<E: std::fmt::Display>(
    path: &Path,
    draw: impl FnOnce(&Path) -> Result<(), E>,
) -> Result<(), CliError> {
    let permissions = check_target(path)?;
    let (f, tmp) = create_temporary(path)?;
    drop(f);
    if let Err(e) = draw(&tmp) {
        let _ = std::fs::remove_file(&tmp);
        return Err(refuse(path, &e.to_string()));
    }
    commit(&tmp, path, permissions)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(tag: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("pdac-atomic-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn writes_and_refuses_cleanly() {
        let dir = scratch("plain");
        let f = dir.join("out.rs");
        write(&f, b"one").unwrap();
        write(&f, b"two").unwrap();
        assert_eq!(std::fs::read(&f).unwrap(), b"two");
        assert!(write(&dir.join("no/such/dir/x.rs"), b"x").is_err());
        assert_eq!(
            std::fs::read_dir(&dir).unwrap().count(),
            1,
            "no temporary file left"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn an_output_folder_is_checked_whole_before_anything_is_written() {
        use std::os::unix::fs::PermissionsExt;
        let dir = scratch("folder");
        // A folder that is a link to another, a file where the folder should be.
        let real = dir.join("real");
        std::fs::create_dir_all(&real).unwrap();
        std::os::unix::fs::symlink(&real, dir.join("link")).unwrap();
        let e = prepare_dir(&dir.join("link"), &["a.csv"])
            .unwrap_err()
            .to_string();
        assert!(e.contains("symbolic link"), "{e}");
        std::fs::write(dir.join("file"), b"x").unwrap();
        let e = prepare_dir(&dir.join("file"), &["a.csv"])
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a folder"), "{e}");
        // A read-only file among those to write: refused before the others are touched.
        let out = dir.join("out");
        prepare_dir(&out, &["a.csv", "b.png"]).unwrap();
        std::fs::write(out.join("a.csv"), b"old").unwrap();
        std::fs::write(out.join("b.png"), b"old").unwrap();
        std::fs::set_permissions(out.join("b.png"), std::fs::Permissions::from_mode(0o444))
            .unwrap();
        let e = prepare_dir(&out, &["a.csv", "b.png"])
            .unwrap_err()
            .to_string();
        assert!(e.contains("b.png") && e.contains("read-only"), "{e}");
        assert_eq!(std::fs::read(out.join("a.csv")).unwrap(), b"old");
        // A missing folder is created.
        prepare_dir(&dir.join("new/deeper"), &["x"]).unwrap();
        assert!(dir.join("new/deeper").is_dir());
        std::fs::set_permissions(out.join("b.png"), std::fs::Permissions::from_mode(0o644))
            .unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn never_writes_through_a_link_into_a_pipe_or_over_a_read_only_file() {
        use std::os::unix::fs::PermissionsExt;
        let dir = scratch("hostile");
        // A symbolic link at the target: refused, the file it points to untouched.
        let victim = dir.join("victim.txt");
        std::fs::write(&victim, b"keep").unwrap();
        let link = dir.join("out.csv");
        std::os::unix::fs::symlink(&victim, &link).unwrap();
        let e = write(&link, b"x").unwrap_err();
        assert!(e.to_string().contains("symbolic link"), "{}", e.to_string());
        assert_eq!(std::fs::read(&victim).unwrap(), b"keep");
        // A dangling link too.
        let dangling = dir.join("dangling.csv");
        std::os::unix::fs::symlink(dir.join("nowhere"), &dangling).unwrap();
        assert!(write(&dangling, b"x").is_err());
        assert!(!dir.join("nowhere").exists());
        // A FIFO: refused at once (no blocking open), left a FIFO.
        let fifo = dir.join("pipe.csv");
        let status = std::process::Command::new("mkfifo").arg(&fifo).status();
        if status.is_ok_and(|s| s.success()) {
            let e = write(&fifo, b"x").unwrap_err();
            assert!(
                e.to_string().contains("not a regular file"),
                "{}",
                e.to_string()
            );
            let kind = std::fs::symlink_metadata(&fifo).unwrap().file_type();
            assert!(!kind.is_file(), "the FIFO was replaced");
        }
        // A directory.
        assert!(
            write(&dir, b"x")
                .unwrap_err()
                .to_string()
                .contains("directory")
        );
        // A read-only file: refused, unchanged.
        let ro = dir.join("ro.rs");
        std::fs::write(&ro, b"old").unwrap();
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o444)).unwrap();
        assert!(
            write(&ro, b"new")
                .unwrap_err()
                .to_string()
                .contains("read-only")
        );
        assert_eq!(std::fs::read(&ro).unwrap(), b"old");
        // An existing file's permissions are kept.
        let private = dir.join("private.json");
        std::fs::write(&private, b"old").unwrap();
        std::fs::set_permissions(&private, std::fs::Permissions::from_mode(0o600)).unwrap();
        write(&private, b"new").unwrap();
        let mode = std::fs::metadata(&private).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o600);
        // Nothing but what was there and what was written.
        let mut names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        assert!(names.iter().all(|n| !n.starts_with('.')), "{names:?}");
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o644)).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_drawing_goes_through_an_exclusive_temporary() {
        let dir = scratch("draw");
        let f = dir.join("plot.svg");
        write_with(&f, |p| std::fs::write(p, b"<svg/>")).unwrap();
        assert_eq!(std::fs::read(&f).unwrap(), b"<svg/>");
        let e = write_with(&f, |_| Err("the plot failed")).unwrap_err();
        assert!(
            e.to_string().contains("the plot failed"),
            "{}",
            e.to_string()
        );
        assert_eq!(std::fs::read(&f).unwrap(), b"<svg/>", "the old file stays");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
