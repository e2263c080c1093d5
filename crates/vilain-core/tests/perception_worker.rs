//! The detector worker session (crates/vilain-core/src/perception): fake workers, small Python
//! scripts written here and run with `Session::start_command`, for every way a worker can fail
//! (each error's code, and no process left behind: every pid is checked in /proc); the real
//! `python -m vilain.models.worker --detector color` for the happy path and for the watchdog
//! (skipped outside CI when the Python lacks `vilain.models`, failing in CI).

use std::ffi::OsString;
use std::io::{BufRead as _, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use vilain_core::knowledge::Knowledge;
use vilain_core::perception::{PerceptionError, PerceptionOptions, Query, Session, Stage, WorkerCommand};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn dir(name: &str) -> PathBuf {
    let d = root().join(format!("target/perception-worker-tests/{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A fake worker: `python3 SCRIPT`, the script being `prelude + body`.
fn fake(name: &str, body: &str) -> WorkerCommand {
    let script = dir(name).join("worker.py");
    let prelude = "import json, os, sys, time\n\
                   def say(doc):\n    sys.stdout.write(json.dumps(doc) + '\\n'); sys.stdout.flush()\n\
                   READY = {'ready': True, 'protocol': 1, 'detector': 'fake', 'captioner': 'none', 'pid': os.getpid()}\n";
    std::fs::write(&script, format!("{prelude}{body}")).unwrap();
    WorkerCommand { program: "python3".into(), args: vec![script.into_os_string()] }
}

fn options(timeout_s: f64) -> PerceptionOptions {
    PerceptionOptions { timeout: Some(Duration::from_secs_f64(timeout_s)), ..PerceptionOptions::default() }
}

fn query() -> Query {
    Query { phrases: vec!["green disk".into()], box_threshold: 0.35, text_threshold: 0.25 }
}

fn image(n: usize) -> PathBuf {
    root().join(format!("data/prodg/hanoi/observations/problem{n}.jpg"))
}

/// The process has exited and was reaped: no /proc entry (a zombie still has one, state Z).
fn gone(pid: u32) -> bool {
    !Path::new(&format!("/proc/{pid}")).exists()
}

/// Exited (reaped, or a zombie of a parent that is not this test's, e.g. init's to reap).
fn exited(pid: u32) -> bool {
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        Err(_) => true,
        Ok(stat) => stat.rsplit_once(')').is_some_and(|(_, rest)| rest.trim_start().starts_with(['Z', 'X'])),
    }
}

/// An answer with one box, as the real worker writes it.
const ANSWER_ONE: &str = "say({'id': req['id'], 'ok': True, 'image_size': [512, 512], 'detections': \
                          [{'phrase': 'green disk', 'bbox': [1, 2, 30, 40], 'score': 0.9, 'caption': ''}]})\n";

#[test]
fn a_fake_worker_serves_several_images_with_one_process_and_gets_the_thresholds() {
    let log = dir("serves").join("requests.jsonl");
    let body = format!(
        "say(READY)\nfor line in sys.stdin:\n    req = json.loads(line)\n    \
         open({log:?}, 'a').write(line)\n    {}",
        ANSWER_ONE.replace('\n', "\n    ")
    );
    let mut s = Session::start_command(&options(20.0), fake("serves", &body)).unwrap();
    let pid = s.pid().unwrap();
    let q = Query { phrases: vec!["green disk".into(), "blue disk".into()], box_threshold: 0.4, text_threshold: 0.3 };
    for n in 1..=3 {
        let d = s.detect(&image(n), &q).unwrap();
        assert_eq!(d.scene.detections.len(), 1);
        assert_eq!(d.scene.image_size, Some([512, 512]));
        assert_eq!(d.scene.detections[0].bbox, [1.0, 2.0, 30.0, 40.0]);
        let doc: serde_json::Value = serde_json::from_str(&d.json).unwrap();
        assert_eq!(doc["detections"][0]["phrase"], "green disk", "{}", d.json);
        assert_eq!(s.pid(), Some(pid));
    }
    assert_eq!(s.starts(), 1);
    let requests: Vec<serde_json::Value> =
        std::fs::read_to_string(&log).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(requests.len(), 3);
    for (i, r) in requests.iter().enumerate() {
        assert_eq!(r["id"], i as u64 + 1);
        assert_eq!(r["box_threshold"], 0.4);
        assert_eq!(r["text_threshold"], 0.3);
        assert_eq!(r["phrases"], serde_json::json!(["green disk", "blue disk"]));
        let path = r["image"].as_str().unwrap();
        assert!(Path::new(path).is_absolute() && path.ends_with(&format!("problem{}.jpg", i + 1)), "{path}");
    }
    drop(s);
    assert!(gone(pid), "dropped: the worker was waited for");
}

#[test]
fn a_worker_that_crashes_mid_request_is_a_crashed_error_with_its_stderr_and_is_reaped() {
    let body = "say(READY)\nsys.stdin.readline()\nsys.stderr.write('Traceback: the model fell over\\n')\nsys.exit(7)\n";
    let mut s = Session::start_command(&options(20.0), fake("crash", body)).unwrap();
    let pid = s.pid().unwrap();
    let e = s.detect(&image(1), &query()).unwrap_err();
    assert_eq!(e.code(), "crashed", "{e}");
    match &e {
        PerceptionError::Crashed { status, stderr } => {
            assert_eq!(*status, Some(7));
            assert!(stderr.contains("the model fell over"), "{stderr}");
        }
        other => panic!("{other:?}"),
    }
    assert!(e.to_string().contains("the detector failed (exit 7)"), "{e}");
    assert!(gone(pid), "reaped");
    assert_eq!(s.pid(), None, "the session holds no dead worker");
    // The next call starts a new worker (which crashes the same way).
    let e = s.detect(&image(1), &query()).unwrap_err();
    assert_eq!(e.code(), "crashed");
    assert_eq!(s.starts(), 2);
}

#[test]
fn a_worker_killed_by_a_signal_reports_it() {
    let body = "say(READY)\nsys.stdin.readline()\nimport signal\nos.kill(os.getpid(), signal.SIGKILL)\n";
    let mut s = Session::start_command(&options(20.0), fake("signal", body)).unwrap();
    let pid = s.pid().unwrap();
    match s.detect(&image(1), &query()).unwrap_err() {
        PerceptionError::Crashed { status, .. } => assert_eq!(status, Some(-9)),
        other => panic!("{other:?}"),
    }
    assert!(gone(pid));
}

#[test]
fn a_worker_that_hangs_on_an_image_is_killed_at_the_time_limit() {
    let body = "say(READY)\nsys.stdin.readline()\ntime.sleep(120)\n";
    // The limit covers the start too: long enough for python3's start on a loaded machine.
    let mut s = Session::start_command(&options(3.0), fake("hang", body)).unwrap();
    let pid = s.pid().unwrap();
    let t0 = Instant::now();
    let e = s.detect(&image(1), &query()).unwrap_err();
    assert!(t0.elapsed() < Duration::from_secs(10), "{:?}", t0.elapsed());
    assert_eq!(e.code(), "timed-out");
    assert!(matches!(e, PerceptionError::TimedOut { stage: Stage::Image, .. }), "{e:?}");
    assert!(e.to_string().contains("did not finish within 3 s (on the image)"), "{e}");
    assert!(gone(pid), "killed and reaped");
    assert_eq!(s.pid(), None);
}

#[test]
fn a_worker_that_hangs_while_loading_is_killed_at_the_time_limit() {
    let cmd = fake("hang-start", "time.sleep(120)\n");
    let t0 = Instant::now();
    let e = Session::start_command(&options(0.5), cmd).err().unwrap();
    assert!(t0.elapsed() < Duration::from_secs(10));
    assert!(matches!(e, PerceptionError::TimedOut { stage: Stage::Loading, .. }), "{e:?}");
    assert!(e.to_string().contains("did not finish within 0.5 s (loading its models)"), "{e}");
}

#[test]
fn garbage_on_stdout_is_a_protocol_error_and_the_worker_is_killed() {
    // Before the ready line.
    let e = Session::start_command(&options(20.0), fake("garbage-start", "print('Loading weights...')\nsay(READY)\n"))
        .err()
        .unwrap();
    assert_eq!(e.code(), "protocol", "{e}");
    assert!(e.to_string().contains("Loading weights..."), "names the line: {e}");
    // Instead of an answer: the worker would serve on, but it is stopped.
    let body = "say(READY)\nfor line in sys.stdin:\n    print('hello', flush=True)\n";
    let mut s = Session::start_command(&options(20.0), fake("garbage", body)).unwrap();
    let pid = s.pid().unwrap();
    let e = s.detect(&image(1), &query()).unwrap_err();
    assert_eq!(e.code(), "protocol", "{e}");
    assert!(e.to_string().contains("\"hello\""), "{e}");
    assert!(gone(pid));
}

#[test]
fn an_answer_to_another_request_is_a_protocol_error() {
    let body = format!(
        "say(READY)\nfor line in sys.stdin:\n    req = json.loads(line)\n    req['id'] += 1\n    {}",
        ANSWER_ONE.replace('\n', "\n    ")
    );
    let mut s = Session::start_command(&options(20.0), fake("wrong-id", &body)).unwrap();
    let pid = s.pid().unwrap();
    let e = s.detect(&image(1), &query()).unwrap_err();
    assert_eq!(e.code(), "protocol");
    assert!(e.to_string().contains("answered request 2 to request 1"), "{e}");
    assert!(gone(pid));
}

#[test]
fn a_ready_line_that_says_missing_weights_is_that_error() {
    let body =
        "say({'ready': False, 'code': 'missing-weights', 'message': 'no weights in /w: huggingface-cli download X'})\n\
                sys.exit(3)\n";
    let e = Session::start_command(&options(20.0), fake("weights", body)).err().unwrap();
    assert_eq!(e.code(), "missing-weights");
    assert!(e.to_string().contains("huggingface-cli download X"), "{e}");
    for (code, ours) in [("bad-device", "bad-device"), ("models-not-installed", "not-installed"), ("new-code", "model")]
    {
        let body = format!("say({{'ready': False, 'code': {code:?}, 'message': 'm'}})\nsys.exit(3)\n");
        let e = Session::start_command(&options(20.0), fake(code, &body)).err().unwrap();
        assert_eq!(e.code(), ours, "{code}: {e}");
    }
    // Another protocol version.
    let body = "say(dict(READY, protocol=2))\nsys.stdin.read()\n";
    let e = Session::start_command(&options(20.0), fake("protocol-2", body)).err().unwrap();
    assert!(e.code() == "protocol" && e.to_string().contains("protocol 2"), "{e}");
}

#[test]
fn a_refused_request_keeps_the_worker_serving() {
    let body = format!(
        "say(READY)\nfor line in sys.stdin:\n    req = json.loads(line)\n    \
         if req['image'].endswith('problem2.jpg'):\n        \
         say({{'id': req['id'], 'ok': False, 'code': 'image-unreadable', 'message': 'not an image'}})\n        \
         continue\n    {}",
        ANSWER_ONE.replace('\n', "\n    ")
    );
    let mut s = Session::start_command(&options(20.0), fake("refused", &body)).unwrap();
    let pid = s.pid().unwrap();
    s.detect(&image(1), &query()).unwrap();
    let e = s.detect(&image(2), &query()).unwrap_err();
    assert_eq!(e.code(), "image", "{e}");
    assert!(e.to_string().contains("not an image"));
    s.detect(&image(3), &query()).unwrap();
    assert_eq!((s.pid(), s.starts()), (Some(pid), 1));
}

#[test]
fn boxes_no_scene_holds_are_a_scene_error() {
    let body = "say(READY)\nfor line in sys.stdin:\n    req = json.loads(line)\n    \
                say({'id': req['id'], 'ok': True, 'image_size': [100, 100], 'detections': \
                [{'phrase': 'green disk', 'bbox': [50, 50, 10, 10], 'score': 1, 'caption': ''}]})\n";
    let mut s = Session::start_command(&options(20.0), fake("bad-box", body)).unwrap();
    let e = s.detect(&image(1), &query()).unwrap_err();
    assert_eq!(e.code(), "scene", "{e}");
    assert!(s.pid().is_some(), "the worker is fine; its boxes were not");
}

#[test]
fn no_python_or_no_package_is_not_installed_with_the_install_hint() {
    let missing = WorkerCommand { program: "/nonexistent/python3".into(), args: vec![] };
    let e = Session::start_command(&options(20.0), missing).err().unwrap();
    assert_eq!(e.code(), "not-installed");
    assert!(e.to_string().contains("pip install \".[vision]\"") && e.to_string().contains("--detections"), "{e}");
    // Python's own exit when the module is not there: status 1 before any ready line.
    let args: Vec<OsString> = ["-m", "vilain_no_such_package.worker"].into_iter().map(OsString::from).collect();
    let e = Session::start_command(&options(20.0), WorkerCommand { program: "python3".into(), args }).err().unwrap();
    assert_eq!(e.code(), "not-installed", "{e}");
    assert!(e.to_string().contains("No module named vilain.models.worker"), "{e}");
    // A worker that exits with another status before it is ready crashed.
    let e = Session::start_command(&options(20.0), fake("exit-9", "sys.exit(9)\n")).err().unwrap();
    assert!(matches!(e, PerceptionError::Crashed { status: Some(9), .. }), "{e:?}");
}

/// The Python that has `vilain.models` (with the worker), or `None` (skip; a failure in CI).
fn python_with_models() -> Option<String> {
    let python = vilain_core::perception::python();
    let ok = Command::new(&python)
        .args(["-c", "import vilain.models.worker, cv2"])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if ok {
        return Some(python);
    }
    assert!(std::env::var_os("CI").is_none(), "CI must install the wheel with the vision extra for `{python}`");
    eprintln!(
        "skipping: `{python}` cannot import vilain.models.worker and cv2 (pip install \".[vision]\", VILAIN_PYTHON)"
    );
    None
}

#[test]
fn the_real_color_worker_serves_three_hanoi_images_in_one_process() {
    let Some(_) = python_with_models() else { return };
    let knowledge = Knowledge::load(&root().join("knowledge/hanoi.toml")).unwrap();
    let query = Query::from_knowledge(&knowledge);
    assert_eq!((query.box_threshold, query.text_threshold), (0.35, 0.25));
    let mut s = Session::start(&options(120.0)).unwrap();
    let pid = s.pid().unwrap();
    for n in [1, 2, 3] {
        let d = s.detect(&image(n), &query).unwrap();
        assert_eq!(d.scene.image_size, Some([512, 512]));
        let sticks = d.scene.detections.iter().filter(|d| d.phrase == "wooden stick").count();
        assert_eq!(sticks, 3, "problem{n}: {}", d.json);
        assert!(d.scene.detections.iter().any(|d| d.phrase.ends_with("disk")), "problem{n}");
        assert_eq!(s.pid(), Some(pid), "one worker for every image");
    }
    // An unreadable image is refused, and the worker serves on.
    let e = s.detect(Path::new("/nonexistent/problem.jpg"), &query).unwrap_err();
    assert_eq!(e.code(), "image", "{e}");
    s.detect(&image(4), &query).unwrap();
    assert_eq!((s.pid(), s.starts()), (Some(pid), 1));
    // The one-shot helper.
    let (scene, text) =
        vilain_core::perception::detect_to_text(&image(1), &knowledge, &PerceptionOptions::default()).unwrap();
    assert_eq!(vilain_core::Scene::from_json(&text, "t").unwrap(), scene);
    drop(s);
    assert!(gone(pid));
}

#[test]
fn a_killed_parent_leaves_no_worker_behind() {
    let Some(python) = python_with_models() else { return };
    // The parent starts the real worker with the parent's own stdin, which this test holds open:
    // only the worker's watchdog can end it once the parent is SIGKILLed.
    let parent_script = "import json, subprocess, sys, time\n\
        w = subprocess.Popen([sys.executable, '-m', 'vilain.models.worker', '--detector', 'color'], stdout=subprocess.PIPE)\n\
        print(json.loads(w.stdout.readline())['pid'], flush=True)\n\
        time.sleep(300)\n";
    let mut parent =
        Command::new(&python).args(["-c", parent_script]).stdin(Stdio::piped()).stdout(Stdio::piped()).spawn().unwrap();
    let mut line = String::new();
    BufReader::new(parent.stdout.take().unwrap()).read_line(&mut line).unwrap();
    let worker: u32 = line.trim().parse().unwrap_or_else(|_| panic!("the worker's pid, got {line:?}"));
    std::thread::sleep(Duration::from_millis(500));
    assert!(!exited(worker), "the worker serves while its parent lives");
    parent.kill().unwrap();
    parent.wait().unwrap();
    let t0 = Instant::now();
    while !exited(worker) && t0.elapsed() < Duration::from_secs(5) {
        std::thread::sleep(Duration::from_millis(50));
    }
    assert!(exited(worker), "worker {worker} still runs {:?} after its parent was killed", t0.elapsed());
    drop(parent.stdin.take());
}
