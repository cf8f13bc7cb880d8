//! Standard output through one checked writer (issue 20).
//!
//! `println!` panics when standard output is closed or full; every command writes through
//! [`out!`] / [`outp!`] instead, which return an error naming "standard output". `main`
//! turns an error whose chain holds [`std::io::ErrorKind::BrokenPipe`] into a quiet end (the
//! reader closed the pipe: `hola info | head -1`) and every other write error into exit 2
//! with the message. [`install_panic_hook`] is the safety net for any `println!` left in a
//! command: the same two outcomes instead of a panic. [`finish`] flushes at the end, so that
//! no run exits 0 after a failed write.

use std::io::Write;

/// Writes one line (`format!` arguments) to standard output.
///
/// Evaluates to `anyhow::Result<()>`; the error names "standard output".
macro_rules! out {
    () => {
        $crate::output::write(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::output::write(format_args!("{}\n", format_args!($($arg)*)))
    };
}
pub(crate) use out;

/// Writes text (`format!` arguments, no newline added) to standard output; see [`out!`].
macro_rules! outp {
    ($($arg:tt)*) => {
        $crate::output::write(format_args!($($arg)*))
    };
}
pub(crate) use outp;

/// The error of a failed write to standard output.
pub fn stdout_error(e: std::io::Error) -> anyhow::Error {
    anyhow::Error::new(e).context("standard output: cannot write")
}

/// Writes `args` to standard output (locked, line-buffered as `println!`).
///
/// # Errors
/// The write error, naming standard output ([`stdout_error`]).
pub fn write(args: std::fmt::Arguments<'_>) -> anyhow::Result<()> {
    std::io::stdout()
        .lock()
        .write_fmt(args)
        .map_err(stdout_error)
}

/// Flushes standard output at the end of a run.
///
/// # Errors
/// The flush error, naming standard output.
pub fn finish() -> anyhow::Result<()> {
    std::io::stdout().flush().map_err(stdout_error)
}

/// Whether an error is a closed pipe on some write (the reader went away).
pub fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// Replaces the panic of `print!`/`println!` on a failed write to standard output (the only
/// panic std raises for it) by the outcome of a checked write: a quiet exit 0 for a closed
/// pipe, exit 2 with `hola: error: standard output: cannot write: …` otherwise. Every other
/// panic goes to the default hook.
pub fn install_panic_hook() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let payload = info.payload();
        let msg = payload
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| payload.downcast_ref::<&str>().copied())
            .unwrap_or("");
        if let Some(why) = msg.strip_prefix("failed printing to stdout: ") {
            if why.contains("Broken pipe") || why.contains("os error 32") {
                std::process::exit(0);
            }
            eprintln!("hola: error: standard output: cannot write: {why}");
            std::process::exit(2);
        }
        default(info)
    }));
}

/// A writer whose errors name what it writes to (a file's path, or "standard output"),
/// keeping their [`std::io::ErrorKind`] (so that a closed pipe is still recognized).
pub struct Named<W> {
    inner: W,
    name: String,
}

impl<W: Write> Named<W> {
    /// `inner`, its errors prefixed by `name`.
    pub fn new(inner: W, name: impl Into<String>) -> Named<W> {
        Named {
            inner,
            name: name.into(),
        }
    }

    fn wrap(&self, e: std::io::Error) -> std::io::Error {
        std::io::Error::new(e.kind(), format!("{}: cannot write: {e}", self.name))
    }
}

impl<W: Write> Write for Named<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.inner.write(buf).map_err(|e| self.wrap(e))
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush().map_err(|e| self.wrap(e))
    }
}

/// Standard output, buffered, its errors naming "standard output".
pub fn stdout() -> Named<std::io::BufWriter<std::io::StdoutLock<'static>>> {
    Named::new(
        std::io::BufWriter::new(std::io::stdout().lock()),
        "standard output",
    )
}

/// A created (truncated) file, buffered, its errors naming the file.
///
/// # Errors
/// The file cannot be created (the error names it).
pub fn create(path: &std::path::Path) -> anyhow::Result<Named<std::io::BufWriter<std::fs::File>>> {
    use anyhow::Context;
    let f =
        std::fs::File::create(path).with_context(|| format!("{}: cannot write", path.display()))?;
    Ok(Named::new(
        std::io::BufWriter::new(f),
        path.display().to_string(),
    ))
}
