//! Exit statuses are written once, in `vilain_cli::ExitStatus`: the README's table and the
//! `--help` table must be the code's.

use std::path::Path;
use std::process::Command;
use vilain_cli::ExitStatus;

#[test]
fn the_readme_table_is_the_codes() {
    let readme = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../README.md")).unwrap();
    let start = readme.find("| status | meaning |").expect("README has the exit-status table");
    let table: String = readme[start..].lines().take_while(|l| l.starts_with('|')).map(|l| format!("{l}\n")).collect();
    assert_eq!(
        table,
        ExitStatus::markdown_table(),
        "README.md's exit-status table differs from vilain_cli::ExitStatus"
    );
}

#[test]
fn every_help_shows_the_table() {
    for args in
        [&["--help"][..], &["check", "--help"], &["plan", "--help"], &["validate", "--help"], &["interpret", "--help"]]
    {
        let out = Command::new(env!("CARGO_BIN_EXE_vilain")).args(args).output().unwrap();
        assert_eq!(out.status.code(), Some(0));
        let help = String::from_utf8_lossy(&out.stdout);
        for status in ExitStatus::ALL {
            let row = format!("  {:<3} {}", status.code(), status.meaning());
            assert!(help.contains(&row), "vilain {args:?}: no row `{row}` in\n{help}");
        }
    }
}

#[test]
fn codes_are_distinct_and_stable() {
    let codes: Vec<u8> = ExitStatus::ALL.iter().map(|s| s.code()).collect();
    assert_eq!(codes, [0, 1, 2, 3, 4, 11, 12]);
    assert_eq!(vilain_cli::exit::USAGE, 2);
}
