//! `vilain eval` against a real Chat Completions server on 127.0.0.1: the protocol end to end,
//! resuming after a kill, and refusing a changed configuration.

#[path = "../../vilain-core/tests/support/mod.rs"]
mod support;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};
use support::mock_llm::{MockLlm, MockReply, RecordedRequest};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn cooking(rel: &str) -> String {
    std::fs::read_to_string(root().join("data/prodg/cooking").join(rel)).unwrap()
}

/// A deterministic model: it answers each prompt with the ground truth of the problem whose
/// instruction it is about (the target's instruction comes after the examples'), except that the
/// first answer for odd-numbered problems names an undeclared `zucchini`, which one CR round fixes.
fn oracle(delay: Duration) -> MockLlm {
    let truths: Vec<(String, String)> = (1..=10)
        .map(|i| {
            (
                cooking(&format!("instructions/problem{i}.txt")).trim().to_string(),
                cooking(&format!("problems/problem{i}.pddl")),
            )
        })
        .collect();
    MockLlm::handler(move |r: &RecordedRequest| {
        let all: String = r.messages().into_iter().map(|(_, c)| c).collect::<Vec<_>>().join("\n");
        let last = r.last_user_message().unwrap_or_default();
        let Some(i) =
            (0..truths.len()).filter(|&i| all.contains(&truths[i].0)).max_by_key(|&i| all.rfind(&truths[i].0))
        else {
            return MockReply::error(400, "no instruction found");
        };
        let problem = &truths[i].1;
        if last.contains("Write the PDDL problem") && i % 2 == 0 {
            return MockReply::delay(delay, problem.replacen("(and", "(and (is-sliced zucchini)", 1));
        }
        if last.contains("Write the PDDL problem") || last.contains("Rewrite the PDDL problem") {
            return MockReply::delay(delay, problem.clone());
        }
        MockReply::delay(delay, "The goal names `zucchini`, which is not an object.")
    })
}

fn eval_cmd(mock: &MockLlm, out: &Path, extra: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_vilain"));
    c.args(["eval", "--data", "data/prodg", "--domain", "cooking", "--whole", "--repeat", "2", "--examples", "2"])
        .args(["--llm-url", &mock.base_url(), "--model", "oracle", "--concurrency", "2", "--json", "--out"])
        .arg(out)
        .args(extra)
        .current_dir(root())
        .env_remove("OPENAI_API_KEY")
        .env_remove("OPENAI_BASE_URL")
        .env_remove("OPENAI_MODEL");
    c
}

