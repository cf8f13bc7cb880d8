//! Part 0 of `hola bench`: the table of issue 16, every row with `paper-reach` and
//! `certified` in the same run, as whole processes (this binary run as a child per job and
//! engine, the two engines in turn), with the CPU ratio certified / paper-reach.
//!
//! Rows: the 100-robot plan `agents100_ex0` (`verify`, `(1,5)`, forbidden `29,1`, one
//! thread); `stealthy` over the whole benchmark (both default schedules, 2 threads); the
//! 128x128 warehouse with 1 000 robots (`generate --warehouse … --seed 7`, `verify
//! --forbidden 2,1`, one thread); `announce --mode per-robot` on `agents100_ex0`
//! (forbidden `0,0`, 2 threads). Figures come from the kernel's accounting of each finished
//! child (`wait4`): user + system CPU seconds, wall seconds, peak resident memory. They are
//! figures of this machine, never assertions.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use anyhow::{bail, Context, Result};

/// One finished child: CPU seconds (user + system), wall seconds, peak memory in MB.
#[derive(Copy, Clone, Debug)]
struct Usage {
    cpu: f64,
    wall: f64,
    peak_mb: f64,
}

/// Runs this binary with `args` (output discarded) and returns its usage.
fn run_child(args: &[String]) -> Result<Usage> {
    run_child_logged(args, None)
}

/// [`run_child`], its standard error written to `log` when given.
fn run_child_logged(args: &[String], log: Option<&Path>) -> Result<Usage> {
    let exe = std::env::current_exe().context("cannot find this program")?;
    let start = Instant::now();
    let stderr = match log {
        Some(path) => Stdio::from(
            std::fs::File::create(path)
                .with_context(|| format!("cannot create {}", path.display()))?,
        ),
        None => Stdio::null(),
    };
    let child = Command::new(&exe)
        .args(args)
        .stdout(Stdio::null())
        .stderr(stderr)
        .spawn()
        .with_context(|| format!("cannot start {}", exe.display()))?;
    let pid = child.id() as libc::pid_t;
    let mut status: libc::c_int = 0;
    // SAFETY: `rusage` is plain data that wait4 fills in; `pid` is our own child, reaped
    // here once (the `Child` handle is not waited on afterwards).
    let usage = unsafe {
        let mut ru: libc::rusage = std::mem::zeroed();
        if libc::wait4(pid, &mut status, 0, &mut ru) != pid {
            bail!("waiting for `hola {}` failed", args.join(" "));
        }
        ru
    };
    let wall = start.elapsed().as_secs_f64();
    let secs = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 / 1e6;
    Ok(Usage {
        cpu: secs(usage.ru_utime) + secs(usage.ru_stime),
        wall,
        peak_mb: usage.ru_maxrss as f64 / 1024.0,
    })
}

/// The median of `xs` (not empty).
fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

/// `hola verify --instance INSTANCE --plan PLAN EXTRA… --threads 1 --engine {E}`.
fn verify_args(instance: String, plan: String, extra: &[&str]) -> Vec<String> {
    let mut v = vec![s("verify"), s("--instance"), instance, s("--plan"), plan];
    v.extend(extra.iter().map(|x| s(x)));
    v.extend(["--threads", "1", "--engine", "{E}"].map(s));
    v
}

fn s(x: &str) -> String {
    x.to_string()
}

/// One row of the table: a label and the arguments of the job with `{E}` for the engine.
struct Job {
    label: String,
    args: Vec<String>,
    /// A file the job writes and that must not exist before a run (`stealthy` resumes).
    output: Option<PathBuf>,
}

impl Job {
    fn args_for(&self, engine: &str) -> Vec<String> {
        self.args.iter().map(|a| a.replace("{E}", engine)).collect()
    }

    fn clean(&self, engine: &str) {
        if let Some(o) = &self.output {
            let p = PathBuf::from(o.to_string_lossy().replace("{E}", engine));
            let _ = std::fs::remove_file(p);
        }
    }
}

/// The jobs of the table for benchmark folder `bench`, with scratch files under `tmp`.
fn jobs(bench: &Path, tmp: &Path) -> Result<Vec<Job>> {
    let name = "map_32by32_obst204_agents100_ex0.yaml";
    let map = bench.join("maps").join(name).display().to_string();
    let plan = bench.join("plans").join(name).display().to_string();
    let wh = tmp.join("wh");
    let gen = [
        "generate",
        "--warehouse",
        "--width",
        "128",
        "--height",
        "128",
        "--agents",
        "1000",
        "--seed",
        "7",
        "-o",
    ];
    let mut g: Vec<String> = gen.iter().map(|x| s(x)).collect();
    g.push(wh.display().to_string());
    run_child(&g).context("generating the 128x128 warehouse")?;
    let stealthy_out = tmp.join("stealthy-{E}.jsonl");
    Ok(vec![
        Job {
            label: "agents100_ex0, (1,5), forbidden 29,1, 1 thread".into(),
            args: verify_args(
                map.clone(),
                plan.clone(),
                &["--schedule", "(1,5)", "--forbidden", "29,1"],
            ),
            output: None,
        },
        Job {
            label: "stealthy, whole benchmark, 2 threads".into(),
            args: vec![
                s("stealthy"),
                bench.display().to_string(),
                s("--threads"),
                s("2"),
                s("--engine"),
                s("{E}"),
                s("-o"),
                stealthy_out.display().to_string(),
            ],
            output: Some(stealthy_out),
        },
        Job {
            label: "warehouse 128x128, 1 000 robots, 1 thread".into(),
            args: verify_args(
                tmp.join("wh.yaml").display().to_string(),
                tmp.join("wh.plan.yaml").display().to_string(),
                &["--forbidden", "2,1"],
            ),
            output: None,
        },
        Job {
            label: "announce per-robot, agents100_ex0, 0,0, 2 threads".into(),
            args: vec![
                s("announce"),
                s("--instance"),
                map,
                s("--plan"),
                plan,
                s("--forbidden"),
                s("0,0"),
                s("--mode"),
                s("per-robot"),
                s("--threads"),
                s("2"),
                s("--engine"),
                s("{E}"),
                s("-o"),
                tmp.join("announce-{E}.yaml").display().to_string(),
            ],
            output: None,
        },
    ])
}

