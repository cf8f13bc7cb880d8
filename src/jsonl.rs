//! The one JSON Lines writer and resumer of `hola`: every command that writes records
//! (`stealthy` and `merge` today; `cross-check` and `experiments` should use it too) gets
//! the same guarantees from here, instead of one copy per command.
//!
//! - **Whole lines.** [`Writer::append`] writes a batch of records as whole lines in one
//!   locked write and flushes; an interrupted run never leaves a half line behind, except
//!   after SIGKILL or a crash of the machine (see the next point).
//! - **Resume.** [`open_for_resume`] reads the records already in a file, **truncates** a
//!   partial last line (a SIGKILL mid-write) instead of appending after it, and refuses a
//!   file whose records were made with other settings ([`Settings`]): a resume never mixes
//!   records that answer different questions.
//! - **Ctrl-C.** [`Writer::exit_on_interrupt`] handles SIGINT and SIGTERM: the batch being
//!   written is finished (it is under the writer's lock), the records in flight are dropped,
//!   the file is flushed, and the process exits with 130. A rerun resumes.
//!
//! Usage (records are any `Serialize + DeserializeOwned` type that holds a `settings`
//! field, see [`Settings`]):
//!
//! ```ignore
//! let settings = Settings::new().with("sensor", "moore").with("engine", "certified");
//! let (old, writer) = jsonl::open_for_resume::<Record>(&path, "stealthy", |r| &r.settings, &settings)?;
//! writer.exit_on_interrupt();
//! writer.append(&new_records)?;
//! ```

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufRead, Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use anyhow::{bail, Context, Result};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

/// Every setting that changes what a record says (for `stealthy`: sensor, engine, horizon
/// extension, the SAT refuter, and the hola version), as `name → value`. Records carry it;
/// a resume with other settings is refused, and summaries name the settings they cover.
#[derive(Clone, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Settings(pub BTreeMap<String, String>);

impl Settings {
    /// The hola version alone.
    pub fn new() -> Settings {
        Settings::default().with("hola", env!("CARGO_PKG_VERSION"))
    }

    /// These settings and `name = value`.
    pub fn with(mut self, name: &str, value: impl ToString) -> Settings {
        self.0.insert(name.to_string(), value.to_string());
        self
    }

    /// The settings that differ between `self` and `other`, as `name: a vs b`.
    pub fn differences(&self, other: &Settings) -> Vec<String> {
        let mut names: Vec<&String> = self.0.keys().chain(other.0.keys()).collect();
        names.sort();
        names.dedup();
        names
            .into_iter()
            .filter_map(|n| {
                let (a, b) = (self.0.get(n), other.0.get(n));
                (a != b).then(|| {
                    format!(
                        "{n}: {} vs {}",
                        a.map_or("(none)", String::as_str),
                        b.map_or("(none)", String::as_str)
                    )
                })
            })
            .collect()
    }
}

impl std::fmt::Display for Settings {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut first = true;
        for (k, v) in &self.0 {
            if !first {
                f.write_str(", ")?;
            }
            first = false;
            write!(f, "{k} = {v}")?;
        }
        Ok(())
    }
}

/// Reads every record of a JSON Lines file; `kind` names the records in errors
/// (`not a stealthy record`). A missing file is an error naming it (use
/// [`open_for_resume`] for outputs that may not exist yet). Blank lines are skipped; a
/// malformed line is an error naming the line, also the last one (a partial last line is
/// repaired only by [`open_for_resume`], which owns the file).
///
/// A record with a key that its type does not define (a misspelled `settngs`, a field of
/// another record kind) is refused, naming the key ([`unknown_key`]): such a line would
/// otherwise be read as a record without that field, silently.
pub fn read_records<T: DeserializeOwned + Serialize>(path: &Path, kind: &str) -> Result<Vec<T>> {
    hola_core::input::check_regular(path)
        .with_context(|| format!("{}: cannot read", path.display()))?;
    let f = File::open(path).with_context(|| format!("{}: cannot read", path.display()))?;
    let mut out = Vec::new();
    for (k, line) in std::io::BufReader::new(f).lines().enumerate() {
        let line = line.with_context(|| format!("{}: cannot read", path.display()))?;
        if line.trim().is_empty() {
            continue;
        }
        let r = parse_record::<T>(&line)
            .with_context(|| format!("{}:{}: not a {kind} record", path.display(), k + 1))?;
        out.push(r);
    }
    Ok(out)
}

/// Parses one record line as `T` and refuses keys that `T` does not define
/// ([`unknown_key`]).
pub fn parse_record<T: DeserializeOwned + Serialize>(line: &str) -> Result<T> {
    let value: serde_json::Value = serde_json::from_str(line)?;
    let record: T = serde_json::from_value(value.clone())?;
    let known = serde_json::to_value(&record)?;
    if let Some(key) = unknown_key(&value, &known, "") {
        bail!("unknown key `{key}` (the record type has no such field)");
    }
    Ok(record)
}

