//! `vilain.Knowledge`, `vilain.Scene`, `vilain.LLM` and `vilain.Interpreter`: thin handles on the
//! `vilain-core` types. `interpret` blocks on the shared tokio runtime with the GIL released;
//! `interpret_async` hands the same future to asyncio ([`crate::runtime::awaitable`]), so an
//! `await` is a tokio task, not a thread.

use crate::args;
use crate::errors::{Fail, IntoPyResult, Kind};
use crate::pddl_api::{domain_input, plan_json};
use crate::source::{load, text_or_path, type_error, Input};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use serde_json::json;
use std::path::PathBuf;
use std::sync::Arc;
use vilain_core::interpreter::{self as core_interp, InterpretOptions};
use vilain_core::knowledge::KnowledgeError;
use vilain_core::llm::ChatModel;
use vilain_core::llm::{CacheMode, LlmClient, LlmConfig, LlmError, RetryPolicy};
use vilain_core::scene::{Detection, SceneError};
use vilain_core::sources::{GoalFrom, GoalSource, InitFrom, InitSource, Source};
use vilain_core::InterpretError;

fn knowledge_fail(e: &KnowledgeError) -> Fail {
    let path = match e {
        KnowledgeError::Io { path, .. }
        | KnowledgeError::Syntax { path, .. }
        | KnowledgeError::Invalid { path, .. } => path.clone(),
        KnowledgeError::Domain { path, entry, symbol, message: _ } => {
            return Fail::new(Kind::Knowledge, e.to_string(), json!({ "path": path, "entry": entry, "symbol": symbol }))
        }
    };
    Fail::new(Kind::Knowledge, e.to_string(), json!({ "path": path }))
}

fn scene_fail(e: &SceneError) -> Fail {
    let path = match e {
        SceneError::BadBox { path, index, .. } => {
            return Fail::new(Kind::Scene, e.to_string(), json!({ "path": path, "index": index }))
        }
        SceneError::Io { path, .. } | SceneError::Format { path, .. } | SceneError::TooManyBoxes { path, .. } => {
            path.clone()
        }
    };
    Fail::new(Kind::Scene, e.to_string(), json!({ "path": path }))
}

fn llm_fail(e: &LlmError) -> Fail {
    Fail::new(Kind::Llm, e.to_string(), json!({ "status": e.status(), "retryable": e.is_retryable() }))
}

/// The interpretation as plain data, its plan with the IPC text.
fn interpretation_json(i: &vilain_core::Interpretation) -> serde_json::Value {
    let mut v = serde_json::to_value(i).unwrap_or_default();
    if let Some(p) = &i.plan {
        v["plan"] = plan_json(p);
    }
    v
}

fn interpret_fail(e: &InterpretError) -> Fail {
    match e {
        InterpretError::Knowledge(k) => knowledge_fail(k),
        InterpretError::Scene(s) => scene_fail(s),
        InterpretError::Llm(l) => llm_fail(l),
        InterpretError::LlmDuringRepair { error, partial, .. } => {
            let mut fail = llm_fail(error);
            fail.message = e.to_string();
            fail.data["partial"] = interpretation_json(partial);
            fail
        }
        InterpretError::Examples(_) | InterpretError::DomainMismatch { .. } => {
            Fail::new(Kind::Knowledge, e.to_string(), json!({ "path": null, "code": e.code() }))
        }
        InterpretError::Config(_) => Fail::new(Kind::Config, e.to_string(), json!({ "code": e.code() })),
        InterpretError::Goal(g) => {
            Fail::new(Kind::Instruction, e.to_string(), json!({ "code": e.code(), "at": g.at, "symbol": g.symbol }))
        }
        InterpretError::NoInit { .. } => Fail::new(Kind::Instruction, e.to_string(), json!({ "code": e.code() })),
        InterpretError::Domain { diagnostics } => Fail::rejected(diagnostics),
    }
}

/// A domain knowledge file (D_K): detector queries, object rules, facts, examples.
#[pyclass(module = "vilain._vilain", frozen)]
pub struct Knowledge {
    inner: vilain_core::Knowledge,
}

