//! Tests of the sweep: manifests, names, status, continuations, Slurm scripts.

use super::*;

const TWO: &str = r#"
    [defaults]
    steps = 300
    [[run]]
    robot = "ur3"
    env = "e1"
    algo = "td3"
    [[run]]
    robot = "epson_ls3_b401s"
    env = "e2"
    algo = "ddpg"
    her = true
    seed = 1
    role = "spread"
    [[run]]
    robot = "ur3"
    env = "e1"
    algo = "td3"
    variant = "lr3e-4"
    overrides = { learning_rate = 3e-4 }
"#;

#[test]
fn a_manifest_resolves_names_defaults_and_roles() {
    let m = Manifest::parse(TWO).unwrap();
    assert_eq!(m.entries.len(), 3);
    assert_eq!(m.entries[0].run_name(), "ur3__e1__td3__0");
    assert_eq!(m.entries[0].steps, 300);
    assert_eq!(m.entries[1].run_name(), "epson_ls3_b401s__e2__ddpg_her__1");
    assert_eq!(m.entries[1].role, Role::Spread);
    assert_eq!(m.entries[2].folder, "td3-lr3e-4");
    assert_eq!(
        m.entries[2].settings.algo_config().unwrap().learning_rate,
        3e-4
    );
    assert_eq!(
        m.entries[0].settings.algo_config().unwrap().total_timesteps,
        300
    );
}

#[test]
fn a_measured_entry_is_done_once_its_run_is_trained_and_ships_nothing() {
    let m =
        Manifest::parse("[[run]]\nrobot='ur3'\nenv='e3'\nalgo='ddpg'\nsteps=300\nrole='measure'\n")
            .unwrap();
    let entry = &m.entries[0];
    assert_eq!(entry.role, Role::Measure);
    let root = std::env::temp_dir().join(format!("reachlab-measure-{}", std::process::id()));
    let dirs = SweepDirs {
        runs: root.join("runs"),
        pretrained: root.join("pretrained"),
    };
    assert_eq!(status(entry, &dirs), Status::New);
    let run = dirs.runs.join(entry.run_name());
    fs::create_dir_all(run.join("model")).unwrap();
    fs::write(run.join("summary.json"), r#"{"timesteps": 300}"#).unwrap();
    fs::write(run.join("model/policy.json"), "{}").unwrap();
    assert_eq!(status(entry, &dirs), Status::Done);
    assert!(!entry.policy_dir(&dirs.pretrained).exists());
    fs::remove_dir_all(&root).unwrap();
}

#[test]
fn a_continuation_names_an_earlier_run_with_fewer_steps() {
    let base = "[[run]]\nrobot='ur3'\nenv='e2'\nalgo='ddpg'\n";
    let ok = format!(
        "{base}[[run]]\nrobot='ur3'\nenv='e2'\nalgo='ddpg'\nvariant='200k'\nsteps=200000\nfrom='ddpg'\n"
    );
    let m = Manifest::parse(&ok).unwrap();
    assert_eq!(m.entries[1].from.as_deref(), Some("ur3__e2__ddpg__0"));
    assert_eq!(m.entries[1].run_name(), "ur3__e2__ddpg-200k__0");
    let fewer = format!(
        "{base}[[run]]\nrobot='ur3'\nenv='e2'\nalgo='ddpg'\nvariant='50k'\nsteps=50000\nfrom='ddpg'\n"
    );
    assert!(Manifest::parse(&fewer).is_err());
    let other = format!(
        "{base}[[run]]\nrobot='ur3'\nenv='e2'\nalgo='ddpg'\nvariant='x'\nsteps=200000\nfrom='ddpg'\noverrides={{learning_rate=1e-4}}\n"
    );
    assert!(Manifest::parse(&other).is_err());
    let missing = "[[run]]\nrobot='ur3'\nenv='e2'\nalgo='ddpg'\nsteps=200000\nfrom='td3'\n";
    assert!(Manifest::parse(missing).is_err());
}

#[test]
fn bad_manifests_name_the_entry() {
    let dup =
        "[[run]]\nrobot='ur3'\nenv='e1'\nalgo='td3'\n[[run]]\nrobot='ur3'\nenv='e1'\nalgo='td3'\n";
    assert!(format!("{:#}", Manifest::parse(dup).unwrap_err()).contains("same run"));
    let bad = "[[run]]\nrobot='kuka'\nenv='e1'\nalgo='td3'\n";
    assert!(format!("{:#}", Manifest::parse(bad).unwrap_err()).contains("run 0"));
    let key = "[[run]]\nrobot='ur3'\nenv='e1'\nalgo='td3'\ncolour=1\n";
    assert!(Manifest::parse(key).is_err());
    let var = "[[run]]\nrobot='ur3'\nenv='e1'\nalgo='td3'\nvariant='a b'\n";
    assert!(Manifest::parse(var).is_err());
}

#[test]
fn the_shipped_zoo_manifest_parses() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../pretrained/zoo.toml");
    let m = Manifest::read(&path).unwrap();
    assert!(m.entries.len() >= 22, "{}", m.entries.len());
    let ship = m.entries.iter().filter(|e| e.role == Role::Ship).count();
    assert!(ship >= 22);
}

