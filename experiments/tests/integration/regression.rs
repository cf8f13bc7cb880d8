//! One test per fixed bug of the `experiments` crate.

use experiments::config::VerifierConfig;

/// Issue 20: `--verifiers paper@T+18446744073709551615` was accepted, and `T + X` wrapped
/// around to a horizon below the makespan (exit 0). `X` is now capped at the largest
/// supported horizon, naming the verifier.
#[test]
fn a_huge_extra_horizon_of_a_verifier_is_refused_not_wrapped() {
    let e = "paper@T+18446744073709551615"
        .parse::<VerifierConfig>()
        .unwrap_err()
        .to_string();
    assert!(e.contains("paper@T+18446744073709551615"), "{e}");
    assert!(e.contains("largest supported horizon"), "{e}");
    let ok: VerifierConfig = "paper@T+1048576".parse().unwrap();
    assert_eq!(ok.horizon(10), 10 + 1_048_576);
}
