//! The detector worker's protocol (version [`PROTOCOL`]): JSON lines over the worker's stdin and
//! stdout, as `python/vilain/models/worker.py` speaks it.
//!
//! 1. The worker builds its models, then writes one [`Ready`] line: `{"ready": true, "protocol":
//!    1, "detector", "captioner", "pid"}`, or `{"ready": false, "code", "message"}` and exits.
//! 2. Per image, one [`Request`] line in, one [`Answer`] line out, with the same `id`:
//!    `{"id", "ok": true, "image_size": [w, h], "detections": [{"phrase", "bbox", "score",
//!    "caption"}]}` or `{"id", "ok": false, "code", "message"}`. A refused request leaves the
//!    worker serving.
//! 3. The end of its stdin ends it (status 0).
//!
//! The codes a worker sends are a closed set, [`WorkerCode`]; they are stable across releases.

use serde::{Deserialize, Serialize};

/// The protocol version this crate speaks; a worker that says another is refused.
pub const PROTOCOL: u32 = 1;

/// One image to detect on.
#[derive(Clone, Debug, Serialize)]
pub struct Request<'a> {
    pub id: u64,
    /// An absolute path: the worker's working folder is not the caller's business.
    pub image: &'a str,
    pub phrases: &'a [String],
    pub box_threshold: f64,
    pub text_threshold: f64,
    /// The image's pixel limit, checked on its header before it is decoded.
    pub max_pixels: u64,
}

/// The worker's first line.
#[derive(Clone, Debug, Deserialize)]
pub struct Ready {
    pub ready: bool,
    #[serde(default)]
    pub protocol: Option<u32>,
    #[serde(default)]
    pub detector: Option<String>,
    #[serde(default)]
    pub captioner: Option<String>,
    #[serde(default)]
    pub pid: Option<u32>,
    #[serde(default)]
    pub code: Option<String>,
    #[serde(default)]
    pub message: Option<String>,
}

/// The answer to one [`Request`]. The detections are kept as the worker wrote them (they are
/// written back verbatim into the detections file, and read by [`crate::scene::Scene::from_json`]).
#[derive(Clone, Debug, Deserialize)]
pub struct Answer {
    /// `null` when the worker could not read the request's id.
    pub id: Option<u64>,
    pub ok: bool,
    #[serde(default)]
    pub image_size: Option<[u32; 2]>,
    #[serde(default)]
    pub detections: Option<Vec<serde_json::Value>>,
    #[serde(default)]
    pub code: Option<String>,
    #[serde(default)]
    pub message: Option<String>,
}

/// Why a worker could not start, or could not answer one request.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WorkerCode {
    /// torch / transformers (or OpenCV, for `color`) are not importable in the worker's Python.
    ModelsNotInstalled,
    /// The model's weights are not on this machine.
    MissingWeights,
    /// A device that is no device, or one this machine lacks.
    BadDevice,
    /// The worker's command line was refused (a detector name it does not know).
    BadArguments,
    /// The request was not one (a bug on this side).
    BadRequest,
    /// The image could not be read or decoded.
    ImageUnreadable,
    /// The model failed (on this image, or while loading), or a code this crate does not know.
    Model,
}

impl WorkerCode {
    /// Every code, for tests and documentation.
    pub const ALL: [WorkerCode; 7] = [
        WorkerCode::ModelsNotInstalled,
        WorkerCode::MissingWeights,
        WorkerCode::BadDevice,
        WorkerCode::BadArguments,
        WorkerCode::BadRequest,
        WorkerCode::ImageUnreadable,
        WorkerCode::Model,
    ];

    /// The code as the worker writes it.
    pub fn as_str(self) -> &'static str {
        match self {
            WorkerCode::ModelsNotInstalled => "models-not-installed",
            WorkerCode::MissingWeights => "missing-weights",
            WorkerCode::BadDevice => "bad-device",
            WorkerCode::BadArguments => "bad-arguments",
            WorkerCode::BadRequest => "bad-request",
            WorkerCode::ImageUnreadable => "image-unreadable",
            WorkerCode::Model => "model",
        }
    }

    /// A code the worker wrote; an unknown one (a newer worker) reads as [`WorkerCode::Model`].
    pub fn parse(code: &str) -> WorkerCode {
        WorkerCode::ALL.into_iter().find(|c| c.as_str() == code).unwrap_or(WorkerCode::Model)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_round_trip_and_unknown_ones_are_model_errors() {
        for c in WorkerCode::ALL {
            assert_eq!(WorkerCode::parse(c.as_str()), c);
        }
        assert_eq!(WorkerCode::parse("out-of-memory"), WorkerCode::Model);
    }

    #[test]
    fn a_request_is_one_json_object() {
        let phrases = vec!["green disk".to_string()];
        let (box_threshold, text_threshold, max_pixels) = (0.35, 0.25, 1000);
        let r = Request { id: 7, image: "/a.jpg", phrases: &phrases, box_threshold, text_threshold, max_pixels };
        assert_eq!(
            serde_json::to_string(&r).unwrap(),
            r#"{"id":7,"image":"/a.jpg","phrases":["green disk"],"box_threshold":0.35,"text_threshold":0.25,"max_pixels":1000}"#
        );
    }
}
