//! Slow-cooling state files: the exact final state of a chain's last finished point, so that a
//! chain resumes where it stopped.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::SweepError;
use crate::config::design::Dimension;
use crate::config::FileError;
use crate::core::math::Linear;
use crate::core::particles::{GrainShape, Particles};
use crate::core::plane::Plane;
use crate::core::scene::Scene;
use crate::core::space::Space;
use crate::core::volume::Volume;
use crate::run::AnyScene;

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
    /// The grains' columns ([`encode`]): 9 in 2D, 13 in 3D.
    pub(crate) particles: Option<Vec<Vec<u64>>>,
    /// The grains' stable ids in column order (absent in older files: `0..N`).
    #[serde(default)]
    pub(crate) ids: Option<Vec<u32>>,
    /// 3 for a 3D bed; absent for 2D (the files of before).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) dimension: Option<usize>,
}

impl ChainState {
    /// The state of `frequency`'s chain after `last_done`, holding the bed `scene` left by the
    /// point at `state_of` (`None`: no bed yet).
    pub(crate) fn of(
        frequency: f64,
        last_done: f64,
        design_hash: String,
        state_of: Option<f64>,
        scene: Option<&AnyScene>,
    ) -> ChainState {
        let (particles, ids, dimension) = match scene {
            Some(AnyScene::Plane(s)) => (
                Some(encode(&s.particles)),
                Some(s.particles.id.clone()),
                None,
            ),
            Some(AnyScene::Volume(s)) => (
                Some(encode(&s.particles)),
                Some(s.particles.id.clone()),
                Some(3),
            ),
            None => (None, None, None),
        };
        ChainState {
            frequency,
            last_done,
            design_hash,
            state_of,
            particles,
            ids,
            dimension,
        }
    }

    /// The stored bed as a scene of `dimension`, its grains of `shape` (the design's); `None`
    /// when it holds none, or none that fits (another dimension, columns of unequal length,
    /// ids of another count).
    pub(crate) fn scene(&self, dimension: Dimension, shape: GrainShape) -> Option<AnyScene> {
        if self.dimension.unwrap_or(2) != dimension.number() as usize {
            return None;
        }
        match dimension {
            Dimension::Two => self
                .particles::<Plane>(shape)
                .map(|p| AnyScene::Plane(Scene::new(p))),
            Dimension::Three => self
                .particles::<Volume>(shape)
                .map(|p| AnyScene::Volume(Scene::new(p))),
        }
    }

    fn particles<S: Space>(&self, shape: GrainShape) -> Option<Particles<S>> {
        let mut p = decode::<S>(self.particles.as_ref()?, shape)?;
        if let Some(ids) = &self.ids {
            if ids.len() != p.len() {
                return None;
            }
            p.id = ids.clone();
        }
        Some(p)
    }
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

/// The columns of `p` as bit patterns: each component of the positions, of the velocities and
/// of the spins (x, y[, z]), then radius, mass, `1/m`, `1/I` (2D: the nine columns of before).
pub(crate) fn encode<S: Space>(p: &Particles<S>) -> Vec<Vec<u64>> {
    fn columns<T: Linear>(v: &[T]) -> impl Iterator<Item = Vec<u64>> + '_ {
        (0..T::COMPONENTS).map(move |k| v.iter().map(|x| x.component(k).to_bits()).collect())
    }
    let b = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
    columns(&p.pos)
        .chain(columns(&p.vel))
        .chain(columns(&p.omega))
        .chain([b(&p.radius), b(&p.mass), b(&p.inv_mass), b(&p.inv_inertia)])
        .collect()
}

fn decode<S: Space>(c: &[Vec<u64>], shape: GrainShape) -> Option<Particles<S>> {
    let (vc, sc) = (
        <S::Vector as Linear>::COMPONENTS,
        <S::Spin as Linear>::COMPONENTS,
    );
    let n = c.first()?.len();
    if c.len() != 2 * vc + sc + 4 || c.iter().any(|v| v.len() != n) {
        return None;
    }
    fn values<T: Linear>(c: &[Vec<u64>], n: usize) -> Vec<T> {
        (0..n)
            .map(|i| T::from_components(|k| f64::from_bits(c[k][i])))
            .collect()
    }
    let f = |v: &[u64]| v.iter().map(|&x| f64::from_bits(x)).collect::<Vec<f64>>();
    let r = 2 * vc + sc;
    Some(Particles {
        pos: values(&c[..vc], n),
        vel: values(&c[vc..2 * vc], n),
        omega: values(&c[2 * vc..r], n),
        radius: f(&c[r]),
        mass: f(&c[r + 1]),
        inv_mass: f(&c[r + 2]),
        inv_inertia: f(&c[r + 3]),
        id: (0..n as u32).collect(),
        shape,
    })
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
