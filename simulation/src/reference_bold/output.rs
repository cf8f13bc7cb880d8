//! The output file of the public code's bold experiment (`announcenet analyze-attackers -t
//! bold ... -o OUT.yaml`): a YAML document `attempts: [...]`, one entry per attempt, each
//! naming its attacker (`attacker_name`) and forbidden cell (`safe: {x, y}`) and giving its
//! outcome. Only the fields the replay compares are read; the others are ignored.

use serde::{Deserialize, Serialize};

use super::ReferenceError;

/// A cell as the public code writes it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PublicXy {
    /// Column.
    pub x: u32,
    /// Row.
    pub y: u32,
}

/// One attempt of a public output file.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PublicAttempt {
    /// The attacker's robot name.
    pub attacker_name: String,
    /// The forbidden cell (an obstacle of the map, opened to the attacker).
    pub safe: PublicXy,
    /// The attacker stood on the forbidden cell (or its attempt ended on a found round trip).
    pub dangerous: bool,
    /// The attempt was detected.
    pub detected: bool,
    /// The largest Manhattan distance between the attacker and its plan cell.
    #[serde(default)]
    pub max_deviated_dist: usize,
    /// The attacker's maximum inter-observation time under the plan, as the public code
    /// computes it.
    #[serde(default)]
    pub max_inter_observation_time: usize,
}

/// A whole public output file.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PublicRun {
    /// The attempts, in file order.
    pub attempts: Vec<PublicAttempt>,
}

impl PublicRun {
    /// Parses the YAML text of an output file; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<PublicRun, ReferenceError> {
        formats::yaml::from_str(text, origin).map_err(|e| ReferenceError::OutputFile {
            origin: origin.to_string(),
            message: e.to_string(),
        })
    }

    /// Dangerous and undetected attempts, the count the public code prints.
    pub fn dangerous_undetected(&self) -> usize {
        self.attempts
            .iter()
            .filter(|a| a.dangerous && !a.detected)
            .count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_output_file_parses_and_unknown_fields_are_ignored() {
        let text = "---\nattempts:\n  - attacker_name: agent0\n    safe:\n      x: 3\n      y: 31\n    dangerous: false\n    detected: true\n    max_deviated_dist: 24\n    max_inter_observation_time: 51\n    min_lookahead: 1\n    avg_lookahead:\n      value: 1.0\n      phantom: ~\n";
        let run = PublicRun::parse(text, "t.yaml").unwrap();
        assert_eq!(run.attempts.len(), 1);
        let a = &run.attempts[0];
        assert_eq!(
            (a.safe.x, a.safe.y, a.dangerous, a.detected),
            (3, 31, false, true)
        );
        assert_eq!(run.dangerous_undetected(), 0);
        let e = PublicRun::parse("attempts: 3", "bad.yaml").unwrap_err();
        assert!(e.to_string().contains("bad.yaml"), "{e}");
    }
}
