//! The fast model of the porcine scene against the full FE model across a
//! box spanning 33× in zonular modulus (release, ignored in the normal
//! suite: `cargo test --release -p overshoot-core -- --ignored fast_model`).

use std::time::Instant;

use super::fast::{FastModel, KeyRange, halton, training_scenes};
use super::request::ForwardRequest;
use super::run::run_forward;
use crate::fsi::NoControl;
use crate::fsi::reduced::parametric::ParametricOptions;
use crate::scene::Scene;
use crate::scene::keys::set_si;
use crate::study::history_deviation::{CameraSampling, pose_deviation};

fn porcine_box() -> Vec<KeyRange> {
    let r = |key: &str, lo_si: f64, hi_si: f64, log: bool| KeyRange {
        key: key.into(),
        lo_si,
        hi_si,
        log,
    };
    vec![
        r("zonules.youngs_modulus", 30e3, 1e6, true),
        r("zonules.pretension", 0.0, 20e3, false),
        r("damping.points[1].value", 2.0, 50.0, true),
        r("damping.points[3].value", 100.0, 800.0, true),
    ]
}

#[test]
#[ignore = "slow: the fast model build and 5 full FE porcine runs (282 s in release under load 3–4)"]
fn fast_model_follows_the_full_fe_model_across_the_porcine_box() {
    let base = Scene::porcine_default();
    let ranges = porcine_box();
    let training = training_scenes(&base, &ranges, 6).unwrap();
    let request = ForwardRequest::new(base.clone());
    let clock = Instant::now();
    let fast = FastModel::build(
        &request,
        &training,
        &ParametricOptions::default(),
        &NoControl,
    )
    .unwrap();
    let build_s = clock.elapsed().as_secs_f64();
    println!("build {build_s:.2} s: {:?}", fast.parametric().build);
    let mut worst = 0.0f64;
    let mut moduli = Vec::new();
    for k in 0..5 {
        // points away from the training sequence (indices 40…)
        let mut u = halton(40 + 7 * k, ranges.len());
        // the modulus across the box: 27× between the extremes
        u[0] = [0.03, 0.97, 0.5, 0.25, 0.75][k];
        let mut scene = base.clone();
        for (r, &x) in ranges.iter().zip(&u) {
            let v = if r.log {
                r.lo_si * (r.hi_si / r.lo_si).powf(x)
            } else {
                r.lo_si + (r.hi_si - r.lo_si) * x
            };
            scene = set_si(&scene, &r.key, v).unwrap();
        }
        moduli.push(scene.zonules.youngs_modulus.si());
        let c = Instant::now();
        let motion = fast.motion(&scene).unwrap();
        let eval_s = c.elapsed().as_secs_f64();
        let full =
            run_forward(&ForwardRequest::new(scene.clone()), &NoControl, &mut |_| {}).unwrap();
        full.completed().unwrap();
        let fast_pose = motion.lens_poses();
        let dev = pose_deviation(
            &fast_pose,
            &full.output.lens_pose,
            CameraSampling::default(),
        )
        .unwrap();
        println!(
            "E {:.1} kPa, s {:.1} kPa: eval {:.1} ms; {dev:?}",
            scene.zonules.youngs_modulus.si() * 1e-3,
            scene.zonules.pretension.si() * 1e-3,
            eval_s * 1e3
        );
        worst = worst
            .max(dev.dec_camera)
            .max(dev.tilt_camera)
            .max(dev.eq4_camera);
    }
    let spread = moduli.iter().cloned().fold(0.0, f64::max)
        / moduli.iter().cloned().fold(f64::INFINITY, f64::min);
    println!(
        "worst camera deviation {:.3} %, modulus spread {spread:.1}×",
        worst * 100.0
    );
    assert!(
        spread >= 20.0,
        "the test points span only {spread:.1}× in modulus"
    );
    assert!(worst <= 0.02, "worst camera deviation {worst}");
}