#[test]
fn wall_time_adds_up_resumed_invocations() {
    let log = "time/total_timesteps,time/time_elapsed\n10,1.0\n20,2.5\n30,0.5\n40,1.5\n";
    assert!((total_wall_time(log) - 4.0).abs() < 1e-12);
    assert_eq!(total_wall_time(""), 0.0);
}

#[test]
fn the_slurm_script_is_an_array_over_the_entries() {
    let m = Manifest::parse(TWO).unwrap();
    let dirs = SweepDirs {
        runs: PathBuf::from("/tmp/runs"),
        pretrained: PathBuf::from("/tmp/p q"),
    };
    let s = slurm_script(Path::new("/bin/train"), Path::new("/m.toml"), &m, &dirs, 2);
    assert!(s.contains("#SBATCH --array=0-2%2"), "{s}");
    assert!(
        s.contains("#SBATCH --output=/tmp/runs/slurm-%A_%a.out"),
        "{s}"
    );
    assert!(s.contains("--index \"$SLURM_ARRAY_TASK_ID\""));
    assert!(s.contains("--pretrained-dir '/tmp/p q'"), "{s}");
}

fn lock_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("reachlab-lock-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn held(dir: &Path) -> Option<String> {
    match Lock::try_take(dir).unwrap() {
        Ok(_) => None,
        Err(Held(why)) => Some(why),
    }
}

#[test]
fn a_lock_holds_its_run_and_is_released_on_drop() {
    let dir = lock_dir("hold");
    let lock = Lock::take(&dir).unwrap();
    let text = fs::read_to_string(dir.join(".sweep-lock")).unwrap();
    assert_eq!(Holder::parse(&text), Some(Holder::me()), "{text}");
    let why = held(&dir).expect("a second process is refused");
    assert!(why.contains("being trained by process"), "{why}");
    assert!(Lock::take(&dir).is_err());
    drop(lock);
    assert!(!dir.join(".sweep-lock").exists());
    assert!(held(&dir).is_none(), "free again");
    // No temporary file is left behind.
    let left: Vec<_> = fs::read_dir(&dir).unwrap().flatten().collect();
    assert!(left.is_empty(), "{left:?}");
    let _ = fs::remove_dir_all(&dir);
}

