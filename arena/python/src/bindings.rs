//! The Python module `swarm_arena._core` (PyO3 + numpy): one class, [`PyBatch`], over
//! [`crate::batch::Batch`]. The Python package (`python/swarm_arena`) builds the PettingZoo
//! `ParallelEnv` (a batch of one match) and the vector environment on it.

use std::{path::PathBuf, sync::Mutex};

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::{
    exceptions::{PyFileNotFoundError, PyRuntimeError, PyValueError},
    prelude::*,
    types::PyDict,
};

use arena_world::params::parse_params;
use learning::obs;
use plugins_sdk::Side;

use crate::{
    batch::Batch,
    episode::{ACTION_DIM, EnvSpec, EpisodeError, entrant},
    opponent,
};

fn episode_err(e: EpisodeError) -> PyErr {
    match e {
        EpisodeError::Actions(_) | EpisodeError::ActionShape { .. } => {
            PyValueError::new_err(e.to_string())
        }
        _ => PyRuntimeError::new_err(e.to_string()),
    }
}

fn side_of(name: &str) -> PyResult<Side> {
    match name {
        "blue" => Ok(Side::Blue),
        "red" => Ok(Side::Red),
        other => Err(PyValueError::new_err(format!(
            "side must be \"blue\" or \"red\", not {other:?}"
        ))),
    }
}

/// n matches of one configuration, stepped together in Rust.
#[pyclass(module = "swarm_arena._core", name = "Batch")]
pub struct PyBatch {
    inner: Mutex<Batch>,
    n: usize,
    teams: usize,
    scale: usize,
}

impl PyBatch {
    fn lock(&self) -> PyResult<std::sync::MutexGuard<'_, Batch>> {
        self.inner
            .lock()
            .map_err(|_| PyRuntimeError::new_err("the batch was poisoned by an earlier panic"))
    }

    fn arrays<'py>(&self, py: Python<'py>, b: &Batch, full: bool) -> PyResult<Bound<'py, PyDict>> {
        let (n, t, s) = (self.n, self.teams, self.scale);
        let d = PyDict::new(py);
        d.set_item(
            "obs",
            PyArray1::from_slice(py, &b.obs).reshape([n, t, s, obs::OBS_DIM])?,
        )?;
        d.set_item(
            "alive",
            PyArray1::from_slice(py, &b.alive).reshape([n, t, s])?,
        )?;
        if full {
            d.set_item(
                "reward",
                PyArray1::from_slice(py, &b.reward).reshape([n, t, s])?,
            )?;
            d.set_item(
                "terminated",
                PyArray1::from_slice(py, &b.terminated).reshape([n, t, s])?,
            )?;
            d.set_item(
                "truncated",
                PyArray1::from_slice(py, &b.truncated).reshape([n, t, s])?,
            )?;
            d.set_item(
                "kills",
                PyArray1::from_slice(py, &b.kills).reshape([n, t, s])?,
            )?;
            d.set_item(
                "collided",
                PyArray1::from_slice(py, &b.collided).reshape([n, t, s])?,
            )?;
            d.set_item("r_l", PyArray1::from_slice(py, &b.r_l).reshape([n, t, s])?)?;
            d.set_item("r_env", PyArray1::from_slice(py, &b.r_env).reshape([n, t])?)?;
            let done: Vec<bool> = b.ended.iter().map(|e| e.done).collect();
            let result: Vec<i8> = b.ended.iter().map(|e| e.result).collect();
            let steps: Vec<u32> = b.ended.iter().map(|e| e.steps).collect();
            let reason: Vec<u8> = b.ended.iter().map(|e| e.reason).collect();
            d.set_item("done", PyArray1::from_vec(py, done))?;
            d.set_item("result", PyArray1::from_vec(py, result))?;
            d.set_item("steps", PyArray1::from_vec(py, steps))?;
            d.set_item("reason", PyArray1::from_vec(py, reason))?;
        }
        Ok(d)
    }
}

