//! A plain-text plan format for visualizers (SEMANTICS §2).
//!
//! One line per time step `t = 0..=T` (`T` the makespan), each line listing every robot's
//! cell at time `t` as `(x,y)`, in instance order, separated by single spaces; robots
//! whose path has ended wait on their last cell (SEMANTICS §2). Lines starting with `#` are
//! comments and blank lines are ignored, so step `t` is the `t`-th remaining line (counting
//! from 0). The writer puts one comment line first:
//!
//! ```text
//! # hola plan: 2 robots, makespan 2; each line: the robots' cells (x,y) at one time step
//! (0,0) (2,1)
//! (1,0) (2,1)
//! (1,1) (2,1)
//! ```
//!
//! The reader accepts spaces around the numbers, commas and parentheses. It needs the
//! instance to know the robots and the grid: each line must list exactly one cell per
//! robot, inside the grid. Whether the result is a valid plan is [`hola_core::validate`]'s
//! business (obstacles, jumps and conflicts are not checked here).

use super::read_text;
use hola_core::error::Error;
use hola_core::error::Place;
use hola_core::error::Result;
use hola_core::model::Instance;
use hola_core::model::Plan;
use std::fmt::Write as _;
use std::path::Path;

/// Writes `plan` (robots aligned with `instance`) as one line per time step `0..=T`.
///
/// Every path must have at least one cell (the [`Plan`] invariant); an empty path is
/// written as `()`, which [`read_plan`] rejects.
pub fn write_plan(instance: &Instance, plan: &Plan) -> String {
    let g = &instance.grid;
    let t_max = plan.makespan();
    let mut s = format!(
        "# hola plan: {} robots, makespan {t_max}; each line: the robots' cells (x,y) at one time step\n",
        plan.num_robots()
    );
    for t in 0..=t_max {
        for (i, p) in plan.paths.iter().enumerate() {
            if i > 0 {
                s.push(' ');
            }
            match p.get(t).or(p.last()) {
                Some(&c) => {
                    let (x, y) = g.xy(c);
                    let _ = write!(s, "({x},{y})");
                }
                None => s.push_str("()"),
            }
        }
        s.push('\n');
    }
    s
}

/// A tiny scanner over one line, tracking the 1-based character column.
struct Scan<'a> {
    chars: std::iter::Peekable<std::str::CharIndices<'a>>,
    col: usize,
}

impl Scan<'_> {
    fn skip_ws(&mut self) {
        while self.chars.next_if(|(_, c)| c.is_whitespace()).is_some() {
            self.col += 1;
        }
    }

    fn peek(&mut self) -> Option<char> {
        self.chars.peek().map(|&(_, c)| c)
    }

    fn eat(&mut self, want: char) -> bool {
        if self.chars.next_if(|&(_, c)| c == want).is_some() {
            self.col += 1;
            true
        } else {
            false
        }
    }

    /// `(x,y)` with optional spaces inside; `None` at the first character that does not fit.
    fn cell(&mut self) -> Option<(i64, i64)> {
        if !self.eat('(') {
            return None;
        }
        self.skip_ws();
        let x = self.int()?;
        self.skip_ws();
        if !self.eat(',') {
            return None;
        }
        self.skip_ws();
        let y = self.int()?;
        self.skip_ws();
        self.eat(')').then_some((x, y))
    }

    /// A decimal integer with optional sign; `None` if there are no digits or it overflows.
    fn int(&mut self) -> Option<i64> {
        let neg = self.eat('-');
        let mut v: Option<i64> = None;
        while let Some((_, c)) = self.chars.next_if(|(_, c)| c.is_ascii_digit()) {
            self.col += 1;
            let d = i64::from(c.to_digit(10).unwrap_or(0));
            v = Some(v.unwrap_or(0).checked_mul(10)?.checked_add(d)?);
        }
        v.map(|v| if neg { -v } else { v })
    }
}

/// Reads a plan written by [`write_plan`] (or by hand in that format) for `instance`;
/// `file` labels errors. Returns every robot's path with exactly `T + 1` cells.
///
/// Errors: a line that is not a list of `(x,y)` pairs, or lists a different number of
/// robots than the instance has, is [`Error::Parse`] at its line and column; a cell outside
/// the grid is [`Error::Invalid`] naming the line, the time step and the robot.
pub fn read_plan(text: &str, file: &str, instance: &Instance) -> Result<Plan> {
    let g = &instance.grid;
    let n = instance.agents.len();
    let mut paths = vec![Vec::new(); n];
    let mut errs = Vec::new();
    let mut t = 0usize;
    for (ln, line) in text.lines().enumerate() {
        let ln = ln + 1;
        let trimmed = line.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            continue;
        }
        let perr = |col: usize, m: String| {
            Error::parse(
                Place {
                    file: file.to_string(),
                    line: Some(ln),
                    column: Some(col),
                },
                m,
            )
        };
        let mut sc = Scan {
            chars: line.char_indices().peekable(),
            col: 1,
        };
        let mut cells = Vec::with_capacity(n);
        loop {
            sc.skip_ws();
            if sc.peek().is_none() {
                break;
            }
            let start_col = sc.col;
            let Some((x, y)) = sc.cell() else {
                return Err(perr(
                    sc.col,
                    format!("time step {t}: expected a cell `(x,y)` with integer x and y"),
                ));
            };
            cells.push((start_col, x, y));
        }
        if cells.len() != n {
            return Err(perr(
                1,
                format!(
                    "time step {t}: {} cells listed, the instance has {n} robots",
                    cells.len()
                ),
            ));
        }
        for ((path, agent), (col, x, y)) in paths.iter_mut().zip(&instance.agents).zip(cells) {
            match g.cell(x, y) {
                Some(c) => path.push(c),
                None => errs.push(format!(
                    "line {ln}, column {col}: time step {t}: robot `{}` at ({x},{y}) is outside the {}x{} grid",
                    agent.name,
                    g.width(),
                    g.height()
                )),
            }
        }
        t += 1;
    }
    if !errs.is_empty() {
        return Err(Error::invalid(file, errs));
    }
    if t == 0 && n > 0 {
        return Err(Error::parse(
            Place::line(file, text.lines().count().max(1)),
            "no time steps: the plan needs at least the line of time 0",
        ));
    }
    Ok(Plan { paths })
}

/// Writes a plan file ([`write_plan`]); I/O problems are [`Error::Io`].
pub fn save_plan(path: impl AsRef<Path>, instance: &Instance, plan: &Plan) -> Result<()> {
    let path = path.as_ref();
    std::fs::write(path, write_plan(instance, plan)).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Reads a plan file ([`read_plan`]); I/O problems are [`Error::Io`].
pub fn load_plan(path: impl AsRef<Path>, instance: &Instance) -> Result<Plan> {
    let (file, text) = read_text(path.as_ref())?;
    read_plan(&text, &file, instance)
}
