//! Scenarios: everything one verification run needs, in one replayable file.
//!
//! A scenario bundles an instance and a plan (SEMANTICS §2), an announcement schedule (§3),
//! forbidden zones (§1), a sensor model (§1), the horizon `H` (§5), the detection mode (§4)
//! and optionally a subset of attackers, a seed and a description.
//!
//! # File format (YAML; JSON is accepted too)
//!
//! ```yaml
//! description: corridor with one opened obstacle   # optional, free-form
//! seed: 7                                          # optional
//! instance:                                        # inline lmrp instance, or
//!   map: {dimensions: [3, 1], obstacles: []}       #   instance_file: inst.yaml
//!   agents:
//!   - {name: a, start: [0, 0], goal: [2, 0]}
//! plan:                                            # inline lmrp plan, or
//!   schedule:                                      #   plan_file: plan.yaml
//!     a: [{x: 0, y: 0, t: 0}, {x: 1, y: 0, t: 1}, {x: 2, y: 0, t: 2}]
//! schedule: (1,1)       # a spec: (p,k), k-ahead:K, k-grouped:K, robust, custom:FILE, or
//!                       # an inline table {horizons: {a: [2, 3]}} (CustomSchedule)
//! forbidden:            # optional; zones {x, y, from?, until?}
//! - {x: 1, y: 0, from: 5}
//! sensor: von-neumann   # optional (default von-neumann)
//! horizon: 2            # optional (default: the plan's makespan T, at least 1)
//! detection: co-observation   # or localization-only (default co-observation)
//! attackers: [a]        # optional (default: every robot)
//! ```
//!
//! Relative `instance_file`, `plan_file` and `custom:FILE` paths are resolved against the
//! scenario file's folder. [`Scenario::to_doc`] writes everything inline, the schedule as
//! its materialized table, so that a replay is exact.
//!
//! Loading checks (each failure an [`Error`] naming the file): the instance
//! ([`instance_from_doc`]); the plan ([`hola_core::validate::validate`], all violations); the
//! forbidden zones (inside the grid, non-empty windows) and that the plan never stands on a
//! forbidden cell at a forbidden time in `0..=H` (SEMANTICS §1); the schedule (every robot,
//! at least `H` decision times, [`Schedule::violations`]); `H ≥ 1`; attackers known and
//! distinct. The scenario-level rules are typed ([`ScenarioViolation`], robots by index and
//! name); an [`Error::Invalid`] lists their messages under the scenario's file.

use crate::schedule::Schedule;
use crate::schedule::ScheduleSpec;
use crate::schedule::{CustomSchedule, ScheduleViolation};
use formats::lmrp::{
    instance_from_doc, instance_to_doc, load_instance, load_plan, plan_doc_to_named, plan_to_doc,
    InstanceDoc, PlanDoc,
};
use formats::{read_text, yaml_name};
use hola_core::error::Error;
use hola_core::error::Place;
use hola_core::error::Result;
use hola_core::model::Instance;
use hola_core::model::Plan;
use hola_core::sensor::SensorModel;
use hola_core::validate::{check_forbidden, validate, validate_plan, validation_error, Violation};
use hola_core::zones::Forbidden;
use hola_core::zones::ForbiddenZone;
use serde::de::{self, MapAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize};
use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

use hola_core::model::Detection;

/// The `schedule` entry of a scenario file: a spec string or an inline table.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
#[serde(untagged)]
pub enum ScheduleDoc {
    /// A named schedule, e.g. `(1,5)`, `robust` or `custom:FILE`.
    Spec(ScheduleSpec),
    /// An inline custom table (its `description` becomes the schedule's label).
    Table(CustomSchedule),
}

impl<'de> Deserialize<'de> for ScheduleDoc {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = ScheduleDoc;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(
                    "a schedule: (p,k), k-ahead:K, k-grouped:K, robust, custom:FILE, or a table {horizons: {ROBOT: [h(0), h(1), ...]}}",
                )
            }
            fn visit_str<E: de::Error>(self, v: &str) -> std::result::Result<ScheduleDoc, E> {
                v.parse().map(ScheduleDoc::Spec).map_err(E::custom)
            }
            fn visit_map<A: MapAccess<'de>>(
                self,
                map: A,
            ) -> std::result::Result<ScheduleDoc, A::Error> {
                CustomSchedule::deserialize(de::value::MapAccessDeserializer::new(map))
                    .map(ScheduleDoc::Table)
            }
        }
        d.deserialize_any(V)
    }
}

/// Deserializes a sensor model inside the string visitor, so that a bad name is reported at
/// its line (a `try_from` conversion would lose the position).
fn sensor_at_its_line<'de, D: Deserializer<'de>>(
    d: D,
) -> std::result::Result<SensorModel, D::Error> {
    struct V;
    impl Visitor<'_> for V {
        type Value = SensorModel;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str("a sensor model: von-neumann, moore, manhattan:R or chebyshev:R")
        }
        fn visit_str<E: de::Error>(self, v: &str) -> std::result::Result<SensorModel, E> {
            v.parse().map_err(E::custom)
        }
    }
    d.deserialize_str(V)
}

/// A scenario file in serde form (unchecked). See the [module docs](self) for the format.
///
/// Exactly one of `instance` / `instance_file` and one of `plan` / `plan_file` must be set.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioDoc {
    /// Free-form description.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// The seed the scenario was generated with, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// The instance, inline.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub instance: Option<InstanceDoc>,
    /// The instance file (lmrp YAML), relative to the scenario's folder.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub instance_file: Option<String>,
    /// The plan, inline.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plan: Option<PlanDoc>,
    /// The plan file (lmrp YAML), relative to the scenario's folder.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plan_file: Option<String>,
    /// The announcement schedule.
    pub schedule: ScheduleDoc,
    /// Forbidden zones (default: none).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub forbidden: Vec<ForbiddenZone>,
    /// Sensor model (default von-neumann).
    #[serde(default, deserialize_with = "sensor_at_its_line")]
    pub sensor: SensorModel,
    /// Horizon `H` (default: the plan's makespan, at least 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub horizon: Option<usize>,
    /// Detection mode (default co-observation).
    #[serde(default)]
    pub detection: Detection,
    /// Attackers by robot name (default: every robot).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub attackers: Option<Vec<String>>,
}

