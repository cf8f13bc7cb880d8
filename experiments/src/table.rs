//! Tables with typed cells, written as markdown (for reading) and CSV (for other tools).
//!
//! A rate cell is `45.0% (45/100)` in markdown; in CSV it becomes five columns
//! (`… %`, `… k`, `… n`, `… wilson lo %`, `… wilson hi %`), so that every count and the 95%
//! Wilson interval are there for whoever re-plots the numbers.

use crate::aggregate::Rate;

/// One cell.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// Text.
    Text(String),
    /// A count.
    Int(usize),
    /// A number with this many decimals.
    Float(f64, usize),
    /// A rate with its counts.
    Rate(Rate),
    /// No value.
    Missing,
}

impl Value {
    fn markdown(&self) -> String {
        match self {
            Value::Text(t) => t.replace('|', "\\|"),
            Value::Int(i) => i.to_string(),
            Value::Float(f, d) => format!("{f:.*}", *d),
            Value::Rate(r) if r.n == 0 => "-".into(),
            Value::Rate(r) => format!("{} ({}/{})", r.short(), r.k, r.n),
            Value::Missing => "-".into(),
        }
    }

    fn csv(&self) -> Vec<String> {
        match self {
            Value::Rate(r) => match r.percent() {
                None => vec![
                    String::new(),
                    "0".into(),
                    "0".into(),
                    String::new(),
                    String::new(),
                ],
                Some(p) => {
                    let (lo, hi) = r.wilson_percent();
                    vec![
                        format!("{p:.2}"),
                        r.k.to_string(),
                        r.n.to_string(),
                        format!("{lo:.2}"),
                        format!("{hi:.2}"),
                    ]
                }
            },
            Value::Text(t) => vec![csv_quote(t)],
            Value::Int(i) => vec![i.to_string()],
            Value::Float(f, d) => vec![format!("{f:.*}", *d + 1)],
            Value::Missing => vec![String::new()],
        }
    }
}

fn csv_quote(t: &str) -> String {
    if t.contains([',', '"', '\n']) {
        format!("\"{}\"", t.replace('"', "\"\""))
    } else {
        t.to_string()
    }
}

/// A table.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    /// File stem (`rq4-von-neumann`).
    pub id: String,
    /// Title.
    pub title: String,
    /// Column names.
    pub header: Vec<String>,
    /// Rows, each as long as the header.
    pub rows: Vec<Vec<Value>>,
    /// Notes printed under the markdown table (what the columns mean, the horizons used).
    pub notes: Vec<String>,
}

impl Table {
    /// A table without rows.
    pub fn new(id: impl Into<String>, title: impl Into<String>, header: Vec<String>) -> Table {
        Table {
            id: id.into(),
            title: title.into(),
            header,
            rows: Vec::new(),
            notes: Vec::new(),
        }
    }

    /// The markdown form: a `###` title, the table, the notes.
    pub fn markdown(&self) -> String {
        let mut s = format!("### {}\n\n", self.title);
        s.push_str(&format!("| {} |\n", self.header.join(" | ")));
        s.push_str(&format!(
            "|{}\n",
            self.header.iter().map(|_| "---|").collect::<String>()
        ));
        for r in &self.rows {
            let cells: Vec<String> = r.iter().map(Value::markdown).collect();
            s.push_str(&format!("| {} |\n", cells.join(" | ")));
        }
        if self.rows.is_empty() {
            s.push_str("\n(no records for this table)\n");
        }
        for n in &self.notes {
            s.push_str(&format!("\n{n}\n"));
        }
        s
    }

    /// The CSV form (rate columns expanded, see the module docs).
    pub fn csv(&self) -> String {
        let rate_col: Vec<bool> = (0..self.header.len())
            .map(|c| {
                self.rows
                    .iter()
                    .any(|r| matches!(r.get(c), Some(Value::Rate(_))))
            })
            .collect();
        let mut head = Vec::new();
        for (c, h) in self.header.iter().enumerate() {
            if rate_col[c] {
                for suffix in [" %", " k", " n", " wilson lo %", " wilson hi %"] {
                    head.push(csv_quote(&format!("{h}{suffix}")));
                }
            } else {
                head.push(csv_quote(h));
            }
        }
        let mut s = head.join(",");
        s.push('\n');
        for r in &self.rows {
            let mut cells = Vec::new();
            for (c, v) in r.iter().enumerate() {
                match (rate_col[c], v) {
                    (true, Value::Rate(_)) => cells.extend(v.csv()),
                    (true, _) => cells.extend(vec![String::new(); 5]),
                    (false, _) => cells.extend(v.csv()),
                }
            }
            s.push_str(&cells.join(","));
            s.push('\n');
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_and_csv_carry_the_same_counts() {
        let mut t = Table::new(
            "t",
            "A table",
            vec!["k".into(), "miss".into(), "note".into()],
        );
        t.rows.push(vec![
            Value::Int(1),
            Value::Rate(Rate { k: 16, n: 100 }),
            Value::Text("a, b".into()),
        ]);
        t.rows
            .push(vec![Value::Int(5), Value::Missing, Value::Missing]);
        let md = t.markdown();
        assert!(md.contains("| 1 | 16.0% (16/100) | a, b |"), "{md}");
        assert!(md.contains("| 5 | - | - |"), "{md}");
        let csv = t.csv();
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(
            lines[0],
            "k,miss %,miss k,miss n,miss wilson lo %,miss wilson hi %,note"
        );
        assert!(lines[1].starts_with("1,16.00,16,100,"), "{csv}");
        assert!(lines[1].ends_with(",\"a, b\""), "{csv}");
        assert_eq!(lines[2], "5,,,,,,");
        // As many fields as the header (the quoted field holds one more comma).
        assert_eq!(lines[1].matches(',').count(), 7, "{csv}");
        assert_eq!(lines[2].matches(',').count(), 6, "{csv}");
    }
}