#[cfg(target_os = "linux")]
#[test]
fn a_dead_holder_or_a_reused_pid_loses_the_lock_and_another_host_keeps_it() {
    let dir = lock_dir("stale");
    let lock = dir.join(".sweep-lock");
    let me = Holder::me();
    assert!(me.start.is_some(), "Linux gives a start time");
    // A pid that no process has (above Linux's largest pid_max).
    let dead = Holder {
        pid: 4_194_305,
        ..me.clone()
    };
    // This process's pid with another start time: the pid was given to another process.
    let reused = Holder {
        start: me.start.map(|s| s + 1),
        ..me.clone()
    };
    for (name, text) in [
        ("dead", dead.text()),
        ("reused", reused.text()),
        ("old format, dead", "4194305\n".to_owned()),
        ("empty", String::new()),
    ] {
        fs::write(&lock, text).unwrap();
        assert!(held(&dir).is_none(), "{name}: should be taken over");
        assert!(!lock.exists(), "{name}: released after the test's take");
    }
    // The first format, a live pid: held.
    fs::write(&lock, format!("{}\n", me.pid)).unwrap();
    assert!(held(&dir).is_some());
    // Another node of a cluster: its pid cannot be looked up here, so the lock holds, and the
    // message says how to clear it.
    let elsewhere = Holder {
        host: "node-7".into(),
        ..dead
    };
    fs::write(&lock, elsewhere.text()).unwrap();
    let why = held(&dir).expect("held");
    assert!(why.contains("on node-7") && why.contains("remove"), "{why}");
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn waiting_for_a_lock_takes_it_once_the_holder_lets_go() {
    let dir = lock_dir("wait");
    let first = Lock::take(&dir).unwrap();
    let release = std::thread::spawn(move || {
        std::thread::sleep(std::time::Duration::from_millis(300));
        drop(first);
    });
    let t = Instant::now();
    let second = Lock::wait(&dir, std::time::Duration::from_millis(20), true).unwrap();
    assert!(t.elapsed() >= std::time::Duration::from_millis(250));
    release.join().unwrap();
    assert!(held(&dir).is_some(), "now the waiter holds it");
    drop(second);
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn the_readme_section_is_replaced_not_repeated() {
    let m = Manifest::parse(TWO).unwrap();
    let variant = &m.entries[2];
    let section = readme_section(variant);
    assert!(
        section.starts_with(README_SECTION)
            && section.contains("--index 2")
            && section.contains("beyond the paper** (`lr3e-4`)")
            && section.contains("[`../td3/`](../td3/)"),
        "{section}"
    );
    assert!(!readme_section(&m.entries[0]).contains("beyond the paper"));
    let once = with_section("# ur3 E1 TD3\n\nfigures\n", &section);
    assert_eq!(with_section(&once, &section), once);
    assert_eq!(once.matches(README_SECTION).count(), 1);
    assert_eq!(thousands(200_000), "200,000");
    assert_eq!(thousands(999), "999");
    assert_eq!(thousands(1_000), "1,000");
}

/// Every shipped folder of the zoo carries its entry's provenance as the sweep writes it: a
/// recipe of our own says so in its README, beside the command that trains it again.
#[test]
fn every_shipped_folder_carries_its_manifest_entry() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let manifest = Manifest::read(&root.join("pretrained/zoo.toml")).unwrap();
    let dirs = SweepDirs {
        runs: root.join("runs/zoo"),
        pretrained: root.join("pretrained"),
    };
    let mut checked = 0;
    for e in manifest.entries.iter().filter(|e| e.role == Role::Ship) {
        if status(e, &dirs) != Status::Done {
            continue;
        }
        let dir = e.policy_dir(&dirs.pretrained);
        let readme = fs::read_to_string(dir.join("README.md")).unwrap();
        assert!(
            readme.ends_with(&readme_section(e)),
            "{}: README.md lacks its zoo section (train sweep pretrained/zoo.toml --provenance)",
            dir.display()
        );
        let meta: serde_json::Value =
            serde_json::from_str(&fs::read_to_string(dir.join("policy.json")).unwrap()).unwrap();
        assert_eq!(
            meta["recipe"]["sweep"]["index"],
            e.index,
            "{}",
            dir.display()
        );
        assert_eq!(
            meta["recipe"]["sweep"]["note"],
            serde_json::json!(e.note),
            "{}",
            dir.display()
        );
        checked += 1;
    }
    assert!(checked >= 40, "{checked} shipped folders");
}