/// A resolved, checked scenario.
///
/// Invariants (established by [`Scenario::new`] and [`Scenario::from_doc`], re-checked by
/// [`Scenario::check`]): the plan is valid for the instance (SEMANTICS §2) and never on a
/// forbidden cell at a forbidden time in `0..=horizon` (§1); the schedule has one row per
/// robot, each with at least `horizon` decision times, and satisfies §3's requirements;
/// `horizon ≥ 1`; `attackers` are distinct robot indices.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Scenario {
    /// The instance.
    pub instance: Instance,
    /// The plan, aligned with the instance's robots.
    pub plan: Plan,
    /// The schedule, materialized for decision times `0..horizon` (at least).
    pub schedule: Schedule,
    /// The forbidden cells `F(t)`.
    pub forbidden: Forbidden,
    /// The sensor model.
    pub sensor: SensorModel,
    /// The horizon `H` (SEMANTICS §5).
    pub horizon: usize,
    /// The detection mode (SEMANTICS §4).
    pub detection: Detection,
    /// The attackers to check, as robot indices, in the order given.
    pub attackers: Vec<usize>,
    /// The seed the scenario was generated with, if any.
    pub seed: Option<u64>,
    /// Free-form description.
    pub description: Option<String>,
}

/// One broken rule of a scenario (the loading checks of the [module docs](self)). Robots
/// are named by index (`robot`) and by name (`name`, for messages); [`fmt::Display`] writes
/// the part of the scenario, the robot, the rule and where it applies.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ScenarioViolation {
    /// The instance breaks its own invariants ([`Instance::check`]).
    Instance(String),
    /// The plan breaks SEMANTICS §2.
    Plan(Violation),
    /// A forbidden zone is outside the grid or has an empty window ([`Forbidden::new`]).
    Zone(hola_core::zones::ZoneViolation),
    /// Planned motion on a forbidden cell at a forbidden time (SEMANTICS §1).
    Forbidden(Violation),
    /// The schedule table does not have one row per robot.
    ScheduleRows {
        /// The schedule's label.
        label: String,
        /// Rows in the table.
        rows: usize,
        /// Robots of the instance.
        robots: usize,
    },
    /// A schedule row covers fewer than `H` decision times.
    ScheduleTooShort {
        /// The schedule's label.
        label: String,
        /// The robot (index).
        robot: usize,
        /// Its name.
        name: String,
        /// Decision times in its row.
        given: usize,
        /// The horizon `H` (decision times needed).
        horizon: usize,
    },
    /// A requirement of SEMANTICS §3 broken by robot `violation.robot()`.
    Schedule {
        /// The schedule's label.
        label: String,
        /// The robot's name.
        name: String,
        /// The rule broken.
        violation: ScheduleViolation,
    },
    /// A schedule entry that cannot be built (an inline table naming unknown robots or
    /// missing some, a spec that needs its file).
    ScheduleEntry {
        /// The schedule's label or spec.
        label: String,
        /// What is wrong.
        message: String,
    },
    /// `H = 0`.
    ZeroHorizon,
    /// An attacker named in the file is not a robot of the instance.
    UnknownAttacker {
        /// The name given.
        name: String,
    },
    /// An attacker index that is not a robot.
    AttackerOutOfRange {
        /// The index given.
        robot: usize,
        /// Robots of the instance.
        robots: usize,
    },
    /// An attacker listed twice.
    DuplicateAttacker {
        /// The robot (index).
        robot: usize,
        /// Its name.
        name: String,
    },
}

impl fmt::Display for ScenarioViolation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ScenarioViolation::Instance(m) => write!(f, "instance: {m}"),
            ScenarioViolation::Plan(v) => write!(f, "plan: {}", v.message()),
            ScenarioViolation::Zone(m) => write!(f, "{m}"),
            ScenarioViolation::Forbidden(v) => write!(f, "forbidden: {}", v.message()),
            ScenarioViolation::ScheduleRows {
                label,
                rows,
                robots,
            } => write!(
                f,
                "schedule `{label}`: {rows} robot rows for {robots} robots"
            ),
            ScenarioViolation::ScheduleTooShort {
                label,
                name,
                given,
                horizon,
                ..
            } => write!(
                f,
                "schedule `{label}`: robot `{name}`: {given} horizons given, {horizon} decision \
                 times needed (H = {horizon})"
            ),
            ScenarioViolation::Schedule {
                label,
                name,
                violation,
            } => write!(f, "schedule `{label}`: {}", violation.named(name)),
            ScenarioViolation::ScheduleEntry { label, message } => {
                write!(f, "schedule `{label}`: {message}")
            }
            ScenarioViolation::ZeroHorizon => f.write_str("horizon: H = 0, it must be at least 1"),
            ScenarioViolation::UnknownAttacker { name } => write!(
                f,
                "attackers: robot `{name}` is not a robot of the instance"
            ),
            ScenarioViolation::AttackerOutOfRange { robot, robots } => write!(
                f,
                "attackers: robot #{robot} does not exist ({robots} robots)"
            ),
            ScenarioViolation::DuplicateAttacker { name, .. } => {
                write!(f, "attackers: robot `{name}` listed twice")
            }
        }
    }
}

/// The label of [`Error::Invalid`] for a scenario built in code ([`Scenario::new`]), which
/// has no file.
pub const BUILT_IN_CODE: &str = "scenario built in code";

