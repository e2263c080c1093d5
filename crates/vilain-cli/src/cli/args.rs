//! Arguments shared by the subcommands: value parsers (clap `value_parser`s: a bad value is a
//! usage error, exit 2, with clap's message naming the option, never a silent default) and the
//! perception options that `interpret --image` and `eval --boxes DETECTOR` both take.

use std::path::PathBuf;
use std::time::{Duration, Instant};
use vilain_core::perception::PerceptionOptions;

/// A ProDG domain: `vilain score` and `vilain eval` read its ground truth.
#[derive(clap::Args, Clone, Debug)]
pub struct DatasetArgs {
    /// The dataset root: DATA/DOMAIN/domain.pddl and problems/ (the ground truth), and for eval
    /// instructions/, annotated_bboxes/ and observations/ (the scene images).
    #[arg(long)]
    pub data: PathBuf,
    /// The domain's folder name, e.g. cooking.
    #[arg(long)]
    pub domain: String,
}

/// The detectors `vilain_models` ships: color (OpenCV, no weights), grounding-dino, owlv2.
pub const DETECTORS: [&str; 3] = ["color", "grounding-dino", "owlv2"];

/// The captioner and weights that go with a detector.
#[derive(clap::Args, Clone, Debug)]
pub struct PerceptionArgs {
    /// Captioner run with the detector: none or blip2.
    #[arg(long, default_value = "none", value_parser = ["none", "blip2"])]
    pub captioner: String,
    /// A local folder with the detector's weights (never downloaded at run time).
    #[arg(long)]
    pub model_dir: Option<PathBuf>,
}

impl PerceptionArgs {
    pub fn options(&self, detector: &str) -> PerceptionOptions {
        PerceptionOptions {
            detector: detector.to_string(),
            captioner: self.captioner.clone(),
            model_dir: self.model_dir.clone(),
        }
    }
}

/// A time limit: positive, finite seconds, within what the clock can add to now (a deadline).
/// `-1`, `0`, `nan`, `inf` and `1e19` are rejected rather than read as "no limit" or left to
/// panic when the deadline is computed.
pub fn positive_seconds(s: &str) -> Result<Duration, String> {
    let secs: f64 = s.trim().parse().map_err(|_| format!("`{s}` is not a number of seconds"))?;
    if !secs.is_finite() || secs <= 0.0 {
        return Err(format!("`{s}` is not a positive, finite number of seconds"));
    }
    let d = Duration::try_from_secs_f64(secs).map_err(|_| format!("{s} seconds is too long a limit"))?;
    if d.is_zero() {
        return Err(format!("{s} seconds rounds to no time at all"));
    }
    Instant::now().checked_add(d).ok_or_else(|| format!("{s} seconds is too long a limit"))?;
    Ok(d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accepts_positive_finite_seconds() {
        assert_eq!(positive_seconds("10"), Ok(Duration::from_secs(10)));
        assert_eq!(positive_seconds("0.25"), Ok(Duration::from_millis(250)));
        assert_eq!(positive_seconds("1e3"), Ok(Duration::from_secs(1000)));
    }

    #[test]
    fn rejects_what_is_no_limit() {
        for bad in ["-1", "0", "-0", "nan", "NaN", "inf", "-inf", "infinity", "1e19", "1e300", "ten", "", "1e-12"] {
            assert!(positive_seconds(bad).is_err(), "{bad:?} accepted");
        }
    }
}
