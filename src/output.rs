//! Output files that never exist half-written: every file is written under a
//! temporary name beside its final path and renamed into place when complete.
//! Also the `.npy` format (numpy's own), written as a stream.

use crate::error::{Error, Result};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Things in progress that a signal must let the run remove or finish (see
/// [`Hold`]): while none is held, the first signal ends the process at once.
static HELD: AtomicUsize = AtomicUsize::new(0);

/// Held while something exists that an interruption must clean up or let
/// finish: an output's temporary file, a directory made for outputs, a
/// fuzzing campaign's scratch and children, and (for good) outputs renamed
/// into place. While any is held a signal only sets the flag, and the run
/// stops at its next [`check_interrupt`] and removes what it made; while none
/// is (reading input, computing before the first output exists) the first
/// signal ends the process at once with exit 130, as there is nothing to
/// remove: a long computation need not reach a check first.
pub struct Hold(());

impl Hold {
    pub fn new() -> Hold {
        HELD.fetch_add(1, Ordering::SeqCst);
        Hold(())
    }

    /// Held until the process ends: outputs are being renamed into place, so
    /// a signal must no longer end the run with exit 130 (all outputs or none).
    pub fn forever(self) {
        std::mem::forget(self);
    }
}

impl Default for Hold {
    fn default() -> Hold {
        Hold::new()
    }
}

impl Drop for Hold {
    fn drop(&mut self) {
        HELD.fetch_sub(1, Ordering::SeqCst);
    }
}

/// True once SIGINT, SIGTERM or SIGHUP arrived (after [`install_interrupt_handler`]).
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

/// What the binary prints on an interruption (the text of
/// `Error::Interrupted`, as `main` prints it).
#[cfg(unix)]
const INTERRUPTED_LINE: &[u8] = b"huntmap: interrupted: no output file was left half-written\n";

#[cfg(unix)]
extern "C" fn on_signal(sig: libc::c_int) {
    INTERRUPTED.store(true, Ordering::SeqCst);
    // SAFETY: write(), _exit() and signal() are async-signal-safe.
    unsafe {
        if HELD.load(Ordering::SeqCst) == 0 {
            // nothing to remove or finish: end now
            libc::write(2, INTERRUPTED_LINE.as_ptr().cast(), INTERRUPTED_LINE.len());
            libc::_exit(130);
        }
        // a second signal ends the process at once
        libc::signal(sig, libc::SIG_DFL);
    }
}

/// SIGINT, SIGTERM and SIGHUP end the run with exit 130: at once where no
/// output is in progress (see [`Hold`]), else at the next check, removing the
/// outputs in progress, instead of killing the process mid-write. SIGXFSZ (a
/// file-size limit, `ulimit -f`) is ignored, so that a write past the limit
/// fails with EFBIG and the run removes its temporaries and says which file,
/// as for a full disk, instead of being killed with them left behind.
pub fn install_interrupt_handler() {
    #[cfg(unix)]
    // SAFETY: the handler only stores to and loads atomics and calls
    // async-signal-safe functions.
    unsafe {
        let h = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
        libc::signal(libc::SIGINT, h);
        libc::signal(libc::SIGTERM, h);
        libc::signal(libc::SIGHUP, h);
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
}

/// Directories made for a run's outputs (shallowest first), removed again
/// (deepest first, each only while empty) unless [`MadeDirs::keep`] is called once the outputs are
/// in place: a failed or interrupted run leaves no directory it made.
pub struct MadeDirs {
    made: Vec<PathBuf>,
    // dropped after the directories are removed
    _hold: Hold,
}

impl MadeDirs {
    /// `create_dir_all(dir)`, remembering which directories it made; `flag`
    /// names the option in errors.
    pub fn create(dir: &Path, flag: &str) -> Result<MadeDirs> {
        let mut made = MadeDirs {
            made: Vec::new(),
            _hold: Hold::new(),
        };
        if let Ok(meta) = std::fs::metadata(dir) {
            if !meta.is_dir() {
                return Err(Error::Request(format!(
                    "{flag} {}: exists and is not a directory",
                    dir.display()
                )));
            }
            return Ok(made);
        }
        // the missing ancestors, deepest first
        let mut missing = Vec::new();
        let mut d = Some(dir);
        while let Some(p) = d {
            if p.as_os_str().is_empty() || std::fs::symlink_metadata(p).is_ok() {
                break;
            }
            missing.push(p.to_path_buf());
            d = p.parent();
        }
        // made shallowest first, each remembered as soon as it exists (one
        // made meanwhile by another process is not ours to remove)
        for p in missing.into_iter().rev() {
            match std::fs::create_dir(&p) {
                Ok(()) => made.made.push(p),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && p.is_dir() => {}
                Err(e) => return Err(io_err(&p, e)),
            }
        }
        Ok(made)
    }

    /// The outputs are in place: the directories stay.
    pub fn keep(mut self) {
        self.made.clear();
    }
}

impl Drop for MadeDirs {
    fn drop(&mut self) {
        // deepest first
        for d in self.made.iter().rev() {
            let _ = std::fs::remove_dir(d);
        }
    }
}

/// Opens an input file for reading without blocking in `open` on a named pipe
/// that no process writes (`mkfifo f.toml`), which would hang the run: the
/// pipe is opened non-blocking, then set back to blocking reads, so that a
/// pipe with a writer (`--vehicle <(generate)`) is read as usual and one
/// without reads as empty.
pub fn open_input(path: &Path) -> std::io::Result<File> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        use std::os::unix::io::AsRawFd;
        let f = std::fs::OpenOptions::new()
            .read(true)
            .custom_flags(libc::O_NONBLOCK)
            .open(path)?;
        // SAFETY: fcntl on a descriptor this function owns
        let rc = unsafe {
            let fd = f.as_raw_fd();
            let flags = libc::fcntl(fd, libc::F_GETFL);
            if flags < 0 {
                flags
            } else {
                libc::fcntl(fd, libc::F_SETFL, flags & !libc::O_NONBLOCK)
            }
        };
        if rc < 0 {
            return Err(std::io::Error::last_os_error());
        }
        Ok(f)
    }
    #[cfg(not(unix))]
    {
        File::open(path)
    }
}

