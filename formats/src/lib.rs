//! File formats of instances, maps and plans (SEMANTICS §1–§2).
//!
//! Every reader takes the text and a *file label* (the path, or a name such as `<input>`)
//! and never panics: malformed input gives [`Error::Parse`] with the label, and the 1-based
//! line and column where known; well-formed input that breaks a rule of SEMANTICS §1–§2
//! (an obstacle outside the grid, two robots on one start, ...) gives [`Error::Invalid`]
//! naming the file, the line where known, and the robot or cell. Every writer's output reads
//! back to the same value (round-trip tested).
//!
//! - [`lmrp`]: libMultiRobotPlanning YAML instances and plans;
//! - [`movingai`]: MovingAI `.map` grids and `.scen` scenario files;
//! - [`plaintext`]: a one-line-per-time-step plan format for visualizers.
//!
//! # libMultiRobotPlanning instance (`lmrp`)
//!
//! ```yaml
//! map:
//!   dimensions: [4, 3]      # [W, H]
//!   obstacles:
//!   - [1, 1]                # [x, y], 0 <= x < W, 0 <= y < H
//! agents:
//! - name: agent0
//!   start: [0, 0]
//!   goal: [3, 2]
//! ```
//!
//! # libMultiRobotPlanning plan (`lmrp`)
//!
//! ```yaml
//! statistics:
//!   cost: 2
//!   makespan: 2
//! schedule:
//!   agent0:
//!     - x: 0
//!       y: 0
//!       t: 0
//!     - x: 1
//!       y: 0
//!       t: 1
//! ```
//!
//! # MovingAI map and scenario (`movingai`)
//!
//! ```text
//! type octile
//! height 2
//! width 3
//! map
//! ..@
//! .T.
//! ```
//!
//! ```text
//! version 1
//! 0 tiny.map 3 2 0 0 2 1 3
//! ```
//!
//! (the writer separates the fields with tabs; the reader also accepts spaces).
//!
//! # Plain-text plan (`plaintext`)
//!
//! ```text
//! # hola plan: 2 robots, makespan 2; line t+1 = positions (x,y) at time t
//! (0,0) (2,1)
//! (1,0) (2,1)
//! (1,1) (2,1)
//! ```
#![deny(missing_docs)]
#![forbid(unsafe_code)]

pub mod lmrp;
pub mod movingai;
pub mod plaintext;
pub mod yaml;

use hola_core::error::Error;
use hola_core::error::Place;
use hola_core::error::Result;
use std::path::Path;

/// Reads a file as UTF-8 text; returns its label (the path as displayed) and its text.
///
/// I/O failures give [`Error::Io`] (a FIFO, a device or a file above
/// [`hola_core::input::MAX_INPUT_BYTES`] among them: [`hola_core::input::read_regular`]);
/// text that is not UTF-8 gives [`Error::Parse`] at the line of the first bad byte.
pub fn read_text(path: &Path) -> Result<(String, String)> {
    let label = path.display().to_string();
    let bytes = hola_core::input::read_regular(path, hola_core::input::MAX_INPUT_BYTES).map_err(
        |source| Error::Io {
            path: path.to_path_buf(),
            source,
        },
    )?;
    match String::from_utf8(bytes) {
        Ok(text) => Ok((label, text)),
        Err(e) => {
            let good = e.utf8_error().valid_up_to();
            let bytes = e.as_bytes();
            let line = 1 + bytes
                .get(..good)
                .map_or(0, |b| b.iter().filter(|&&c| c == b'\n').count());
            Err(Error::parse(
                Place::line(label, line),
                "the file is not valid UTF-8 text",
            ))
        }
    }
}

/// A YAML error as an [`Error::Parse`] at its line and column (or at the end of the input
/// when serde_yaml_ng gives no location).
pub fn yaml_error(file: &str, text: &str, e: &serde_yaml_ng::Error) -> Error {
    let mut message = e.to_string();
    // serde_yaml_ng appends " at line L column C"; the place carries that already.
    if let Some(pos) = message.rfind(" at line ") {
        let tail = &message[pos + " at line ".len()..];
        let mut words = tail.split(' ');
        let ok = matches!(
            (words.next(), words.next(), words.next(), words.next()),
            (Some(l), Some("column"), Some(c), None)
                if l.bytes().all(|b| b.is_ascii_digit()) && c.bytes().all(|b| b.is_ascii_digit())
        );
        if ok {
            message.truncate(pos);
        }
    }
    if message.ends_with("expected u32") {
        message.push_str(" (coordinates and sizes are non-negative integers)");
    }
    let place = match e.location() {
        Some(loc) => Place {
            file: file.to_string(),
            line: Some(loc.line().max(1)),
            column: Some(loc.column().max(1)),
        },
        None => {
            message.push_str(" (at the end of the input)");
            Place::line(file, text.lines().count().max(1))
        }
    };
    Error::parse(place, message)
}

/// Writes a YAML scalar for a name: plain when that is unambiguous, else double-quoted with
/// escapes for `"`, `\` and every character YAML does not allow raw (controls, DEL, ...).
pub fn yaml_name(name: &str) -> String {
    const SPECIAL: [&str; 12] = [
        "null", "true", "false", "yes", "no", "on", "off", "y", "n", "nan", "inf", "~",
    ];
    let plain = name
        .chars()
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'))
        && !SPECIAL.contains(&name.to_ascii_lowercase().as_str());
    if plain {
        return name.to_string();
    }
    let mut s = String::with_capacity(name.len() + 2);
    s.push('"');
    for c in name.chars() {
        let u = u32::from(c);
        match c {
            '"' => s.push_str("\\\""),
            '\\' => s.push_str("\\\\"),
            _ if (0x20..0x7f).contains(&u)
                || (u >= 0xa0 && u != 0xfeff && u != 0xfffe && u != 0xffff) =>
            {
                s.push(c)
            }
            _ if u <= 0xffff => s.push_str(&format!("\\u{u:04X}")),
            _ => s.push_str(&format!("\\U{u:08X}")),
        }
    }
    s.push('"');
    s
}

#[cfg(test)]
mod tests;
