//! Reference schemes of issue 3: WCSPH hydrostatics and its dam-break front against EISPH.

use runup::sph::scheme::SchemeKind;
use runup::verify::{run_case, Case, VerifyOptions};

fn opts(scheme: SchemeKind, spacing: Option<f64>) -> VerifyOptions {
    VerifyOptions {
        scheme,
        spacing,
        ..Default::default()
    }
}

#[test]
fn wcsph_hydrostatic_2d_within_three_percent() {
    let r = run_case(Case::Hydrostatic2d, &opts(SchemeKind::Wcsph, None)).unwrap();
    assert_eq!(r.scheme, "wcsph");
    let m = &r.metrics;
    assert!(m["pressure_l2"] < 0.03, "WCSPH L2 {}", m["pressure_l2"]);
    assert!(m["spurious_speed_over_sqrt_gh"] < 0.05);
    assert_eq!(m["particles_inside_wall"], 0.0);
}

#[test]
fn wcsph_and_eisph_fronts_agree_on_the_dam_break() {
    let d = Some(runup::verify::cases::KO_L / 20.0);
    let e = run_case(Case::DambreakKo2d, &opts(SchemeKind::Eisph, d)).unwrap();
    let w = run_case(Case::DambreakKo2d, &opts(SchemeKind::Wcsph, d)).unwrap();
    let (fe, fw) = (e.metrics["front_rms_ko"], w.metrics["front_rms_ko"]);
    assert!(fw <= 0.35, "WCSPH front RMS {fw}");
    // Both lead the experiment by about the same amount (largest lead within 5 points).
    let (le, lw) = (
        e.metrics["front_max_lead_ko"],
        w.metrics["front_max_lead_ko"],
    );
    assert!((le - lw).abs() < 0.05, "leads {le} vs {lw}");
    assert!((fe - fw).abs() / fe < 0.15, "front RMS {fe} vs {fw}");
}