/// The first key (as a dotted path, `settings.engine`, `runs[2].name`) present in `input`
/// but absent from `known`, the re-serialization of what was read from `input`; `None`
/// when every key was read. A key that `known` omits is accepted only when its value is
/// empty (`null`, `[]`, `{}`): types skip such fields when they write them, so a file that
/// hola wrote always passes. Objects are compared key by key and arrays element by element
/// (when both have the same length).
pub fn unknown_key(
    input: &serde_json::Value,
    known: &serde_json::Value,
    at: &str,
) -> Option<String> {
    use serde_json::Value;
    let empty = |v: &Value| match v {
        Value::Null => true,
        Value::Array(a) => a.is_empty(),
        Value::Object(o) => o.is_empty(),
        _ => false,
    };
    match (input, known) {
        (Value::Object(i), Value::Object(k)) => {
            for (name, v) in i {
                let path = if at.is_empty() {
                    name.clone()
                } else {
                    format!("{at}.{name}")
                };
                match k.get(name) {
                    None if empty(v) => {}
                    None => return Some(path),
                    Some(kv) => {
                        if let Some(p) = unknown_key(v, kv, &path) {
                            return Some(p);
                        }
                    }
                }
            }
            None
        }
        (Value::Array(i), Value::Array(k)) if i.len() == k.len() => i
            .iter()
            .zip(k)
            .enumerate()
            .find_map(|(n, (a, b))| unknown_key(a, b, &format!("{at}[{n}]"))),
        _ => None,
    }
}

/// Truncates a partial last line of `path` (no final newline, or not valid JSON), returning
/// the number of bytes dropped. A missing file is fine (0).
pub fn repair_tail(path: &Path) -> Result<u64> {
    let bytes = match hola_core::input::read_regular(path, u64::MAX) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(0),
        Err(e) => return Err(e).with_context(|| format!("{}: cannot read", path.display())),
    };
    let body_end = match bytes.iter().rposition(|&c| c == b'\n') {
        Some(i) => i + 1,
        None => 0,
    };
    let mut keep = body_end;
    if body_end == bytes.len() {
        // Ends with a newline: the last line may still be a cut record glued to a newline
        // by an older hola; drop it only if it is not JSON.
        let start = bytes[..body_end.saturating_sub(1)]
            .iter()
            .rposition(|&c| c == b'\n')
            .map_or(0, |i| i + 1);
        let last = &bytes[start..body_end];
        let blank = last.iter().all(u8::is_ascii_whitespace);
        if !blank && serde_json::from_slice::<serde_json::Value>(last).is_err() {
            keep = start;
        }
    }
    let dropped = (bytes.len() - keep) as u64;
    if dropped > 0 {
        let f = std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .with_context(|| format!("{}: cannot repair", path.display()))?;
        f.set_len(keep as u64)
            .with_context(|| format!("{}: cannot repair", path.display()))?;
        eprintln!(
            "{}: dropped a partial last line ({dropped} bytes) left by an interrupted run",
            path.display()
        );
    }
    Ok(dropped)
}

/// Opens `path` for appending after reading its records: repairs a partial last line
/// ([`repair_tail`]), reads the records, and refuses (an error listing the differences)
/// when a record's settings (`settings_of`) are not `settings`. Creates the file and its
/// folder when missing.
pub fn open_for_resume<T: DeserializeOwned + Serialize>(
    path: &Path,
    kind: &str,
    settings_of: impl Fn(&T) -> &Settings,
    settings: &Settings,
) -> Result<(Vec<T>, Writer)> {
    repair_tail(path)?;
    let records: Vec<T> = if path.exists() {
        read_records(path, kind)?
    } else {
        Vec::new()
    };
    if let Some(r) = records.iter().find(|r| settings_of(r) != settings) {
        bail!(
            "{}: its records were made with other settings ({}); this run's would not be \
             comparable. Write to another file (-o), or rerun with the file's settings",
            path.display(),
            settings_of(r).differences(settings).join("; ")
        );
    }
    if let Some(dir) = path.parent() {
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("{}: cannot create folder", dir.display()))?;
        }
    }
    let mut file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)
        .with_context(|| format!("{}: cannot write", path.display()))?;
    file.seek(std::io::SeekFrom::End(0))
        .with_context(|| format!("{}: cannot write", path.display()))?;
    Ok((records, Writer::new(path.to_path_buf(), file)))
}

/// Writes `records` to `path` as a new file (replacing it), one whole line each.
pub fn write_all<T: Serialize>(path: &Path, records: &[T]) -> Result<()> {
    let mut text = String::new();
    for r in records {
        text.push_str(&serde_json::to_string(r)?);
        text.push('\n');
    }
    crate::commands::write_file(path, &text)
}

