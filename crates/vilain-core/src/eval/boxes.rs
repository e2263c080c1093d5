//! Where an evaluation's boxes come from: the dataset's annotations, or a detector run once per
//! ground-truth scene image and cached.
//!
//! A detector's boxes for ground-truth problem N live in `OUT/detections/problemN.json`, written
//! through a temporary file and a rename (a killed run never leaves half a file there). A resumed
//! run, every generation of problem N and the report all read that one file, so the scores and the
//! drawn boxes are those of the same detection, and the detector (seconds per image, or a GPU)
//! runs at most once per scene and run folder.

use super::run::{EvalConfig, EvalError, EvalPaths};
use crate::perception::{self, PerceptionOptions};
use crate::scene::Scene;
use std::path::{Path, PathBuf};

/// `--boxes annotated`: the dataset's own boxes.
pub const ANNOTATED: &str = "annotated";

/// The scene image of ground-truth problem `n`: `DATA/<domain>/observations/problemN.{jpg,png}`.
pub fn image_path(data: &Path, domain: &str, n: usize) -> Option<PathBuf> {
    let dir = data.join(domain).join("observations");
    ["jpg", "png", "jpeg"].iter().map(|e| dir.join(format!("problem{n}.{e}"))).find(|p| p.is_file())
}

/// Where the run's boxes for ground-truth problem `n` are read from.
pub fn boxes_path(config: &EvalConfig, data: &Path, out: &Path, n: usize) -> PathBuf {
    if config.boxes == ANNOTATED {
        data.join(&config.domain).join(format!("annotated_bboxes/problem{n}.json"))
    } else {
        out.join(format!("detections/problem{n}.json"))
    }
}

/// The detector's options a configuration names (`None` for annotated boxes).
pub fn perception_options(config: &EvalConfig) -> Option<PerceptionOptions> {
    (config.boxes != ANNOTATED).then(|| PerceptionOptions {
        detector: config.boxes.clone(),
        captioner: config.captioner.clone(),
        model_dir: config.model_dir.clone(),
        ..PerceptionOptions::default()
    })
}

/// The boxes of ground-truth problem `n`: the annotations, the cached detections, or (first
/// time) the detector's, cached atomically. `knowledge` gives the detector its phrases.
pub fn scene(config: &EvalConfig, paths: &EvalPaths, n: usize) -> Result<Scene, EvalError> {
    let (data, knowledge) = (paths.data.as_path(), paths.knowledge.as_path());
    let path = boxes_path(config, data, &paths.out, n);
    let Some(mut options) = perception_options(config) else {
        return Scene::load(&path).map_err(|e| EvalError::Setup(e.into()));
    };
    if path.is_file() {
        // Reused: a rerun or resume sees the boxes the recorded generations used.
        return Scene::load(&path).map_err(|e| EvalError::BadDetections { path: path.clone(), message: e.to_string() });
    }
    let image = image_path(data, &config.domain, n)
        .ok_or_else(|| EvalError::NoImage(data.join(&config.domain).join(format!("observations/problem{n}.jpg"))))?;
    let dir = path.parent().expect("detections/problemN.json has a folder");
    std::fs::create_dir_all(dir).map_err(|source| EvalError::Io { path: dir.to_path_buf(), source })?;
    options.timeout = paths.detect_timeout;
    let tmp = path.with_extension("json.tmp");
    let result = perception::detect(&image, knowledge, &options, &tmp);
    let scene = match result {
        Ok(s) => s,
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            return Err(EvalError::Perception { image, source: e });
        }
    };
    std::fs::rename(&tmp, &path).map_err(|source| EvalError::Io { path: path.clone(), source })?;
    Ok(scene)
}
