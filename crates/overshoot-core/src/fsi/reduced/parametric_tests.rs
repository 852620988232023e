//! The fast parametric model against the full solver: the toy eye in the
//! normal suite, the porcine scene across a 20× box in release
//! (`cargo test --release -p overshoot-core -- --ignored parametric`).

use crate::fsi::params::{FsiParams, Material, RegionPrestress};
use crate::fsi::rotation::RotationProfile;
use crate::fsi::{FsiSolver, NoControl};
use crate::study::history_deviation::{CameraSampling, pose_deviation};

use super::parametric::{ParameterBox, ParametricModel, ParametricOptions, ParametricPoint};
use super::tests::damped_toy_eye;
use crate::model::fast::halton;

/// A point of `bounds` from unit coordinates `u` (modulus log-uniform,
/// pretension uniform, the damping curve's values scaled log-uniformly).
pub(crate) fn point_from_unit(
    u: &[f64],
    bounds: &ParameterBox,
    base_damping: &[(f64, f64)],
    rotation: &RotationProfile,
) -> ParametricPoint {
    let (e0, e1) = bounds.zonule_modulus_pa;
    let (s0, s1) = bounds.zonule_pretension_pa;
    let (c0, c1) = bounds.damping_pa_s;
    let scale = (c0.max(1e-3) / 5.0).max(0.2) * (5.0f64).powf(2.0 * u[2]);
    ParametricPoint {
        zonule_modulus_pa: e0 * (e1 / e0).powf(u[0]),
        zonule_pretension_pa: s0 + (s1 - s0) * u[1],
        damping_points: base_damping
            .iter()
            .map(|&(t, c)| (t, (c * scale).clamp(c0, c1)))
            .collect(),
        rotation: rotation.clone(),
    }
}

/// `params` at `point` for the full solver.
fn full_params(params: &FsiParams, point: &ParametricPoint, zonules: &str) -> FsiParams {
    let mut p = params.clone();
    for r in &mut p.regions {
        if r.region == zonules
            && let Material::Solid { young_pa, .. } = &mut r.material
        {
            *young_pa = point.zonule_modulus_pa;
        }
    }
    p.prestress = if point.zonule_pretension_pa > 0.0 {
        vec![RegionPrestress {
            region: zonules.into(),
            stress_pa: point.zonule_pretension_pa,
        }]
    } else {
        Vec::new()
    };
    if let Some(d) = p.damping.as_mut() {
        d.control_points = point.damping_points.clone();
    }
    p.rotation = point.rotation.clone();
    p
}

/// The toy eye's box, its training points and the fast model built on them.
struct ToyBox {
    mesh: crate::mesh::TriMesh,
    params: FsiParams,
    bounds: ParameterBox,
    /// The scene's damping control points.
    base: Vec<(f64, f64)>,
    training: Vec<ParametricPoint>,
    model: ParametricModel,
}

/// [`ToyBox`] with `n_training` Halton training points.
fn toy_box_model(n_training: usize) -> ToyBox {
    let (mesh, params) = damped_toy_eye();
    let bounds = ParameterBox {
        zonule_modulus_pa: (200e3, 4e6),
        zonule_pretension_pa: (0.0, 20e3),
        damping_pa_s: (2.0, 800.0),
    };
    let base = params.damping.as_ref().unwrap().control_points.clone();
    let training: Vec<ParametricPoint> = (0..n_training)
        .map(|k| point_from_unit(&halton(k, 3), &bounds, &base, &params.rotation))
        .collect();
    let model = ParametricModel::build(
        &mesh,
        &params,
        &["zonules".to_string()],
        &bounds,
        &training,
        &ParametricOptions::default(),
        &NoControl,
    )
    .unwrap();
    ToyBox {
        mesh,
        params,
        bounds,
        base,
        training,
        model,
    }
}

