//! The `signal` target: the `huntmap` binary itself, signalled at a random point.

use super::Rng;
use std::time::Instant;

thread_local! {
    /// Set by a signal case that ended before the handler was installed.
    pub(super) static BEFORE_HANDLER: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    /// Set by a signal case: seconds from the signal to the child's exit.
    pub(super) static STOP_SECONDS: std::cell::Cell<f64> = const { std::cell::Cell::new(0.0) };
}

static HUNTMAP_EXE: std::sync::OnceLock<std::path::PathBuf> = std::sync::OnceLock::new();

/// The `huntmap` binary the `signal` target runs: set by a caller that is not
/// `huntmap` itself (a test: `env!("CARGO_BIN_EXE_huntmap")`); otherwise the
/// running executable.
pub fn set_huntmap_exe(path: std::path::PathBuf) {
    let _ = HUNTMAP_EXE.set(path);
}

fn huntmap_exe() -> std::path::PathBuf {
    HUNTMAP_EXE
        .get_or_init(|| std::env::current_exe().unwrap_or_else(|_| "huntmap".into()))
        .clone()
}

/// A child still running this long after its signal is a failure, seconds.
pub const SIGNAL_STOP_SECONDS: f64 = 10.0;

/// One case of the `signal` target: commands run beforehand (unsignalled:
/// the split run whose parts `merge` joins), the command signalled, the
/// outputs it must write all or none, the signal and its delay.
#[derive(Debug, Clone)]
pub struct SignalCase {
    pub setup: Vec<Vec<String>>,
    pub args: Vec<String>,
    /// Output file names (in the case's directory), each complete or none.
    pub outputs: Vec<String>,
    /// Other files that are there before the run (merge's parts).
    pub inputs: Vec<String>,
    pub signal: i32,
    pub delay_ms: u64,
}

fn signal_name(sig: i32) -> &'static str {
    match sig {
        libc::SIGINT => "SIGINT",
        libc::SIGTERM => "SIGTERM",
        libc::SIGHUP => "SIGHUP",
        _ => "?",
    }
}

fn s(x: &str) -> String {
    x.to_string()
}

/// A small two-axis (sometimes one-axis) map grid as command-line arguments,
/// and its number of points.
fn small_grid(rng: &mut Rng, two_axes: bool) -> (Vec<String>, usize) {
    let nx = 8 + rng.below(153);
    let ny = if two_axes { 8 + rng.below(113) } else { 1 };
    let mut a = vec![
        s("--x"),
        format!(
            "speed:{:.3}:{:.3}:{}",
            rng.uniform(1.0, 20.0),
            rng.uniform(150.0, 400.0),
            nx
        ),
    ];
    if two_axes {
        a.push(s("--y"));
        a.push(if rng.chance(0.5) {
            format!("eps2:0.01:100:{ny}:log")
        } else {
            format!("g:0:{:.2}:{ny}", rng.uniform(0.5, 3.0))
        });
    }
    if rng.chance(0.5) && !a.iter().any(|x| x.starts_with("g:")) {
        a.push(s("--fixed"));
        a.push(format!("g={:.3}", rng.uniform(0.0, 2.0)));
    }
    a.push(s("--group"));
    a.push(rng.pick(&["lateral", "yaw", "both"]).to_string());
    (a, nx * ny)
}

/// About how long a map or merge of `points` with `outputs` takes on a busy
/// 2-core machine, in milliseconds (start-up, the kernel, the boundaries'
/// refinement, the 1600 x 1200 picture): the scale of the random delay.
fn typical_ms(points: usize, outputs: &[String]) -> usize {
    let mut t = 8 + points / 600;
    if outputs.iter().any(|o| o.starts_with('b')) {
        t += 10 + points / 1500;
    }
    if outputs.iter().any(|o| o.ends_with(".png")) {
        t += 300;
    }
    if outputs.iter().any(|o| o.ends_with(".svg")) {
        t += 60;
    }
    t
}

/// Map outputs: `(arguments, output files)`, never empty. `svg` only where
/// the command takes it.
fn map_outputs(rng: &mut Rng, two_axes: bool, svg: bool) -> (Vec<String>, Vec<String>) {
    loop {
        let (mut a, mut o) = (Vec::new(), Vec::new());
        if rng.chance(0.6) {
            a.extend([s("--field"), s("f.npy")]);
            o.extend([s("f.npy"), s("f.json")]);
            if rng.chance(0.2) {
                a.extend([s("--layers"), s("growth,frequency,label")]);
            }
        }
        if two_axes && rng.chance(0.4) {
            a.extend([s("--png"), s("p.png")]);
            o.push(s("p.png"));
        }
        if svg && two_axes && rng.chance(0.25) {
            a.extend([s("--svg"), s("s.svg")]);
            o.push(s("s.svg"));
        }
        if rng.chance(0.4) {
            a.extend([s("--boundary"), s("b.csv")]);
            o.push(s("b.csv"));
        }
        if rng.chance(0.3) {
            a.extend([s("--boundary"), s("b.json")]);
            o.push(s("b.json"));
        }
        if !o.is_empty() {
            return (a, o);
        }
    }
}

