//! The registry gives each engine name one configuration (issue 16, item 6): the certified
//! engine has the SAT refuter exactly when the mode asks for it, the memory limit is split
//! over the workers, and unknown names are refused with the list of known ones.

use engines::registry::{
    default_engines, engines_by_names, EngineConfig, SatRefuterMode, AUTO_MAX_CELLS,
    AUTO_MAX_ROBOTS,
};
use hola_core::limits::MemoryLimit;
use verifier::EngineKind;

#[test]
fn the_certified_engine_has_the_sat_refuter_exactly_when_the_mode_asks() {
    for mode in [
        SatRefuterMode::Auto,
        SatRefuterMode::On,
        SatRefuterMode::Off,
    ] {
        let config = EngineConfig::new(EngineKind::Certified).with_sat_refuter(mode);
        for (robots, cells) in [
            (2, 9),
            (AUTO_MAX_ROBOTS, AUTO_MAX_CELLS),
            (AUTO_MAX_ROBOTS + 1, 9),
            (2, AUTO_MAX_CELLS + 1),
        ] {
            let engine = config.certified(robots, cells);
            assert_eq!(
                engine.refuter.is_some(),
                mode.asks(robots, cells),
                "{mode} on {robots} robots, {cells} cells"
            );
        }
    }
    assert!(SatRefuterMode::Auto.asks(AUTO_MAX_ROBOTS, AUTO_MAX_CELLS));
    assert!(!SatRefuterMode::Auto.asks(AUTO_MAX_ROBOTS + 1, 1));
}

#[test]
fn the_memory_limit_is_split_over_the_workers_and_names_build_their_engine() {
    let config = EngineConfig::new(EngineKind::Certified)
        .with_memory(MemoryLimit(1 << 30))
        .with_workers(4);
    assert_eq!(config.per_worker_memory(), MemoryLimit(1 << 28));
    assert_eq!(config.with_workers(0).workers, 1);
    for kind in [
        EngineKind::Certified,
        EngineKind::Paper,
        EngineKind::PaperReach,
    ] {
        let engine = EngineConfig::new(kind).build(5, 25);
        assert_eq!(engine.name(), kind.to_string());
        assert_eq!(engine.guarantee(), kind.guarantee());
    }
    let settings = EngineConfig::new(EngineKind::Paper).settings();
    assert_eq!(
        settings,
        [
            ("engine", "paper".to_string()),
            ("sat-refuter", "auto".to_string())
        ]
    );
}

#[test]
fn unknown_engine_names_are_refused_with_the_known_ones() {
    let names: Vec<String> = default_engines().iter().map(|e| e.name()).collect();
    assert_eq!(
        names,
        ["paper", "paper-reach", "certified", "exact", "brute"]
    );
    let picked: Vec<String> = engines_by_names("paper, certified")
        .unwrap()
        .iter()
        .map(|e| e.name())
        .collect();
    assert_eq!(picked, ["paper", "certified", "exact"]);
    let e = engines_by_names("paper,nope").err().expect("refused");
    assert_eq!(e.name, "nope");
    assert!(e
        .to_string()
        .contains("known: paper, paper-reach, certified, exact, brute"));
    assert_eq!("off".parse::<SatRefuterMode>(), Ok(SatRefuterMode::Off));
    assert!("maybe".parse::<SatRefuterMode>().is_err());
}
