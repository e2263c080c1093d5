//! One tiny file per diagnostic code (`tests/fixtures/<code>.pddl`). Each file's first line says
//! what it must produce: `; expect: CODE at LINE:COL [symbol `SYM`]`; a second line
//! `; domain: FILE` makes it a problem checked against that domain. The rendered report of every
//! fixture is a snapshot, so that a change of wording or layout is reviewed.

use pddl::{check_sources, source_from_bytes, Code, Mode};
use std::path::Path;

struct Expect {
    code: String,
    line: u32,
    column: u32,
    symbol: Option<String>,
    domain: Option<String>,
}

fn header(bytes: &[u8]) -> Expect {
    let text = String::from_utf8_lossy(bytes);
    let mut lines = text.lines();
    let first = lines.next().unwrap().strip_prefix("; expect: ").expect("fixture header");
    let (code, rest) = first.split_once(" at ").unwrap();
    let (pos, symbol) = match rest.split_once(" symbol `") {
        Some((pos, sym)) => (pos, Some(sym.trim_end_matches('`').to_string())),
        None => (rest, None),
    };
    let (line, column) = pos.split_once(':').unwrap();
    let domain = lines.next().and_then(|l| l.strip_prefix("; domain: ")).map(str::to_string);
    Expect { code: code.into(), line: line.parse().unwrap(), column: column.parse().unwrap(), symbol, domain }
}

#[test]
fn every_fixture_gives_its_diagnostic() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".pddl") && !n.starts_with('_'))
        .collect();
    names.sort();
    assert!(names.len() >= 30, "only {} fixtures", names.len());
    let mut covered = Vec::new();
    let mut failures = Vec::new();
    for name in &names {
        let bytes = std::fs::read(dir.join(name)).unwrap();
        let want = header(&bytes);
        let shown = format!("fixtures/{name}");
        let diags = match source_from_bytes(&shown, &bytes) {
            Err(d) => vec![d],
            Ok(src) => match &want.domain {
                Some(dom) => {
                    let dsrc =
                        source_from_bytes(&format!("fixtures/{dom}"), &std::fs::read(dir.join(dom)).unwrap()).unwrap();
                    check_sources(&dsrc, Some(&src), Mode::Strict).diagnostics
                }
                None => check_sources(&src, None, Mode::Strict).diagnostics,
            },
        };
        let hit = diags.iter().find(|d| d.code.as_str() == want.code && d.file.name() == shown);
        let Some(d) = hit else {
            let got: Vec<String> = diags.iter().map(|d| d.short()).collect();
            failures.push(format!("{name}: no `{}` diagnostic; got:\n  {}", want.code, got.join("\n  ")));
            continue;
        };
        let at = d.file.line_col(d.span.start);
        if (at.line, at.column) != (want.line, want.column) {
            failures.push(format!("{name}: expected at {}:{}, got {}", want.line, want.column, d.short()));
        }
        if want.symbol.as_deref().is_some_and(|s| d.symbol.as_deref() != Some(s)) {
            failures.push(format!("{name}: expected symbol {:?}, got {:?}", want.symbol, d.symbol));
        }
        assert!(!d.message.is_empty());
        covered.push(d.code);
        let rendered: Vec<String> = diags.iter().map(|d| d.render(false)).collect();
        insta::assert_snapshot!(name.trim_end_matches(".pddl"), rendered.join("\n"));
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // Codes with no fixture must be ones a file cannot produce.
    // (plan-file codes have their cases in tests/validate.rs.)
    let unreachable_by_file = [Code::InputTooLarge, Code::NoPddlFound, Code::SeveralPddlBlocks, Code::TruncatedAnswer];
    let plan_codes = [
        "plan-syntax",
        "unknown-action",
        "plan-wrong-arity",
        "plan-undeclared-object",
        "plan-type-mismatch",
        "precondition-violated",
        "goal-not-reached",
        "undefined-cost",
        "validation-limit",
    ];
    let missing: Vec<&str> = Code::ALL
        .iter()
        .filter(|c| !covered.contains(c) && !unreachable_by_file.contains(c) && !plan_codes.contains(&c.as_str()))
        .map(|c| c.as_str())
        .collect();
    assert!(missing.is_empty(), "codes without a fixture: {missing:?}");
}
