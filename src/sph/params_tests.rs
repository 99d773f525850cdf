//! Unit tests of the scheme parameters.

use super::*;

#[test]
fn alpha_limit_matches_spec_prefactors() {
    let p = SchemeParams {
        kernel: Some(KernelKind::CubicSpline),
        ..Default::default()
    };
    let d = 0.01;
    let h = 1.2 * d;
    // 2-D: ≈ 0.6 (h/H)², 3-D: ≈ 0.49 (h/H)².
    let a2 = p.alpha_limit(d, 2, 40.0 * d) / (h / (40.0 * d)).powi(2);
    let a3 = p.alpha_limit(d, 3, 40.0 * d) / (h / (40.0 * d)).powi(2);
    assert!((a2 - 0.60).abs() < 0.02, "{a2}");
    assert!((a3 - 0.49).abs() < 0.02, "{a3}");
}

#[test]
fn alpha_above_limit_is_refused_by_name() {
    let p = SchemeParams {
        alpha: Some(1e-2),
        ..Default::default()
    };
    let err = p.resolve_alpha(0.01, 2, 0.4).unwrap_err();
    assert!(matches!(err, ParamError::AlphaAboveLimit { .. }));
    assert!(err.to_string().contains("alpha_max"));
    let warn = SchemeParams {
        alpha_policy: AlphaPolicy::Warn,
        ..p.clone()
    };
    assert_eq!(warn.resolve_alpha(0.01, 2, 0.4), Ok(1e-2));
    // Shallow water admits the same α (docs/numerics.md "Source term and α": 10 d deep → α_max ≈
    // 8.7e-3 … 1e-2).
    assert!(p.resolve_alpha(0.01, 2, 0.05).is_ok());
}

#[test]
fn bad_values_are_named() {
    let p = SchemeParams {
        beta: Some(1.5),
        ..Default::default()
    };
    assert!(matches!(
        p.validate(),
        Err(ParamError::OutOfRange { name: "beta", .. })
    ));
}