#[pymethods]
impl Knowledge {
    #[new]
    fn new(py: Python<'_>, #[pyo3(from_py_with = args::knowledge_path)] path: PathBuf) -> PyResult<Self> {
        let inner =
            py.detach(move || vilain_core::Knowledge::load(&path).map_err(|e| knowledge_fail(&e))).or_raise(py)?;
        Ok(Knowledge { inner })
    }

    /// From TOML text; relative paths in it (the examples folder) resolve against `base_dir`.
    #[staticmethod]
    #[pyo3(signature = (text, base_dir = None))]
    fn from_toml(
        py: Python<'_>,
        #[pyo3(from_py_with = args::toml_text)] text: String,
        #[pyo3(from_py_with = args::base_dir)] base_dir: Option<PathBuf>,
    ) -> PyResult<Self> {
        let inner = py
            .detach(move || {
                vilain_core::Knowledge::from_toml(&text, "<knowledge>", base_dir.unwrap_or_default())
                    .map_err(|e| knowledge_fail(&e))
            })
            .or_raise(py)?;
        Ok(Knowledge { inner })
    }

    /// The domain name the file is for.
    #[getter]
    fn domain(&self) -> &str {
        &self.inner.domain
    }

    /// The detector's text queries, in the file's order.
    #[getter]
    fn phrases(&self) -> Vec<String> {
        self.inner.queries()
    }

    #[getter]
    fn facts(&self) -> Vec<String> {
        self.inner.facts.clone()
    }

    #[getter]
    fn characteristics(&self) -> &str {
        &self.inner.characteristics
    }

    #[getter]
    fn box_threshold(&self) -> f64 {
        self.inner.detector.box_threshold
    }

    #[getter]
    fn text_threshold(&self) -> f64 {
        self.inner.detector.text_threshold
    }

    /// The PDDL objects the file's rules make from a scene: `(name, type, detection)`, type
    /// `None` when untyped, detection the index of the box that became the object (`None` for a
    /// fixed object). The core's object estimator, no LLM.
    fn objects(
        &self,
        py: Python<'_>,
        #[pyo3(from_py_with = scene_arg)] scene: Bound<'_, Scene>,
    ) -> Vec<(String, Option<String>, Option<usize>)> {
        let scene = &scene.get().inner;
        py.detach(|| {
            vilain_core::estimate::objects::estimate(scene, &self.inner)
                .objects
                .into_iter()
                .map(|o| (o.name, o.ty, o.detection))
                .collect()
        })
    }

    /// `scene` with the file's `[[fixture]]` boxes, scaled to its image size and marked
    /// `source = "fixture"`, in place of the detector's boxes for those phrases: what
    /// `vilain interpret --image` does with a detector's scene. A scene without an image size
    /// comes back unchanged (a fixture is a fraction of the image).
    fn with_fixtures(&self, #[pyo3(from_py_with = scene_arg)] scene: Bound<'_, Scene>) -> Scene {
        let mut inner = scene.get().inner.clone();
        inner.add_fixtures(&self.inner.fixtures);
        Scene { inner }
    }

    fn __repr__(&self) -> String {
        format!("Knowledge(domain={:?}, phrases={:?})", self.inner.domain, self.inner.queries())
    }
}

/// What the camera saw: detections (phrase, box, score, caption) and the image size.
#[pyclass(module = "vilain._vilain", frozen)]
pub struct Scene {
    inner: vilain_core::Scene,
}

