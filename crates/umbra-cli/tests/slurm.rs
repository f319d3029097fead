//! `scripts/slurm/` on a real Slurm cluster (a local one, [`local_slurm`]): a 4-task job array
//! of `ptfilter -shard` and the `ptmerge` job that depends on it give the single run's file byte
//! for byte; a task killed mid-run leaves no shard, its merge never runs, and submitting that
//! one task again (with a new merge) completes the job.
//!
//! Needs Debian's `slurm-wlm` and `munge`, and root. Without them the test says so and passes,
//! except when the environment variable `CI` is set: then it fails.

mod local_slurm;

use local_slurm::{wait_for, Cluster};
use std::path::Path;
use std::process::Command;
use std::time::Instant;

const UMBRA: &str = env!("CARGO_BIN_EXE_umbra");

/// The job ids `submit.sh` prints: `array A merge M`.
fn submit(c: &Cluster, dir: &Path, tasks: Option<&str>, args: &[&str]) -> (String, String) {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scripts/slurm/submit.sh");
    let mut cmd = c.command("bash", dir);
    cmd.arg(script)
        .args(["4", "part", "merged.ptc"])
        .args(args)
        .env("UMBRA", UMBRA);
    if let Some(t) = tasks {
        cmd.env("TASKS", t);
    }
    let o = cmd.output().expect("run submit.sh");
    let text = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(
        o.status.success(),
        "submit.sh: {text}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let w: Vec<&str> = text.split_whitespace().collect();
    assert!(
        w.len() == 4 && w[0] == "array" && w[2] == "merge",
        "submit.sh printed `{text}`"
    );
    (w[1].to_string(), w[3].to_string())
}

fn slurm_cluster() -> Option<Cluster> {
    match Cluster::start() {
        Ok(c) => Some(c),
        Err(e) if std::env::var_os("CI").is_some() => panic!("Slurm did not start (CI is set): {e}"),
        Err(e) => {
            eprintln!("skipped: Slurm did not start (apt-get install slurm-wlm munge; needs root): {e}");
            None
        }
    }
}

#[test]
fn a_job_array_of_shards_and_its_merge_give_the_single_run() {
    let Some(c) = slurm_cluster() else { return };
    let dir = c.dir.path().join("work");
    std::fs::create_dir(&dir).unwrap();
    let bunny = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/meshes/bunny_lowres.obj");
    let o = Command::new(UMBRA)
        .arg("ptconvert")
        .arg(bunny)
        .args(["-groundplane", "-spacing", "0.14", "bunny.ptc"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let args = [
        "-filter",
        "occlusion",
        "-clamp",
        "1",
        "-envdirs",
        "1",
        "bunny.ptc",
    ];

    let t = Instant::now();
    let o = Command::new(UMBRA)
        .args(["ptfilter", "-progress", "0"])
        .args(args)
        .arg("single.ptc")
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let single_s = t.elapsed().as_secs_f64();
    let single = std::fs::read(dir.join("single.ptc")).unwrap();

    let t = Instant::now();
    let (array, merge) = submit(&c, &dir, None, &args);
    assert!(c.wait_idle(90.0), "the jobs did not finish");
    let farm_s = t.elapsed().as_secs_f64();
    for k in 0..4 {
        assert_eq!(c.state(&format!("{array}_{k}")), "COMPLETED", "task {k}");
    }
    assert_eq!(
        c.state(&merge),
        "COMPLETED",
        "{}",
        std::fs::read_to_string(dir.join(format!("slurm-{merge}.out"))).unwrap_or_default()
    );
    assert!(
        std::fs::read(dir.join("merged.ptc")).unwrap() == single,
        "merged differs from the single run"
    );
    eprintln!("single run {single_s:.2} s; 4-task array and merge {farm_s:.2} s (from submission)");

    // Task 2 killed mid-run: no shard, the merge never runs; run again, it completes.
    for f in [
        "merged.ptc",
        "part.0.ptc",
        "part.1.ptc",
        "part.2.ptc",
        "part.3.ptc",
    ] {
        std::fs::remove_file(dir.join(f)).unwrap();
    }
    let (array, merge) = submit(&c, &dir, None, &args);
    let task = format!("{array}_2");
    assert!(
        wait_for(60.0, || c.state(&task) == "RUNNING"),
        "task 2 did not start"
    );
    std::thread::sleep(std::time::Duration::from_millis(300));
    assert!(
        !dir.join("part.2.ptc").exists(),
        "task 2 ended before it could be killed"
    );
    // --full: the signal goes to the batch step, which is ptfilter itself (the script execs it).
    let o = c.run("scancel", &["--full", "--signal=KILL", &task]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(c.wait_idle(90.0), "the other tasks did not finish");
    let state = c.state(&task);
    assert!(
        ["CANCELLED", "FAILED"].contains(&state.as_str()),
        "task 2 is {state}: it ended before it was killed"
    );
    assert!(!dir.join("part.2.ptc").exists(), "a killed task left a shard");
    assert_eq!(c.reason(&merge), "DependencyNeverSatisfied");
    assert!(!dir.join("merged.ptc").exists());
    c.run("scancel", &[&merge]);
    let (array, merge) = submit(&c, &dir, Some("2"), &args);
    assert!(c.wait_idle(90.0), "the rerun did not finish");
    assert_eq!(c.state(&format!("{array}_2")), "COMPLETED");
    assert_eq!(c.state(&merge), "COMPLETED");
    assert!(
        std::fs::read(dir.join("merged.ptc")).unwrap() == single,
        "merged differs after the rerun"
    );
}
