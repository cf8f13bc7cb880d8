//! MovingAI benchmark files: `.map` grids and `.scen` scenarios (SEMANTICS §1–§2).
//!
//! A `.map` file is a header of `type T`, `height H` and `width W` lines (any order, each
//! once), a line `map`, then exactly `H` rows of exactly `W` characters: `.`, `G` and `S`
//! are free, `@`, `O`, `T` and `W` are obstacles (row `y` of the file is grid row `y`).
//! Any other character is an error naming its line and column. Blank lines after the rows
//! are ignored; other extra lines are errors.
//!
//! A `.scen` file is a `version V` line, then one line per agent of nine fields separated
//! by tabs (or, on a line without tabs, by spaces): bucket, map file, map width, map
//! height, start x, start y, goal x, goal y, optimal length. [`instance_from_scen`] takes
//! the first `n` agents, named `agent0`, `agent1`, ... in file order.
//!
//! See the [module docs](super) for examples.

use super::read_text;
use hola_core::error::Error;
use hola_core::error::Place;
use hola_core::error::Result;
use hola_core::grid::Grid;
use hola_core::grid::MAX_SIDE;
use hola_core::model::Agent;
use hola_core::model::Instance;
use std::fmt::Write as _;
use std::path::Path;

/// Whether a map character is free; `None` for characters that are not map cells.
fn cell_kind(c: char) -> Option<bool> {
    match c {
        '.' | 'G' | 'S' => Some(true),
        '@' | 'O' | 'T' | 'W' => Some(false),
        _ => None,
    }
}

fn perr(file: &str, line: usize, column: Option<usize>, message: impl Into<String>) -> Error {
    Error::parse(
        Place {
            file: file.to_string(),
            line: Some(line),
            column,
        },
        message,
    )
}

/// Parses a side length in `1..=MAX_SIDE`.
fn side(file: &str, line: usize, what: &str, v: &str) -> Result<u32> {
    match v.parse::<u32>() {
        Ok(n) if (1..=MAX_SIDE).contains(&n) => Ok(n),
        Ok(0) => Err(perr(
            file,
            line,
            None,
            format!("{what} 0: the map is empty"),
        )),
        _ => Err(perr(
            file,
            line,
            None,
            format!("{what} `{v}` is not an integer in 1..={MAX_SIDE}"),
        )),
    }
}

/// Reads a `.map` grid; `file` labels errors ([`Error::Parse`] with line and column).
pub fn read_map(text: &str, file: &str) -> Result<Grid> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim_end_matches('\r')));
    let (mut ty, mut height, mut width) = (None, None, None);
    let mut last = 0;
    loop {
        let Some((n, l)) = lines.next() else {
            return Err(perr(
                file,
                last.max(1),
                None,
                "truncated header: expected `type`, `height`, `width` and `map` lines",
            ));
        };
        last = n;
        let l = l.trim();
        if l == "map" {
            break;
        }
        let mut words = l.split_whitespace();
        let (key, val, extra) = (words.next(), words.next(), words.next());
        let (Some(key), Some(val), None) = (key, val, extra) else {
            return Err(perr(
                file,
                n,
                None,
                format!("expected `type T`, `height H`, `width W` or `map`, found `{l}`"),
            ));
        };
        let slot = match key {
            "type" => {
                if ty.replace(val.to_string()).is_some() {
                    return Err(perr(file, n, None, "`type` given twice"));
                }
                continue;
            }
            "height" => &mut height,
            "width" => &mut width,
            _ => {
                return Err(perr(
                    file,
                    n,
                    None,
                    format!("unknown header key `{key}` (expected type, height, width, map)"),
                ))
            }
        };
        if slot.replace(side(file, n, key, val)?).is_some() {
            return Err(perr(file, n, None, format!("`{key}` given twice")));
        }
    }
    let missing = |what: &str| {
        perr(
            file,
            last,
            None,
            format!("missing `{what}` line before `map`"),
        )
    };
    ty.ok_or_else(|| missing("type"))?;
    let h = height.ok_or_else(|| missing("height"))?;
    let w = width.ok_or_else(|| missing("width"))?;
    let mut blocked = Vec::new();
    for y in 0..h {
        let Some((n, row)) = lines.next() else {
            return Err(perr(
                file,
                last + 1,
                None,
                format!("the map has {h} rows but only {y} are given (end of file)"),
            ));
        };
        last = n;
        let mut count = 0u32;
        for (x, c) in row.chars().enumerate() {
            match cell_kind(c) {
                Some(free) => {
                    if x < w as usize && !free {
                        blocked.push((x as u32, y));
                    }
                }
                None => {
                    return Err(perr(
                        file,
                        n,
                        Some(x + 1),
                        format!("unknown map character {c:?} (free: . G S, blocked: @ O T W)"),
                    ))
                }
            }
            count = count.saturating_add(1);
        }
        if count != w {
            return Err(perr(
                file,
                n,
                None,
                format!("row {y} has {count} cells, the width is {w}"),
            ));
        }
    }
    if let Some((n, _)) = lines.find(|(_, l)| !l.trim().is_empty()) {
        return Err(perr(
            file,
            n,
            None,
            format!("extra line after the {h} rows of the map"),
        ));
    }
    Ok(Grid::with_obstacles(w, h, &blocked))
}