#[pymethods]
impl Scene {
    /// From detections: `{"phrase": str, "bbox": [x1, y1, x2, y2], "score"?: float,
    /// "caption"?: str, "label"?: str}` each, or the detectors' `Detection` objects (anything
    /// with a `to_dict()` giving that dict).
    #[staticmethod]
    #[pyo3(signature = (detections, image_size = None))]
    fn from_detections(
        py: Python<'_>,
        detections: &Bound<'_, PyAny>,
        #[pyo3(from_py_with = args::image_size)] image_size: Option<(u32, u32)>,
    ) -> PyResult<Self> {
        let expected = "a list of dicts or Detections";
        if detections.cast::<pyo3::types::PyString>().is_ok() || detections.cast::<pyo3::types::PyDict>().is_ok() {
            return Err(type_error("detections", expected, detections));
        }
        let iter = detections.try_iter().map_err(|_| type_error("detections", expected, detections))?;
        let mut out = Vec::new();
        for (i, item) in iter.enumerate() {
            let mut item = item?;
            if item.cast::<pyo3::types::PyDict>().is_err() && item.hasattr("to_dict")? {
                item = item.call_method0("to_dict")?;
            }
            if item.cast::<pyo3::types::PyDict>().is_err() {
                return Err(PyTypeError::new_err(format!(
                    "detections[{i}]: expected a dict or a Detection, got {}",
                    item.get_type().name()?
                )));
            }
            let d: Detection = pythonize::depythonize(&item).map_err(|e| {
                Fail::new(Kind::Scene, format!("detections[{i}]: {e}"), json!({ "path": null })).into_py(py)
            })?;
            out.push(d);
        }
        let inner = vilain_core::Scene { image_size: image_size.map(|(w, h)| [w, h]), detections: out };
        // The core's rules for a box (finite, ordered, inside the image, a phrase), as `Scene.load`.
        let inner = py
            .detach(move || inner.validate("<detections>").map(|()| inner).map_err(|e| scene_fail(&e)))
            .or_raise(py)?;
        Ok(Scene { inner })
    }

    /// From JSON text: ProDG's `annotated_bboxes` layout or `{"detections": [...]}`.
    #[staticmethod]
    fn from_json(py: Python<'_>, #[pyo3(from_py_with = args::json_text)] text: String) -> PyResult<Self> {
        let inner = py
            .detach(move || {
                vilain_core::Scene::from_json(&text, "<scene>")
                    .and_then(|scene| scene.validate("<scene>").map(|()| scene))
                    .map_err(|e| scene_fail(&e))
            })
            .or_raise(py)?;
        Ok(Scene { inner })
    }

    /// From a JSON file (either layout).
    #[staticmethod]
    fn load(py: Python<'_>, #[pyo3(from_py_with = args::scene_path)] path: PathBuf) -> PyResult<Self> {
        let inner = py.detach(move || vilain_core::Scene::load(&path).map_err(|e| scene_fail(&e))).or_raise(py)?;
        Ok(Scene { inner })
    }

    /// The detections as dicts, in order.
    #[getter]
    fn detections<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(pythonize::pythonize(py, &self.inner.detections)?)
    }

    #[getter]
    fn image_size(&self) -> Option<(u32, u32)> {
        self.inner.image_size.map(|[w, h]| (w, h))
    }

    /// vilain's detections JSON (`{"image_size", "detections"}`): `Scene.from_json` reads it
    /// back to an equal scene.
    fn to_json(&self) -> String {
        serde_json::to_string_pretty(&self.inner).expect("plain data serializes")
    }

    /// ProDG's `annotated_bboxes` JSON (no image size: the layout has none).
    fn to_prodg_json(&self) -> String {
        self.inner.to_prodg_json()
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.cast::<Scene>().is_ok_and(|o| o.get().inner == self.inner)
    }

    fn __len__(&self) -> usize {
        self.inner.detections.len()
    }

    fn __repr__(&self) -> String {
        format!("Scene({} detections)", self.inner.detections.len())
    }
}

/// A `vilain.Scene` argument, or a `TypeError` naming `scene`.
fn scene_arg<'py>(obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, Scene>> {
    Ok(obj.cast::<Scene>().map_err(|_| type_error("scene", "vilain.Scene", obj))?.clone())
}

/// An OpenAI-compatible Chat Completions client. Unset arguments come from the environment
/// (`OPENAI_BASE_URL`, `OPENAI_API_KEY`, `OPENAI_MODEL`, `VILAIN_LLM_CACHE`, ...).
#[pyclass(module = "vilain._vilain", name = "LLM", frozen)]
pub struct Llm {
    client: Arc<LlmClient>,
    model: String,
    url: String,
}

