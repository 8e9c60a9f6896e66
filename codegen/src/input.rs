//! Reading input files (specs, URDFs) with bounds: only a regular file is read (a FIFO would
//! block forever, a device such as `/dev/zero` would never end), and no more than
//! [`MAX_INPUT_BYTES`]. Every file the compiler and the CLI read goes through [`read_input`].

use std::io::Read;
use std::path::Path;

/// The largest input file read (bytes): 64 MiB, some ten times the largest robot description
/// we know of (URDFs are kilobytes to a few megabytes; meshes are never read).
pub const MAX_INPUT_BYTES: u64 = 64 << 20;

/// The text of the file at `path`: a regular file (a symbolic link to one is fine) of at most
/// [`MAX_INPUT_BYTES`], in UTF-8. Errors say which of these it is not.
pub fn read_input(path: &Path) -> std::io::Result<String> {
    use std::io::{Error, ErrorKind};
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    // Opening a FIFO for reading blocks until a writer comes: open without blocking, then look
    // at what was opened.
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        const O_NONBLOCK: i32 = 0o4000;
        options.custom_flags(O_NONBLOCK);
    }
    let file = options.open(path)?;
    let meta = file.metadata()?;
    if !meta.is_file() {
        return Err(Error::new(
            ErrorKind::InvalidInput,
            "not a regular file (a FIFO, a device, a directory or a socket): pdac reads \
             regular files only",
        ));
    }
    if meta.len() > MAX_INPUT_BYTES {
        return Err(Error::new(
            ErrorKind::InvalidInput,
            format!(
                "{} bytes, more than the {} MiB an input file may have",
                meta.len(),
                MAX_INPUT_BYTES >> 20
            ),
        ));
    }
    let mut bytes = Vec::new();
    // The file may grow after the check: read one byte past the limit at most.
    file.take(MAX_INPUT_BYTES + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(Error::new(
            ErrorKind::InvalidInput,
            format!(
                "more than the {} MiB an input file may have",
                MAX_INPUT_BYTES >> 20
            ),
        ));
    }
    String::from_utf8(bytes).map_err(|_| Error::new(ErrorKind::InvalidData, "not UTF-8 text"))
}

/// Whether a terminal or an editor would not show `c` as itself: a control character (C0 or C1),
/// a bidirectional-formatting character (which reorders the text around it), an invisible
/// joiner or separator, or a line or paragraph separator. Names with one are refused; messages
/// escape them.
pub fn is_hidden(c: char) -> bool {
    c.is_control()
        || matches!(
            c,
            '\u{200b}'..='\u{200f}'
                | '\u{202a}'..='\u{202e}'
                | '\u{2060}'..='\u{2069}'
                | '\u{2028}'
                | '\u{2029}'
                | '\u{061c}'
                | '\u{feff}'
        )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_regular_files_and_refuses_the_rest() {
        let dir = std::env::temp_dir().join(format!("pdac-input-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("a.toml");
        std::fs::write(&f, "x = 1").unwrap();
        assert_eq!(read_input(&f).unwrap(), "x = 1");
        let e = read_input(&dir).unwrap_err();
        assert!(e.to_string().contains("not a regular file"), "{e}");
        #[cfg(unix)]
        {
            let e = read_input(Path::new("/dev/zero")).unwrap_err();
            assert!(e.to_string().contains("not a regular file"), "{e}");
            let fifo = dir.join("pipe.toml");
            if std::process::Command::new("mkfifo")
                .arg(&fifo)
                .status()
                .is_ok_and(|s| s.success())
            {
                let e = read_input(&fifo).unwrap_err();
                assert!(e.to_string().contains("not a regular file"), "{e}");
            }
        }
        // Past the limit (a sparse file: no disk is used).
        let big = dir.join("big.urdf");
        let file = std::fs::File::create(&big).unwrap();
        file.set_len(MAX_INPUT_BYTES + 1).unwrap();
        let e = read_input(&big).unwrap_err();
        assert!(e.to_string().contains("MiB"), "{e}");
        std::fs::write(&f, [0xff, 0xfe]).unwrap();
        assert!(read_input(&f).unwrap_err().to_string().contains("UTF-8"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