/// Writes a `.map` grid (`type octile`, `.` free, `@` blocked); [`read_map`] reads it back.
pub fn write_map(grid: &Grid) -> String {
    let (w, h) = (grid.width(), grid.height());
    let mut s = format!("type octile\nheight {h}\nwidth {w}\nmap\n");
    for y in 0..h {
        for x in 0..w {
            let free = grid
                .cell(x.into(), y.into())
                .is_some_and(|c| grid.is_free(c));
            s.push(if free { '.' } else { '@' });
        }
        s.push('\n');
    }
    s
}

/// Reads a `.map` file ([`read_map`]); I/O problems are [`Error::Io`].
pub fn load_map(path: impl AsRef<Path>) -> Result<Grid> {
    let (file, text) = read_text(path.as_ref())?;
    read_map(&text, &file)
}

/// One agent line of a `.scen` file.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenEntry {
    /// 1-based line of the file (0 for entries not read from a file); [`write_scen`] writes
    /// entry `k` on line `k + 2`.
    pub line: usize,
    /// Difficulty bucket.
    pub bucket: u64,
    /// The map file named by the line.
    pub map: String,
    /// Width of that map.
    pub width: u32,
    /// Height of that map.
    pub height: u32,
    /// Start `(x, y)`.
    pub start: (u32, u32),
    /// Goal `(x, y)`.
    pub goal: (u32, u32),
    /// Optimal path length as written (finite).
    pub optimal: f64,
}

/// Reads a `.scen` file's agent lines; `file` labels errors ([`Error::Parse`] with line and
/// column of the bad field). Blank lines are skipped.
pub fn read_scen(text: &str, file: &str) -> Result<Vec<ScenEntry>> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim_end_matches('\r')));
    let header = lines
        .next()
        .map(|(_, l)| l.split_whitespace().collect::<Vec<_>>());
    match header.as_deref() {
        Some(["version", v]) if v.parse::<f64>().is_ok_and(f64::is_finite) => {}
        _ => return Err(perr(file, 1, None, "expected a `version N` header line")),
    }
    let mut out = Vec::new();
    for (n, l) in lines {
        if l.trim().is_empty() {
            continue;
        }
        // (column, field) pairs, columns 1-based in characters.
        let fields: Vec<(usize, &str)> = if l.contains('\t') {
            let mut col = 1;
            l.split('\t')
                .map(|f| {
                    let c = col;
                    col += f.chars().count() + 1;
                    (c, f.trim())
                })
                .collect()
        } else {
            let mut v = Vec::new();
            let mut start = None;
            for (i, (b, ch)) in l.char_indices().enumerate() {
                match (ch.is_whitespace(), start) {
                    (false, None) => start = Some((i + 1, b)),
                    (true, Some((c, sb))) => {
                        v.push((c, l.get(sb..b).unwrap_or("")));
                        start = None;
                    }
                    _ => {}
                }
            }
            if let Some((c, sb)) = start {
                v.push((c, l.get(sb..).unwrap_or("")));
            }
            v
        };
        let [bucket, map, width, height, sx, sy, gx, gy, opt] = fields[..] else {
            return Err(perr(
                file,
                n,
                None,
                format!("expected 9 fields (bucket, map, width, height, start x, start y, goal x, goal y, optimal length), found {}", fields.len()),
            ));
        };
        let int = |(c, f): (usize, &str), what: &str| -> Result<u32> {
            f.parse::<u32>().map_err(|_| {
                perr(
                    file,
                    n,
                    Some(c),
                    format!("{what} `{f}` is not a non-negative integer"),
                )
            })
        };
        let entry = ScenEntry {
            line: n,
            bucket: bucket.1.parse::<u64>().map_err(|_| {
                perr(
                    file,
                    n,
                    Some(bucket.0),
                    format!("bucket `{}` is not a non-negative integer", bucket.1),
                )
            })?,
            map: map.1.to_string(),
            width: int(width, "map width")?,
            height: int(height, "map height")?,
            start: (int(sx, "start x")?, int(sy, "start y")?),
            goal: (int(gx, "goal x")?, int(gy, "goal y")?),
            optimal: match opt.1.parse::<f64>() {
                Ok(v) if v.is_finite() => v,
                _ => {
                    return Err(perr(
                        file,
                        n,
                        Some(opt.0),
                        format!("optimal length `{}` is not a finite number", opt.1),
                    ))
                }
            },
        };
        out.push(entry);
    }
    Ok(out)
}

