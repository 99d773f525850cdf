//! The pressure schemes, one file each over the shared core: EISPH (the method of this
//! project) and the reference schemes ISPH and WCSPH (docs/numerics.md "Pressure schemes").
//! Their interface is [`super::scheme::PressureScheme`], their options `super::options`.

pub mod eisph;
pub mod isph;
pub mod wcsph;