/// One line on stderr. A closed or broken stderr never ends the run (the
/// binary ignores SIGPIPE and this ignores the write's error), so the outputs
/// in progress are still completed or removed.
pub fn note(line: &str) {
    use std::io::Write as _;
    let _ = writeln!(std::io::stderr(), "{line}");
}

/// A progress bar on stderr for `len` steps, drawn only once the work has run
/// for a second (and never with `quiet`); `what` names the steps.
pub fn progress(len: u64, what: &str, quiet: bool) -> Progress {
    let bar = indicatif::ProgressBar::with_draw_target(
        Some(len),
        indicatif::ProgressDrawTarget::hidden(),
    );
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{{bar:40}} {{pos}}/{{len}} {what}, {{elapsed}} elapsed, about {{eta}} left"
        ))
        .expect("a valid template"),
    );
    Progress {
        bar,
        quiet,
        shown: std::sync::atomic::AtomicBool::new(false),
        start: std::time::Instant::now(),
    }
}

/// See [`progress`]; shared between threads.
pub struct Progress {
    bar: indicatif::ProgressBar,
    quiet: bool,
    shown: std::sync::atomic::AtomicBool,
    start: std::time::Instant,
}

impl Progress {
    pub fn inc(&self, n: u64) {
        self.bar.inc(n);
        if !self.quiet
            && self.start.elapsed().as_secs_f64() > 1.0
            && !self.shown.swap(true, Ordering::SeqCst)
        {
            self.bar
                .set_draw_target(indicatif::ProgressDrawTarget::stderr());
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.bar.finish_and_clear();
    }
}

fn io_err(path: &Path, e: std::io::Error) -> Error {
    Error::Io {
        path: path.display().to_string(),
        source: e,
    }
}

/// The extension a file given to `flag` must have: a picture, field or table
/// is written in the format its name says (`--png a.svg` would write PNG bytes
/// under a name that says SVG).
fn extension_of(flag: &str) -> Option<&'static str> {
    match flag {
        "--png" => Some("png"),
        "--svg" => Some("svg"),
        "--field" => Some("npy"),
        "--csv" => Some("csv"),
        "--json" => Some("json"),
        _ => None,
    }
}

