//! `vilain score` as a user runs it.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn vilain(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vilain")).arg("score").args(args).current_dir(root()).output().unwrap()
}

#[test]
fn ground_truth_scores_one_and_json_has_a_row_per_problem() {
    let o = vilain(&[
        "--data",
        "data/prodg",
        "--domain",
        "cooking",
        "--generated",
        "data/prodg/cooking/problems",
        "--repeat",
        "1",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for k in ["r_syntax", "r_plan", "r_part_objects", "r_part_init", "r_part_goal", "r_all"] {
        assert_eq!(v["metrics"][k], 1.0, "{k}");
    }
    assert_eq!(v["rows"].as_array().unwrap().len(), 10);
    assert_eq!(v["rows"][0]["plan"]["verdict"], "valid");
    assert_eq!(v["compat"], "default");
}

#[test]
fn text_output_lists_what_is_wrong() {
    let o = vilain(&[
        "--data",
        "data/prodg",
        "--domain",
        "blocksworld",
        "--generated",
        "data/prodg/hanoi/problems",
        "--repeat",
        "1",
    ]);
    assert_eq!(o.status.code(), Some(0));
    let out = String::from_utf8(o.stdout).unwrap();
    assert!(out.starts_with("blocksworld (10 problems, Default rules)\nR_syntax    0.00  (0/10)\n"), "{out}");
    assert!(out.contains("problem1 (truth 1): rejected;"), "{out}");
}

#[test]
fn a_missing_dataset_or_zero_repeat_is_a_usage_error() {
    let o = vilain(&["--data", "no/such/dir", "--domain", "cooking", "--generated", "data/prodg/cooking/problems"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot read domain file `no/such/dir/cooking/domain.pddl`"));
    let o = vilain(&["--data", "data/prodg", "--domain", "cooking", "--generated", "x", "--repeat", "0"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn a_mistyped_folder_or_a_zero_time_limit_is_a_usage_error_not_zero_scores() {
    let score = |generated: &str, extra: &[&str]| {
        let mut args = vec!["--data", "data/prodg", "--domain", "cooking", "--generated", generated, "--repeat", "1"];
        args.extend(extra);
        let o = vilain(&args);
        (o.status.code(), String::from_utf8_lossy(&o.stderr).into_owned())
    };
    let (code, err) = score("data/prodg/cooking/problemz", &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("`data/prodg/cooking/problemz` is not a folder of generated problems"), "{err}");
    let (code, err) = score("data/prodg/cooking", &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("holds none of the generated problems `problem1.pddl` .. `problem10.pddl`"), "{err}");
    for bad in ["--time-limit=0", "--time-limit=-1", "--time-limit=nan"] {
        let (code, err) = score("data/prodg/cooking/problems", &[bad]);
        assert_eq!(code, Some(2), "--time-limit {bad}: {err}");
        assert!(err.contains("--time-limit"), "{err}");
    }
}