#[pymethods]
impl PyBatch {
    /// `n` matches at scale N against the plugin `opponent` (None: both teams from Python).
    #[new]
    #[pyo3(signature = (n, scale, opponent=None, opponent_config=String::new(), params_toml=String::new(), plugin_dir=None, learner=String::from("blue"), record=false, autoreset=false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        n: usize,
        scale: u32,
        opponent: Option<String>,
        opponent_config: String,
        params_toml: String,
        plugin_dir: Option<PathBuf>,
        learner: String,
        record: bool,
        autoreset: bool,
    ) -> PyResult<Self> {
        if n == 0 || scale == 0 {
            return Err(PyValueError::new_err("n and scale must be at least 1"));
        }
        let params = parse_params(&params_toml)
            .map_err(|e| PyValueError::new_err(format!("invalid params: {e}")))?;
        let learner = side_of(&learner)?;
        let mut spec = match opponent {
            Some(name) => {
                let source = opponent::load(&name, plugin_dir.as_deref())
                    .map_err(|e| PyFileNotFoundError::new_err(e.to_string()))?;
                EnvSpec::against(scale, params, learner, entrant(source, &opponent_config))
            }
            None => EnvSpec::both(scale, params),
        };
        spec.record = record;
        let teams = spec.teams().len();
        Ok(PyBatch {
            inner: Mutex::new(Batch::new(n, spec, autoreset)),
            n,
            teams,
            scale: scale as usize,
        })
    }

    /// The teams played from Python, in array order (`"blue"`, `"red"`).
    #[getter]
    fn teams(&self) -> PyResult<Vec<&'static str>> {
        let b = self.lock()?;
        Ok(b.episodes()[0].teams().iter().map(|s| s.as_str()).collect())
    }

    /// Starts match i on seed `seed + i`; returns `{"obs", "alive"}`.
    fn reset<'py>(&self, py: Python<'py>, seed: u64) -> PyResult<Bound<'py, PyDict>> {
        let mut guard = self.lock()?;
        let b: &mut Batch = &mut guard;
        py.detach(|| b.reset(seed)).map_err(episode_err)?;
        self.arrays(py, b, false)
    }

    /// Steps every match with `actions` of shape (n, teams, N, 2), float32, C-contiguous.
    fn step<'py>(
        &self,
        py: Python<'py>,
        actions: PyReadonlyArrayDyn<'py, f32>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let want = [self.n, self.teams, self.scale, ACTION_DIM];
        if actions.shape() != want {
            return Err(PyValueError::new_err(format!(
                "actions must have shape {want:?}, got {:?}",
                actions.shape()
            )));
        }
        let a = actions
            .as_slice()
            .map_err(|_| PyValueError::new_err("actions must be C-contiguous"))?;
        let mut guard = self.lock()?;
        let b: &mut Batch = &mut guard;
        py.detach(|| b.step(a)).map_err(episode_err)?;
        self.arrays(py, b, true)
    }

    /// Writes match i's replay so far (needs `record=True`).
    fn write_replay(&self, i: usize, path: PathBuf) -> PyResult<()> {
        let b = self.lock()?;
        let e = b
            .episodes()
            .get(i)
            .ok_or_else(|| PyValueError::new_err(format!("no match {i}")))?;
        e.write_replay(&path).map_err(episode_err)
    }

    /// The current seed of match i.
    fn seed(&self, i: usize) -> PyResult<u64> {
        let b = self.lock()?;
        b.episodes()
            .get(i)
            .map(|e| e.seed())
            .ok_or_else(|| PyValueError::new_err(format!("no match {i}")))
    }
}

/// The observation layout: version, width and the offsets of its blocks.
#[pyfunction]
fn obs_layout(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("version", obs::OBS_LAYOUT_VERSION)?;
    d.set_item("dim", obs::OBS_DIM)?;
    d.set_item("own", obs::OWN_OFFSET)?;
    d.set_item("goal", obs::GOAL_OFFSET)?;
    d.set_item("counts", obs::COUNT_OFFSET)?;
    d.set_item("allies", obs::ALLY_OFFSET)?;
    d.set_item("enemies", obs::ENEMY_OFFSET)?;
    d.set_item("obstacles", obs::OBSTACLE_OFFSET)?;
    d.set_item("k_allies", obs::K_ALLIES)?;
    d.set_item("k_enemies", obs::K_ENEMIES)?;
    d.set_item("m_obstacles", obs::M_OBSTACLES)?;
    d.set_item("neighbour_features", obs::NEIGHBOUR_FEATURES)?;
    d.set_item("obstacle_features", obs::OBSTACLE_FEATURES)?;
    Ok(d)
}

/// The compiled core of `swarm_arena`.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyBatch>()?;
    m.add_function(wrap_pyfunction!(obs_layout, m)?)?;
    m.add("OBS_DIM", obs::OBS_DIM)?;
    m.add("OBS_LAYOUT_VERSION", obs::OBS_LAYOUT_VERSION)?;
    m.add("ACTION_DIM", ACTION_DIM)?;
    Ok(())
}
