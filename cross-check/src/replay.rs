//! Re-checking a proof record ([`crate::proof::ProofRecord`]): a seeded sample of its
//! items re-run with exact and brute force on every pair, their digests compared with the
//! recorded ones (`hola cross-check --replay FILE --sample N`).

use crate::error::{Error, Result};
use crate::exhaustive::{self, Bound, Engines};
use crate::proof::{item_digest_hex, ProofRecord};
use planner::rng::Rng;
use std::path::Path;

/// What a replay found.
pub struct Replay {
    /// Items re-checked, with their index.
    pub checked: Vec<u64>,
    /// Items whose digest differs: index, recorded, recomputed.
    pub mismatches: Vec<(u64, String, String)>,
}

/// Re-runs a seeded sample of `sample` items of a record with exact and brute on every pair
/// and compares their digests with the record's.
///
/// # Errors
/// [`Error::Record`] when the record is of another hola version or its bound is not the
/// named bound of this version (the digests would not be comparable).
pub fn replay(
    path: &Path,
    rec: &ProofRecord,
    sample: usize,
    seed: u64,
    eng: &Engines<'_>,
) -> Result<Replay> {
    let bad = |why: String| Error::Record {
        path: path.to_path_buf(),
        why,
    };
    if rec.hola != env!("CARGO_PKG_VERSION") {
        return Err(bad(format!(
            "written by hola {}, this is {}",
            rec.hola,
            env!("CARGO_PKG_VERSION")
        )));
    }
    let b = exhaustive::bound(&rec.bound.name)?;
    if b != rec.bound {
        return Err(bad(format!(
            "bound `{}` differs from this version's",
            b.name
        )));
    }
    Ok(replay_bound(&b, rec, sample, seed, eng))
}

/// [`replay`] against the bound `b` (not checked against the named bounds).
pub fn replay_bound(
    b: &Bound,
    rec: &ProofRecord,
    sample: usize,
    seed: u64,
    eng: &Engines<'_>,
) -> Replay {
    let (_, all) = exhaustive::items(b);
    let mut pool: Vec<&(u64, String)> = rec.items.iter().collect();
    let mut rng = Rng::new(seed);
    let take = sample.min(pool.len());
    for i in 0..take {
        let j = i + rng.below((pool.len() - i) as u64) as usize;
        pool.swap(i, j);
    }
    let chosen: Vec<&(u64, String)> = pool.into_iter().take(take).collect();
    let results: Vec<(u64, String, String)> = {
        use rayon::prelude::*;
        chosen
            .par_iter()
            .map(|(k, d)| {
                let now = all
                    .get(*k as usize)
                    .map(|it| {
                        item_digest_hex(exhaustive::run_item(b, it, eng, rec.seed, true).digest)
                    })
                    .unwrap_or_else(|| "no such item".into());
                (*k, d.clone(), now)
            })
            .collect()
    };
    Replay {
        checked: results.iter().map(|r| r.0).collect(),
        mismatches: results.into_iter().filter(|r| r.1 != r.2).collect(),
    }
}
