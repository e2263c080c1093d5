//! The detector and captioner, which live in Python (`vilain.models`): this module runs
//! `python -m vilain.models detect` and reads the detections it writes.
//!
//! Why a process and not an embedded interpreter: the Rust binary must not link Python, and the
//! models (OpenCV, torch) belong to the Python environment the user installed them into. Which
//! Python: `VILAIN_PYTHON` (the wheel's `vilain` command sets it to its own interpreter, so the
//! models of that environment are used), else `python3` on `PATH`.

use crate::scene::{Scene, SceneError};
use std::io::Read as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;
use wait_timeout::ChildExt as _;

/// What the user picked: detector and captioner names as `vilain.models` spells them.
#[derive(Clone, Debug)]
pub struct PerceptionOptions {
    /// `color` (OpenCV, no weights), `grounding-dino` or `owlv2`.
    pub detector: String,
    /// `none` or `blip2`.
    pub captioner: String,
    /// A local folder with the detector's weights.
    pub model_dir: Option<PathBuf>,
    /// How long the detector process may run before it is killed (`None`: no limit). A hung
    /// Python or a model far too slow for the machine must not hang `interpret` or `eval`.
    pub timeout: Option<Duration>,
}

/// Generous: BLIP-2 captioning every box of a scene on a CPU takes minutes.
pub const DEFAULT_TIMEOUT: Duration = Duration::from_secs(900);

impl Default for PerceptionOptions {
    fn default() -> Self {
        PerceptionOptions {
            detector: "color".into(),
            captioner: "none".into(),
            model_dir: None,
            timeout: Some(DEFAULT_TIMEOUT),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum PerceptionError {
    #[error(
        "`{python}` cannot run the detector: {reason}. The detectors come with the Python package: \
         `pip install \".[vision]\"` in the repository (OpenCV only, for --detector color) or \
         `pip install \".[models]\"` (Grounding DINO, OWLv2, BLIP-2); set VILAIN_PYTHON to that \
         environment's python, or pass the boxes with --detections BOXES.json"
    )]
    NotInstalled { python: String, reason: String },
    #[error("the detector failed (exit {status}): {stderr}")]
    Failed { status: i32, stderr: String },
    #[error("the detector did not finish within {} s and was stopped (raise the limit with --detect-timeout)", .after.as_secs_f64())]
    TimedOut { after: Duration },
    #[error("cannot hold the detections in a temporary folder: {0}")]
    Temp(std::io::Error),
    #[error(transparent)]
    Scene(#[from] SceneError),
}

/// The Python interpreter that runs the models.
pub fn python() -> String {
    std::env::var("VILAIN_PYTHON").ok().filter(|p| !p.is_empty()).unwrap_or_else(|| "python3".into())
}

/// Runs the detector (and captioner) on `image` with the knowledge file's phrases; the
/// detections are written to `out_json` (kept, so a run can be repeated on the same boxes) and
/// read back as a [`Scene`].
pub fn detect(
    image: &Path,
    knowledge: &Path,
    options: &PerceptionOptions,
    out_json: &Path,
) -> Result<Scene, PerceptionError> {
    let python = python();
    let mut cmd = Command::new(&python);
    cmd.args(["-m", "vilain.models", "detect", "--image"])
        .arg(image)
        .arg("--knowledge")
        .arg(knowledge)
        .args(["--detector", &options.detector, "--captioner", &options.captioner, "--out"])
        .arg(out_json);
    if let Some(dir) = &options.model_dir {
        cmd.arg("--model-dir").arg(dir);
    }
    cmd.stdin(Stdio::null()).stdout(Stdio::null()).stderr(Stdio::piped());
    let mut child =
        cmd.spawn().map_err(|e| PerceptionError::NotInstalled { python: python.clone(), reason: e.to_string() })?;
    // Read stderr beside the wait, so a chatty detector cannot fill the pipe and stall.
    let mut pipe = child.stderr.take();
    let reader = std::thread::spawn(move || {
        let mut text = Vec::new();
        if let Some(p) = pipe.as_mut() {
            let _ = p.read_to_end(&mut text);
        }
        text
    });
    let waited = match options.timeout {
        Some(limit) => child.wait_timeout(limit),
        None => child.wait().map(Some),
    };
    let status = match waited {
        Ok(Some(status)) => status,
        Ok(None) => {
            let _ = child.kill();
            let _ = child.wait();
            return Err(PerceptionError::TimedOut { after: options.timeout.unwrap_or_default() });
        }
        Err(e) => return Err(PerceptionError::Failed { status: -1, stderr: e.to_string() }),
    };
    let stderr = String::from_utf8_lossy(&reader.join().unwrap_or_default()).trim().to_string();
    match status.code() {
        Some(0) => Ok(Scene::load(out_json)?),
        // Python itself says the package is missing (exit 1, ModuleNotFoundError), or
        // vilain.models says its models are (exit 4).
        Some(1) if stderr.contains("No module named") => {
            Err(PerceptionError::NotInstalled { python, reason: stderr.lines().last().unwrap_or_default().to_string() })
        }
        Some(4) => Err(PerceptionError::NotInstalled { python, reason: stderr }),
        status => Err(PerceptionError::Failed { status: status.unwrap_or(-1), stderr }),
    }
}

/// [`detect`] into a private temporary folder (never a predictable path that another user, or
/// another call in this process, could also use); returns the scene and the detections JSON as
/// the detector wrote it, for `--out`.
pub fn detect_to_text(
    image: &Path,
    knowledge: &Path,
    options: &PerceptionOptions,
) -> Result<(Scene, String), PerceptionError> {
    let dir = tempfile::Builder::new().prefix("vilain-detections-").tempdir().map_err(PerceptionError::Temp)?;
    let file = dir.path().join("detections.json");
    let scene = detect(image, knowledge, options, &file)?;
    let text = std::fs::read_to_string(&file).map_err(PerceptionError::Temp)?;
    Ok((scene, text))
}
