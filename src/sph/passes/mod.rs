//! The passes over a particle's neighbours that every scheme shares beside `core.rs`: the
//! kernel terms in vector lanes (`pair_block`), the predictor, the corrector with the
//! optional shifting, and the wall-pressure stencil (docs/numerics.md "One EISPH step").

pub mod corrector;
pub mod pair_block;
pub mod predictor;
pub mod wall_stencil;