/// Refuses a `path` given to `flag` whose extension is not its format's
/// ([`check_output_path`] checks it; a split run, which writes only its part
/// file, checks its final outputs' with this before the work, not at merge).
pub fn check_extension(path: &Path, flag: &str) -> Result<()> {
    if let Some(ext) = extension_of(flag) {
        let given = path.extension().and_then(|e| e.to_str());
        if !given.is_some_and(|g| g.eq_ignore_ascii_case(ext)) {
            return Err(Error::Request(format!(
                "{flag} {}: the file must end in .{ext}",
                path.display()
            )));
        }
    }
    Ok(())
}

/// Refuses, before the work, a split run's final output whose file name the
/// part files cannot carry: they name each output by its file name as text,
/// and merge writes the outputs under those names, so a name that is not
/// UTF-8 (merge would write another) or holds a control character (merge
/// refuses it) would waste every part.
pub fn check_split_name(path: &Path, flag: &str) -> Result<()> {
    let name = path.file_name().unwrap_or_default();
    match name.to_str() {
        None => Err(Error::Request(format!(
            "{flag} {}: with --tile the file name must be UTF-8 text (the part files carry it as text)",
            path.display()
        ))),
        Some(s) if s.chars().any(char::is_control) => Err(Error::Request(format!(
            "{flag} {s:?}: with --tile a file name with a control character cannot be carried by the part files"
        ))),
        Some(_) => Ok(()),
    }
}

