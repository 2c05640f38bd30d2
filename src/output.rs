//! Output files that never exist half-written: every file is written under a
//! temporary name beside its final path and renamed into place when complete.
//! Also the `.npy` format (numpy's own), written as a stream.

use crate::error::{Error, Result};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// True once SIGINT or SIGTERM arrived (after [`install_interrupt_handler`]).
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

/// Errs with [`Error::Interrupted`] once a signal arrived: long loops call this
/// between steps, and unwinding drops (so removes) the temporary files.
pub fn check_interrupt() -> Result<()> {
    if interrupted() {
        Err(Error::Interrupted)
    } else {
        Ok(())
    }
}

#[cfg(unix)]
extern "C" fn on_signal(sig: libc::c_int) {
    INTERRUPTED.store(true, Ordering::SeqCst);
    // a second signal ends the process at once
    // SAFETY: signal() is async-signal-safe.
    unsafe {
        libc::signal(sig, libc::SIG_DFL);
    }
}

/// SIGINT and SIGTERM stop the work at the next tile and remove the outputs in
/// progress, instead of killing the process mid-write.
pub fn install_interrupt_handler() {
    #[cfg(unix)]
    // SAFETY: the handler only stores to an atomic and calls signal().
    unsafe {
        let h = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
        libc::signal(libc::SIGINT, h);
        libc::signal(libc::SIGTERM, h);
    }
}

fn io_err(path: &Path, e: std::io::Error) -> Error {
    Error::Io {
        path: path.display().to_string(),
        source: e,
    }
}

/// Checks, before any work, that `path` can be written: its directory exists and
/// is a directory, and `path` is not a directory itself.
pub fn check_output_path(path: &Path, flag: &str) -> Result<()> {
    let dir = parent_dir(path);
    if !dir.is_dir() {
        return Err(Error::Request(format!(
            "{flag} {}: directory {} does not exist",
            path.display(),
            dir.display()
        )));
    }
    if path.is_dir() {
        return Err(Error::Request(format!(
            "{flag} {}: is a directory, not a file",
            path.display()
        )));
    }
    // an existing device, pipe or socket is never replaced by a rename
    if let Ok(meta) = std::fs::metadata(path) {
        if !meta.is_file() {
            return Err(Error::Request(format!(
                "{flag} {}: exists and is not a regular file",
                path.display()
            )));
        }
    }
    Ok(())
}

fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Free bytes on the file system holding `path`'s directory, where the platform
/// tells.
pub fn free_bytes(path: &Path) -> Option<u64> {
    #[cfg(unix)]
    {
        use std::ffi::CString;
        use std::os::unix::ffi::OsStrExt;
        let dir = parent_dir(path);
        let c = CString::new(dir.as_os_str().as_bytes()).ok()?;
        let mut s: libc::statvfs = unsafe { std::mem::zeroed() };
        // SAFETY: c is a valid NUL-terminated path, s a valid out-pointer.
        let rc = unsafe { libc::statvfs(c.as_ptr(), &mut s) };
        if rc == 0 {
            return Some(s.f_bavail as u64 * s.f_frsize as u64);
        }
        None
    }
    #[cfg(not(unix))]
    {
        let _ = path;
        None
    }
}

/// Refuses outputs that would not fit: `needs` is (path, bytes) per output; the
/// outputs that share a directory are added up against its free space.
pub fn check_space(needs: &[(PathBuf, u64)]) -> Result<()> {
    for (path, _) in needs {
        let dir = parent_dir(path);
        let total: u64 = needs
            .iter()
            .filter(|(p, _)| parent_dir(p) == dir)
            .map(|(_, b)| *b)
            .sum();
        if let Some(free) = free_bytes(path) {
            if total > free {
                return Err(Error::Request(format!(
                    "{}: the outputs need {} but only {} are free there; use a smaller grid",
                    path.display(),
                    human_bytes(total),
                    human_bytes(free)
                )));
            }
        }
    }
    Ok(())
}

