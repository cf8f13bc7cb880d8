//! Reading input files safely: regular files only, and no more bytes than a bound.
//!
//! A path that names a FIFO, a device, a socket or a folder would block the reader forever
//! or feed it unbounded data (`/dev/zero`), so every reader of hola, the trusted checker
//! among them, opens its files through [`read_regular`]: the file is opened, its type is
//! taken from the open handle (no race with a rename), and only a regular file is read.
//!
//! Invariant: [`read_regular`] never reads more than `max_bytes + 1` bytes and never
//! blocks on anything but a regular file's disk I/O.

use std::io::Read;
use std::path::Path;

/// The largest input file any reader accepts (256 MiB): far above every instance, plan,
/// scenario or certificate hola writes, far below what would exhaust the machine.
pub const MAX_INPUT_BYTES: u64 = 256 << 20;

/// The error kind and message of a path that is not a regular file.
fn not_regular(kind: &str) -> std::io::Error {
    std::io::Error::new(
        std::io::ErrorKind::InvalidInput,
        format!("not a regular file ({kind}); hola reads regular files only"),
    )
}

/// Checks that `path` names a regular file (links followed) without opening it.
///
/// # Errors
/// The error of looking it up, or [`std::io::ErrorKind::InvalidInput`] naming its kind.
pub fn check_regular(path: &Path) -> std::io::Result<()> {
    let meta = std::fs::metadata(path)?;
    if meta.is_file() {
        Ok(())
    } else {
        Err(not_regular(kind_of(&meta)))
    }
}

/// Reads the regular file at `path` whole, refusing any other kind of file (FIFO, device,
/// socket, folder) and files above `max_bytes`.
///
/// # Errors
/// The open or read error; [`std::io::ErrorKind::InvalidInput`] for a file that is not
/// regular or is larger than `max_bytes` (the message says which).
pub fn read_regular(path: &Path, max_bytes: u64) -> std::io::Result<Vec<u8>> {
    // Opening a FIFO for reading blocks until a writer appears: look at the path first
    // (following links), then check the open handle again.
    check_regular(path)?;
    let file = open_nonblocking(path)?;
    let meta = file.metadata()?;
    if !meta.is_file() {
        return Err(not_regular(kind_of(&meta)));
    }
    if meta.len() > max_bytes {
        return Err(too_large(meta.len(), max_bytes));
    }
    let mut bytes = Vec::with_capacity(meta.len().min(MAX_INPUT_BYTES) as usize);
    file.take(max_bytes.saturating_add(1))
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > max_bytes {
        return Err(too_large(bytes.len() as u64, max_bytes));
    }
    Ok(bytes)
}

/// Reads the regular file at `path` as UTF-8 text (see [`read_regular`]), at most
/// [`MAX_INPUT_BYTES`].
///
/// # Errors
/// As [`read_regular`]; [`std::io::ErrorKind::InvalidData`] for text that is not UTF-8.
pub fn read_regular_text(path: &Path) -> std::io::Result<String> {
    let bytes = read_regular(path, MAX_INPUT_BYTES)?;
    String::from_utf8(bytes).map_err(|e| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "not UTF-8 text (a bad byte at offset {})",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

/// Opens `path` for reading; on Linux with `O_NONBLOCK`, so that a FIFO swapped in after
/// the first look cannot block the open (regular files ignore the flag).
fn open_nonblocking(path: &Path) -> std::io::Result<std::fs::File> {
    let mut o = std::fs::OpenOptions::new();
    o.read(true);
    #[cfg(target_os = "linux")]
    {
        use std::os::unix::fs::OpenOptionsExt;
        const O_NONBLOCK: i32 = 0o4000;
        o.custom_flags(O_NONBLOCK);
    }
    o.open(path)
}

fn too_large(len: u64, max: u64) -> std::io::Error {
    std::io::Error::new(
        std::io::ErrorKind::InvalidInput,
        format!(
            "{} is larger than the largest input hola reads ({})",
            crate::limits::bytes(len),
            crate::limits::bytes(max)
        ),
    )
}

fn kind_of(meta: &std::fs::Metadata) -> &'static str {
    let t = meta.file_type();
    if t.is_dir() {
        return "a folder";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    "not a regular file"
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn folders_and_devices_are_refused_and_files_are_read() {
        let e = read_regular(Path::new("/"), 10).unwrap_err();
        assert!(e.to_string().contains("a folder"), "{e}");
        #[cfg(unix)]
        {
            let e = read_regular(Path::new("/dev/zero"), 10).unwrap_err();
            assert!(e.to_string().contains("a device"), "{e}");
        }
        let p = std::env::temp_dir().join(format!("hola-input-{}", std::process::id()));
        std::fs::write(&p, "abc").unwrap();
        assert_eq!(read_regular(&p, 3).unwrap(), b"abc");
        assert!(read_regular(&p, 2).is_err());
        assert_eq!(read_regular_text(&p).unwrap(), "abc");
        std::fs::remove_file(&p).unwrap();
    }
}
