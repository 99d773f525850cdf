//! Reference schemes: WCSPH hydrostatics and its dam-break front against EISPH.

use runup::sph::scheme::SchemeKind;
use runup::verify::{run_case, Case, VerifyOptions};

mod common;

use common::assert_tolerances;

fn opts(scheme: SchemeKind, spacing: Option<f64>) -> VerifyOptions {
    VerifyOptions {
        scheme,
        spacing,
        ..Default::default()
    }
}

/// WCSPH in the 40-d tank against the EISPH case's tolerances: L2 (1.3 %), bottom pressure,
/// spurious speed and walls are met; an expected failure of the volume drift, 0.502 % against
/// ≤ 0.5 % (the continuity density drifts).
#[test]
fn wcsph_hydrostatic_2d_meets_all_but_the_volume_tolerance() {
    let r = run_case(Case::Hydrostatic2d, &opts(SchemeKind::Wcsph, None)).unwrap();
    assert_eq!(r.scheme, "wcsph");
    assert_tolerances(&r, &["volume_drift"]);
}

#[test]
fn wcsph_and_eisph_fronts_agree_on_the_dam_break() {
    let d = Some(runup::verify::cases::KO_L / 20.0);
    let e = run_case(Case::DambreakKo2d, &opts(SchemeKind::Eisph, d)).unwrap();
    let w = run_case(Case::DambreakKo2d, &opts(SchemeKind::Wcsph, d)).unwrap();
    let (fe, fw) = (e.metrics["front_rms_ko"], w.metrics["front_rms_ko"]);
    assert_tolerances(&w, &[]);
    // Both lead the experiment by about the same amount (largest lead within 5 points).
    let (le, lw) = (
        e.metrics["front_max_lead_ko"],
        w.metrics["front_max_lead_ko"],
    );
    assert!((le - lw).abs() < 0.05, "leads {le} vs {lw}");
    assert!((fe - fw).abs() / fe < 0.15, "front RMS {fe} vs {fw}");
}
