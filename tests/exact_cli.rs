//! `hola exact` and `hola check-certificate` end to end (issue 4, acceptance 1).

use std::process::Command;

fn hola() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hola"))
}

#[test]
fn exact_on_the_default_5x5_writes_certificates_that_check_and_tampering_is_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let have_rate = instances::certificate::find_rate().is_some();
    let mut args = vec!["exact", "--format", "jsonl", "--certificate", d];
    if have_rate {
        args.push("--proof");
    } else {
        eprintln!("skipped the proof part: `rate` is not installed");
    }
    let out = hola().args(&args).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        matches!(out.status.code(), Some(0 | 1)),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let recs: Vec<serde_json::Value> = stdout
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert!(!recs.is_empty());
    let mut secure = None;
    for r in &recs {
        assert!(r["rounds"].as_u64().unwrap() >= 1);
        let v = r["verdict"].as_str().unwrap();
        assert!(["secure", "attack", "unknown"].contains(&v));
        let Some(cert) = r["certificate"].as_str() else {
            continue;
        };
        let chk = hola().args(["check-certificate", cert]).output().unwrap();
        assert_eq!(
            chk.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&chk.stdout)
        );
        if v == "secure" && secure.is_none() {
            secure = Some(cert.to_string());
        }
    }
    // Tamper with a secure certificate: move robot 0 of the first continuation far away.
    let cert = secure.expect("the default scenario has a secure (a, s)");
    let mut c: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&cert).unwrap()).unwrap();
    let conts = c["verdict"]["continuations"].as_array_mut().unwrap();
    if conts.is_empty() {
        conts.push(serde_json::json!([[[9, 9]]]));
    } else {
        let last = conts[0][0].as_array().unwrap().len() - 1;
        conts[0][0][last] = serde_json::json!([0, 0]);
        conts[0][0][last - 1] = serde_json::json!([4, 4]);
    }
    let bad = dir.path().join("tampered.json");
    std::fs::write(&bad, serde_json::to_string(&c).unwrap()).unwrap();
    let chk = hola()
        .args(["check-certificate", bad.to_str().unwrap()])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&chk.stdout);
    assert_eq!(chk.status.code(), Some(1), "{text}");
    assert!(text.contains("rejected"), "{text}");
}