/// The typed violations of a schedule table for `instance` over `horizon` decision times.
fn schedule_violations(
    schedule: &Schedule,
    instance: &Instance,
    horizon: usize,
) -> Vec<ScenarioViolation> {
    let n = instance.agents.len();
    let label = &schedule.label;
    let rows = schedule.horizons.len();
    if rows != n {
        return vec![ScenarioViolation::ScheduleRows {
            label: label.clone(),
            rows,
            robots: n,
        }];
    }
    let mut errs = Vec::new();
    for (robot, row) in schedule.horizons.iter().enumerate() {
        if row.len() < horizon {
            errs.push(ScenarioViolation::ScheduleTooShort {
                label: label.clone(),
                robot,
                name: instance.agents[robot].name.clone(),
                given: row.len(),
                horizon,
            });
        }
    }
    errs.extend(
        schedule
            .violations()
            .into_iter()
            .map(|violation| ScenarioViolation::Schedule {
                label: label.clone(),
                name: instance.agents[violation.robot()].name.clone(),
                violation,
            }),
    );
    errs
}

/// Why [`Scenario::build_schedule`] failed: typed violations of the scenario's own entry
/// (listed under the scenario's file), or an error of another file (`custom:FILE`).
enum ScheduleError {
    Entry(Vec<ScenarioViolation>),
    Other(Error),
}

impl From<Error> for ScheduleError {
    fn from(e: Error) -> Self {
        ScheduleError::Other(e)
    }
}

impl Scenario {
    /// The default horizon for a plan: its makespan `T`, but at least 1.
    pub fn default_horizon(plan: &Plan) -> usize {
        plan.makespan().max(1)
    }

    /// A scenario built in code, with co-observation detection, every robot an attacker,
    /// no seed and no description. Checks every invariant (see [`Scenario`]); violations
    /// are one [`Error::Invalid`] labelled [`BUILT_IN_CODE`].
    pub fn new(
        instance: Instance,
        plan: Plan,
        schedule: Schedule,
        forbidden: Forbidden,
        sensor: SensorModel,
        horizon: usize,
    ) -> Result<Scenario> {
        let attackers = (0..instance.agents.len()).collect();
        let s = Scenario {
            instance,
            plan,
            schedule,
            forbidden,
            sensor,
            horizon,
            detection: Detection::default(),
            attackers,
            seed: None,
            description: None,
        };
        let errs = s.check();
        if errs.is_empty() {
            Ok(s)
        } else {
            Err(Error::invalid(
                BUILT_IN_CODE,
                errs.iter().map(ToString::to_string).collect(),
            ))
        }
    }

    /// Checks the invariants of [`Scenario`]: every violation (empty = fine).
    pub fn check(&self) -> Vec<ScenarioViolation> {
        let mut errs: Vec<ScenarioViolation> = self
            .instance
            .check()
            .into_iter()
            .map(ScenarioViolation::Instance)
            .collect();
        errs.extend(
            validate_plan(&self.instance, &self.plan)
                .into_iter()
                .map(ScenarioViolation::Plan),
        );
        if errs.is_empty() {
            errs.extend(
                check_forbidden(&self.instance, &self.plan, &self.forbidden, self.horizon)
                    .into_iter()
                    .map(ScenarioViolation::Forbidden),
            );
        }
        errs.extend(schedule_violations(
            &self.schedule,
            &self.instance,
            self.horizon,
        ));
        if self.horizon == 0 {
            errs.push(ScenarioViolation::ZeroHorizon);
        }
        let n = self.instance.agents.len();
        for (k, &a) in self.attackers.iter().enumerate() {
            if a >= n {
                errs.push(ScenarioViolation::AttackerOutOfRange {
                    robot: a,
                    robots: n,
                });
            } else if self.attackers[..k].contains(&a) {
                errs.push(ScenarioViolation::DuplicateAttacker {
                    robot: a,
                    name: self.instance.agents[a].name.clone(),
                });
            }
        }
        errs
    }

    /// The decision times to verify: `0..min(T, H)` with `T` the plan's makespan
    /// (SEMANTICS §5: horizon-limiting requires every `(a, s)` with `s < T` secure; `s < H`
    /// is needed for a non-empty attack window).
    pub fn decision_times(&self) -> Range<usize> {
        0..self.plan.makespan().min(self.horizon)
    }

    /// The robot names in instance order.
    pub fn names(&self) -> Vec<&str> {
        self.instance
            .agents
            .iter()
            .map(|a| a.name.as_str())
            .collect()
    }

    /// Reads and checks a scenario file (YAML or JSON). Relative paths inside it are
    /// resolved against its folder.
    pub fn load(path: impl AsRef<Path>) -> Result<Scenario> {
        let path = path.as_ref();
        let (file, text) = read_text(path)?;
        let doc = Scenario::parse_doc(&text, &file)?;
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Scenario::from_doc(&doc, &file, &base)
    }

    /// Parses scenario text (YAML or JSON) into its serde form; `file` labels errors.
    pub fn parse_doc(text: &str, file: &str) -> Result<ScenarioDoc> {
        formats::yaml::from_str(text, file)
    }

    /// Resolves and checks a scenario document; `file` labels messages, `base_dir` resolves
    /// relative file references.
    pub fn from_doc(doc: &ScenarioDoc, file: &str, base_dir: &Path) -> Result<Scenario> {
        let resolve = |p: &str| -> PathBuf {
            let p = Path::new(p);
            if p.is_absolute() {
                p.to_path_buf()
            } else {
                base_dir.join(p)
            }
        };
        let one_of = |what: &str| {
            Error::parse(
                Place::file(file),
                format!("exactly one of `{what}` and `{what}_file` must be given"),
            )
        };
        // instance
        let instance = match (&doc.instance, &doc.instance_file) {
            (Some(d), None) => instance_from_doc(d, file)?,
            (None, Some(p)) => load_instance(resolve(p))?,
            _ => return Err(one_of("instance")),
        };
        // plan
        let (named, plan_label) = match (&doc.plan, &doc.plan_file) {
            (Some(d), None) => (plan_doc_to_named(d), file.to_string()),
            (None, Some(p)) => {
                let path = resolve(p);
                (load_plan(&path)?, path.display().to_string())
            }
            _ => return Err(one_of("plan")),
        };
        let plan = validate(&instance, &named, &plan_label)
            .map_err(|v| validation_error(&plan_label, &v))?;
        Scenario::assemble(instance, plan, doc, file, base_dir)
    }