/// Measured: see the println.
#[test]
fn the_fast_model_follows_the_full_solver_across_a_box_on_the_toy_eye() {
    let ToyBox {
        mesh,
        params,
        bounds,
        base,
        training,
        model,
    } = toy_box_model(6);
    println!("build: {:?}", model.build);
    // the output-verified truncation: fewer dimensions than the energy
    // tolerance keeps, every candidate reported, the kept one within the
    // tolerance at the training and validation points
    let b = &model.build;
    let tol = ParametricOptions::default().output_tolerance;
    assert!(b.dimension <= b.energy_dimension, "{b:?}");
    assert!(b.validation_points > 0 && !b.truncation.is_empty(), "{b:?}");
    let kept = b.truncation.iter().find(|s| s.dimension == b.dimension);
    assert!(
        kept.is_some_and(|s| s.worst_deviation <= tol) || b.dimension == b.energy_dimension,
        "{b:?}"
    );
    for k in [20, 27] {
        let point = point_from_unit(&halton(k, 3), &bounds, &base, &params.rotation);
        let fast = model.evaluate_quiet(&point).unwrap();
        let mut full = FsiSolver::new(&mesh, full_params(&params, &point, "zonules")).unwrap();
        let reference = full.run(&NoControl, &mut |_| {}).unwrap();
        let dev = pose_deviation(
            &fast.lens_pose,
            &reference.lens_pose,
            CameraSampling::default(),
        )
        .unwrap();
        println!("point {point:?}: {dev:?}");
        assert_eq!(fast.lens_pose.len(), reference.lens_pose.len());
        assert!(
            dev.dec_camera < 0.02 && dev.tilt_camera < 0.02,
            "point {k}: {dev:?}"
        );
    }
    // outside the box: refused by name
    let mut outside = training[0].clone();
    outside.zonule_modulus_pa = 10e6;
    let e = model.evaluate_quiet(&outside).unwrap_err().to_string();
    assert!(e.contains("zonules.youngs_modulus"), "{e}");
}

/// The build is the same on one thread and on two (its Krylov levels and
/// its training, validation and truncation runs are spread over threads
/// with results in order): the same dimension and bit-identical poses.
#[test]
fn the_build_is_bit_identical_on_one_and_two_threads() {
    let (mesh, params) = damped_toy_eye();
    let bounds = ParameterBox {
        zonule_modulus_pa: (200e3, 4e6),
        zonule_pretension_pa: (0.0, 20e3),
        damping_pa_s: (2.0, 800.0),
    };
    let base = params.damping.as_ref().unwrap().control_points.clone();
    let training: Vec<ParametricPoint> = (0..4)
        .map(|k| point_from_unit(&halton(k, 3), &bounds, &base, &params.rotation))
        .collect();
    let point = point_from_unit(&halton(20, 3), &bounds, &base, &params.rotation);
    let run = |threads: usize| {
        let opts = ParametricOptions {
            threads,
            ..ParametricOptions::default()
        };
        let model = ParametricModel::build(
            &mesh,
            &params,
            &["zonules".to_string()],
            &bounds,
            &training,
            &opts,
            &NoControl,
        )
        .unwrap();
        (
            model.dimension(),
            model.evaluate_quiet(&point).unwrap().lens_pose,
        )
    };
    let (r1, p1) = run(1);
    let (r2, p2) = run(2);
    assert_eq!(r1, r2);
    assert_eq!(p1.len(), p2.len());
    for (a, b) in p1.iter().zip(&p2) {
        assert_eq!(a.dec_mm.to_bits(), b.dec_mm.to_bits(), "{a:?} {b:?}");
        assert_eq!(a.tilt_deg.to_bits(), b.tilt_deg.to_bits(), "{a:?} {b:?}");
    }
}

/// The fast model's lens history is a smooth function of the damping:
/// every damping value of a 0.2 %-step scan moves it by about the same
/// amount, with second differences far below the first. The tolerance
/// band of the full solver refactorises at steps chosen by a comparison
/// and made the porcine trace jump where a switch moved by one step
/// (`modal_damping`); a fit's finite differences and profiles need this.
#[test]
fn the_fast_models_history_is_smooth_in_the_damping() {
    let ToyBox {
        training, model, ..
    } = toy_box_model(4);
    // C_min (the second of Table 3's points) alone: scaling every point
    // together would keep the band's switching steps where they are
    let histories: Vec<Vec<f64>> = (0..=40)
        .map(|k| {
            let mut point = training[0].clone();
            point.damping_points[1].1 = 5.0 * 1.002f64.powi(k);
            let out = model.evaluate_quiet(&point).unwrap();
            out.lens_pose.iter().map(|p| p.dec_mm).collect()
        })
        .collect();
    let rms = |f: &dyn Fn(usize) -> f64, n: usize| {
        ((0..n).map(|i| f(i).powi(2)).sum::<f64>() / n as f64).sqrt()
    };
    let n = histories[0].len();
    let first: Vec<f64> = histories
        .windows(2)
        .map(|w| rms(&|i| w[1][i] - w[0][i], n))
        .collect();
    let second: Vec<f64> = histories
        .windows(3)
        .map(|w| rms(&|i| w[2][i] - 2.0 * w[1][i] + w[0][i], n))
        .collect();
    let show = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:.2e}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    println!(
        "first differences {}\nsecond differences {}",
        show(&first),
        show(&second)
    );
    let smallest_first = first.iter().copied().fold(f64::INFINITY, f64::min);
    let worst_second = second.iter().copied().fold(0.0, f64::max);
    assert!(smallest_first > 0.0, "the damping must move the history");
    assert!(
        worst_second < 0.05 * smallest_first,
        "not smooth: second difference {worst_second:e} against first {smallest_first:e}"
    );
}