#[pymethods]
impl Llm {
    #[new]
    #[pyo3(signature = (model = None, *, base_url = None, api_key = None, cache_dir = None, cache_mode = None,
        timeout = None, max_attempts = None, max_concurrency = None, max_answer_mb = None, constrain = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        #[pyo3(from_py_with = args::model)] model: Option<String>,
        #[pyo3(from_py_with = args::base_url)] base_url: Option<String>,
        #[pyo3(from_py_with = args::api_key)] api_key: Option<String>,
        #[pyo3(from_py_with = args::cache_dir)] cache_dir: Option<PathBuf>,
        #[pyo3(from_py_with = args::cache_mode)] cache_mode: Option<String>,
        #[pyo3(from_py_with = args::timeout)] timeout: Option<f64>,
        #[pyo3(from_py_with = args::max_attempts)] max_attempts: Option<u32>,
        #[pyo3(from_py_with = args::max_concurrency)] max_concurrency: Option<usize>,
        #[pyo3(from_py_with = args::max_answer_mb)] max_answer_mb: Option<u64>,
        #[pyo3(from_py_with = args::constrain)] constrain: Option<String>,
    ) -> PyResult<Self> {
        let mut b = LlmConfig::builder_from_env().cli_overrides(base_url.as_deref(), model.as_deref());
        if let Some(k) = api_key {
            b = b.api_key(k);
        }
        if let Some(d) = cache_dir {
            b = b.cache_dir(d);
        }
        if let Some(m) = cache_mode {
            b = b.cache_mode(m.parse::<CacheMode>().map_err(|e| PyValueError::new_err(format!("cache_mode: {e}")))?);
        }
        if let Some(t) = timeout {
            let t = pddl::limits::seconds(t).map_err(|e| PyValueError::new_err(format!("timeout: {e}")))?;
            b = b.request_timeout(t).connect_timeout(t);
        }
        if let Some(n) = max_attempts {
            b = b.retry(RetryPolicy { max_attempts: n.max(1), ..RetryPolicy::default() });
        }
        if let Some(n) = max_concurrency {
            b = b.max_concurrency(n);
        }
        if let Some(c) = constrain {
            b = b.constrain(c.parse().map_err(|e| PyValueError::new_err(format!("constrain: {e}")))?);
        }
        if let Some(mb) = max_answer_mb {
            let n =
                vilain_core::llm::answer_limit(mb).map_err(|e| PyValueError::new_err(format!("max_answer_mb: {e}")))?;
            b = b.max_answer_bytes(n);
        }
        let client = b.build().and_then(LlmClient::new).map_err(|e| llm_fail(&e)).or_raise(py)?;
        let config = client.config();
        let (model, url) = (config.model.clone(), config.display_url());
        Ok(Llm { client: Arc::new(client), model, url })
    }

    #[getter]
    fn model(&self) -> &str {
        &self.model
    }

    /// The server URL, a password in it masked.
    #[getter]
    fn base_url(&self) -> &str {
        &self.url
    }

    fn __repr__(&self) -> String {
        // Never the key.
        format!("LLM(model={:?}, base_url={:?})", self.model, self.url)
    }
}

/// The ViLaIn interpreter for one domain and knowledge file.
#[pyclass(module = "vilain._vilain", frozen)]
pub struct Interpreter {
    inner: Arc<vilain_core::Interpreter>,
}

fn knowledge_arg(py: Python<'_>, obj: &Bound<'_, PyAny>) -> PyResult<vilain_core::Knowledge> {
    if let Ok(k) = obj.cast::<Knowledge>() {
        return Ok(k.get().inner.clone());
    }
    // As for the domain: a `str` is the file's text, an `os.PathLike` the file.
    match text_or_path(obj)? {
        Some(Input::Path(p)) => Ok(Knowledge::new(py, p)?.inner),
        Some(Input::Text(s)) => {
            let looks_like_a_file = !s.contains('\n') && std::path::Path::new(&s).is_file();
            py.detach(move || {
                vilain_core::Knowledge::from_toml(&s, "<knowledge>", PathBuf::new()).map_err(|e| {
                    let mut f = knowledge_fail(&e);
                    if looks_like_a_file {
                        f.message = format!("{} (a str is TOML text: pass pathlib.Path(...) for a file)", f.message);
                    }
                    f
                })
            })
            .or_raise(py)
        }
        _ => Err(type_error("knowledge", "vilain.Knowledge, str (TOML text) or os.PathLike (a knowledge file)", obj)),
    }
}