/// A random case and the run's typical duration here, in milliseconds.
pub(super) fn signal_input(rng: &mut Rng) -> SignalCase {
    let signal = *rng.pick(&[libc::SIGINT, libc::SIGTERM, libc::SIGHUP][..]);
    let common = [s("--backend"), s("cpu"), s("--quiet")];
    let (setup, args, outputs, inputs, typical_ms) = match rng.below(24) {
        0..=15 => {
            let two = rng.chance(0.8);
            let mut args = vec![s("map")];
            let (grid, points) = small_grid(rng, two);
            args.extend(grid);
            let (o_args, outputs) = map_outputs(rng, two, true);
            args.extend(o_args);
            args.extend(common.clone());
            let t = typical_ms(points, &outputs);
            (Vec::new(), args, outputs, Vec::new(), t)
        }
        16..=21 => {
            // the parts of a split run, made beforehand, then merged
            let n = 2 + rng.below(2);
            let (grid, points) = small_grid(rng, true);
            let (o_args, outputs) = map_outputs(rng, true, false);
            let mut setup = Vec::new();
            for i in 1..=n {
                let mut a = vec![s("map")];
                a.extend(grid.clone());
                a.extend(o_args.clone());
                a.extend(common.clone());
                a.extend([s("--tile"), format!("{i}/{n}")]);
                setup.push(a);
            }
            // the parts, whatever the split run named them (`PARTS` is
            // replaced by the part files it wrote)
            let inputs = Vec::new();
            let args = vec![s("merge"), s("PARTS")];
            // merge reads the parts and refines the boundaries again
            let t = typical_ms(points / 4, &outputs);
            (setup, args, outputs, inputs, t)
        }
        22 => {
            // design on a small volume (its optimum search takes seconds)
            let mut args = vec![
                s("design"),
                s("--stiffness"),
                format!("eps2:0.01:100:{}:log", 4 + rng.below(5)),
                s("--damping"),
                format!("g:0:2:{}", 3 + rng.below(3)),
                s("--speed"),
                format!("speed:1:250:{}", 8 + rng.below(9)),
            ];
            let mut outputs = Vec::new();
            while outputs.is_empty() {
                for (flag, name) in [
                    ("--field", "d.npy"),
                    ("--csv", "d.csv"),
                    ("--png", "d.png"),
                    ("--svg", "d.svg"),
                ] {
                    if rng.chance(0.4) {
                        args.extend([s(flag), s(name)]);
                        outputs.push(s(name));
                        if name == "d.npy" {
                            outputs.push(s("d.json"));
                        }
                    }
                }
            }
            args.extend(common.clone());
            (Vec::new(), args, outputs, Vec::new(), 4500)
        }
        _ => {
            // every figure of the paper, 30 files committed together (8 s)
            let args = vec![
                s("figures"),
                s("--out"),
                s("."),
                s("--backend"),
                s("cpu"),
                s("--quiet"),
            ];
            let mut outputs = Vec::new();
            for stem in crate::figures::STEMS {
                for ext in ["png", "svg", "csv"] {
                    outputs.push(format!("{stem}.{ext}"));
                }
            }
            (Vec::new(), args, outputs, Vec::new(), 8000)
        }
    };
    // from at once to a third past the typical duration: sometimes the run
    // has finished first; and one case in seven long after it (six times the
    // typical duration and 3 s more), so that finished runs occur on a loaded
    // machine too (the wait ends as soon as the run does)
    let delay_ms = if rng.chance(0.1) {
        0
    } else if rng.chance(0.15) {
        (typical_ms * 6 + 3000) as u64
    } else {
        rng.below(typical_ms * 4 / 3 + 1) as u64
    };
    SignalCase {
        setup,
        args,
        outputs,
        inputs,
        signal,
        delay_ms,
    }
}

pub(super) fn describe_signal(c: &SignalCase) -> String {
    let mut d = String::new();
    for a in &c.setup {
        d += &format!("(beforehand: huntmap {}) ", a.join(" "));
    }
    if !c.setup.is_empty() {
        d += "(PARTS: the part files these wrote) ";
    }
    d += &format!(
        "huntmap {}; {} after {} ms",
        c.args.join(" "),
        signal_name(c.signal),
        c.delay_ms
    );
    d
}