    /// The scenario of `instance` and its `plan` with the other entries of `doc` (schedule,
    /// forbidden zones, sensor, horizon, detection, attackers, seed, description; its
    /// `instance` and `plan` entries are not read): the one constructor that every scenario
    /// passes, from a file ([`Scenario::from_doc`]) or built in code.
    ///
    /// Precondition: `plan` is valid for `instance` (SEMANTICS §2: [`validate`] or
    /// [`validate_plan`] found nothing); the caller established it, and it is not checked
    /// again. Everything else is checked here, once: the horizon (`H ≥ 1`), the zones and
    /// the plan's cells at forbidden times (§1), the attackers, the schedule (§3). `file`
    /// labels the violations, `base_dir` resolves a `custom:FILE` schedule.
    pub fn assemble(
        instance: Instance,
        plan: Plan,
        doc: &ScenarioDoc,
        file: &str,
        base_dir: &Path,
    ) -> Result<Scenario> {
        let mut errs: Vec<ScenarioViolation> = Vec::new();
        // horizon
        let horizon = doc
            .horizon
            .unwrap_or_else(|| Scenario::default_horizon(&plan));
        if horizon == 0 {
            errs.push(ScenarioViolation::ZeroHorizon);
        }
        // Capped before any per-step work (issue 20).
        if horizon > hola_core::limits::MAX_HORIZON {
            return Err(Error::invalid(
                file,
                vec![format!(
                    "horizon: {horizon} is above the largest supported horizon {}",
                    hola_core::limits::MAX_HORIZON
                )],
            ));
        }
        let entries = (plan.num_robots() as u64).saturating_mul(horizon as u64);
        if entries > hola_core::limits::MAX_SCHEDULE_ENTRIES {
            return Err(Error::invalid(
                file,
                vec![format!(
                    "horizon: {horizon} decision times for {} robots need {entries} schedule \
                     entries, more than the largest supported {}",
                    plan.num_robots(),
                    hola_core::limits::MAX_SCHEDULE_ENTRIES
                )],
            ));
        }
        if doc.attackers.as_ref().is_some_and(Vec::is_empty) {
            return Err(Error::invalid(
                file,
                vec!["attackers: the list is empty (omit the key to check every robot)".into()],
            ));
        }
        // forbidden zones
        let forbidden = match Forbidden::new(&instance.grid, &doc.forbidden) {
            Ok(f) => {
                errs.extend(
                    check_forbidden(&instance, &plan, &f, horizon)
                        .into_iter()
                        .map(ScenarioViolation::Forbidden),
                );
                Some(f)
            }
            Err(e) => {
                errs.extend(e.into_iter().map(ScenarioViolation::Zone));
                None
            }
        };
        // attackers
        let attackers = match &doc.attackers {
            None => (0..instance.agents.len()).collect(),
            Some(names) => {
                let mut out = Vec::new();
                for n in names {
                    match instance.agent_index(n) {
                        None => errs.push(ScenarioViolation::UnknownAttacker { name: n.clone() }),
                        Some(i) if out.contains(&i) => {
                            errs.push(ScenarioViolation::DuplicateAttacker {
                                robot: i,
                                name: n.clone(),
                            })
                        }
                        Some(i) => out.push(i),
                    }
                }
                out
            }
        };
        // schedule
        let schedule =
            match Scenario::build_schedule(&doc.schedule, &instance, &plan, horizon, base_dir) {
                Ok(s) => Some(s),
                Err(ScheduleError::Entry(v)) => {
                    errs.extend(v);
                    None
                }
                Err(ScheduleError::Other(e)) => return Err(e),
            };
        if !errs.is_empty() {
            return Err(Error::invalid(
                file,
                errs.iter().map(ToString::to_string).collect(),
            ));
        }
        let (Some(forbidden), Some(schedule)) = (forbidden, schedule) else {
            unreachable!("errors were reported above");
        };
        Ok(Scenario {
            instance,
            plan,
            schedule,
            forbidden,
            sensor: doc.sensor,
            horizon,
            detection: doc.detection,
            attackers,
            seed: doc.seed,
            description: doc.description.clone(),
        })
    }

    /// Materializes a schedule entry for decision times `0..horizon`. Problems of an inline
    /// entry are typed violations for the caller to list under the scenario's file; a
    /// `custom:FILE` table's errors name that file.
    fn build_schedule(
        doc: &ScheduleDoc,
        instance: &Instance,
        plan: &Plan,
        horizon: usize,
        base_dir: &Path,
    ) -> std::result::Result<Schedule, ScheduleError> {
        let names: Vec<&str> = instance.agents.iter().map(|a| a.name.as_str()).collect();
        let entry = |label: &str, msgs: Vec<String>| -> Vec<ScenarioViolation> {
            msgs.into_iter()
                .map(|message| ScenarioViolation::ScheduleEntry {
                    label: label.to_string(),
                    message,
                })
                .collect()
        };
        match doc {
            ScheduleDoc::Table(t) => {
                let label = t.description.clone().unwrap_or_else(|| "custom".into());
                Schedule::from_custom(t, &names, horizon, &label)
                    .map_err(|e| ScheduleError::Entry(entry(&label, texts(&e))))
            }
            ScheduleDoc::Spec(ScheduleSpec::Custom(p)) => {
                let path = if Path::new(p).is_absolute() {
                    PathBuf::from(p)
                } else {
                    base_dir.join(p)
                };
                let (file, text) = read_text(&path)?;
                let t: CustomSchedule = formats::yaml::from_str(&text, &file)?;
                let label = t
                    .description
                    .clone()
                    .unwrap_or_else(|| format!("custom:{p}"));
                Schedule::from_custom(&t, &names, horizon, &label).map_err(|e| {
                    let msgs = entry(&label, texts(&e))
                        .iter()
                        .map(ToString::to_string)
                        .collect();
                    ScheduleError::Other(Error::invalid(file, msgs))
                })
            }
            ScheduleDoc::Spec(spec) => {
                let s = Schedule::from_spec(spec, plan, horizon).map_err(|m| {
                    ScheduleError::Entry(entry(&spec.to_string(), vec![m.to_string()]))
                })?;
                let bad: Vec<ScenarioViolation> = schedule_violations(&s, instance, 0);
                if bad.is_empty() {
                    Ok(s)
                } else {
                    Err(ScheduleError::Entry(bad))
                }
            }
        }
    }