/// A source list argument (`"grammar,llm"`), by the core's parser; `None`: the default.
fn sources_arg<S: Source>(text: Option<String>) -> PyResult<Option<vilain_core::sources::Sources<S>>> {
    text.map(|t| t.parse().map_err(|e: vilain_core::sources::SourceError| PyValueError::new_err(e.to_string())))
        .transpose()
}

/// The interpreter's defaults and source names, as the core declares them: the Python
/// signature (`vilain.Interpreter`) takes its defaults from here, and a test compares the CLI's.
#[pyfunction]
pub fn interpret_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    let d = InterpretOptions::default();
    let names = |all: &[&'static str]| all.to_vec();
    let v = json!({
        "cr_rounds": d.cr_rounds,
        "cot": d.cot,
        "whole": d.whole,
        "k": d.k,
        "seed": d.seed,
        "time_limit": core_interp::DEFAULT_TIME_LIMIT_S,
        "max_diagnostics": d.max_diagnostics,
        "samples": d.samples,
        "max_samples": core_interp::MAX_SAMPLES,
        "init_from": null,
        "goal_from": null,
        "init_sources": names(&<InitSource as Source>::ALL.iter().map(|s| Source::name(*s)).collect::<Vec<_>>()),
        "goal_sources": names(&<GoalSource as Source>::ALL.iter().map(|s| Source::name(*s)).collect::<Vec<_>>()),
    });
    Ok(pythonize::pythonize(py, &v)?)
}

/// Every closed set of names an option takes, as the core declares them: the stubs' `Literal`
/// types are compared with these by a test.
#[pyfunction]
pub fn choices(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    use pddl::heuristic::HeuristicKind;
    use pddl::planner::SearchKind;
    let v = json!({
        "search": SearchKind::ALL.iter().map(|k| k.name()).collect::<Vec<_>>(),
        "heuristic": HeuristicKind::ALL.iter().map(|k| k.name()).collect::<Vec<_>>(),
        "cache_mode": CacheMode::ALL.iter().map(|m| m.name()).collect::<Vec<_>>(),
        "constrain": vilain_core::llm::format::Constrain::ALL.iter().map(|c| c.name()).collect::<Vec<_>>(),
        "init_from": <InitSource as Source>::ALL.iter().map(|s| Source::name(*s)).collect::<Vec<_>>(),
        "goal_from": <GoalSource as Source>::ALL.iter().map(|s| Source::name(*s)).collect::<Vec<_>>(),
    });
    Ok(pythonize::pythonize(py, &v)?)
}

