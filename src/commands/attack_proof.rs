//! The DRAT proof that `verify --certificate` and `exact --certificate` attach to an
//! `Attack` certificate (issue 19, item 4; `docs/drat-at-scale.md`): the checker's trusted
//! reduced continuation query, solved by varisat with proof output.

use anyhow::Result;
use checker::ProofFiles;
use exact::Problem;
use hola_core::limits::MemoryLimit;

/// Writes the DRAT proof of the attack `walk` at `(a, s)` beside its certificate in `dir`
/// (`cert-a<A>-s<S>.cnf` / `.drat`): the checker's trusted reduced query
/// (`checker::query`) solved by varisat ([`exact::ProofOutput`]). A query above the memory
/// limit or a satisfiable one (the query is a relaxation) gets no proof: a warning on
/// stderr, and `None` (the certificate then goes without a proof and `check-certificate`
/// says "not fully checked").
pub(crate) fn attack_proof(
    dir: &std::path::Path,
    problem: &Problem,
    a: usize,
    s: usize,
    walk: &[instances::Cell],
    memory: MemoryLimit,
) -> Result<Option<ProofFiles>> {
    let stem = format!("cert-a{a}-s{s}");
    let (cnf, drat) = (format!("{stem}.cnf"), format!("{stem}.drat"));
    let (cnf_path, drat_path) = (dir.join(&cnf), dir.join(&drat));
    let files = exact::ProofOutput {
        cnf: &cnf_path,
        drat: &drat_path,
        max_memory: Some(memory),
    };
    match files.write(problem, a, s, walk) {
        Ok(_) => Ok(Some(ProofFiles { cnf, drat })),
        Err(e @ (exact::ExactError::MemoryLimit { .. } | exact::ExactError::Solver(_))) => {
            eprintln!("warning: {stem}: no DRAT proof written: {e}");
            Ok(None)
        }
        Err(e) => Err(e.into()),
    }
}
