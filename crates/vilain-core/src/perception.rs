//! The detector and captioner, which live in Python (`vilain_models`): this module runs
//! `python -m vilain_models detect` and reads the detections it writes.
//!
//! Why a process and not an embedded interpreter: the Rust binary must not link Python, and the
//! models (OpenCV, torch) belong to the Python environment the user installed them into. Which
//! Python: `VILAIN_PYTHON` (the wheel's `vilain` command sets it to its own interpreter, so the
//! models of that environment are used), else `python3` on `PATH`.

use crate::scene::{Scene, SceneError};
use std::path::{Path, PathBuf};
use std::process::Command;

/// What the user picked: detector and captioner names as `vilain_models` spells them.
#[derive(Clone, Debug)]
pub struct PerceptionOptions {
    /// `color` (OpenCV, no weights), `grounding-dino` or `owlv2`.
    pub detector: String,
    /// `none` or `blip2`.
    pub captioner: String,
    /// A local folder with the detector's weights.
    pub model_dir: Option<PathBuf>,
}

impl Default for PerceptionOptions {
    fn default() -> Self {
        PerceptionOptions { detector: "color".into(), captioner: "none".into(), model_dir: None }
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
    cmd.args(["-m", "vilain_models", "detect", "--image"])
        .arg(image)
        .arg("--knowledge")
        .arg(knowledge)
        .args(["--detector", &options.detector, "--captioner", &options.captioner, "--out"])
        .arg(out_json);
    if let Some(dir) = &options.model_dir {
        cmd.arg("--model-dir").arg(dir);
    }
    let out =
        cmd.output().map_err(|e| PerceptionError::NotInstalled { python: python.clone(), reason: e.to_string() })?;
    let stderr = String::from_utf8_lossy(&out.stderr).trim().to_string();
    match out.status.code() {
        Some(0) => Ok(Scene::load(out_json)?),
        // Python itself says the package is missing (exit 1, ModuleNotFoundError), or
        // vilain_models says its models are (exit 4).
        Some(1) if stderr.contains("No module named") => {
            Err(PerceptionError::NotInstalled { python, reason: stderr.lines().last().unwrap_or_default().to_string() })
        }
        Some(4) => Err(PerceptionError::NotInstalled { python, reason: stderr }),
        status => Err(PerceptionError::Failed { status: status.unwrap_or(-1), stderr }),
    }
}