/// Whether process `pid` catches `sig` now (`SigCgt` in /proc): before
/// `huntmap` installs its handler a signal ends it by the default action.
fn catches(pid: u32, sig: i32) -> bool {
    let Ok(st) = std::fs::read_to_string(format!("/proc/{pid}/status")) else {
        return true;
    };
    st.lines()
        .find_map(|l| l.strip_prefix("SigCgt:"))
        .and_then(|m| u64::from_str_radix(m.trim(), 16).ok())
        .is_some_and(|m| m & (1u64 << (sig - 1)) != 0)
}

/// Checks that an output file is complete: a `.npy` whose size matches its
/// header's shape, JSON that parses, CSV with a header and equal rows, a PNG
/// up to its IEND chunk, an SVG up to `</svg>` and its newline.
pub fn check_complete(path: &std::path::Path) -> Result<(), String> {
    let name = path
        .file_name()
        .unwrap_or_default()
        .to_string_lossy()
        .to_string();
    let b = std::fs::read(path).map_err(|e| format!("{name}: {e}"))?;
    let bad = |why: &str| Err(format!("{name} incomplete: {why} ({} bytes)", b.len()));
    match path.extension().and_then(|e| e.to_str()).unwrap_or("") {
        "npy" => {
            if b.len() < 10 || &b[..6] != b"\x93NUMPY" {
                return bad("no .npy magic");
            }
            let hl = u16::from_le_bytes([b[8], b[9]]) as usize;
            if b.len() < 10 + hl {
                return bad("shorter than its header");
            }
            let h = String::from_utf8_lossy(&b[10..10 + hl]).to_string();
            if !h.contains("'descr': '<f4'") {
                return bad("not float32");
            }
            let Some(shape) = h
                .split("'shape': (")
                .nth(1)
                .and_then(|t| t.split(')').next())
            else {
                return bad("no shape in the header");
            };
            let mut n = 1usize;
            for d in shape.split(',').map(str::trim).filter(|d| !d.is_empty()) {
                match d.parse::<usize>() {
                    Ok(k) => n *= k,
                    Err(_) => return bad("unreadable shape"),
                }
            }
            if b.len() != 10 + hl + 4 * n {
                return bad(&format!("shape ({shape}) needs {} bytes", 10 + hl + 4 * n));
            }
            Ok(())
        }
        "json" => match serde_json::from_slice::<serde_json::Value>(&b) {
            Ok(_) => Ok(()),
            Err(e) => bad(&format!("not JSON: {e}")),
        },
        "csv" => {
            let t = String::from_utf8_lossy(&b);
            let mut lines = t.lines();
            let Some(head) = lines.next() else {
                return bad("empty");
            };
            if !head.starts_with(|c: char| c.is_ascii_alphabetic()) || !t.ends_with('\n') {
                return bad("no header line, or no final newline");
            }
            let cols = head.split(',').count();
            if let Some(l) = lines.find(|l| l.split(',').count() != cols) {
                return bad(&format!("a row of other width than the header: {l:?}"));
            }
            Ok(())
        }
        "png" => {
            if b.starts_with(b"\x89PNG\r\n\x1a\n") && b.ends_with(b"IEND\xaeB`\x82") {
                Ok(())
            } else {
                bad("no PNG signature or no IEND chunk at the end")
            }
        }
        "svg" => {
            let t = String::from_utf8_lossy(&b);
            if t.contains("<svg") && t.ends_with("</svg>\n") {
                Ok(())
            } else {
                bad("no <svg> ... </svg>")
            }
        }
        _ => Ok(()),
    }
}

fn run_quiet(args: &[String], dir: &std::path::Path) -> Result<(), String> {
    let out = std::process::Command::new(huntmap_exe())
        .args(args)
        .current_dir(dir)
        .stdin(std::process::Stdio::null())
        .output()
        .map_err(|e| format!("cannot start {}: {e}", huntmap_exe().display()))?;
    if out.status.success() {
        Ok(())
    } else {
        Err(format!(
            "setup `huntmap {}` failed ({}): {}",
            args.join(" "),
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        ))
    }
}

