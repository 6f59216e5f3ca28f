//! Slow-cooling state files: the exact final state of a chain's last finished point, so that a
//! chain resumes where it stopped.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::SweepError;
use crate::config::FileError;
use crate::core::math::Vec2;
use crate::core::particles::{GrainShape, Particles};

/// The exact final state of a chain's last finished point (floats as their bit patterns).
#[derive(Debug, Serialize, Deserialize)]
pub(crate) struct ChainState {
    pub(crate) frequency: f64,
    /// The last point of the chain that has its results line.
    pub(crate) last_done: f64,
    /// Its design fingerprint.
    pub(crate) design_hash: String,
    /// `Aω` of the point whose final state `particles` is (differs from `last_done` when that
    /// point failed); `None`: no state yet (all points so far failed).
    pub(crate) state_of: Option<f64>,
    pub(crate) particles: Option<[Vec<u64>; 9]>,
    /// The grains' stable ids in column order (absent in older files: `0..N`).
    #[serde(default)]
    pub(crate) ids: Option<Vec<u32>>,
}

/// Folder of the slow-cooling states of a results file: `<output>.states/`.
pub fn states_dir(output: &Path) -> PathBuf {
    let mut s = output.as_os_str().to_owned();
    s.push(".states");
    PathBuf::from(s)
}

pub(crate) fn state_path(output: &Path, frequency: f64) -> PathBuf {
    states_dir(output).join(format!("f-{frequency:?}.json"))
}

pub(crate) fn encode(p: &Particles) -> [Vec<u64>; 9] {
    let b = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
    [
        p.pos.iter().map(|v| v.x.to_bits()).collect(),
        p.pos.iter().map(|v| v.y.to_bits()).collect(),
        p.vel.iter().map(|v| v.x.to_bits()).collect(),
        p.vel.iter().map(|v| v.y.to_bits()).collect(),
        b(&p.omega),
        b(&p.radius),
        b(&p.mass),
        b(&p.inv_mass),
        b(&p.inv_inertia),
    ]
}

fn decode(c: &[Vec<u64>; 9], shape: GrainShape) -> Option<Particles> {
    let n = c[0].len();
    if c.iter().any(|v| v.len() != n) {
        return None;
    }
    let f = |v: &[u64]| v.iter().map(|&x| f64::from_bits(x)).collect::<Vec<f64>>();
    let pair = |x: &[u64], y: &[u64]| {
        x.iter()
            .zip(y)
            .map(|(&a, &b)| Vec2::new(f64::from_bits(a), f64::from_bits(b)))
            .collect()
    };
    Some(Particles {
        pos: pair(&c[0], &c[1]),
        vel: pair(&c[2], &c[3]),
        omega: f(&c[4]),
        radius: f(&c[5]),
        mass: f(&c[6]),
        inv_mass: f(&c[7]),
        inv_inertia: f(&c[8]),
        id: (0..n as u32).collect(),
        shape,
    })
}

/// The decoded state with its stored ids, if they fit; its grains of `shape` (the design's).
pub(crate) fn decode_state(state: &ChainState, shape: GrainShape) -> Option<Particles> {
    let mut p = decode(state.particles.as_ref()?, shape)?;
    if let Some(ids) = &state.ids {
        if ids.len() != p.len() {
            return None;
        }
        p.id = ids.clone();
    }
    Some(p)
}

pub(crate) fn write_state(path: &Path, state: &ChainState) -> Result<(), SweepError> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(FileError::write(dir))?;
    }
    let tmp = path.with_extension("json.tmp");
    let text = serde_json::to_string(state).map_err(|e| SweepError::Results {
        path: path.to_path_buf(),
        reason: format!("cannot encode the chain state: {e}"),
    })?;
    std::fs::write(&tmp, text).map_err(FileError::write(&tmp))?;
    Ok(std::fs::rename(&tmp, path).map_err(FileError::write(path))?)
}

pub(crate) fn read_state(path: &Path) -> Option<ChainState> {
    serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()
}
