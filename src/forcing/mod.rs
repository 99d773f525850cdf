//! The forcing of a scene: the piston wavemaker ([`paddle`], its motion in [`piston`]), the
//! inflow buffer ([`inflow`]), the volume sources ([`source`]), Manning bed friction
//! ([`friction`]), the sponges ([`sponge`]) and the outlets with the mass budget ([`outlet`]), built with the scene's particles by [`build_forcing`], the one particle builder of
//! `rasterize`, `partition` and `solve`. Their step on the simulation is
//! `solve::forcing_step`.

pub mod drive;
pub mod friction;
pub mod inflow;
pub mod inflow_step;
pub mod outlet;
pub mod paddle;
pub mod piston;
pub mod source;
pub mod sponge;

use crate::math::Vector;
use crate::scene::{build_particles, BuiltScene, Scene};

/// The forcing state of a run.
#[derive(Clone, Debug, Default)]
pub struct Forcing<const D: usize> {
    /// The inflow buffer, if the scene has one.
    pub inflow: Option<inflow::Inflow<D>>,
    /// The wavemaker paddle, if the scene has one.
    pub paddle: Option<paddle::Paddle<D>>,
    /// Damping zones.
    pub sponges: Vec<sponge::Sponge<D>>,
    /// Outlet boxes (lo, hi), m.
    pub outlets: Vec<(Vector<D>, Vector<D>)>,
    /// Manning bed friction, if the scene has it.
    pub friction: Option<friction::Friction<D>>,
    /// Volume sources, if the scene has any.
    pub sources: Option<source::Sources<D>>,
}

/// The particles of a validated scene with its forcing: the wavemaker's paddle is built as one
/// more (last) obstacle, and the inflow buffer's columns are added to the particles.
pub fn build_forcing<const D: usize>(scene: &Scene) -> (BuiltScene<D>, Forcing<D>) {
    let mut with_paddle = scene.clone();
    if let Some(w) = &scene.wavemaker {
        with_paddle.obstacle.push(w.paddle);
    }
    let mut built = build_particles::<D>(&with_paddle);
    let mut forcing = scene_forcing(scene);
    forcing.paddle = paddle::Paddle::from_scene(scene, &built.particles, scene.obstacle.len() + 1);
    forcing.inflow = inflow::Inflow::build(scene, &mut built.particles);
    forcing.sources = source::Sources::build(scene, &built.particles);
    (built, forcing)
}

/// True when the scene's forcing is set up from the whole particle set (a wavemaker paddle,
/// whose particles it marks by id): such a scene is built whole on every rank. An inflow
/// buffer needs only its floor and the particle count, volume sources the count, which a
/// census gives ([`inflow::Inflow::build_on`], [`source::Sources::numbered`]).
pub fn needs_whole_scene(scene: &Scene) -> bool {
    scene.wavemaker.is_some()
}

/// The forcing that needs no particles: bed friction, damping zones and outlets.
pub fn scene_forcing<const D: usize>(scene: &Scene) -> Forcing<D> {
    Forcing {
        friction: friction::Friction::build(scene),
        sponges: sponge::Sponge::from_scene(scene),
        outlets: scene
            .outlet
            .iter()
            .map(|b| {
                (
                    crate::math::from_xyz::<D>(b.lo),
                    crate::math::from_xyz::<D>(b.hi),
                )
            })
            .collect(),
        ..Default::default()
    }
}