/// Set by the SIGINT/SIGTERM handler.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

extern "C" fn on_signal(_: libc::c_int) {
    INTERRUPTED.store(true, Ordering::SeqCst);
}

/// Whether SIGINT or SIGTERM arrived (after [`Writer::exit_on_interrupt`]).
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

/// An append-only JSON Lines file shared by worker threads.
#[derive(Clone)]
pub struct Writer {
    inner: Arc<Mutex<File>>,
    path: PathBuf,
    written: Arc<std::sync::atomic::AtomicUsize>,
}

impl Writer {
    fn new(path: PathBuf, file: File) -> Writer {
        Writer {
            inner: Arc::new(Mutex::new(file)),
            path,
            written: Arc::default(),
        }
    }

    /// Appends `records` as whole lines in one locked write, and flushes. After an
    /// interrupt nothing more is written (the records are dropped; a rerun redoes them).
    pub fn append<T: Serialize>(&self, records: &[T]) -> Result<()> {
        if records.is_empty() {
            return Ok(());
        }
        let mut text = String::new();
        for r in records {
            text.push_str(&serde_json::to_string(r)?);
            text.push('\n');
        }
        let mut f = self.inner.lock().unwrap_or_else(|e| e.into_inner());
        if interrupted() {
            return Ok(());
        }
        f.write_all(text.as_bytes())
            .and_then(|_| f.flush())
            .with_context(|| format!("{}: cannot write", self.path.display()))?;
        self.written
            .fetch_add(records.len(), std::sync::atomic::Ordering::Relaxed);
        Ok(())
    }

    /// Records written by this writer.
    pub fn written(&self) -> usize {
        self.written.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// Handles SIGINT and SIGTERM from now on: a watcher thread waits for the signal, takes
    /// the writer's lock (so a batch being written is finished, never cut), flushes, says
    /// how many records were written and exits with 130.
    pub fn exit_on_interrupt(&self) {
        // SAFETY: the handler only stores to an atomic (async-signal-safe).
        unsafe {
            libc::signal(libc::SIGINT, on_signal as *const () as libc::sighandler_t);
            libc::signal(libc::SIGTERM, on_signal as *const () as libc::sighandler_t);
        }
        let me = self.clone();
        std::thread::spawn(move || loop {
            if interrupted() {
                let mut f = me.inner.lock().unwrap_or_else(|e| e.into_inner());
                let _ = f.flush();
                let _ = f.sync_data();
                eprintln!(
                    "interrupted: {} record(s) written to {}, each whole; rerun the same \
                     command to resume",
                    me.written(),
                    me.path.display()
                );
                std::process::exit(130);
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize, Deserialize, PartialEq, Debug)]
    struct R {
        k: u32,
        settings: Settings,
    }

    #[test]
    fn a_partial_last_line_is_truncated_and_other_settings_refused() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("o.jsonl");
        let s = Settings::new().with("sensor", "von-neumann");
        let a = serde_json::to_string(&R {
            k: 1,
            settings: s.clone(),
        })
        .unwrap();
        std::fs::write(&p, format!("{a}\n{}", &a[..a.len() / 2])).unwrap();
        let (old, w) = open_for_resume::<R>(&p, "test", |r| &r.settings, &s).unwrap();
        assert_eq!(old.len(), 1);
        w.append(&[R {
            k: 2,
            settings: s.clone(),
        }])
        .unwrap();
        let all: Vec<R> = read_records(&p, "test").unwrap();
        assert_eq!(all.iter().map(|r| r.k).collect::<Vec<_>>(), vec![1, 2]);
        let other = Settings::new().with("sensor", "moore");
        let e = open_for_resume::<R>(&p, "test", |r| &r.settings, &other)
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("sensor: von-neumann vs moore"), "{e}");
    }

    #[test]
    fn unknown_keys_are_named_and_written_records_pass() {
        let r = R {
            k: 7,
            settings: Settings::new(),
        };
        let line = serde_json::to_string(&r).unwrap();
        assert_eq!(parse_record::<R>(&line).unwrap(), r);
        let extra = line.replacen('{', r#"{"kk":1,"#, 1);
        let e = parse_record::<R>(&extra).unwrap_err().to_string();
        assert!(e.contains("unknown key `kk`"), "{e}");
        // Nested objects are compared too; empty values that a writer would skip pass.
        use serde_json::json;
        let known = json!({"a": {"b": 1}, "c": [{"d": 2}]});
        assert_eq!(
            unknown_key(&json!({"a": {"b": 1, "x": 0}}), &known, ""),
            Some("a.x".into())
        );
        assert_eq!(
            unknown_key(&json!({"c": [{"d": 2, "y": 1}]}), &known, ""),
            Some("c[0].y".into())
        );
        assert_eq!(
            unknown_key(&json!({"a": {"b": 1}, "z": []}), &known, ""),
            None
        );
    }
}
