//! Lattice generation: container walls (one wall layer + dummy layers), hollow obstacles, and
//! fluid on the same lattice, with optional hydrostatic pressure ([`super::walk`]); plane
//! beaches (wall and dummy layers on the slope), a terrain floor (the rasterizer's column pass,
//! walked a row at a time by [`super::rows`]) and an initial solitary wave ([`super::shore`]).

use super::shore::Shore;
use super::sink::Sink;
use super::walk::Walk;
use crate::math::Vector;
use crate::particles::{ParticleKind, ParticleSet};
use crate::scene::Scene;
use crate::sph::boundary::{Solid, SolidGeometry};

/// Particles plus the solid geometry for non-penetration.
#[derive(Debug)]
pub struct BuiltScene<const D: usize> {
    /// All particles.
    pub particles: ParticleSet<D>,
    /// Solids for the signed-distance test.
    pub geometry: SolidGeometry<D>,
}

/// Builds the particles of a validated scene in `D` dimensions.
pub fn build_particles<const D: usize>(scene: &Scene) -> BuiltScene<D> {
    build_into(scene, Sink::all())
}

/// Builds the particles of a validated scene that `keep` accepts (by position, kind and
/// identifier), each with the identifier it has in the whole scene.
pub fn build_particles_where<const D: usize>(
    scene: &Scene,
    keep: &mut dyn FnMut(&Vector<D>, ParticleKind, u32) -> bool,
) -> BuiltScene<D> {
    build_into(scene, Sink::new(keep))
}

fn build_into<const D: usize>(scene: &Scene, mut ps: Sink<D>) -> BuiltScene<D> {
    let walk = Walk::<D>::new(scene);
    let mut shore = Shore::<D>::new(scene);
    if shore.replaces_floor() {
        super::counts::walk_terrain(&walk, &mut shore, &mut ps);
    } else {
        // Odometer over the index box, x fastest, then y, then z: the identifiers' order.
        let mut idx = walk.lo_i;
        'walk: loop {
            walk.visit(&shore, &idx, &mut ps);
            let mut k = 0;
            loop {
                if k == D {
                    break 'walk;
                }
                idx[k] += 1;
                if idx[k] < walk.hi_i[k] {
                    break;
                }
                idx[k] = walk.lo_i[k];
                k += 1;
            }
        }
        shore.push_beaches(&mut ps, walk.rho0);
    }
    finish(ps.ps, walk.tlo, walk.thi, walk.obstacles, shore.solids())
}

pub(super) fn finish<const D: usize>(
    particles: ParticleSet<D>,
    lo: Vector<D>,
    hi: Vector<D>,
    obstacles: Vec<(Vector<D>, Vector<D>)>,
    extra: Vec<Solid<D>>,
) -> BuiltScene<D> {
    // Obstacles first: a wavemaker's paddle is found as the last obstacle.
    let mut solids = vec![Solid::Container { lo, hi }];
    solids.extend(
        obstacles
            .into_iter()
            .map(|(lo, hi)| Solid::Block { lo, hi }),
    );
    solids.extend(extra);
    BuiltScene {
        particles,
        geometry: SolidGeometry {
            solids,
            moving: None,
        },
    }
}
