//! `train sweep --slurm` on a real one-node Slurm brought up on localhost by this test (Debian's
//! slurm-wlm with munge, configured in a temporary folder and torn down after, also on failure):
//! a two-entry sweep of tiny runs is submitted with `sbatch --wait`, and both run directories,
//! their exports and the aggregate are checked.
//!
//! Needs root and `slurmctld`/`slurmd`/`munged` on PATH (`cargo xtask test` installs them);
//! without them it prints SKIPPED, unless `REACHLAB_REQUIRE_SLURM=1`.

#![allow(clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

fn have(tool: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {tool}")])
        .output()
        .is_ok_and(|o| o.status.success())
}

fn sh(cmd: &str) -> (bool, String) {
    let out = Command::new("sh").args(["-c", cmd]).output().expect("sh");
    (
        out.status.success(),
        format!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        ),
    )
}

/// Stops what the test started, in reverse order, when dropped.
struct Cluster {
    dir: PathBuf,
    conf: PathBuf,
    started_munged: bool,
}

impl Drop for Cluster {
    fn drop(&mut self) {
        for pid_file in ["slurmd.pid", "slurmctld.pid"] {
            let _ = sh(&format!(
                "kill $(cat {}) 2>/dev/null",
                self.dir.join(pid_file).display()
            ));
        }
        if self.started_munged {
            let _ = sh("kill $(cat /run/munge/munged.pid) 2>/dev/null");
        }
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

fn wait_for(what: &str, timeout: Duration, mut ok: impl FnMut() -> bool) {
    let start = Instant::now();
    while !ok() {
        assert!(start.elapsed() < timeout, "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(300));
    }
}

fn bring_up(dir: &Path) -> Cluster {
    std::fs::create_dir_all(dir.join("spool")).expect("spool");
    std::fs::create_dir_all(dir.join("state")).expect("state");
    // munge: a key, its run folder, the daemon (unless one answers already).
    let munge_ok = || sh("munge -n | unmunge").0;
    let mut started_munged = false;
    if !munge_ok() {
        let (ok, out) = sh(
            "set -e; mkdir -p /etc/munge /run/munge /var/lib/munge /var/log/munge; \
             [ -f /etc/munge/munge.key ] || mungekey --create; \
             chown -R munge:munge /etc/munge /run/munge /var/lib/munge /var/log/munge; \
             chmod 400 /etc/munge/munge.key; chmod 755 /run/munge; \
             su -s /bin/sh munge -c munged",
        );
        assert!(ok, "starting munged: {out}");
        started_munged = true;
        wait_for("munge", Duration::from_secs(20), munge_ok);
    }
    let (_, host) = sh("hostname -s");
    let host = host.trim().to_owned();
    let (_, cpus) = sh("nproc");
    let d = dir.display();
    let conf = dir.join("slurm.conf");
    std::fs::write(
        &conf,
        format!(
            "ClusterName=reachlab-test\nSlurmctldHost={host}\nSlurmUser=root\nSlurmdUser=root\n\
             AuthType=auth/munge\nStateSaveLocation={d}/state\nSlurmdSpoolDir={d}/spool\n\
             SlurmctldPidFile={d}/slurmctld.pid\nSlurmdPidFile={d}/slurmd.pid\n\
             SlurmctldLogFile={d}/slurmctld.log\nSlurmdLogFile={d}/slurmd.log\n\
             ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\nMpiDefault=none\n\
             SelectType=select/cons_tres\nSelectTypeParameters=CR_Core\n\
             JobAcctGatherType=jobacct_gather/none\nReturnToService=2\n\
             NodeName={host} CPUs={} State=UNKNOWN\n\
             PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP\n",
            cpus.trim()
        ),
    )
    .expect("slurm.conf");
    let cluster = Cluster {
        dir: dir.to_path_buf(),
        conf: conf.clone(),
        started_munged,
    };
    let (ok, out) = sh(&format!("slurmctld -f {}", conf.display()));
    assert!(ok, "slurmctld: {out}");
    let (ok, out) = sh(&format!("slurmd -f {}", conf.display()));
    assert!(ok, "slurmd: {out}");
    wait_for("an idle node", Duration::from_secs(60), || {
        let (ok, out) = sh(&format!("SLURM_CONF={} sinfo -h -o %t", conf.display()));
        ok && out.trim() == "idle"
    });
    cluster
}

#[test]
fn a_two_entry_sweep_runs_as_a_slurm_job_array() {
    let required = std::env::var("REACHLAB_REQUIRE_SLURM").as_deref() == Ok("1");
    let root = sh("id -u").1.trim() == "0";
    if !(have("slurmctld") && have("slurmd") && have("sbatch") && have("munged") && root) {
        assert!(
            !required,
            "REACHLAB_REQUIRE_SLURM=1 but slurm-wlm/munge are missing or not root"
        );
        println!("SKIPPED: slurm-wlm and munge are not installed (or not root)");
        return;
    }
    let base = std::env::temp_dir().join(format!("reachlab-slurm-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let cluster = bring_up(&base.join("cluster"));
    let manifest = base.join("zoo.toml");
    std::fs::write(
        &manifest,
        "[defaults]\nsteps = 300\n\
         [[run]]\nrobot = \"ur3\"\nenv = \"e1\"\nalgo = \"td3\"\n\
         [[run]]\nrobot = \"epson_ls3_b401s\"\nenv = \"e2\"\nalgo = \"ddpg\"\n",
    )
    .expect("manifest");
    let runs = base.join("runs");
    let pretrained = base.join("pretrained");
    let train = |args: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_train"))
            .arg("sweep")
            .arg(&manifest)
            .args(args)
            .arg("--runs-dir")
            .arg(&runs)
            .arg("--pretrained-dir")
            .arg(&pretrained)
            .output()
            .expect("train");
        let text = format!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(out.status.success(), "train sweep {args:?}: {text}");
        text
    };
    train(&["--slurm", "--max-parallel", "2"]);
    let script = std::fs::read_to_string(runs.join("sweep.sbatch")).expect("script");
    assert!(script.contains("#SBATCH --array=0-1%2"), "{script}");
    let (ok, out) = sh(&format!(
        "cd {} && SLURM_CONF={} sbatch --wait {}",
        base.display(),
        cluster.conf.display(),
        runs.join("sweep.sbatch").display()
    ));
    let logs = sh(&format!("cat {}/slurm-*.out", runs.display())).1;
    assert!(ok, "sbatch --wait: {out}\n{logs}");
    for (run, folder) in [
        ("ur3__e1__td3__0", "ur3/e1/td3"),
        ("epson_ls3_b401s__e2__ddpg__0", "epson_ls3_b401s/e2/ddpg"),
    ] {
        let dir = runs.join(run);
        for f in [
            "run.toml",
            "progress.csv",
            "summary.json",
            "model/policy.json",
        ] {
            assert!(dir.join(f).is_file(), "{run}: {f} missing\n{logs}");
        }
        let policy = pretrained.join(folder).join("policy.json");
        let meta: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&policy).expect("policy")).expect("json");
        assert_eq!(meta["recipe"]["timesteps"], 300, "{folder}");
        assert!(meta["evaluation"]["random_targets"]["interval95"].is_object());
    }
    // The aggregate (each task refreshes it; `--status` writes it after the last): both done; a
    // second pass is a no-op.
    let status = train(&["--status"]);
    assert!(status.contains("done"), "{status}");
    let agg: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(runs.join("sweep.json")).expect("aggregate"))
            .expect("json");
    assert_eq!(agg["done"], 2, "{agg}");
    assert_eq!(agg["total"], 2);
    let again = train(&["--index", "1"]);
    assert!(again.contains("is done"), "{again}");
    drop(cluster);
    let _ = std::fs::remove_dir_all(&base);
}
