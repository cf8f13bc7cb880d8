//! The engines the cross-check compares, all behind [`instances::Engine`].
//!
//! The default list ([`default_engines`]): the paper's verifier (`paper`), it with the
//! reachability shortcut (`paper-reach`), the certified verifier when the `verifier` crate
//! has it, the exact SAT engine (`exact`) and the brute-force oracle (`brute`).

use instances::Engine;
use std::time::Duration;

/// The exact engine's budget used by the cross-check: 5 s per SAT call, 20 s per `(a, s)`.
pub fn exact_budget() -> exact::Budget {
    exact::Budget {
        query_time: Some(Duration::from_secs(5)),
        total_time: Some(Duration::from_secs(20)),
        ..exact::Budget::default()
    }
}

/// The brute-force oracle's limits used by the cross-check (at most 25 cells, 4 robots,
/// `H ≤ 8`, 20 000 continuations, 300 000 walk prefixes).
pub fn brute_limits() -> exact::brute::Limits {
    exact::brute::Limits {
        continuations: 20_000,
        walk_nodes: 300_000,
        ..exact::brute::Limits::default()
    }
}

/// The engines compared by default, in this order: `paper`, `paper-reach`, the certified
/// verifier (when present), `exact`, `brute`.
pub fn default_engines() -> Vec<Box<dyn Engine>> {
    let mut v: Vec<Box<dyn Engine>> = vec![
        Box::new(verifier::PaperEngine::new(verifier::Engine::Paper)),
        Box::new(verifier::PaperEngine::new(verifier::Engine::PaperReach)),
    ];
    v.push(Box::new(verifier::CertifiedEngine::default()));
    v.push(Box::new(exact::SatEngine {
        budget: exact_budget(),
    }));
    v.push(Box::new(exact::BruteEngine {
        limits: brute_limits(),
    }));
    v
}

/// The default engines whose names are listed (comma-separated); `exact` is always kept
/// (it is the reference). Unknown names are an error.
pub fn engines_by_names(list: &str) -> Result<Vec<Box<dyn Engine>>, String> {
    let wanted: Vec<&str> = list
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .collect();
    let all = default_engines();
    let names: Vec<String> = all.iter().map(|e| e.name()).collect();
    for w in &wanted {
        if !names.iter().any(|n| n == w) {
            return Err(format!(
                "unknown engine `{w}` (known: {})",
                names.join(", ")
            ));
        }
    }
    Ok(all
        .into_iter()
        .filter(|e| e.name() == "exact" || wanted.contains(&e.name().as_str()))
        .collect())
}