fn lines(out: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(out.join("results.jsonl"))
        .unwrap_or_default()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

fn fresh(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn summary(o: &Output) -> serde_json::Value {
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn a_killed_run_resumes_to_the_same_scores_as_an_unbroken_one() {
    let mock = oracle(Duration::from_millis(150));
    let whole = fresh("eval-unbroken");
    let unbroken = summary(&eval_cmd(&mock, &whole, &[]).output().unwrap());

    let broken = fresh("eval-broken");
    let mut child = eval_cmd(&mock, &broken, &[]).stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
    let t0 = Instant::now();
    while lines(&broken).len() < 4 && t0.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let before = lines(&broken).len();
    assert!((4..20).contains(&before), "killed after {before} of 20 generations");
    let resumed = summary(&eval_cmd(&mock, &broken, &[]).output().unwrap());

    let mut ks: Vec<u64> = lines(&broken).iter().map(|l| l["k"].as_u64().unwrap()).collect();
    ks.sort_unstable();
    assert_eq!(ks, (1..=20).collect::<Vec<_>>(), "exactly one line per generation");
    assert_eq!(resumed["steps"], unbroken["steps"], "same scores as the unbroken run");
    assert_eq!(resumed["codes_per_round"], unbroken["codes_per_round"]);
    // The oracle's protocol: plain misses the odd problems' goals, one CR round fixes them.
    let plain = &unbroken["steps"][0]["default"]["metrics"];
    assert_eq!(plain["r_syntax"], 0.5);
    assert_eq!(plain["r_plan"], 0.5);
    for step in [1, 2] {
        let m = &unbroken["steps"][step]["default"]["metrics"];
        assert_eq!(
            (m["r_syntax"].as_f64(), m["r_plan"].as_f64(), m["r_all"].as_f64()),
            (Some(1.0), Some(1.0), Some(1.0)),
            "step {step}"
        );
    }
    assert_eq!(unbroken["codes_per_round"][0]["undefined-object"], 10);
    assert!(unbroken["codes_per_round"][1].get("undefined-object").is_none());
    for step in ["plain", "refine_once", "refine_twice"] {
        assert!(whole.join(step).join("problems/problem20.pddl").is_file(), "{step}");
    }
    let md = std::fs::read_to_string(whole.join("report.md")).unwrap();
    assert!(md.contains("| refine_twice (paper, GPT-4) | 0.99 | 0.99 | 1.00 | 0.93 | 0.93 | 0.71 |"), "{md}");
    assert!(md.contains("| plain | 0.50 [0.50] | 0.50 [0.50] |"), "{md}");
    assert!(md.contains("- round 0: input-errors 10, solved 10; codes: `undefined-object` 10"), "{md}");
    check_html_in_chromium(&whole.join("report.html"));
}

/// Chromium: Debian's `chromium` (or `chromium-headless-shell`); CI installs it.
fn chromium() -> Option<PathBuf> {
    let found = ["chromium-headless-shell", "chromium", "/usr/lib/chromium/headless_shell", "chromium-browser"]
        .iter()
        .map(PathBuf::from)
        .find(|p| Command::new(p).arg("--version").output().is_ok_and(|o| o.status.success()));
    if found.is_none() {
        assert!(std::env::var_os("CI").is_none(), "CI must install chromium (Debian's chromium-headless-shell)");
        eprintln!("skipping the rendering check: no chromium (apt-get install chromium-headless-shell)");
    }
    found
}

/// The report renders offline: a screenshot that is not blank, every image decoded, no console
/// message at all.
fn check_html_in_chromium(html: &Path) {
    let Some(chrome) = chromium() else { return };
    let dir = html.parent().unwrap();
    let png = dir.join("report.png");
    let url = format!("file://{}", html.canonicalize().unwrap().display());
    let common =
        ["--headless", "--no-sandbox", "--disable-gpu", "--disable-extensions", "--allow-file-access-from-files"];
    let shot = Command::new(&chrome)
        .args(common)
        .args(["--enable-logging=stderr", "--v=0", "--window-size=1200,1600"])
        .arg(format!("--screenshot={}", png.display()))
        .arg(&url)
        .output()
        .unwrap();
    assert!(shot.status.success(), "{}", String::from_utf8_lossy(&shot.stderr));
    let log = String::from_utf8_lossy(&shot.stderr);
    assert!(!log.contains("CONSOLE"), "console messages: {log}");
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&png).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let pixels = &buf[..info.buffer_size()];
    let distinct: std::collections::HashSet<&[u8]> = pixels.chunks(info.color_type.samples()).collect();
    assert!(distinct.len() > 50, "the screenshot looks blank: {} colours", distinct.len());
    // Every embedded image decodes: chromium's DOM after load, with a script that counts them.
    let probe = dir.join("probe.html");
    let page = std::fs::read_to_string(html).unwrap().replace(
        "</body>",
        "<script>addEventListener('load',()=>{const im=[...document.querySelectorAll('image')];         Promise.all(im.map(i=>new Promise(r=>{const x=new Image();x.onload=()=>r(x.naturalWidth>0);x.onerror=()=>r(false);x.src=i.getAttribute('href');})))         .then(ok=>{document.body.dataset.images=ok.filter(Boolean).length+'/'+im.length;});});</script></body>",
    );
    std::fs::write(&probe, page).unwrap();
    let dom = Command::new(&chrome)
        .args(common)
        .args(["--virtual-time-budget=5000", "--dump-dom"])
        .arg(format!("file://{}", probe.canonicalize().unwrap().display()))
        .output()
        .unwrap();
    let dom = String::from_utf8_lossy(&dom.stdout);
    assert!(
        dom.contains("data-images=\"10/10\""),
        "images loaded: {}",
        dom.split("data-images=").nth(1).map_or("none", |s| &s[..20.min(s.len())])
    );
}

#[test]
fn a_changed_configuration_is_refused() {
    let mock = oracle(Duration::ZERO);
    let out = fresh("eval-changed");
    summary(&eval_cmd(&mock, &out, &["--cr", "1"]).output().unwrap());
    let o = eval_cmd(&mock, &out, &["--cr", "2"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("another configuration") && err.contains("cr_rounds: 1 then, 2 now"), "{err}");
    assert_eq!(lines(&out).len(), 20, "the old results are untouched");
}
