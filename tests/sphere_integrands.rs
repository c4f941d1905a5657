//! Sphere and hemisphere integrands against quadrature and Parseval.

use mcvar::integrand::sphere::sphere_integrand;
use mcvar::sampler::sphere::SphereDomain;
use mcvar::special::quadrature::gauss_legendre;
use mcvar::special::sph_harm::{Harmonics, ylm_real};
use std::f64::consts::PI;

#[test]
fn cap_coefficients_match_quadrature() {
    // ⟨cap, Y_l^0⟩ = 2π ∫_{x0}^1 P̄_l^0(x) dx by 200-point Gauss–Legendre on
    // [x0, 1] (exact for l ≤ 399), against the closed form's P_F(l)(2l+1).
    for theta in [30.0f64, 60.0, 120.0] {
        let f = sphere_integrand(&format!("cap:theta={theta}"), SphereDomain::Sphere).unwrap();
        let lmax = 150;
        let pf = f.angular_power(lmax);
        let x0 = theta.to_radians().cos();
        let (nodes, weights) = gauss_legendre(200);
        let mut h = Harmonics::new(lmax);
        let mut c = vec![0.0; lmax + 1];
        for (x, w) in nodes.iter().zip(&weights) {
            let t = x0 + (1.0 - x0) * (x + 1.0) / 2.0;
            h.at(&[(1.0 - t * t).sqrt(), 0.0, t]);
            for (l, cl) in c.iter_mut().enumerate() {
                *cl += 2.0 * PI * w * (1.0 - x0) / 2.0 * h.p(l, 0);
            }
        }
        for l in 0..=lmax {
            let q = c[l] * c[l] / (2 * l + 1) as f64;
            assert!(
                (q - pf[l]).abs() < 1e-14 * pf[0],
                "θ0 = {theta}, l = {l}: {q} vs {}",
                pf[l]
            );
        }
        assert!((f.integral() - 2.0 * PI * (1.0 - x0)).abs() < 1e-15);
    }
}

#[test]
fn cap_parseval_within_the_tail_bound() {
    // Σ_{l=1}^{L}(2l+1)P_F(l) approaches ∫F² − (∫F)²/4π from below; the
    // remainder must be within the Bernstein tail bound, and not far under it.
    for (domain, spec) in [
        (SphereDomain::Sphere, "cap:theta=60"),
        (SphereDomain::Hemisphere, "cap:theta=60"),
        (SphereDomain::Sphere, "cap:theta=150"),
    ] {
        let f = sphere_integrand(spec, domain).unwrap();
        let lmax = 20000;
        let pf = f.angular_power(lmax);
        let partial: f64 = pf
            .iter()
            .enumerate()
            .skip(1)
            .map(|(l, p)| (2 * l + 1) as f64 * p)
            .sum();
        let rest = f.spectral_energy() - partial;
        let bound = f.tail_bound(lmax);
        assert!(
            rest >= -1e-12 && rest <= bound,
            "{spec} on {domain:?}: rest {rest:e}, bound {bound:e}"
        );
        assert!(
            bound < 20.0 * rest,
            "{spec}: bound {bound:e} loose against {rest:e}"
        );
    }
}

#[test]
fn hemisphere_cap_energy_is_of_its_even_extension() {
    // F_e = cap + antipodal cap: ∫F_e² − (∫F_e)²/4π with ∫F_e = 2A.
    let f = sphere_integrand("cap:theta=45", SphereDomain::Hemisphere).unwrap();
    let a = 2.0 * PI * (1.0 - 45f64.to_radians().cos());
    assert!((f.spectral_energy() - (2.0 * a - (2.0 * a).powi(2) / (4.0 * PI))).abs() < 1e-14);
    let pf = f.angular_power(9);
    assert!(
        pf.iter().skip(1).step_by(2).all(|&p| p == 0.0),
        "odd degrees vanish"
    );
}

#[test]
fn sh_integrand_is_orthonormal_by_quadrature() {
    // ∫Y_4^0 = 0 and ∫Y_4^0² = 1 by 10 Gauss–Legendre nodes × 20 φ points (exact for degree 8).
    let f = sphere_integrand("sh", SphereDomain::Sphere).unwrap();
    let (nodes, weights) = gauss_legendre(10);
    let (mut s1, mut s2) = (0.0, 0.0);
    for (x, w) in nodes.iter().zip(&weights) {
        for k in 0..20 {
            let phi = 2.0 * PI * k as f64 / 20.0;
            let s = (1.0 - x * x).sqrt();
            let v = f.value(&[s * phi.cos(), s * phi.sin(), *x]);
            s1 += w * v * 2.0 * PI / 20.0;
            s2 += w * v * v * 2.0 * PI / 20.0;
        }
    }
    assert!(s1.abs() < 1e-14 && (s2 - 1.0).abs() < 1e-14, "{s1} {s2}");
    assert_eq!(f.angular_power(6)[4], 1.0 / 9.0);
    assert!((ylm_real(4, 0, &[0.0, 0.0, 1.0]) - 3.0 / (4.0 * PI).sqrt()).abs() < 1e-15);
}

#[test]
fn bad_sphere_integrands_are_errors() {
    for (spec, domain) in [
        ("cap:theta=0", SphereDomain::Sphere),
        ("cap:theta=180", SphereDomain::Sphere),
        ("cap:theta=-5", SphereDomain::Sphere),
        ("cap:theta=100", SphereDomain::Hemisphere),
        ("sh:l=3", SphereDomain::Hemisphere),
        ("sh:l=4,m=5", SphereDomain::Sphere),
        ("sh:l=2.5", SphereDomain::Sphere),
        ("disk", SphereDomain::Sphere),
    ] {
        assert!(sphere_integrand(spec, domain).is_err(), "{spec}");
    }
}