/// Writes a `.scen` file (`version 1`, tab-separated fields); [`read_scen`] reads it back
/// with `line = k + 2` for entry `k`. Tabs and line breaks in map names are written as
/// spaces, and the other fields of a map name are trimmed on reading.
pub fn write_scen(entries: &[ScenEntry]) -> String {
    let mut s = String::from("version 1\n");
    for e in entries {
        let map: String = e
            .map
            .chars()
            .map(|c| {
                if matches!(c, '\t' | '\n' | '\r') {
                    ' '
                } else {
                    c
                }
            })
            .collect();
        let _ = writeln!(
            s,
            "{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}",
            e.bucket,
            map.trim(),
            e.width,
            e.height,
            e.start.0,
            e.start.1,
            e.goal.0,
            e.goal.1,
            e.optimal
        );
    }
    s
}

/// The first `n` agents of a scenario as an [`Instance`] on `grid`, named `agent0..`.
///
/// Errors ([`Error::Invalid`] for `file`, each message naming the line and the agent):
/// fewer than `n` entries; an entry whose width and height differ from the map's; a start
/// or goal outside the grid, on an obstacle, or shared with another agent
/// ([`Instance::check`]).
pub fn instance_from_scen(
    grid: &Grid,
    entries: &[ScenEntry],
    n: usize,
    file: &str,
) -> Result<Instance> {
    let Some(entries) = entries.get(..n) else {
        return Err(Error::invalid(
            file,
            vec![format!(
                "the scenario has {} agents, {n} requested",
                entries.len()
            )],
        ));
    };
    let (w, h) = (grid.width(), grid.height());
    let mut errs = Vec::new();
    let mut agents = Vec::with_capacity(n);
    for (i, e) in entries.iter().enumerate() {
        let at = format!("line {}: agent{i}", e.line);
        if (e.width, e.height) != (w, h) {
            errs.push(format!(
                "{at}: the scenario says the map is {}x{}, the map is {w}x{h}",
                e.width, e.height
            ));
            continue;
        }
        let cell = |what: &str, (x, y): (u32, u32), errs: &mut Vec<String>| {
            let c = grid.cell(x.into(), y.into());
            if c.is_none() {
                errs.push(format!("{at}: {what} ({x},{y}) is outside the {w}x{h} map"));
            }
            c
        };
        let (s, g) = (
            cell("start", e.start, &mut errs),
            cell("goal", e.goal, &mut errs),
        );
        if let (Some(start), Some(goal)) = (s, g) {
            agents.push(Agent {
                name: format!("agent{i}"),
                start,
                goal,
            });
        }
    }
    if !errs.is_empty() {
        return Err(Error::invalid(file, errs));
    }
    let instance = Instance {
        grid: grid.clone(),
        agents,
    };
    let problems = instance.problems();
    if problems.is_empty() {
        return Ok(instance);
    }
    Err(Error::invalid(
        file,
        problems
            .iter()
            .map(|p| {
                let m = p.display(&instance).to_string();
                match entries.get(p.robot()).map(|e| e.line) {
                    Some(l) => format!("line {l}: {m}"),
                    None => m,
                }
            })
            .collect(),
    ))
}

/// The scenario entries of an instance on a map file called `map`: `line = k + 2`, the
/// optimal length is the 4-connected shortest-path length (0 where the goal is
/// unreachable) and the bucket is that length divided by 4.
pub fn scen_from_instance(instance: &Instance, map: &str) -> Vec<ScenEntry> {
    let g = &instance.grid;
    instance
        .agents
        .iter()
        .enumerate()
        .map(|(k, a)| {
            let d = g
                .distances_from(a.start)
                .get(a.goal.index())
                .copied()
                .filter(|&d| d != u32::MAX)
                .unwrap_or(0);
            ScenEntry {
                line: k + 2,
                bucket: u64::from(d / 4),
                map: map.to_string(),
                width: g.width(),
                height: g.height(),
                start: g.xy(a.start),
                goal: g.xy(a.goal),
                optimal: f64::from(d),
            }
        })
        .collect()
}

/// Reads a `.map` file and the first `n` agents of a `.scen` file
/// ([`read_map`], [`read_scen`], [`instance_from_scen`]); I/O problems are [`Error::Io`].
pub fn load_instance(
    map_path: impl AsRef<Path>,
    scen_path: impl AsRef<Path>,
    n: usize,
) -> Result<Instance> {
    let grid = load_map(map_path)?;
    let (file, text) = read_text(scen_path.as_ref())?;
    let entries = read_scen(&text, &file)?;
    instance_from_scen(&grid, &entries, n, &file)
}
