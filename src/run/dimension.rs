//! The run layer in both dimensions. Planning, running, pouring, frames and trajectories are
//! written once, generic over the core's [`Space`](crate::core::space::Space) (2D [`Plane`], 3D
//! [`Volume`]); what the run layer needs of a space beyond the core is [`RunSpace`]. A design
//! picks its space once, here: [`plan`] gives a [`Plan`] in the design's dimension, and a run's
//! output ([`super::RunOutput`]) is the same type in both, its final state an [`AnyScene`].

use crate::config::design::{Damper, Design, Dimension};
use crate::core::container::{Container, Cuboid};
use crate::core::plane::Plane;
use crate::core::scene::Scene;
use crate::core::timestep::TimeStep;
use crate::core::volume::Volume;

use super::error::RunError;
use super::frames::{run_with_frames, FrameRequest, FrameSpace, Frames};
use super::plan::{initial_scene, plan_in, RunPlan};
use super::point::{run, Progress, RunOutput};

/// What the run layer needs of a space: the box of a design, the same box at another height
/// (the pour), and the conversion of its scenes to and from [`AnyScene`].
pub trait RunSpace: FrameSpace {
    /// The dimension as a design names it.
    const DESIGN_DIMENSION: Dimension;
    /// The box of a validated design in this space; `None` when the design is of the other
    /// dimension (a 2D design has no `box_width`, a 3D one has).
    fn container(damper: &Damper) -> Option<Self::Container>;
    /// The same box with its lid at `height` (`None`: open).
    fn with_height(container: &Self::Container, height: Option<f64>) -> Self::Container;
    /// A scene of this space as a scene of either space.
    fn any(scene: Scene<Self>) -> AnyScene;
    /// The scene of this space, if `scene` is one.
    fn scene(scene: AnyScene) -> Option<Scene<Self>>;
}

impl RunSpace for Plane {
    const DESIGN_DIMENSION: Dimension = Dimension::Two;
    fn container(d: &Damper) -> Option<Container> {
        d.box_width.is_none().then_some(Container {
            length: d.box_length,
            height: d.box_height,
        })
    }
    fn with_height(c: &Container, height: Option<f64>) -> Container {
        Container { height, ..*c }
    }
    fn any(scene: Scene<Plane>) -> AnyScene {
        AnyScene::Plane(scene)
    }
    fn scene(scene: AnyScene) -> Option<Scene<Plane>> {
        match scene {
            AnyScene::Plane(s) => Some(s),
            AnyScene::Volume(_) => None,
        }
    }
}

impl RunSpace for Volume {
    const DESIGN_DIMENSION: Dimension = Dimension::Three;
    /// The front and back walls have the wall law (a real pocket's walls are all alike).
    fn container(d: &Damper) -> Option<Cuboid> {
        d.box_width.map(|width| Cuboid {
            length: d.box_length,
            width,
            height: d.box_height,
            front_back_law: None,
        })
    }
    fn with_height(c: &Cuboid, height: Option<f64>) -> Cuboid {
        Cuboid { height, ..*c }
    }
    fn any(scene: Scene<Volume>) -> AnyScene {
        AnyScene::Volume(scene)
    }
    fn scene(scene: AnyScene) -> Option<Scene<Volume>> {
        match scene {
            AnyScene::Volume(s) => Some(s),
            AnyScene::Plane(_) => None,
        }
    }
}

/// A scene of either space: the final state of a run (the start of the next point in slow
/// cooling).
#[derive(Debug, Clone, PartialEq)]
pub enum AnyScene {
    /// A 2D scene.
    Plane(Scene<Plane>),
    /// A 3D scene.
    Volume(Scene<Volume>),
}

impl AnyScene {
    /// The 2D scene, if it is one.
    pub fn as_plane(&self) -> Option<&Scene<Plane>> {
        match self {
            AnyScene::Plane(s) => Some(s),
            AnyScene::Volume(_) => None,
        }
    }