/// Checks, before any work, that `path` can be written: it names a file (no
/// trailing `/`) with the extension of its flag's format (`--png` .png, `--svg`
/// .svg, `--field` .npy, `--csv` .csv, `--json` .json, in any case), its
/// directory exists, is a directory and takes a new file (a probe temporary is
/// made there and removed), and `path` is not a directory, device, pipe or
/// socket.
pub fn check_output_path(path: &Path, flag: &str) -> Result<()> {
    let dir = parent_dir(path);
    let text = path.as_os_str().to_string_lossy();
    if text.ends_with('/') || path.file_name().is_none() {
        return Err(Error::Request(format!(
            "{flag} {}: names a directory, not a file",
            path.display()
        )));
    }
    if !dir.is_dir() {
        let why = if dir.exists() {
            "is not a directory"
        } else {
            "does not exist"
        };
        return Err(Error::Request(format!(
            "{flag} {}: directory {} {why}",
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
    let _hold = Hold::new();
    if let Err(e) = tempfile::Builder::new()
        .prefix(".huntmap-probe-")
        .tempfile_in(&dir)
    {
        return Err(Error::Request(format!(
            "{flag} {}: cannot write in directory {}: {e}",
            path.display(),
            dir.display()
        )));
    }
    #[cfg(unix)]
    if let Some(why) = sticky_refusal(path, &dir) {
        return Err(Error::Request(format!("{flag} {}: {why}", path.display())));
    }
    check_extension(path, flag)
}

/// In a sticky directory (such as /tmp) only the owner of a file (or of the
/// directory) may replace it: say so before the work, not at the rename.
#[cfg(unix)]
fn sticky_refusal(path: &Path, dir: &Path) -> Option<String> {
    use std::os::unix::fs::MetadataExt;
    let d = std::fs::metadata(dir).ok()?;
    let f = std::fs::symlink_metadata(path).ok()?;
    // SAFETY: geteuid has no preconditions.
    let me = unsafe { libc::geteuid() };
    if d.mode() & 0o1000 != 0 && me != 0 && f.uid() != me && d.uid() != me {
        return Some(format!(
            "exists in the sticky directory {} and belongs to another user (uid {}), so it cannot be replaced",
            dir.display(),
            f.uid()
        ));
    }
    None
}

/// What a path will be once written: the file it names where one exists
/// (device and inode, so hard links and symbolic links are the same file),
/// else its canonical directory joined with its name.
#[derive(Debug, PartialEq, Eq)]
enum Identity {
    Inode(u64, u64),
    Path(PathBuf),
}

fn identity(path: &Path) -> Identity {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let Ok(m) = std::fs::metadata(path) {
            return Identity::Inode(m.dev(), m.ino());
        }
    }
    let dir = parent_dir(path);
    let dir = dir.canonicalize().unwrap_or(dir);
    match path.file_name() {
        Some(n) => Identity::Path(dir.join(n)),
        None => Identity::Path(dir),
    }
}

/// Refuses, before any work, two outputs that are one file however spelled
/// (`x` and `./x`, hard and symbolic links, a sidecar or part file that is
/// another output), and an output that is one of the inputs. Each entry is
/// (what names it, e.g. "--field" or "--field's sidecar", path).
pub fn check_distinct(outputs: &[(String, PathBuf)], inputs: &[(String, PathBuf)]) -> Result<()> {
    let ids: Vec<Identity> = outputs.iter().map(|(_, p)| identity(p)).collect();
    for i in 0..outputs.len() {
        for j in 0..i {
            if ids[i] == ids[j] {
                return Err(Error::Request(format!(
                    "{} {} and {} {} are the same file: give each output its own name",
                    outputs[j].0,
                    outputs[j].1.display(),
                    outputs[i].0,
                    outputs[i].1.display()
                )));
            }
        }
        for (flag, p) in inputs {
            if p.exists() && identity(p) == ids[i] {
                return Err(Error::Request(format!(
                    "{} {} is the input {flag} {}: refusing to overwrite an input",
                    outputs[i].0,
                    outputs[i].1.display(),
                    p.display()
                )));
            }
        }
    }
    Ok(())
}

/// The outputs of a split run (`--tile`), checked before any work: its part
/// file `part`, and the outputs `merge` will write where it puts them, by file
/// name beside the part (a directory, a pipe or an input there would stop the
/// merge): each path's kind ([`check_output_path`]) and distinct from each
/// other and from `inputs`. (`merge --dir` writes them elsewhere: these are the
/// parts' own directory's.)
pub fn check_split_outputs(
    outputs: &[(String, PathBuf)],
    inputs: &[(String, PathBuf)],
    part: &Path,
) -> Result<()> {
    let dir = parent_dir(part);
    let merged: Vec<(String, PathBuf)> = outputs
        .iter()
        .filter_map(|(flag, p)| {
            p.file_name().map(|n| {
                (
                    format!("{flag} {}, merged beside the parts as", p.display()),
                    dir.join(n),
                )
            })
        })
        .collect();
    for i in 0..merged.len() {
        for j in 0..i {
            if merged[i].1.file_name() == merged[j].1.file_name() {
                return Err(Error::Request(format!(
                    "{} {} and {} {}: merge writes both beside the parts as {}: give each output its own file name",
                    outputs[j].0,
                    outputs[j].1.display(),
                    outputs[i].0,
                    outputs[i].1.display(),
                    merged[i].1.display()
                )));
            }
        }
    }
    for (flag, p) in &merged {
        check_output_path(p, flag)?;
    }
    check_distinct(&merged, inputs)?;
    let flag = "--tile's part file".to_string();
    check_output_path(part, &flag)?;
    check_distinct(&[(flag, part.to_path_buf())], inputs)
}

/// Memory the system can still give this process, bytes (Linux's
/// MemAvailable), where the platform tells.
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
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

/// How well an output's size is known before it is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Size {
    /// The bytes it will have (a field, a part).
    Exact,
    /// An upper bound (a PNG at its uncompressed pixels, a boundary file with
    /// every grid edge crossed).
    AtMost,
}

/// Refuses outputs that would not fit: `needs` is (path, bytes, how well
/// known) per output; the outputs that share a directory are added up against
/// its free space. Where only the upper bounds ([`Size::AtMost`]) exceed it, a
/// note says they may not fit, and the run goes on.
pub fn check_space(needs: &[(PathBuf, u64, Size)]) -> Result<()> {
    let mut seen: Vec<PathBuf> = Vec::new();
    for (path, _, _) in needs {
        let dir = parent_dir(path);
        if seen.contains(&dir) {
            continue;
        }
        seen.push(dir.clone());
        let here: Vec<&(PathBuf, u64, Size)> = needs
            .iter()
            .filter(|(p, _, _)| parent_dir(p) == dir)
            .collect();
        let total: u64 = here.iter().map(|(_, b, _)| *b).sum();
        let Some(free) = free_bytes(path) else {
            continue;
        };
        if total <= free {
            continue;
        }
        // what is sure: the exact sizes, and a page of each bounded one
        let exact: u64 = here
            .iter()
            .map(|(_, b, s)| match s {
                Size::Exact => *b,
                Size::AtMost => (*b).min(4096),
            })
            .sum();
        let need = if here.iter().all(|(_, _, s)| *s == Size::Exact) {
            format!("need {}", human_bytes(total))
        } else {
            format!(
                "need up to {} (at least {}; a picture is counted at its uncompressed pixels, a boundary file with every grid edge crossed)",
                human_bytes(total),
                human_bytes(exact)
            )
        };
        if exact > free {
            return Err(Error::Request(format!(
                "{}: the outputs {need} but only {} are free there; use a smaller grid or write them elsewhere",
                path.display(),
                human_bytes(free)
            )));
        }
        // only the bounds exceed it: a PNG is most often a few per cent of its
        // bound, and a write that fails leaves no output (they are committed
        // together)
        note(&format!(
            "huntmap: note: {}: the outputs {need} and {} are free there: they may not fit (were a write to fail, no output is written)",
            path.display(),
            human_bytes(free)
        ));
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
/// [`AtomicFile::commit`] (or, with the other outputs of a run, by
/// [`commit_all`]); dropped without commit, the temporary is removed.
///
/// The temporary is made by the `tempfile` crate: created exclusively (O_EXCL,
/// so never through a symbolic link planted at its name, dangling or not) under
/// an unpredictable name `.NAME.tmp-RANDOM` beside the final path, with the
/// permissions a plain `File::create` gives (0666 less the umask).
pub struct AtomicFile {
    path: PathBuf,
    writer: Option<BufWriter<tempfile::NamedTempFile>>,
    // dropped after the writer (fields drop in order): held until the
    // temporary is gone
    _hold: Hold,
}

impl AtomicFile {
    pub fn create(path: &Path) -> Result<AtomicFile> {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_else(|| "out".into());
        let dir = parent_dir(path);
        // held before the temporary exists
        let hold = Hold::new();
        let prefix = format!(".{name}.tmp-");
        let mut b = tempfile::Builder::new();
        b.prefix(&prefix).rand_bytes(10);
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            b.permissions(std::fs::Permissions::from_mode(0o666));
        }
        let f = b.tempfile_in(&dir).map_err(|e| io_err(path, e))?;
        Ok(AtomicFile {
            path: path.to_path_buf(),
            writer: Some(BufWriter::with_capacity(1 << 20, f)),
            _hold: hold,
        })
    }

    /// The final path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    pub fn write_all(&mut self, bytes: &[u8]) -> Result<()> {
        let w = self.writer.as_mut().expect("open");
        w.write_all(bytes).map_err(|e| io_err(&self.path, e))
    }

    /// Flushes and syncs; the data stays under the temporary name.
    fn sync(&mut self) -> Result<()> {
        let w = self.writer.as_mut().expect("open");
        w.flush().map_err(|e| io_err(&self.path, e))?;
        w.get_ref()
            .as_file()
            .sync_all()
            .map_err(|e| io_err(&self.path, e))
    }

    /// Flushes, syncs and renames into place; on any failure the temporary is
    /// removed.
    pub fn commit(self) -> Result<()> {
        commit_all(vec![self])
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.writer.as_mut().expect("open").write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.writer.as_mut().expect("open").flush()
    }
}

/// An exclusive advisory lock (flock) on a directory, held while a run renames
/// its outputs into it: two runs writing the same outputs commit one after the
/// other, so a field and its sidecar always come from the same run.
struct DirLock {
    #[cfg(unix)]
    _dir: File,
}

impl DirLock {
    fn take(dir: &Path) -> Result<DirLock> {
        #[cfg(unix)]
        {
            use std::os::unix::io::AsRawFd;
            let f = File::open(dir).map_err(|e| io_err(dir, e))?;
            loop {
                // SAFETY: flock on a file descriptor we own.
                let rc = unsafe { libc::flock(f.as_raw_fd(), libc::LOCK_EX) };
                if rc == 0 {
                    break;
                }
                let e = std::io::Error::last_os_error();
                if e.kind() != std::io::ErrorKind::Interrupted {
                    return Err(io_err(dir, e));
                }
            }
            Ok(DirLock { _dir: f })
        }
        #[cfg(not(unix))]
        {
            let _ = dir;
            Ok(DirLock {})
        }
    }
}

/// A second name for the file (or symbolic link) at `path` before a commit
/// replaces it, so that a commit that fails later can put it back: a hard link
/// (no copy), else a copy, else the file itself renamed aside (the directory's
/// write permission, which the commit needs anyway, is enough for that); `None`
/// where nothing is there or none of these works (the commit then replaces it
/// without a way back, as a plain rename would).
fn keep_previous(path: &Path) -> Option<PathBuf> {
    let meta = std::fs::symlink_metadata(path).ok()?;
    let name = path.file_name()?.to_string_lossy().to_string();
    let dir = parent_dir(path);
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos());
    for k in 0..16u32 {
        let bak = dir.join(format!(
            ".{name}.previous-{}-{nanos}-{k}",
            std::process::id()
        ));
        let made = if meta.file_type().is_symlink() {
            #[cfg(unix)]
            {
                std::fs::read_link(path).and_then(|target| std::os::unix::fs::symlink(target, &bak))
            }
            #[cfg(not(unix))]
            {
                return None;
            }
        } else if meta.is_file() {
            std::fs::hard_link(path, &bak).or_else(|e| {
                if e.kind() == std::io::ErrorKind::AlreadyExists {
                    Err(e)
                } else {
                    // a copy made exclusively, never through a link at its name
                    std::fs::OpenOptions::new()
                        .write(true)
                        .create_new(true)
                        .open(&bak)
                        .and_then(|mut to| {
                            let mut from = File::open(path)?;
                            std::io::copy(&mut from, &mut to).map(|_| ())
                        })
                        .inspect_err(|_| {
                            let _ = std::fs::remove_file(&bak);
                        })
                }
            })
        } else {
            return None;
        };
        match made {
            Ok(()) => return Some(bak),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            // neither a link nor a copy (no hard links, an unreadable file):
            // the file itself goes aside until the commit is through
            Err(_) => return std::fs::rename(path, &bak).ok().map(|_| bak),
        }
    }
    None
}

/// Commits the outputs of one run, all or none: every file is flushed and
/// synced under its temporary name first, then (holding a lock on each
/// directory) all are renamed into place. When any step fails, the temporaries
/// are removed, and the files this call had already renamed are removed or,
/// where they replaced a file, the previous file is put back: a failed run
/// leaves the outputs of the run before it as they were.
pub fn commit_all(mut files: Vec<AtomicFile>) -> Result<()> {
    for f in files.iter_mut() {
        f.sync()?;
    }
    check_interrupt()?;
    let mut dirs: Vec<PathBuf> = files
        .iter()
        .map(|f| {
            let d = parent_dir(&f.path);
            d.canonicalize().unwrap_or(d)
        })
        .collect();
    dirs.sort();
    dirs.dedup();
    let _locks = dirs
        .iter()
        .map(|d| DirLock::take(d))
        .collect::<Result<Vec<_>>>()?;
    // from here outputs come into place: a signal no longer ends the run
    Hold::new().forever();
    // (final path, the previous file's second name) of each file in place
    let mut done: Vec<(PathBuf, Option<PathBuf>)> = Vec::new();
    for mut f in files {
        let previous = keep_previous(&f.path);
        let w = f.writer.take().expect("open");
        let result = match w.into_inner() {
            Ok(tmp) => tmp.persist(&f.path).map(|_| ()).map_err(|e| e.error),
            Err(e) => Err(e.into_error()),
        };
        if let Err(e) = result {
            if let Some(b) = &previous {
                if std::fs::symlink_metadata(&f.path).is_err() {
                    // it had gone aside (no link, no copy): back it comes
                    let _ = std::fs::rename(b, &f.path);
                } else {
                    let _ = std::fs::remove_file(b);
                }
            }
            let mut kept = Vec::new();
            for (p, previous) in done.iter().rev() {
                match previous {
                    Some(b) => {
                        // never removed where it could not go back: it may be
                        // the previous file's only copy
                        if std::fs::rename(b, p).is_err() {
                            kept.push(format!("{} is kept as {}", p.display(), b.display()));
                        }
                    }
                    None => {
                        let _ = std::fs::remove_file(p);
                    }
                }
            }
            let e = io_err(&f.path, e);
            if kept.is_empty() {
                return Err(e);
            }
            return Err(Error::Output(format!(
                "{e}; the previous outputs could not all be put back: {}",
                kept.join(", ")
            )));
        }
        done.push((f.path.clone(), previous));
    }
    for (_, previous) in done {
        if let Some(b) = previous {
            let _ = std::fs::remove_file(b);
        }
    }
    Ok(())
}

/// A complete file of `bytes`, not yet committed.
pub fn bytes_file(path: &Path, bytes: &[u8]) -> Result<AtomicFile> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes)?;
    Ok(f)
}