pub fn human_bytes(b: u64) -> String {
    let units = ["B", "KiB", "MiB", "GiB", "TiB", "PiB"];
    let mut x = b as f64;
    let mut i = 0;
    while x >= 1024.0 && i + 1 < units.len() {
        x /= 1024.0;
        i += 1;
    }
    format!("{x:.1} {}", units[i])
}

/// A file written under a temporary name and renamed into place by
/// [`AtomicFile::commit`]; dropped without commit, the temporary is removed.
pub struct AtomicFile {
    path: PathBuf,
    tmp: PathBuf,
    writer: Option<BufWriter<File>>,
}

impl AtomicFile {
    pub fn create(path: &Path) -> Result<AtomicFile> {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_else(|| "out".into());
        let tmp = parent_dir(path).join(format!(".{name}.tmp-{}", std::process::id()));
        let f = File::create(&tmp).map_err(|e| io_err(&tmp, e))?;
        Ok(AtomicFile {
            path: path.to_path_buf(),
            tmp,
            writer: Some(BufWriter::with_capacity(1 << 20, f)),
        })
    }

    pub fn write_all(&mut self, bytes: &[u8]) -> Result<()> {
        let w = self.writer.as_mut().expect("open");
        w.write_all(bytes).map_err(|e| io_err(&self.path, e))
    }

    /// Flushes, syncs and renames into place.
    pub fn commit(mut self) -> Result<()> {
        let w = self.writer.take().expect("open");
        let f = w
            .into_inner()
            .map_err(|e| io_err(&self.path, e.into_error()))?;
        f.sync_all().map_err(|e| io_err(&self.path, e))?;
        drop(f);
        std::fs::rename(&self.tmp, &self.path).map_err(|e| io_err(&self.path, e))
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Writes a JSON value, pretty-printed, to `path` atomically.
pub fn write_json(path: &Path, value: &serde_json::Value) -> Result<()> {
    write_atomic(
        path,
        serde_json::to_string_pretty(value)
            .expect("a JSON value serialises")
            .as_bytes(),
    )
}

/// Writes `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes)?;
    f.commit()
}

/// The `.npy` header (format 1.0) of a little-endian float32 C-order array.
pub fn npy_header(shape: &[usize]) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    let shape_txt = if dims.len() == 1 {
        format!("({},)", dims[0])
    } else {
        format!("({})", dims.join(", "))
    };
    let mut dict = format!("{{'descr': '<f4', 'fortran_order': False, 'shape': {shape_txt}, }}");
    // magic (6) + version (2) + length (2) + dict + '\n' padded to 64 bytes
    let unpadded = 10 + dict.len() + 1;
    let pad = (64 - unpadded % 64) % 64;
    dict.push_str(&" ".repeat(pad));
    dict.push('\n');
    let mut out = Vec::with_capacity(10 + dict.len());
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(dict.len() as u16).to_le_bytes());
    out.extend_from_slice(dict.as_bytes());
    out
}

/// A float32 `.npy` file written as a stream of values in C order.
pub struct NpyWriter {
    file: AtomicFile,
    expected: u64,
    written: u64,
}

impl NpyWriter {
    pub fn create(path: &Path, shape: &[usize]) -> Result<NpyWriter> {
        let mut file = AtomicFile::create(path)?;
        file.write_all(&npy_header(shape))?;
        Ok(NpyWriter {
            file,
            expected: shape.iter().map(|&d| d as u64).product(),
            written: 0,
        })
    }

    pub fn write(&mut self, values: &[f32]) -> Result<()> {
        let mut buf = Vec::with_capacity(values.len() * 4);
        for v in values {
            buf.extend_from_slice(&v.to_le_bytes());
        }
        self.written += values.len() as u64;
        self.file.write_all(&buf)
    }

    pub fn finish(self) -> Result<()> {
        if self.written != self.expected {
            return Err(Error::Numerical(format!(
                "field has {} values, expected {}",
                self.written, self.expected
            )));
        }
        self.file.commit()
    }
}

/// `FILE.npy` -> `FILE.json`.
pub fn sidecar_path(path: &Path) -> PathBuf {
    path.with_extension("json")
}
