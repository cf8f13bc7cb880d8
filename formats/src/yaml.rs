//! Guards run on YAML text before it is parsed (issue 20).
//!
//! The YAML parser's work on deeply nested input grows faster than the input (200 KB of
//! `[[[[…` took 34 s), so every YAML reader of hola first measures the nesting depth with a
//! linear scan ([`check_depth`]) and refuses a document nested deeper than
//! [`MAX_YAML_DEPTH`], naming the line and column where the limit is crossed. No format of
//! hola nests deeper than 8 (scenario → instance → map → obstacles → pair).
//!
//! [`from_str`] is the one entry point of the readers: the depth check, then serde.

use hola_core::error::{Error, Place, Result};

/// The deepest nesting (block indentation levels, sequence dashes and flow brackets
/// together) that a YAML input of hola may have.
pub const MAX_YAML_DEPTH: usize = 32;

/// Refuses `text` when its nesting depth exceeds [`MAX_YAML_DEPTH`].
///
/// The depth at a point is the number of open block levels (distinct indentations of the
/// enclosing lines, plus the `- ` indicators that open a sequence on the same line) plus the
/// open flow brackets (`[`, `{`) outside quoted scalars and comments. The scan is linear in
/// the text and over-approximates nothing that a parser would nest less deeply.
///
/// # Errors
/// [`Error::Parse`] at the line and column where the depth first exceeds the limit.
pub fn check_depth(text: &str, file: &str) -> Result<()> {
    let mut indents: Vec<usize> = Vec::new();
    let mut flow = 0usize;
    // Quote state survives line ends (multi-line quoted scalars).
    let mut quote: Option<char> = None;
    for (ln, line) in text.lines().enumerate() {
        let col_of_depth = |depth: usize, col: usize| -> Result<()> {
            if depth > MAX_YAML_DEPTH {
                return Err(Error::parse(
                    Place {
                        file: file.to_string(),
                        line: Some(ln + 1),
                        column: Some(col + 1),
                    },
                    format!(
                        "the document is nested deeper than {MAX_YAML_DEPTH} levels \
                         (the largest depth hola reads)"
                    ),
                ));
            }
            Ok(())
        };
        let mut block = 0usize;
        if quote.is_none() && flow == 0 {
            let indent = line.len() - line.trim_start_matches(' ').len();
            let rest = &line[indent..];
            if rest.is_empty() || rest.starts_with('#') {
                continue;
            }
            while indents.last().is_some_and(|&i| i > indent) {
                indents.pop();
            }
            if indents.last() != Some(&indent) {
                indents.push(indent);
            }
            block = indents.len();
            // `- - - x`: each dash opens one more sequence on this line.
            let mut r = rest;
            let mut col = indent;
            while let Some(t) = r.strip_prefix('-') {
                if !(t.is_empty() || t.starts_with([' ', '\t'])) {
                    break;
                }
                block += 1;
                col_of_depth(block, col)?;
                let next = t.trim_start_matches([' ', '\t']);
                col += r.len() - next.len();
                r = next;
            }
            col_of_depth(block, indent)?;
        }
        let mut prev: Option<char> = None;
        let mut chars = line.char_indices().peekable();
        while let Some((col, c)) = chars.next() {
            match quote {
                Some('\'') => {
                    if c == '\'' {
                        if chars.peek().is_some_and(|&(_, n)| n == '\'') {
                            chars.next();
                        } else {
                            quote = None;
                        }
                    }
                }
                Some(_) => {
                    if c == '\\' {
                        chars.next();
                    } else if c == '"' {
                        quote = None;
                    }
                }
                None => {
                    let token_start =
                        prev.is_none_or(|p| matches!(p, ' ' | '\t' | '[' | '{' | ',' | ':' | '-'));
                    match c {
                        '#' if prev.is_none_or(|p| p == ' ' || p == '\t') => break,
                        '\'' | '"' if token_start => quote = Some(c),
                        '[' | '{' => {
                            flow += 1;
                            col_of_depth(block + flow, col)?;
                        }
                        ']' | '}' => flow = flow.saturating_sub(1),
                        _ => {}
                    }
                }
            }
            prev = Some(c);
        }
    }
    Ok(())
}

/// Parses YAML `text` into `T` after [`check_depth`]; serde errors become
/// [`Error::Parse`] at their line and column ([`crate::yaml_error`]).
///
/// # Errors
/// The depth refusal or the parse error, naming `file`.
pub fn from_str<T: serde::de::DeserializeOwned>(text: &str, file: &str) -> Result<T> {
    check_depth(text, file)?;
    serde_yaml_ng::from_str(text).map_err(|e| crate::yaml_error(file, text, &e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deep_flow_and_block_nesting_is_refused_fast_and_normal_files_pass() {
        let deep = "a: ".to_string() + &"[".repeat(200_000);
        let t = std::time::Instant::now();
        let e = check_depth(&deep, "deep.yaml").unwrap_err().to_string();
        assert!(t.elapsed() < std::time::Duration::from_secs(1));
        assert!(e.starts_with("deep.yaml:1:"), "{e}");
        assert!(e.contains("nested deeper"), "{e}");
        let dashes = "- ".repeat(100) + "x\n";
        assert!(check_depth(&dashes, "d").is_err());
        let mut block = String::new();
        for k in 0..100 {
            block.push_str(&format!("{}k{k}:\n", " ".repeat(k)));
        }
        let e = check_depth(&block, "b").unwrap_err().to_string();
        assert!(e.starts_with("b:33:"), "{e}");
        let ok = "map:\n  dimensions: [4, 3]\n  obstacles:\n  - [1, 1]\nagents:\n- name: \"a[[[[\"\n  start: [0, 0]  # [[[[\n  goal: [3, 2]\n";
        check_depth(ok, "ok").unwrap();
        let quoted = "name: 'it''s [[[['\nother: \"\\\" [[[[\"\n";
        check_depth(quoted, "q").unwrap();
    }
}