    /// The scenario in file form with everything inline: the instance, the plan, the
    /// schedule as its materialized table (label in `description`), zones, sensor, horizon,
    /// detection, attackers (omitted when every robot is one, in order), seed, description.
    /// Loading it back gives an equal scenario.
    pub fn to_doc(&self) -> ScenarioDoc {
        let names = self.names();
        let all: Vec<usize> = (0..names.len()).collect();
        ScenarioDoc {
            description: self.description.clone(),
            seed: self.seed,
            instance: Some(instance_to_doc(&self.instance)),
            instance_file: None,
            plan: Some(plan_to_doc(&self.instance, &self.plan)),
            plan_file: None,
            schedule: ScheduleDoc::Table(
                self.schedule
                    .to_custom(&names, Some(self.schedule.label.clone())),
            ),
            forbidden: self.forbidden.to_zones(&self.instance.grid),
            sensor: self.sensor,
            horizon: Some(self.horizon),
            detection: self.detection,
            attackers: (self.attackers != all).then(|| {
                self.attackers
                    .iter()
                    .map(|&i| names[i].to_string())
                    .collect()
            }),
        }
    }

    /// [`Scenario::to_doc`] as YAML text, compact: short collections (coordinates, one
    /// robot's steps or horizons, zones) are written in flow style on one line each.
    pub fn to_yaml(&self) -> String {
        doc_to_yaml(&self.to_doc())
    }

    /// Writes [`Scenario::to_yaml`] to `path`.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        std::fs::write(path, self.to_yaml()).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })
    }
}