#[pymethods]
impl Interpreter {
    /// Every option is required here: `vilain.Interpreter` (python/vilain/_api.py) declares the
    /// signature once, its defaults from [`interpret_defaults`].
    #[new]
    #[pyo3(signature = (domain, knowledge, llm, *, cr_rounds, cot, whole, k, seed, exclude_examples, time_limit,
        max_diagnostics, init_from, goal_from, samples))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        domain: &Bound<'_, PyAny>,
        knowledge: &Bound<'_, PyAny>,
        llm: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = args::cr_rounds)] cr_rounds: usize,
        #[pyo3(from_py_with = args::cot)] cot: bool,
        #[pyo3(from_py_with = args::whole)] whole: bool,
        #[pyo3(from_py_with = args::k)] k: Option<usize>,
        #[pyo3(from_py_with = args::seed)] seed: u64,
        #[pyo3(from_py_with = args::exclude_examples)] exclude_examples: Vec<String>,
        #[pyo3(from_py_with = args::interpreter_time_limit)] time_limit: f64,
        #[pyo3(from_py_with = args::max_diagnostics)] max_diagnostics: usize,
        #[pyo3(from_py_with = args::init_from)] init_from: Option<String>,
        #[pyo3(from_py_with = args::goal_from)] goal_from: Option<String>,
        #[pyo3(from_py_with = args::samples)] samples: usize,
    ) -> PyResult<Self> {
        let d = domain_input(domain, "domain")?;
        let knowledge = knowledge_arg(py, knowledge)?;
        // No LLM: the offline configuration (unless the sources ask for one: a ValueError).
        let client: Option<Arc<dyn ChatModel>> = match llm {
            Some(l) => {
                let c: Arc<LlmClient> =
                    l.cast::<Llm>().map_err(|_| type_error("llm", "vilain.LLM or None", l))?.get().client.clone();
                Some(c)
            }
            None => None,
        };
        let time_limit =
            pddl::limits::seconds(time_limit).map_err(|e| PyValueError::new_err(format!("time_limit: {e}")))?;
        let init_from: Option<InitFrom> = sources_arg(init_from)?;
        let goal_from: Option<GoalFrom> = sources_arg(goal_from)?;
        if k == Some(0) {
            return Err(PyValueError::new_err("k: 0 examples; at least 1 (as in the knowledge file)"));
        }
        if !(1..=core_interp::MAX_SAMPLES).contains(&samples) {
            return Err(PyValueError::new_err(format!("samples: {samples}; 1 to {}", core_interp::MAX_SAMPLES)));
        }
        let mut options = InterpretOptions {
            init_from,
            goal_from,
            cr_rounds,
            cot,
            whole,
            seed,
            k,
            exclude_examples,
            max_diagnostics,
            samples,
            ..InterpretOptions::default()
        };
        options.planner.time_limit = Some(time_limit);
        let inner = py
            .detach(move || -> Result<vilain_core::Interpreter, Fail> {
                let file = load(d, "domain", "<domain>")?;
                vilain_core::Interpreter::new(file, knowledge, client, options).map_err(|e| interpret_fail(&e))
            })
            .or_raise(py)?;
        Ok(Interpreter { inner: Arc::new(inner) })
    }

    /// The sources in force: `(init_from, goal_from)` as lists of names.
    #[getter]
    fn sources(&self) -> (String, String) {
        let (i, g) = self.inner.sources();
        (i.to_string(), g.to_string())
    }

    /// Interprets `instruction` in `scene`: the core's `Interpretation` as plain data.
    fn interpret<'py>(
        &self,
        py: Python<'py>,
        #[pyo3(from_py_with = scene_arg)] scene: Bound<'py, Scene>,
        #[pyo3(from_py_with = args::instruction)] instruction: String,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (inner, scene) = (&self.inner, &scene.get().inner);
        let rt = crate::runtime::get()?;
        let interrupt = crate::interrupt::Interrupt::new();
        let out = py.detach(|| {
            let cancel = Some(interrupt.cancel());
            if !inner.has_llm() {
                // Nothing awaits: the planner's polls are the only checks needed.
                return Some(inner.interpret_blocking_with(scene, &instruction, cancel));
            }
            let work = inner.interpret_with(scene, &instruction, cancel);
            rt.block_on(async {
                tokio::select! {
                    biased;
                    out = work => Some(out),
                    () = interrupt.watch() => None,
                }
            })
        });
        // Ctrl-C: its handler's exception; the LLM requests in flight were dropped with the future.
        if let Some(e) = interrupt.take() {
            return Err(e);
        }
        let out =
            out.expect("the watch resolves only once a handler raised").map_err(|e| interpret_fail(&e)).or_raise(py)?;
        Ok(pythonize::pythonize(py, &interpretation_json(&out))?)
    }

    /// As `interpret`, as an awaitable running on the tokio runtime.
    fn interpret_async<'py>(
        &self,
        py: Python<'py>,
        #[pyo3(from_py_with = scene_arg)] scene: Bound<'py, Scene>,
        #[pyo3(from_py_with = args::instruction)] instruction: String,
    ) -> PyResult<Bound<'py, PyAny>> {
        // The task outlives this call: it owns its copies.
        let (inner, scene) = (self.inner.clone(), scene.get().inner.clone());
        let work = async move {
            let out = inner.interpret(&scene, &instruction).await;
            out.as_ref().map(interpretation_json).map_err(interpret_fail)
        };
        crate::runtime::awaitable(py, work, |py, out| match out {
            Ok(json) => Ok(pythonize::pythonize(py, &json)?.unbind()),
            Err(fail) => Err(fail.into_py(py)),
        })
    }

    fn __repr__(&self) -> String {
        format!("Interpreter(domain={:?})", self.inner.domain().name.text)
    }
}