/// Prints the table (see the module docs), each job run `runs` times per engine (the
/// engines in turn), medians.
pub fn print_table(bench: &Path, runs: usize) -> Result<()> {
    if !bench.join("maps").is_dir() {
        println!(
            "0. skipped: {} has no maps/ (pass --bench DIR)",
            bench.display()
        );
        return Ok(());
    }
    let tmp = std::env::temp_dir().join(format!("hola-bench-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
    println!(
        "0. issue 16's table: whole processes, paper-reach and certified in turn, median of {runs} run(s)"
    );
    println!(
        "  {:<50} {:>20} {:>20} {:>7}",
        "job", "paper-reach cpu/wall/MB", "certified cpu/wall/MB", "cpu ×"
    );
    let result = (|| -> Result<()> {
        for job in jobs(bench, &tmp)? {
            let mut per: Vec<Vec<Usage>> = vec![Vec::new(), Vec::new()];
            for _ in 0..runs.max(1) {
                for (k, engine) in ["paper-reach", "certified"].iter().enumerate() {
                    job.clean(engine);
                    per[k].push(run_child(&job.args_for(engine))?);
                }
            }
            let fig = |u: &[Usage]| {
                (
                    median(u.iter().map(|x| x.cpu).collect()),
                    median(u.iter().map(|x| x.wall).collect()),
                    median(u.iter().map(|x| x.peak_mb).collect()),
                )
            };
            let ratios: Vec<f64> = per[1]
                .iter()
                .zip(&per[0])
                .map(|(c, p)| c.cpu / p.cpu.max(1e-9))
                .collect();
            let (pc, pw, pm) = fig(&per[0]);
            let (cc, cw, cm) = fig(&per[1]);
            println!(
                "  {:<50} {:>20} {:>20} {:>7.2}",
                job.label,
                format!("{pc:.2}/{pw:.2}/{pm:.0}"),
                format!("{cc:.2}/{cw:.2}/{cm:.0}"),
                median(ratios)
            );
        }
        Ok(())
    })();
    let _ = std::fs::remove_dir_all(&tmp);
    result
}

/// The last row of issue 16's table: the whole set of `hola experiments` (docs/reproduction.md:
/// `--sensor both`, every research question) run once as a child into a temporary folder,
/// with its wall and CPU time and the CPU seconds of the certified engine's parts, as the
/// run itself reports them ("time of this run's jobs by part"). It has no `paper-reach`
/// column: the set runs both engines.
pub fn print_experiments_row(bench: &Path) -> Result<()> {
    if !bench.join("maps").is_dir() {
        println!(
            "0. experiments row skipped: {} has no maps/ (pass --bench DIR)",
            bench.display()
        );
        return Ok(());
    }
    let tmp = std::env::temp_dir().join(format!("hola-bench-exp-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
    let log = tmp.join("experiments.err");
    let args: Vec<String> = vec![
        "experiments".into(),
        "--bench".into(),
        bench.display().to_string(),
        "--out".into(),
        tmp.join("runs").display().to_string(),
        "--sensor".into(),
        "both".into(),
    ];
    let result = (|| -> Result<()> {
        let usage = run_child_logged(&args, Some(&log))?;
        let text = std::fs::read_to_string(&log)
            .with_context(|| format!("cannot read {}", log.display()))?;
        // lines like `  (1,k) jobs: verify certified@T      24.3`
        let certified: f64 = text
            .lines()
            .filter(|l| l.contains("certified@"))
            .filter_map(|l| l.split_whitespace().last()?.parse::<f64>().ok())
            .sum();
        println!(
            "  {:<50} {:>20} {:>20}",
            "hola experiments, whole set (both sensors)",
            "-",
            format!("{:.0}/{:.0}/{:.0}", usage.cpu, usage.wall, usage.peak_mb)
        );
        println!(
            "  (of its {:.0} s CPU, {certified:.0} s in the certified engine's parts; wall {:.1} min)",
            usage.cpu,
            usage.wall / 60.0
        );
        Ok(())
    })();
    let _ = std::fs::remove_dir_all(&tmp);
    result
}