/// Writes a scenario document as YAML: block mappings at the top, flow style for every
/// mapping whose values are all scalars and every sequence of scalars or such mappings, and
/// block sequences with flow items otherwise. Strings are plain only where unambiguous.
pub fn doc_to_yaml(doc: &ScenarioDoc) -> String {
    use serde_yaml_ng::Value;
    fn scalar(v: &Value) -> Option<String> {
        match v {
            Value::Null => Some("null".into()),
            Value::Bool(b) => Some(b.to_string()),
            Value::Number(n) => Some(n.to_string()),
            Value::String(s) => Some(yaml_name(s)),
            _ => None,
        }
    }
    fn flow(v: &Value) -> String {
        match v {
            Value::Sequence(items) => {
                format!(
                    "[{}]",
                    items.iter().map(flow).collect::<Vec<_>>().join(", ")
                )
            }
            Value::Mapping(m) => format!(
                "{{{}}}",
                m.iter()
                    .map(|(k, v)| format!("{}: {}", key(k), flow(v)))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            Value::Tagged(t) => flow(&t.value),
            other => scalar(other).unwrap_or_default(),
        }
    }
    /// Keys as scalars, except that the coordinate key `y` stays plain as in lmrp files
    /// (YAML 1.2 and PyYAML read it as a string).
    fn key(k: &Value) -> String {
        match k {
            Value::String(s) if s == "y" => "y".into(),
            other => flow(other),
        }
    }
    fn flat_map(v: &Value) -> bool {
        matches!(v, Value::Mapping(m) if m.values().all(|x| scalar(x).is_some()))
    }
    fn flat_seq(v: &Value) -> bool {
        match v {
            Value::Sequence(items) => items.iter().all(|x| {
                scalar(x).is_some()
                    || flat_map(x)
                    || matches!(x, Value::Sequence(s) if s.iter().all(|y| scalar(y).is_some()))
            }),
            _ => false,
        }
    }
    fn block(m: &serde_yaml_ng::Mapping, indent: usize, out: &mut String) {
        let pad = " ".repeat(indent);
        for (k, v) in m {
            out.push_str(&pad);
            out.push_str(&key(k));
            out.push(':');
            match v {
                Value::Mapping(inner) if !inner.is_empty() && !flat_map(v) => {
                    out.push('\n');
                    block(inner, indent + 2, out);
                }
                Value::Sequence(items) if !items.is_empty() && !flat_seq(v) => {
                    out.push('\n');
                    for item in items {
                        out.push_str(&pad);
                        out.push_str("- ");
                        out.push_str(&flow(item));
                        out.push('\n');
                    }
                }
                _ => {
                    out.push(' ');
                    out.push_str(&flow(v));
                    out.push('\n');
                }
            }
        }
    }
    let value = serde_yaml_ng::to_value(doc).expect("scenario documents serialize");
    let mut out = String::new();
    match &value {
        Value::Mapping(m) => block(m, 0, &mut out),
        other => out.push_str(&flow(other)),
    }
    out
}

/// The messages of `items`, in order.
fn texts<T: std::fmt::Display>(items: &[T]) -> Vec<String> {
    items.iter().map(ToString::to_string).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use formats::lmrp::{write_instance, write_plan};
    use hola_core::cell::Cell;
    use hola_core::grid::Grid;
    use hola_core::model::Agent;

    /// The example of the module docs.
    const DOC_EXAMPLE: &str = "\
description: corridor with one opened obstacle
seed: 7
instance:
  map: {dimensions: [3, 1], obstacles: []}
  agents:
  - {name: a, start: [0, 0], goal: [2, 0]}
plan:
  schedule:
    a: [{x: 0, y: 0, t: 0}, {x: 1, y: 0, t: 1}, {x: 2, y: 0, t: 2}]
schedule: (1,1)
forbidden:
- {x: 1, y: 0, from: 5}
sensor: von-neumann
horizon: 2
detection: co-observation
attackers: [a]
";

    fn tmp_dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("hola-scenario-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn parse(text: &str, file: &str) -> Result<Scenario> {
        let doc = Scenario::parse_doc(text, file)?;
        Scenario::from_doc(&doc, file, Path::new("."))
    }

    /// The messages of `Error::Invalid` for `text` read as `file`, which the error names.
    fn rejected(text: &str, file: &str) -> Vec<String> {
        let (named, msgs) = invalid_messages(parse(text, file).unwrap_err());
        assert_eq!(named, file);
        msgs
    }

    fn invalid_messages(e: Error) -> (String, Vec<String>) {
        match e {
            Error::Invalid { file, messages } => (file, messages),
            other => panic!("expected Error::Invalid, got {other}"),
        }
    }

    /// 4x3 grid with obstacle (1,1); robots `a` (0,0)->(3,0) and `b` (0,2)->(3,2).
    fn sample() -> Scenario {
        let grid = Grid::with_obstacles(4, 3, &[(1, 1)]);
        let c = |x, y| grid.cell(x, y).unwrap();
        let instance = Instance::pair(&grid, [(0, 0), (3, 0)], [(0, 2), (3, 2)]);
        let plan = Plan {
            paths: vec![
                vec![c(0, 0), c(1, 0), c(2, 0), c(3, 0)],
                vec![c(0, 2), c(0, 2), c(1, 2), c(2, 2), c(3, 2)],
            ],
        };
        let horizon = 6;
        let schedule = Schedule::from_spec(&ScheduleSpec::Robust, &plan, horizon).unwrap();
        let forbidden = Forbidden::new(
            &grid,
            &[
                ForbiddenZone {
                    x: 1,
                    y: 1,
                    from: None,
                    until: None,
                },
                ForbiddenZone {
                    x: 0,
                    y: 1,
                    from: Some(2),
                    until: Some(4),
                },
            ],
        )
        .unwrap();
        let mut s = Scenario::new(
            instance,
            plan,
            schedule,
            forbidden,
            SensorModel::Moore,
            horizon,
        )
        .unwrap();
        s.detection = Detection::LocalizationOnly;
        s.attackers = vec![1];
        s.seed = Some(42);
        s.description = Some("sample: two robots, \"quoted\" text".into());
        assert!(s.check().is_empty());
        s
    }

    #[test]
    fn documented_example_loads() {
        let s = parse(DOC_EXAMPLE, "doc.yaml").unwrap();
        assert_eq!(s.horizon, 2);
        assert_eq!(s.schedule.horizons, vec![vec![2, 3]]);
        assert_eq!(s.attackers, vec![0]);
        assert_eq!(s.seed, Some(7));
        assert_eq!(s.decision_times(), 0..2);
        assert!(s.forbidden.contains(Cell(1), 5) && !s.forbidden.contains(Cell(1), 1));
        // the inline table form of the same schedule gives the same horizons
        let t = DOC_EXAMPLE.replace("schedule: (1,1)", "schedule: {horizons: {a: [2, 3]}}");
        let s2 = parse(&t, "doc.yaml").unwrap();
        assert_eq!(s2.schedule.horizons, s.schedule.horizons);
        assert_eq!(s2.schedule.label, "custom");
    }

    #[test]
    fn defaults() {
        let t = "\
instance:
  map: {dimensions: [3, 1]}
  agents: [{name: a, start: [0, 0], goal: [2, 0]}, {name: b, start: [2, 0], goal: [1, 0]}]
plan:
  schedule:
    a: [{x: 0, y: 0, t: 0}, {x: 1, y: 0, t: 1}]
    b: [{x: 2, y: 0, t: 0}]
schedule: robust
";
        let s = parse(t, "d.yaml").unwrap();
        assert_eq!(s.horizon, 1, "default H = makespan");
        assert_eq!(s.sensor, SensorModel::VonNeumann);
        assert_eq!(s.detection, Detection::CoObservation);
        assert_eq!(s.attackers, vec![0, 1]);
        assert!(s.forbidden.zones().is_empty());
        assert_eq!(s.decision_times(), 0..1);
        // a plan where nobody moves still gets H = 1, and no decision time
        let still = t.replace(", {x: 1, y: 0, t: 1}", "");
        let s = parse(&still, "d.yaml").unwrap();
        assert_eq!((s.horizon, s.decision_times()), (1, 0..0));
    }

    #[test]
    fn round_trip_yaml_json_and_file() {
        let s = sample();
        let yaml = s.to_yaml();
        let back = parse(&yaml, "rt.yaml").unwrap();
        assert_eq!(back, s, "yaml:\n{yaml}");
        let json = serde_json::to_string(&s.to_doc()).unwrap();
        assert_eq!(parse(&json, "rt.json").unwrap(), s);
        let dir = tmp_dir("roundtrip");
        let path = dir.join("s.yaml");
        s.save(&path).unwrap();
        assert_eq!(Scenario::load(&path).unwrap(), s);
        // the decision times are capped by the makespan (T = 4 < H = 6)
        assert_eq!(s.decision_times(), 0..4);
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn odd_robot_names_round_trip() {
        let grid = Grid::new(6, 1);
        let names = ["no", "7", "a b: c", "[x], {y}", "y", "\"q\"\\"];
        let instance = Instance {
            agents: names
                .iter()
                .enumerate()
                .map(|(k, n)| Agent {
                    name: n.to_string(),
                    start: Cell(k as u32),
                    goal: Cell(k as u32),
                })
                .collect(),
            grid,
        };
        let plan = Plan {
            paths: (0..6).map(|k| vec![Cell(k)]).collect(),
        };
        let schedule = Schedule::pk(2, 3, 6, 1);
        let forbidden = Forbidden::none(&instance.grid);
        let mut s = Scenario::new(
            instance,
            plan,
            schedule,
            forbidden,
            SensorModel::Chebyshev(2),
            1,
        )
        .unwrap();
        s.attackers = vec![5, 2];
        s.description = Some("multi\nline: # not a comment".into());
        let yaml = s.to_yaml();
        assert_eq!(parse(&yaml, "odd.yaml").unwrap(), s, "{yaml}");
    }

    #[test]
    fn file_references_are_relative_to_the_scenario() {
        let s = sample();
        let dir = tmp_dir("refs");
        std::fs::create_dir_all(dir.join("data")).unwrap();
        std::fs::write(dir.join("data/inst.yaml"), write_instance(&s.instance)).unwrap();
        std::fs::write(dir.join("data/plan.yaml"), write_plan(&s.instance, &s.plan)).unwrap();
        let names = s.names();
        let table = s.schedule.to_custom(&names, Some(s.schedule.label.clone()));
        std::fs::write(
            dir.join("data/h.yaml"),
            serde_yaml_ng::to_string(&table).unwrap(),
        )
        .unwrap();
        let text = "\
instance_file: data/inst.yaml
plan_file: data/plan.yaml
schedule: custom:data/h.yaml
forbidden: [{x: 1, y: 1}, {x: 0, y: 1, from: 2, until: 4}]
sensor: moore
horizon: 6
detection: localization-only
attackers: [b]
seed: 42
description: 'sample: two robots, \"quoted\" text'
";
        std::fs::write(dir.join("s.yaml"), text).unwrap();
        assert_eq!(Scenario::load(dir.join("s.yaml")).unwrap(), s);
        // an invalid plan file is reported under its own name
        let mut bad = s.plan.clone();
        bad.paths[1][1] = s.plan.paths[1][2];
        bad.paths[1][2] = s.plan.paths[1][1];
        std::fs::write(dir.join("data/plan.yaml"), write_plan(&s.instance, &bad)).unwrap();
        let (file, msgs) = invalid_messages(Scenario::load(dir.join("s.yaml")).unwrap_err());
        assert!(file.ends_with("plan.yaml"), "{file}");
        assert!(
            msgs.iter().any(|m| m.contains("jump") && m.contains("`b`")),
            "{msgs:?}"
        );
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn missing_files_are_io_errors() {
        let t = DOC_EXAMPLE.replace("schedule: (1,1)", "schedule: custom:nope/h.yaml");
        let e = parse(&t, "s.yaml").unwrap_err();
        assert!(matches!(e, Error::Io { .. }), "{e}");
        assert!(e.to_string().contains("h.yaml"));
    }

    #[test]
    fn unknown_robot_in_custom_table() {
        let t = DOC_EXAMPLE.replace(
            "schedule: (1,1)",
            "schedule: {horizons: {a: [2, 3], zed: [2, 3]}}",
        );
        let e = parse(&t, "bad.yaml").unwrap_err();
        let s = e.to_string();
        assert!(s.starts_with("bad.yaml:"), "{s}");
        let (_, msgs) = invalid_messages(e);
        assert!(
            msgs.iter()
                .any(|m| m.contains("`zed`") && m.contains("not a robot")),
            "{msgs:?}"
        );
    }

    #[test]
    fn bad_schedules() {
        // decreasing, and h < s + 2 at s = 1
        let t = DOC_EXAMPLE.replace("schedule: (1,1)", "schedule: {horizons: {a: [4, 2]}}");
        let msgs = rejected(&t, "bad.yaml");
        assert_eq!(msgs.len(), 2, "{msgs:?}");
        assert!(
            msgs.iter()
                .all(|m| m.contains("robot `a`") && m.contains("h(1) = 2")),
            "{msgs:?}"
        );
        // too short for H = 2
        let t = DOC_EXAMPLE.replace("schedule: (1,1)", "schedule: {horizons: {a: [2]}}");
        let (_, msgs) = invalid_messages(parse(&t, "bad.yaml").unwrap_err());
        assert!(msgs[0].contains("2 decision times needed"), "{msgs:?}");
        // an unparsable spec is a parse error at its line
        let t = DOC_EXAMPLE.replace("schedule: (1,1)", "schedule: (5,2)");
        let e = parse(&t, "bad.yaml").unwrap_err();
        assert!(
            matches!(&e, Error::Parse { place, .. } if place.line == Some(10)),
            "{e}"
        );
        assert!(e.to_string().contains("1 ≤ p ≤ k"), "{e}");
        // programmatic schedules are checked too, with robot names
        let s = sample();
        let mut sched = s.schedule.clone();
        sched.horizons[1][3] = 1;
        let e = Scenario::new(
            s.instance.clone(),
            s.plan.clone(),
            sched.clone(),
            s.forbidden.clone(),
            s.sensor,
            s.horizon,
        )
        .unwrap_err();
        assert!(e.to_string().contains("robot `b`: h(3) = 1"), "{e}");
        assert!(e.to_string().starts_with(BUILT_IN_CODE), "{e}");
        // ... as typed violations carrying the robot's index.
        let mut bad = s.clone();
        bad.schedule = sched;
        bad.attackers = vec![1, 1, 7];
        let v = bad.check();
        assert!(
            v.iter().any(|v| matches!(
                v,
                ScenarioViolation::Schedule { violation, name, .. }
                    if violation.robot() == 1 && name == "b"
            )),
            "{v:?}"
        );
        assert!(v.contains(&ScenarioViolation::DuplicateAttacker {
            robot: 1,
            name: "b".into()
        }));
        assert!(v.contains(&ScenarioViolation::AttackerOutOfRange {
            robot: 7,
            robots: 2
        }));
        // Plan violations name the rule and robots, without the aligned plan's label.
        let mut swapped = s.clone();
        swapped.plan.paths[1][1] = s.plan.paths[1][3];
        let v = swapped.check();
        assert!(matches!(&v[0], ScenarioViolation::Plan(_)), "{v:?}");
        let m = v[0].to_string();
        assert!(m.starts_with("plan: robot `b`: jump"), "{m}");
    }

    #[test]
    fn forbidden_zone_out_of_grid() {
        let t = DOC_EXAMPLE.replace("{x: 1, y: 0, from: 5}", "{x: 3, y: 0}");
        let msgs = rejected(&t, "fz.yaml");
        assert!(
            msgs[0].contains("(3,0)") && msgs[0].contains("outside"),
            "{msgs:?}"
        );
    }

    #[test]
    fn plan_on_a_forbidden_cell() {
        let t = DOC_EXAMPLE.replace("{x: 1, y: 0, from: 5}", "{x: 1, y: 0, from: 1, until: 1}");
        let msgs = rejected(&t, "fz.yaml");
        assert!(
            msgs[0].contains("robot `a`") && msgs[0].contains("(1,0) at t = 1"),
            "{msgs:?}"
        );
        // the goal cell forbidden after the plan's end, but within H: the parked robot is on it
        let t = DOC_EXAMPLE
            .replace("{x: 1, y: 0, from: 5}", "{x: 2, y: 0, from: 4}")
            .replace("horizon: 2", "horizon: 4");
        let (_, msgs) = invalid_messages(parse(&t, "fz.yaml").unwrap_err());
        assert!(msgs[0].contains("(2,0) at t = 4"), "{msgs:?}");
    }

    #[test]
    fn invalid_plan_reports_every_violation() {
        let t = "\
instance:
  map: {dimensions: [4, 1]}
  agents:
  - {name: a, start: [0, 0], goal: [1, 0]}
  - {name: b, start: [1, 0], goal: [0, 0]}
  - {name: d, start: [3, 0], goal: [2, 0]}
plan:
  schedule:
    a: [{x: 0, y: 0, t: 0}, {x: 1, y: 0, t: 1}]
    b: [{x: 1, y: 0, t: 0}, {x: 0, y: 0, t: 1}]
    c: [{x: 0, y: 0, t: 0}]
    d: [{x: 3, y: 0, t: 0}, {x: 2, y: 0, t: 1}, {x: 1, y: 0, t: 2}]
schedule: (1,1)
";
        let (file, msgs) = invalid_messages(parse(t, "p.yaml").unwrap_err());
        assert_eq!(file, "p.yaml");
        assert!(
            msgs.iter()
                .any(|m| m.contains("`c`") && m.contains("not a robot")),
            "{msgs:?}"
        );
        assert_eq!(msgs.len(), 3, "{msgs:?}");
        // `a` parked on (1,0) since t = 1 meets `d` there at t = 2
        let vertex = |m: &String| {
            m.contains("vertex conflict")
                && m.contains("`a` and `d`")
                && m.contains("(1,0) at t = 2")
        };
        assert!(msgs.iter().any(vertex), "{msgs:?}");
        let swap =
            |m: &String| m.contains("edge conflict") && m.contains("`a`") && m.contains("`b`");
        assert!(msgs.iter().any(swap), "{msgs:?}");
    }

    #[test]
    fn other_bad_fields() {
        let cases = [
            ("horizon: 2", "horizon: 0", "H = 0"),
            (
                "attackers: [a]",
                "attackers: [a, x]",
                "robot `x` is not a robot",
            ),
            ("attackers: [a]", "attackers: [a, a]", "listed twice"),
        ];
        for (from, to, want) in cases {
            let t = DOC_EXAMPLE.replace(from, to);
            let msgs = rejected(&t, "o.yaml");
            assert!(msgs.iter().any(|m| m.contains(want)), "{to}: {msgs:?}");
        }
        // unknown keys and bad enums are parse errors at their line
        for (from, to, line) in [
            ("seed: 7", "seed: 7\ncolour: red", 3),
            ("detection: co-observation", "detection: psychic", 15),
            ("sensor: von-neumann", "sensor: lidar", 13),
        ] {
            let t = DOC_EXAMPLE.replace(from, to);
            let e = parse(&t, "o.yaml").unwrap_err();
            assert!(
                matches!(&e, Error::Parse { place, .. } if place.line == Some(line)),
                "{to}: {e}"
            );
            assert!(e.to_string().starts_with("o.yaml:"), "{e}");
        }
        // instance given twice / plan missing
        let t = DOC_EXAMPLE.replace("seed: 7", "seed: 7\ninstance_file: x.yaml");
        assert!(parse(&t, "o.yaml")
            .unwrap_err()
            .to_string()
            .contains("exactly one of `instance`"));
        let t = DOC_EXAMPLE
            .replace("plan:", "unused:")
            .replace("unused:", "plan_x:");
        assert!(parse(&t, "o.yaml").is_err());
    }

    /// The benchmark folder (SEMANTICS §7), or `None` with a printed reason.
    fn benchmark() -> Option<PathBuf> {
        let dir = std::env::var_os("HOLA_BENCHMARK")
            .map(PathBuf::from)
            .unwrap_or_else(|| {
                PathBuf::from(concat!(
                    env!("CARGO_MANIFEST_DIR"),
                    "/../../shared/benchmark"
                ))
            });
        if dir.join("instances.txt").is_file() {
            Some(dir)
        } else {
            eprintln!("skipped: no benchmark at {}", dir.display());
            None
        }
    }

    #[test]
    fn benchmark_plans_are_valid_and_scenarios_replay() {
        let Some(dir) = benchmark() else { return };
        let list = std::fs::read_to_string(dir.join("instances.txt")).unwrap();
        let names: Vec<&str> = list
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .collect();
        assert_eq!(names.len(), 100);
        let start = std::time::Instant::now();
        for (k, name) in names.iter().enumerate() {
            let instance = load_instance(dir.join(format!("maps/{name}.yaml"))).unwrap();
            let plan_file = dir.join(format!("plans/{name}.yaml"));
            let named = load_plan(&plan_file).unwrap();
            let plan = validate(&instance, &named, &plan_file.display().to_string())
                .unwrap_or_else(|v| panic!("{}", validation_error(name, &v)));
            if k % 10 == 0 {
                // the paper's setup: first obstacle forbidden (opened to the attacker), robust
                let (ox, oy) = instance.grid.obstacles()[0];
                let text = format!(
                    "instance_file: {}\nplan_file: {}\nschedule: robust\nforbidden: [{{x: {ox}, y: {oy}}}]\nattackers: [{}]\n",
                    dir.join(format!("maps/{name}.yaml")).display(),
                    plan_file.display(),
                    instance.agents[0].name
                );
                let s = parse(&text, name).unwrap();
                assert_eq!(s.plan, plan);
                assert_eq!(s.decision_times(), 0..plan.makespan());
                assert_eq!(parse(&s.to_yaml(), "replay").unwrap(), s);
            }
        }
        eprintln!(
            "100 benchmark plans loaded and validated in {:?}",
            start.elapsed()
        );
    }
}
