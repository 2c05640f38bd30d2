//! `--tile I/N` and `huntmap merge`: the merged files are the single run's, byte for
//! byte; incomplete or mixed sets of parts are refused.

use std::path::{Path, PathBuf};
use std::process::Command;

fn huntmap(args: &[String]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_huntmap"))
        .args(args)
        .output()
        .expect("run huntmap")
}

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("huntmap-slab-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(d.join("one")).unwrap();
    std::fs::create_dir_all(d.join("split")).unwrap();
    d
}

fn args(base: &[&str], dir: &Path, outs: &[&str], extra: &[String]) -> Vec<String> {
    let mut a: Vec<String> = base.iter().map(|s| s.to_string()).collect();
    for o in outs {
        let flag = if o.ends_with(".npy") {
            "--field"
        } else if o.ends_with(".png") {
            "--png"
        } else {
            "--boundary"
        };
        a.push(flag.into());
        a.push(dir.join(o).display().to_string());
    }
    a.extend_from_slice(extra);
    a
}

fn split_and_merge(name: &str, base: &[&str], outs: &[&str], n: usize) {
    let d = tmpdir(name);
    let o = huntmap(&args(base, &d.join("one"), outs, &[]));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut parts = Vec::new();
    // slabs run in any order, as a scheduler's array tasks do
    for i in (1..=n).rev() {
        let o = huntmap(&args(
            base,
            &d.join("split"),
            outs,
            &["--tile".into(), format!("{i}/{n}")],
        ));
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        parts.push(
            d.join("split")
                .join(format!("{}.part-{i}-of-{n}", outs[0]))
                .display()
                .to_string(),
        );
    }
    // nothing but the parts before the merge
    assert_eq!(std::fs::read_dir(d.join("split")).unwrap().count(), n);
    let mut m = vec!["merge".to_string()];
    m.extend(parts.iter().cloned());
    let o = huntmap(&m);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in outs.iter().map(|s| s.to_string()).chain(
        outs.iter()
            .filter(|s| s.ends_with(".npy"))
            .map(|s| s.replace(".npy", ".json")),
    ) {
        let (a, b) = (
            std::fs::read(d.join("one").join(&f)).unwrap(),
            std::fs::read(d.join("split").join(&f)).unwrap(),
        );
        assert!(a == b, "{name}: {f} differs");
    }
    // an incomplete set, a doubled part, parts of another run
    let o = huntmap(&[m[0].clone(), parts[0].clone(), parts[1].clone()]);
    assert!(
        !o.status.success()
            && String::from_utf8_lossy(&o.stderr).contains("missing or given twice")
    );
    let mut twice = m.clone();
    twice[1] = parts[2].clone();
    let o = huntmap(&twice);
    assert!(!o.status.success(), "a doubled part was accepted");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_split_two_axis_map_merges_to_the_same_bytes_across_slab_seams() {
    split_and_merge(
        "2d",
        &[
            "map",
            "--x",
            "speed:5:250:150",
            "--y",
            "eps2:0.01:100:97:log",
            "--fixed",
            "g=0.5",
            "--backend",
            "cpu",
            "--quiet",
        ],
        &["f.npy", "b.csv", "b.json", "p.png"],
        5,
    );
}

#[test]
fn a_split_three_axis_map_merges_to_the_same_bytes() {
    split_and_merge(
        "3d",
        &[
            "map",
            "--x",
            "speed:5:250:64",
            "--y",
            "eps2:0.01:100:40:log",
            "--z",
            "g:0:1:7",
            "--backend",
            "cpu",
            "--quiet",
        ],
        &["f.npy", "b.csv"],
        3,
    );
}

#[test]
fn parts_of_different_runs_and_bad_tiles_are_refused() {
    let d = tmpdir("mixed");
    let base = [
        "map",
        "--x",
        "speed:5:250:40",
        "--y",
        "eps2:0.01:100:20:log",
        "--backend",
        "cpu",
        "--quiet",
    ];
    let a = args(
        &base,
        &d.join("split"),
        &["f.npy"],
        &[
            "--tile".into(),
            "1/2".into(),
            "--fixed".into(),
            "g=0.5".into(),
        ],
    );
    let b = args(
        &base,
        &d.join("split"),
        &["f.npy"],
        &[
            "--tile".into(),
            "2/2".into(),
            "--fixed".into(),
            "g=0.4".into(),
        ],
    );
    assert!(huntmap(&a).status.success() && huntmap(&b).status.success());
    let p = |i: usize| {
        d.join("split")
            .join(format!("f.npy.part-{i}-of-2"))
            .display()
            .to_string()
    };
    let o = huntmap(&["merge".into(), p(1), p(2)]);
    assert!(
        !o.status.success()
            && String::from_utf8_lossy(&o.stderr).contains("belongs to another split run")
    );
    for bad in ["0/4", "5/4", "x/4", "3"] {
        let o = huntmap(&args(
            &base,
            &d.join("one"),
            &["f.npy"],
            &["--tile".into(), bad.into()],
        ));
        assert!(
            !o.status.success() && String::from_utf8_lossy(&o.stderr).contains("expected I/N"),
            "{bad}"
        );
    }
    let o = huntmap(&args(
        &base,
        &d.join("one"),
        &["f.npy"],
        &["--tile".into(), "1/21".into()],
    ));
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("only 20 rows"));
    std::fs::remove_dir_all(&d).ok();
}