/// Runs one signal case: Ok(true) when the signal arrived during the work
/// (exit 130, no outputs), Ok(false) when the run finished first (exit 0,
/// every output complete), else the broken guarantee.
pub(super) fn check_signal(c: &SignalCase) -> Result<bool, String> {
    use std::time::Duration;
    let root = tempfile::Builder::new()
        .prefix("huntmap-fuzz-signal-")
        .tempdir()
        .map_err(|e| format!("a temporary directory: {e}"))?;
    let dir = root.path().join("work");
    std::fs::create_dir(&dir).map_err(|e| e.to_string())?;
    for a in &c.setup {
        run_quiet(a, &dir)?;
    }
    let mut c = c.clone();
    if !c.setup.is_empty() {
        let mut parts: Vec<String> = std::fs::read_dir(&dir)
            .map_err(|e| e.to_string())?
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().to_string())
            .collect();
        parts.sort();
        if parts.len() != c.setup.len() || parts.iter().any(|p| !p.contains(".part-")) {
            return Err(format!("the split run left {parts:?}, not one part a tile"));
        }
        c.args = c.args.iter().filter(|a| *a != "PARTS").cloned().collect();
        c.args.extend(parts.iter().cloned());
        c.inputs = parts;
    }
    let c = &c;
    let err_path = root.path().join("stderr.txt");
    let err_file = std::fs::File::create(&err_path).map_err(|e| e.to_string())?;
    let mut child = std::process::Command::new(huntmap_exe())
        .args(&c.args)
        .current_dir(&dir)
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(err_file)
        .spawn()
        .map_err(|e| format!("cannot start {}: {e}", huntmap_exe().display()))?;
    let pid = child.id();
    let start = Instant::now();
    let delay = Duration::from_millis(c.delay_ms);
    // wait for the delay, or for the run to finish first
    let mut status = None;
    while start.elapsed() < delay {
        match child.try_wait() {
            Ok(Some(s)) => {
                status = Some(s);
                break;
            }
            Ok(None) if crate::output::interrupted() => break,
            Ok(None) => std::thread::sleep(Duration::from_millis(1)),
            Err(e) => return Err(format!("waiting for the child: {e}")),
        }
    }
    let mut handled = true;
    let mut sent_after = None;
    if status.is_none() {
        handled = catches(pid, c.signal);
        // SAFETY: kill() on our own child, not yet reaped (so the pid is its).
        unsafe {
            libc::kill(pid as libc::pid_t, c.signal);
        }
        let sent = Instant::now();
        sent_after = Some(start.elapsed().as_secs_f64());
        loop {
            match child.try_wait() {
                Ok(Some(s)) => {
                    status = Some(s);
                    STOP_SECONDS.with(|b| b.set(sent.elapsed().as_secs_f64()));
                    break;
                }
                Ok(None) if crate::output::interrupted() => {
                    // the campaign itself was signalled: it ends at once
                    let _ = child.kill();
                    let _ = child.wait();
                    return Ok(false);
                }
                Ok(None) if sent.elapsed().as_secs_f64() > SIGNAL_STOP_SECONDS => {
                    let _ = child.kill();
                    let _ = child.wait();
                    return Err(format!(
                        "still running {SIGNAL_STOP_SECONDS} s after the signal"
                    ));
                }
                Ok(None) => std::thread::sleep(Duration::from_millis(2)),
                Err(e) => return Err(format!("waiting for the child: {e}")),
            }
        }
    }
    let status = status.expect("the child ended");
    let stderr = std::fs::read_to_string(&err_path).unwrap_or_default();
    let when = match sent_after {
        Some(t) => format!("signal sent at {:.3} s", t),
        None => format!("finished first, at {:.3} s", start.elapsed().as_secs_f64()),
    };
    let fail = |what: String| Err(format!("{what} ({when}); stderr: {:?}", stderr.trim()));
    if stderr.contains("panicked") || stderr.contains("RUST_BACKTRACE") {
        return fail("a panic".into());
    }
    let mut left: Vec<String> = std::fs::read_dir(&dir)
        .map_err(|e| e.to_string())?
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().to_string())
        .collect();
    left.sort();
    if left.iter().any(|n| n.contains(".tmp-")) {
        return fail(format!("temporaries left: {left:?}"));
    }
    if let Some(x) = left
        .iter()
        .find(|n| !c.outputs.contains(n) && !c.inputs.contains(n))
    {
        return fail(format!("an unexpected file {x:?} among {left:?}"));
    }
    if let Some(x) = c.inputs.iter().find(|n| !left.contains(n)) {
        return fail(format!("the input {x:?} is gone: {left:?}"));
    }
    let present: Vec<&String> = c.outputs.iter().filter(|o| left.contains(o)).collect();
    use std::os::unix::process::ExitStatusExt;
    let code = status.code();
    if code.is_none() && status.signal() == Some(c.signal) && !handled {
        // ended by the default action before huntmap installed its handler
        if present.is_empty() {
            BEFORE_HANDLER.with(|b| b.set(true));
            return Ok(true);
        }
        return fail(format!("killed before its handler, yet left {left:?}"));
    }
    match code {
        Some(130) if sent_after.is_some() => {
            if present.is_empty() {
                Ok(true)
            } else {
                fail(format!("exit 130 but outputs {present:?} were left"))
            }
        }
        Some(0) => {
            if present.len() != c.outputs.len() {
                return fail(format!(
                    "exit 0 but only {present:?} of {:?} written",
                    c.outputs
                ));
            }
            for o in &c.outputs {
                if let Err(e) = check_complete(&dir.join(o)) {
                    return fail(e);
                }
            }
            Ok(false)
        }
        _ => fail(format!("ended with {status}, outputs present {present:?}")),
    }
}
