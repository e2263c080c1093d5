//! Reading an input file with bounds: only a regular file is read (a FIFO would block forever and
//! a device such as `/dev/zero` never ends), and at most a limit of bytes (a 200 MB file that an
//! LLM wrote or a link to a device must not take the machine's memory). One rule for every input
//! of every front end (PDDL, plans, knowledge files, detections, instructions); the limit is per
//! process, set by the front ends' `--max-input-mb` option.

use std::io::{self, Read as _};
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

/// 256 MiB: ten times the largest IPC problem of the benchmark collection; raise it per run.
pub const DEFAULT_MAX_INPUT_BYTES: u64 = 256 << 20;

static MAX_INPUT_BYTES: AtomicU64 = AtomicU64::new(DEFAULT_MAX_INPUT_BYTES);

/// Sets the process's limit (`--max-input-mb`).
pub fn set_max_input_bytes(bytes: u64) {
    MAX_INPUT_BYTES.store(bytes, Ordering::Relaxed);
}

pub fn max_input_bytes() -> u64 {
    MAX_INPUT_BYTES.load(Ordering::Relaxed)
}

/// What a path is, for the message when it is not a regular file.
fn kind(meta: &std::fs::Metadata) -> &'static str {
    use std::os::unix::fs::FileTypeExt as _;
    let t = meta.file_type();
    if t.is_dir() {
        "a folder"
    } else if t.is_fifo() {
        "a FIFO"
    } else if t.is_socket() {
        "a socket"
    } else if t.is_char_device() || t.is_block_device() {
        "a device"
    } else {
        "not a regular file"
    }
}

fn not_regular(meta: &std::fs::Metadata) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, format!("{}: only a regular file is read", kind(meta)))
}

/// The bytes of the regular file at `path` (links followed), at most [`max_input_bytes`].
pub fn read_bytes(path: &Path) -> io::Result<Vec<u8>> {
    // Checked before opening: opening a FIFO for reading blocks until a writer comes.
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(not_regular(&meta));
    }
    let file = std::fs::File::open(path)?;
    let meta = file.metadata()?;
    if !meta.is_file() {
        return Err(not_regular(&meta));
    }
    let limit = max_input_bytes();
    let mut bytes = Vec::with_capacity(meta.len().min(limit) as usize);
    file.take(limit.saturating_add(1)).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(io::Error::new(
            io::ErrorKind::InvalidData,
            format!("larger than the input limit of {} MiB (raise it with --max-input-mb)", limit >> 20),
        ));
    }
    Ok(bytes)
}

/// As [`read_bytes`], as UTF-8 text.
pub fn read_text(path: &Path) -> io::Result<String> {
    String::from_utf8(read_bytes(path)?).map_err(|e| {
        io::Error::new(io::ErrorKind::InvalidData, format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to()))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fifo_a_folder_and_a_device_are_refused_at_once() {
        let dir = std::env::temp_dir().join(format!("pddl-input-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let fifo = dir.join("fifo.pddl");
        assert!(std::process::Command::new("mkfifo").arg(&fifo).status().unwrap().success());
        let e = read_bytes(&fifo).unwrap_err();
        assert_eq!(e.to_string(), "a FIFO: only a regular file is read");
        assert_eq!(read_bytes(&dir).unwrap_err().to_string(), "a folder: only a regular file is read");
        let link = dir.join("zero.pddl");
        std::os::unix::fs::symlink("/dev/zero", &link).unwrap();
        assert_eq!(read_bytes(&link).unwrap_err().to_string(), "a device: only a regular file is read");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_file_over_the_limit_is_refused_and_one_at_it_is_read() {
        let path = std::env::temp_dir().join(format!("pddl-input-size-{}", std::process::id()));
        std::fs::write(&path, vec![b'x'; 3 << 20]).unwrap();
        // The limit is per process: this test alone changes it, and puts it back.
        set_max_input_bytes(2 << 20);
        let over = read_bytes(&path).unwrap_err().to_string();
        set_max_input_bytes(3 << 20);
        let at = read_bytes(&path).map(|b| b.len());
        set_max_input_bytes(DEFAULT_MAX_INPUT_BYTES);
        assert_eq!(over, "larger than the input limit of 2 MiB (raise it with --max-input-mb)");
        assert_eq!(at.unwrap(), 3 << 20);
        let _ = std::fs::remove_file(&path);
    }
}