/// The stiffness-only assembly of the slopes gives the full assembly's
/// solid stiffness, pressure mass and solid divergence rows bit for bit,
/// and leaves the fluid and mass operators empty.
#[test]
fn the_solid_stiffness_assembly_is_the_full_ones_solid_part() {
    use crate::fem::space::P2Space;
    use crate::fsi::operators::Operators;
    let (mesh, mut params) = damped_toy_eye();
    params.prestress = vec![RegionPrestress {
        region: "zonules".into(),
        stress_pa: 5e3,
    }];
    let full = Operators::assemble(&mesh, &params, P2Space::new(&mesh)).unwrap();
    let part = Operators::assemble_solid_stiffness(&mesh, &params, P2Space::new(&mesh)).unwrap();
    for (f, p) in [(&full.stiff, &part.stiff), (&full.pmass, &part.pmass)] {
        assert_eq!((&f.row_ptr, &f.col), (&p.row_ptr, &p.col));
        assert!(
            f.val
                .iter()
                .zip(&p.val)
                .all(|(a, b)| a.to_bits() == b.to_bits())
        );
    }
    assert!(!full.stiff.val.is_empty() && !full.visc.val.is_empty());
    assert!(part.mass.val.is_empty() && part.visc.val.is_empty() && part.damp.val.is_empty());
    for q in (0..full.n_p).filter(|&q| full.p_solid[q]) {
        let (a, b) = (
            full.div.row_ptr[q]..full.div.row_ptr[q + 1],
            part.div.row_ptr[q]..part.div.row_ptr[q + 1],
        );
        assert_eq!(full.div.col[a.clone()], part.div.col[b.clone()], "row {q}");
        assert_eq!(full.div.val[a], part.div.val[b], "row {q}");
    }
}

/// The zonule-only assembly of the slopes: two of them at different
/// zonular moduli (and pretensions) differ as the whole solid stiffness
/// does — stiffness and condensed volumetric part — while holding only the
/// zonules' elements and pressure unknowns.
#[test]
fn the_zonule_assemblies_differ_as_the_whole_stiffness_does() {
    use super::project::project_stiffness;
    use crate::fem::space::P2Space;
    use crate::fsi::operators::Operators;
    use nalgebra::DMatrix;
    let (mesh, params) = damped_toy_eye();
    let zonules = vec!["zonules".to_string()];
    let regions = vec![mesh.region_index("zonules").unwrap()];
    let n2 = 2 * Operators::assemble(&mesh, &params, P2Space::new(&mesh))
        .unwrap()
        .n_v;
    // a few smooth, fixed test directions as the basis rows
    let vt = DMatrix::<f64>::from_fn(3, n2, |j, i| ((i * (j + 3)) as f64 * 0.013).sin());
    let whole = |e: f64, s: f64| {
        let p = super::parametric::with_zonules(&params, &zonules, e, s);
        let ops = Operators::assemble_solid_stiffness(&mesh, &p, P2Space::new(&mesh)).unwrap();
        project_stiffness(&ops, &vt).unwrap().k
    };
    let zonule = |e: f64, s: f64| {
        let p = super::parametric::with_zonules(&params, &zonules, e, s);
        let ops =
            Operators::assemble_region_stiffness(&mesh, &p, P2Space::new(&mesh), &regions).unwrap();
        let solid_dofs = ops.p_solid.iter().filter(|&&b| b).count();
        (project_stiffness(&ops, &vt).unwrap().k, solid_dofs)
    };
    let (z0, n_zonule_p) = zonule(200e3, 1e3);
    let (z1, _) = zonule(800e3, 1e3);
    let (z2, _) = zonule(200e3, 9e3);
    let w0 = whole(200e3, 1e3);
    let full_ops = Operators::assemble(&mesh, &params, P2Space::new(&mesh)).unwrap();
    let n_solid_p = full_ops.p_solid.iter().filter(|&&b| b).count();
    assert!(
        0 < n_zonule_p && n_zonule_p < n_solid_p,
        "{n_zonule_p} of {n_solid_p}"
    );
    for (z, w) in [(&z1, whole(800e3, 1e3)), (&z2, whole(200e3, 9e3))] {
        let dz = z - &z0;
        let dw = w - &w0;
        let scale = dw.abs().max();
        assert!(scale > 0.0);
        assert!(
            (&dz - &dw).abs().max() < 1e-9 * scale,
            "zonule difference {dz} against the whole {dw}"
        );
    }
}
