//! What the maps of a run say about where they are: the DEM's CRS and the run's offset, and
//! the buildings to outline.

use crate::scene::Scene;

/// Georeferencing and buildings of a lab scene's maps: local = map coordinates, the terrain
/// raster's CRS, the obstacles' plans as footprints.
pub fn scene_maps(scene: &Scene) -> crate::io::hazard_h5::MapMeta {
    use crate::hazard::summary::Footprint;
    let mut buildings: Vec<Footprint> = scene
        .obstacle
        .iter()
        .enumerate()
        .map(|(k, b)| Footprint {
            name: format!("obstacle {k}"),
            ring: vec![
                [b.lo[0], b.lo[1]],
                [b.hi[0], b.lo[1]],
                [b.hi[0], b.hi[1]],
                [b.lo[0], b.hi[1]],
            ],
        })
        .collect();
    let terrain = scene.terrain.as_ref();
    for b in terrain
        .and_then(|t| t.footprints.as_deref())
        .map_or(&[][..], |v| &v[..])
    {
        for (k, p) in b.polygon.0.iter().enumerate() {
            buildings.push(Footprint {
                name: if k == 0 {
                    b.label.clone()
                } else {
                    format!("{} part {k}", b.label)
                },
                ring: p.exterior().points().map(|q| [q.x(), q.y()]).collect(),
            });
        }
    }
    for b in terrain
        .and_then(|t| t.raised.as_deref())
        .map_or(&[][..], |r| &r.blocks[..])
    {
        buildings.push(Footprint {
            name: b.label.clone(),
            ring: b.ring.clone(),
        });
    }
    crate::io::hazard_h5::MapMeta {
        offset: scene.origin,
        crs_wkt: terrain.and_then(|t| t.crs_wkt.clone()).unwrap_or_default(),
        buildings,
        dim: scene.dim,
    }
}