/// A pretty-printed JSON file, not yet committed.
pub fn json_file(path: &Path, value: &serde_json::Value) -> Result<AtomicFile> {
    let mut f = AtomicFile::create(path)?;
    serde_json::to_writer_pretty(&mut f, value).map_err(|e| io_err(path, e.into()))?;
    Ok(f)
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

/// A shape as Python writes the tuple: `(200,)`, `(64, 200)`.
pub fn shape_tuple(shape: &[usize]) -> String {
    let dims: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    if dims.len() == 1 {
        format!("({},)", dims[0])
    } else {
        format!("({})", dims.join(", "))
    }
}

/// The `.npy` header (format 1.0) of a little-endian float32 C-order array.
pub fn npy_header(shape: &[usize]) -> Vec<u8> {
    let shape_txt = shape_tuple(shape);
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
        self.into_file()?.commit()
    }

    /// The complete file, not yet committed (for [`commit_all`]).
    pub fn into_file(self) -> Result<AtomicFile> {
        if self.written != self.expected {
            return Err(Error::Output(format!(
                "field has {} values, expected {}",
                self.written, self.expected
            )));
        }
        Ok(self.file)
    }
}

/// `FILE.npy` -> `FILE.json`.
pub fn sidecar_path(path: &Path) -> PathBuf {
    path.with_extension("json")
}
