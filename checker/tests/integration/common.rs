//! Statements, certificates and proofs shared by the modules.

use checker::{Certificate, CertifiedVerdict, ProofFiles, Statement, Xy, FORMAT};
use hola_core::model::Detection;
use hola_core::sensor::SensorModel;
use hola_core::zones::ForbiddenZone;
use std::path::{Path, PathBuf};

/// `rate`, or `None` with a printed reason.
pub fn rate() -> Option<PathBuf> {
    let r = checker::find_rate();
    if r.is_none() {
        eprintln!("skipped: the DRAT checker `rate` is not installed");
    }
    r
}

/// The 2x3 counterexample of `cross-check/tests/regressions/paper-default-run-pushed-robot`:
/// robots r0, r1 (the attacker, parked on (1,0)), r2; r2's plan pushes r0 away from the
/// attacker; the free cell (0,0) is forbidden; `H = 2`, `s = 0`, per-robot horizons
/// `h(0) = (2, 2, 3)`. The walk `(1,0) (0,0) (1,0)` is a stealthy attack.
pub fn pushed_robot() -> (Statement, Vec<Xy>) {
    let st = Statement {
        width: 2,
        height: 3,
        obstacles: vec![],
        plan: vec![
            vec![[1, 2], [1, 2], [1, 1]],
            vec![[1, 0]],
            vec![[0, 2], [0, 2], [1, 2]],
        ],
        sensor: SensorModel::VonNeumann,
        forbidden: vec![ForbiddenZone {
            x: 0,
            y: 0,
            from: None,
            until: None,
        }],
        detection: Detection::CoObservation,
        horizon: 2,
        attacker: 1,
        decision_time: 0,
        announced: vec![2, 2, 3],
    };
    (st, vec![[1, 0], [0, 0], [1, 0]])
}

/// The trusted query of `walk` in `st`, written to `dir/<stem>.cnf`, solved by varisat with
/// its DRAT proof in `dir/<stem>.drat`; whether it is satisfiable.
pub fn write_query_and_proof(st: &Statement, walk: &[Xy], dir: &Path, stem: &str) -> bool {
    let world = st.resolve().expect("a valid statement");
    let cells: Vec<_> = walk
        .iter()
        .map(|&[x, y]| world.grid.cell(x as i64, y as i64).expect("on the grid"))
        .collect();
    let q = checker::query::continuation_query(&world, &cells, u64::MAX).expect("no limit");
    let text = q.cnf.to_dimacs();
    std::fs::write(dir.join(format!("{stem}.cnf")), &text).unwrap();
    let file = std::fs::File::create(dir.join(format!("{stem}.drat"))).unwrap();
    let mut solver = varisat::Solver::new();
    solver.write_proof(file, varisat::ProofFormat::Drat);
    solver.add_dimacs_cnf(text.as_bytes()).unwrap();
    let sat = solver.solve().unwrap();
    solver.close_proof().unwrap();
    sat
}

/// The `Attack` certificate of `walk` in `st` with the proof files `stem.cnf`/`stem.drat`.
pub fn attack(st: Statement, walk: Vec<Xy>, stem: &str) -> Certificate {
    let end = st.decision_time + walk.len() - 1;
    Certificate {
        format: FORMAT.into(),
        engine: "test".into(),
        statement: st,
        verdict: CertifiedVerdict::Attack {
            walk,
            end,
            proof: Some(ProofFiles {
                cnf: format!("{stem}.cnf"),
                drat: format!("{stem}.drat"),
            }),
        },
    }
}

/// Why `cert` is rejected (panics if it is accepted or not checked).
pub fn rejection(cert: &Certificate, dir: &Path, rate: &Path) -> String {
    match checker::check(cert, dir, Some(rate)) {
        Err(checker::CheckError::Rejected(why)) => why,
        other => panic!("expected a rejection, got {other:?}"),
    }
}
