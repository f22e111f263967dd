use super::*;

fn results(dir: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/results").join(dir)
}

/// A study small enough for a test: two seeds, one update, a few short courses.
fn tiny(threads: usize) -> PlanarStudyConfig {
    PlanarStudyConfig::from_toml(&format!(
        "[run]\nlabel = \"tiny\"\nthreads = {threads}\n[planar]\ndistance = 3.0\ntest_steps = 5\ntrain_steps = 5\n\
         updates = 1\nseeds = [3, 4]\ntest_courses = 3\n"
    ))
    .unwrap()
}

fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("microbot-planar-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = vec![];
    for sub in [dir.to_path_buf(), dir.join("learners")] {
        for e in std::fs::read_dir(&sub).unwrap().flatten() {
            if e.file_type().unwrap().is_file() && !e.file_name().to_string_lossy().starts_with('.') {
                out.push((e.path().strip_prefix(dir).unwrap().display().to_string(), std::fs::read(e.path()).unwrap()));
            }
        }
    }
    out.sort();
    out
}

/// The table the study writes from the first registration's committed reports is the one
/// `summary.sh` printed from them (docs/results/planar-seeds/summary.md), digit for digit: the
/// Rust tabulation and the shell one agree, verdicts included.
#[test]
fn the_first_registrations_table_is_the_one_its_script_printed() {
    let dir = results("planar-seeds");
    let rows: Vec<SeedRow> = (1..=10)
        .map(|s| {
            let train = std::fs::read_to_string(dir.join(format!("train-s{s}.txt"))).unwrap();
            let test = std::fs::read_to_string(dir.join(format!("test-s{s}.txt"))).unwrap();
            SeedRow::from_reports(s, &train, summary::parse_summary_line(&test).unwrap())
        })
        .collect();
    let ours = summary_markdown("planar-seeds", &rows);
    let committed = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    assert_eq!(ours.split_once("\n\n").unwrap().1, committed);
    let v = verdicts(&rows);
    assert_eq!((v.p1, v.p2, v.at_target), ("fails", Some("holds"), 2));
}

/// A run writes each seed's three files and the summary; the same configuration on one thread
/// or two writes the same bytes; run again into its folder it reads every seed back and writes
/// nothing new; a folder of another configuration is refused.
#[test]
fn a_study_is_the_same_bytes_on_any_threads_and_resumes() {
    let (one, two) = (scratch("one"), scratch("two"));
    let a = run(&tiny(1).check().unwrap(), &one).unwrap();
    let b = run(&tiny(2).check().unwrap(), &two).unwrap();
    assert_eq!(a.iter().map(|o| o.seed).collect::<Vec<_>>(), [3, 4]);
    assert_eq!(
        a.iter().map(|o| (&o.train, &o.test)).collect::<Vec<_>>(),
        b.iter().map(|o| (&o.train, &o.test)).collect::<Vec<_>>()
    );
    let (fa, fb) = (files(&one), files(&two));
    let names: Vec<&str> = fa.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "config.toml",
            "learners/s3.json",
            "learners/s4.json",
            "summary.md",
            "test-s3.txt",
            "test-s4.txt",
            "timing.json",
            "train-s3.txt",
            "train-s4.txt"
        ]
    );
    // Only the configuration's thread count and the timing differ.
    for ((name, x), (_, y)) in fa.iter().zip(&fb) {
        if name != "config.toml" && name != "timing.json" {
            assert!(x == y, "{name} differs between one thread and two");
        }
    }
    assert_ne!(a[0].train, a[1].train, "two seeds, two trainings");
    assert!(
        a[0].train.starts_with("# tiny seed 3\n")
            && a[0].test.starts_with("# tiny seed 3: 3 test courses of seed 7171\n")
    );
    assert_eq!(run(&tiny(1).check().unwrap(), &one).unwrap(), a);
    let untimed = |f: Vec<(String, Vec<u8>)>| f.into_iter().filter(|(n, _)| n != "timing.json").collect::<Vec<_>>();
    assert_eq!(untimed(files(&one)), untimed(fa));
    let timing: PlanarTiming = serde_json::from_slice(&std::fs::read(one.join("timing.json")).unwrap()).unwrap();
    assert_eq!((timing.resumed, timing.seeds), (vec![3, 4], vec![]), "the second run read both seeds back");
    let err = run(&tiny(2).check().unwrap(), &one).unwrap_err().to_string();
    assert!(err.contains("another configuration"), "{err}");
    for d in [one, two] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

/// Every bad value is refused once, naming its key.
#[test]
fn check_refuses_bad_values_by_name() {
    for (text, key) in [
        ("[planar]\nseeds = []\n", "planar.seeds"),
        ("[planar]\nseeds = [1, 1]\n", "planar.seeds"),
        ("[planar]\nupdates = 0\n", "planar.updates"),
        ("[planar]\ntrain_steps = 0\n", "planar.train_steps"),
        ("[planar]\nminibatch = 0\n", "planar.minibatch"),
        ("[planar]\ntest_courses = 0\n", "planar.test_courses"),
        ("[planar]\njoint_max = 4.0\n", "planar.joint_max"),
        ("[run]\nthreads = 0\n[planar]\n", "run.threads"),
        ("[planar]\nsuccess_radius = 20.0\n", "success_radius"),
        ("[planar]\ngamma = 1.5\n", "gamma"),
    ] {
        let err = PlanarStudyConfig::from_toml(text).unwrap().check().unwrap_err().to_string();
        assert!(err.contains(key), "{text:?} → {err}");
    }
    let err = PlanarStudyConfig::from_toml("[planar]\nseedz = [1]\n").unwrap_err().to_string();
    assert!(err.contains("seedz"), "{err}");
}

/// A configuration writes every key and reads back equal.
#[test]
fn a_configuration_round_trips_through_its_text() {
    let cfg = tiny(2);
    assert_eq!(PlanarStudyConfig::from_toml(&cfg.to_toml()).unwrap(), cfg);
    assert!(is_planar(&cfg.to_toml()));
}

/// A summary line reads back as what it prints, `-` as none.
#[test]
fn a_summary_line_reads_back() {
    let s = summary::parse_summary_line("x\nsummary reached=94 of=100 success=0.940 speed=0.24210 time_ratio=1.166\n")
        .unwrap();
    assert_eq!(s, TestSummary { reached: 94, of: 100, speed: Some(0.2421), time_ratio: Some(1.166) });
    let none = summary::parse_summary_line("summary reached=0 of=4 success=0.000 speed=- time_ratio=-").unwrap();
    assert_eq!((none.speed, none.time_ratio), (None, None));
    assert!(summary::parse_summary_line("no summary here").is_none());
}