    /// The 3D scene, if it is one.
    pub fn as_volume(&self) -> Option<&Scene<Volume>> {
        match self {
            AnyScene::Volume(s) => Some(s),
            AnyScene::Plane(_) => None,
        }
    }

    /// The scene's dimension.
    pub fn dimension(&self) -> Dimension {
        match self {
            AnyScene::Plane(_) => Dimension::Two,
            AnyScene::Volume(_) => Dimension::Three,
        }
    }
}

/// The plan of a design in its own dimension ([`plan`]).
#[derive(Debug, Clone)]
pub enum Plan {
    /// A 2D design.
    Plane(RunPlan<Plane>),
    /// A 3D design.
    Volume(RunPlan<Volume>),
}

/// `$body` with `$p` bound to the plan of either space (the one place the dimension is matched).
macro_rules! each_space {
    ($plan:expr, $p:ident => $body:expr) => {
        match $plan {
            Plan::Plane($p) => $body,
            Plan::Volume($p) => $body,
        }
    };
}

/// The run plan of `design` in its dimension (`damper.dimension`): see [`plan_in`].
pub fn plan(design: &Design) -> Result<Plan, RunError> {
    match design.damper.dimension() {
        Dimension::Two => plan_in::<Plane>(design).map(Plan::Plane),
        Dimension::Three => plan_in::<Volume>(design).map(Plan::Volume),
    }
}

impl Plan {
    /// The dimension of the design planned.
    pub fn dimension(&self) -> Dimension {
        match self {
            Plan::Plane(_) => Dimension::Two,
            Plan::Volume(_) => Dimension::Three,
        }
    }

    /// The time step and how it was chosen.
    pub fn timestep(&self) -> &TimeStep {
        each_space!(self, p => &p.timestep)
    }

    /// Steps per driving cycle.
    pub fn steps_per_cycle(&self) -> u64 {
        each_space!(self, p => p.steps_per_cycle)
    }

    /// Total steps of the run ([`RunPlan::total_steps`]).
    pub fn total_steps(&self) -> u64 {
        each_space!(self, p => p.total_steps())
    }

    /// The plan continuing a run at `previous_amplitude` [m] ([`RunPlan::continuing`]).
    pub fn continuing(&self, previous_amplitude: f64) -> Plan {
        match self {
            Plan::Plane(p) => Plan::Plane(p.continuing(previous_amplitude)),
            Plan::Volume(p) => Plan::Volume(p.continuing(previous_amplitude)),
        }
    }

    /// The initial state ([`initial_scene`]).
    pub fn initial_scene(&self) -> Result<AnyScene, RunError> {
        match self {
            Plan::Plane(p) => initial_scene(p).map(AnyScene::Plane),
            Plan::Volume(p) => initial_scene(p).map(AnyScene::Volume),
        }
    }

    /// [`run_with_frames`] from the initial state in the plan's space: the run and the frames of
    /// `request`.
    pub fn run_with_frames<P: Progress + ?Sized>(
        &self,
        progress: &mut P,
        request: &FrameRequest,
    ) -> Result<(RunOutput, Frames), RunError> {
        each_space!(self, p => run_with_frames(p, None, progress, request, &mut ()))
    }

    /// Runs the plan from `start` (or its initial state): [`super::run`] in the plan's space. A
    /// start of the other dimension is refused.
    pub fn run<P: Progress + ?Sized>(
        &self,
        start: Option<AnyScene>,
        progress: &mut P,
    ) -> Result<RunOutput, RunError> {
        each_space!(self, p => {
            let start = start.map(|s| in_space(p, s)).transpose()?;
            run(p, start, progress)
        })
    }
}

/// `scene` as a scene of `plan`'s space; a refusal when it is of the other dimension.
pub fn in_space<S: RunSpace>(_plan: &RunPlan<S>, scene: AnyScene) -> Result<Scene<S>, RunError> {
    let design = scene.dimension().number();
    S::scene(scene).ok_or(RunError::Dimension {
        design,
        runs: S::DESIGN_DIMENSION.number(),
    })
}
