//! A scene as a fit model: parameters by dotted scene key
//! (`scene::keys`), predictions = the exact-optics Δx_P4−P1 the camera
//! would record at the target's samples.
//!
//! The samples are times on the **stop axis** (`τ = t − t_stop`, the one
//! alignment rule of `model`). For a parameter point `x`:
//!
//! ```text
//! scene(x)  = base with every scene key of x set (validated)
//! motion    = the fast parametric model of scene(x), or the full FE model
//! Δx_k      = exact Δx_P4−P1 of the pose averaged over the exposure at
//!             t = t_stop(x) + τ_k + δ_stop            (mm)
//!           + b                                        (baseline offset)
//! ```
//!
//! with the nuisance parameters `stop_offset_s` (δ_stop: what the
//! recording's stop estimate misses of the motion's clock) and
//! `dx_baseline` (b, a length in SI like every fit value: the offset
//! between the model's and the eye's Δx at rest — geometry the model does
//! not know). Either may be left out (0).
//!
//! The motions of the last two physical points are kept: an evaluation
//! that moves only the nuisances (the Jacobian's nuisance columns) costs
//! the optics alone.

use std::cell::{Cell, RefCell};
use std::rc::Rc;

use crate::fsi::NoControl;
use crate::model::camera::exposed_pose;
use crate::model::{
    FastModel, ForwardOverrides, ForwardRequest, ModelError, ModelKind, Motion, run_forward,
};
use crate::optics::{Prescription, PurkinjeImage, SolverParams, trace_pattern};
use crate::scene::Scene;
use crate::scene::keys::set_si_all;

use super::model::{AdditiveOffset, FitModel, FitModelError};
use super::space_mapping::MotionDefect;

/// The nuisance key of the stop-time offset (s).
pub const STOP_OFFSET_KEY: &str = "stop_offset_s";
/// The nuisance key of the Δx baseline offset (a length; SI metres).
pub const BASELINE_KEY: &str = "dx_baseline";
/// The nuisance key of the P1 track's offset (a length; SI metres): where
/// the camera's axis meets the eye, which the model does not know.
pub const P1_BASELINE_KEY: &str = "p1_baseline";

/// Whether `key` is one of the nuisance keys this model handles.
pub fn is_nuisance_key(key: &str) -> bool {
    key == STOP_OFFSET_KEY || key == BASELINE_KEY || key == P1_BASELINE_KEY
}

/// What runs the motion of a parameter point.
#[derive(Clone)]
pub enum Engine {
    /// The fast parametric model (built for the fit's box).
    Fast(std::sync::Arc<FastModel>),
    /// The full FE forward model with these overrides (preset, Δt, ...).
    Full(ForwardOverrides),
}

/// The scene → Δx trace map a fit drives (see the module doc).
pub struct SceneTraceModel {
    base: Scene,
    scene_dir: Option<std::path::PathBuf>,
    /// The fit's keys in order; nuisance keys are handled here.
    keys: Vec<String>,
    engine: Engine,
    rx: Prescription,
    optics: SolverParams,
    times_from_stop_s: Vec<f64>,
    /// Samples of the P1 channel (stop axis), predicted after the Δx ones.
    p1_times_from_stop_s: Vec<f64>,
    /// For each P1 sample, the Δx sample at the same time (its trace
    /// already has the P1 centre), if any.
    p1_at_dx_sample: Vec<Option<usize>>,
    exposure_s: f64,
    evaluations: Cell<usize>,
    /// Wall time spent in the motion (the engine) and in the optics.
    motion_s: Cell<f64>,
    optics_s: Cell<f64>,
    /// The last two physical points (bits of their non-nuisance values)
    /// and their motions, the latest first: a central-difference Jacobian
    /// returns to its centre after each physical column.
    last_motions: RefCell<Vec<(Vec<u64>, Rc<Motion>)>>,
    /// Evaluations that reused a kept motion.
    motion_reuses: Cell<usize>,
    /// Added to every motion of the engine (output space mapping).
    motion_correction: Option<MotionDefect>,
}

/// Where a model's evaluations spent their time.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct EvaluationTimes {
    pub evaluations: usize,
    /// Total wall time of the motions (fast or full model), s.
    pub motion_s: f64,
    /// Total wall time of the exact optics of the samples, s.
    pub optics_s: f64,
    /// Evaluations that moved only nuisances and reused the last motion.
    pub motion_reuses: usize,
}

impl SceneTraceModel {
    /// `keys` in the fit's parameter order (scene keys and the nuisance
    /// keys above); `times_from_stop_s` the target's samples.
    pub fn new(
        base: Scene,
        scene_dir: Option<std::path::PathBuf>,
        keys: Vec<String>,
        engine: Engine,
        times_from_stop_s: Vec<f64>,
        exposure_s: f64,
    ) -> Result<Self, ModelError> {
        let rx = Prescription::from_scene(&base)?;
        Ok(Self {
            base,
            scene_dir,
            keys,
            engine,
            rx,
            optics: SolverParams::default(),
            times_from_stop_s,
            p1_times_from_stop_s: Vec::new(),
            p1_at_dx_sample: Vec::new(),
            exposure_s,
            evaluations: Cell::new(0),
            motion_s: Cell::new(0.0),
            optics_s: Cell::new(0.0),
            last_motions: RefCell::new(Vec::new()),
            motion_reuses: Cell::new(0),
            motion_correction: None,
        })
    }

    /// The same model with `defect` added to every motion of its engine
    /// (`fit::space_mapping`); kept motions are dropped.
    pub fn with_motion_correction(mut self, defect: MotionDefect) -> Self {
        self.motion_correction = Some(defect);
        self.last_motions.borrow_mut().clear();
        self
    }

    /// Adds the P1 channel: the x of the P1 circle centre (mm, world x at
    /// the eye, plus the `p1_baseline` nuisance) at these samples, predicted
    /// after the Δx samples.
    pub fn with_p1(mut self, times_from_stop_s: Vec<f64>) -> Self {
        let dx_index: std::collections::HashMap<u64, usize> = self
            .times_from_stop_s
            .iter()
            .enumerate()
            .map(|(i, t)| (t.to_bits(), i))
            .collect();
        self.p1_at_dx_sample = times_from_stop_s
            .iter()
            .map(|t| dx_index.get(&t.to_bits()).copied())
            .collect();
        self.p1_times_from_stop_s = times_from_stop_s;
        self
    }

    /// Model evaluations so far.
    pub fn evaluations(&self) -> usize {
        self.evaluations.get()
    }

    /// Evaluations so far and where their time went.
    pub fn times(&self) -> EvaluationTimes {
        EvaluationTimes {
            evaluations: self.evaluations.get(),
            motion_s: self.motion_s.get(),
            optics_s: self.optics_s.get(),
            motion_reuses: self.motion_reuses.get(),
        }
    }

    pub fn engine(&self) -> &Engine {
        &self.engine
    }

    /// The scene at `x_si` (nuisance keys skipped).
    pub fn scene_at(&self, x_si: &[f64]) -> Result<Scene, ModelError> {
        let values: Vec<(&str, f64)> = self
            .keys
            .iter()
            .zip(x_si)
            .filter(|(key, _)| !is_nuisance_key(key))
            .map(|(key, &v)| (key.as_str(), v))
            .collect();
        set_si_all(&self.base, &values).map_err(|e| ModelError::BadOverride {
            name: "fit parameter",
            value: values.last().map_or(f64::NAN, |v| v.1),
            reason: e.to_string(),
        })
    }

    fn nuisance(&self, x_si: &[f64], key: &str) -> f64 {
        self.keys
            .iter()
            .position(|k| k == key)
            .map_or(0.0, |i| x_si[i])
    }

    /// The motion of `scene` with this model's engine (and its motion
    /// correction, when it has one).
    pub fn motion_of(&self, scene: &Scene) -> Result<Motion, ModelError> {
        let motion = self.engine_motion_of(scene)?;
        Ok(match &self.motion_correction {
            Some(defect) => defect.apply(&motion),
            None => motion,
        })
    }

    /// The motion of `scene` with this model's engine alone.
    pub fn engine_motion_of(&self, scene: &Scene) -> Result<Motion, ModelError> {
        match &self.engine {
            Engine::Fast(fast) => fast.motion(scene),
            Engine::Full(overrides) => full_motion(scene, self.scene_dir.clone(), overrides),
        }
    }

    /// Δx (mm) of `motion` at the samples, with the nuisance values
    /// (SI: s and m).
    pub fn trace_of(&self, motion: &Motion, stop_offset_s: f64, baseline_m: f64) -> Vec<f64> {
        let images = [PurkinjeImage::P1, PurkinjeImage::P4];
        self.times_from_stop_s
            .iter()
            .map(|&tau| {
                let t = motion.t_stop_s + tau + stop_offset_s;
                let pose = exposed_pose(motion, t, self.exposure_s);
                trace_pattern(&self.rx, &pose, &images, &self.optics)
                    .dx_p4_p1_m()
                    .map_or(f64::NAN, |dx| (dx + baseline_m) * 1e3)
            })
            .collect()
    }

    /// The P1 centre x (mm) of `motion` at the P1 samples, with the
    /// nuisance values (SI: s and m).
    pub fn p1_trace_of(&self, motion: &Motion, stop_offset_s: f64, p1_baseline_m: f64) -> Vec<f64> {
        let images = [PurkinjeImage::P1];
        self.p1_times_from_stop_s
            .iter()
            .map(|&tau| {
                let t = motion.t_stop_s + tau + stop_offset_s;
                let pose = exposed_pose(motion, t, self.exposure_s);
                trace_pattern(&self.rx, &pose, &images, &self.optics)
                    .center_m(PurkinjeImage::P1)
                    .map_or(f64::NAN, |c| (c[0] + p1_baseline_m) * 1e3)
            })
            .collect()
    }

    /// The predictions at `x_si` (the Δx samples, then the P1 samples),
    /// and the motion behind them.
    pub fn predict(&self, x_si: &[f64]) -> Result<(Vec<f64>, Rc<Motion>), ModelError> {
        self.evaluations.set(self.evaluations.get() + 1);
        let clock = std::time::Instant::now();
        let motion = self.physical_motion(x_si)?;
        let between = clock.elapsed().as_secs_f64();
        let out = self.predictions_of(
            &motion,
            self.nuisance(x_si, STOP_OFFSET_KEY),
            self.nuisance(x_si, BASELINE_KEY),
            self.nuisance(x_si, P1_BASELINE_KEY),
        );
        self.motion_s.set(self.motion_s.get() + between);
        self.optics_s
            .set(self.optics_s.get() + clock.elapsed().as_secs_f64() - between);
        Ok((out, motion))
    }

    /// [`trace_of`](Self::trace_of) followed by
    /// [`p1_trace_of`](Self::p1_trace_of), with one trace per frame: a P1
    /// sample at the time of a Δx sample takes its P1 centre from that
    /// sample's trace.
    pub fn predictions_of(
        &self,
        motion: &Motion,
        stop_offset_s: f64,
        baseline_m: f64,
        p1_baseline_m: f64,
    ) -> Vec<f64> {
        let with_p1 = !self.p1_times_from_stop_s.is_empty();
        let both = [PurkinjeImage::P1, PurkinjeImage::P4];
        let n_dx = self.times_from_stop_s.len();
        let mut p1_at_dx = vec![f64::NAN; if with_p1 { n_dx } else { 0 }];
        let mut out: Vec<f64> = Vec::with_capacity(self.n_outputs());
        for (k, &tau) in self.times_from_stop_s.iter().enumerate() {
            let t = motion.t_stop_s + tau + stop_offset_s;
            let pose = exposed_pose(motion, t, self.exposure_s);
            let pattern = trace_pattern(&self.rx, &pose, &both, &self.optics);
            if with_p1 {
                p1_at_dx[k] = pattern
                    .center_m(PurkinjeImage::P1)
                    .map_or(f64::NAN, |c| c[0]);
            }
            out.push(
                pattern
                    .dx_p4_p1_m()
                    .map_or(f64::NAN, |dx| (dx + baseline_m) * 1e3),
            );
        }
        for (k, &tau) in self.p1_times_from_stop_s.iter().enumerate() {
            let shared = self.p1_at_dx_sample[k]
                .map(|i| p1_at_dx[i])
                .filter(|v| v.is_finite());
            let x_m = shared.unwrap_or_else(|| {
                let t = motion.t_stop_s + tau + stop_offset_s;
                let pose = exposed_pose(motion, t, self.exposure_s);
                trace_pattern(&self.rx, &pose, &[PurkinjeImage::P1], &self.optics)
                    .center_m(PurkinjeImage::P1)
                    .map_or(f64::NAN, |c| c[0])
            });
            out.push((x_m + p1_baseline_m) * 1e3);
        }
        out
    }

    /// The motion of `x_si`'s physical values: the last one when only the
    /// nuisances moved.
    fn physical_motion(&self, x_si: &[f64]) -> Result<Rc<Motion>, ModelError> {
        let key: Vec<u64> = self
            .keys
            .iter()
            .zip(x_si)
            .filter(|(k, _)| !is_nuisance_key(k))
            .map(|(_, v)| v.to_bits())
            .collect();
        let hit = self
            .last_motions
            .borrow()
            .iter()
            .find(|(k, _)| *k == key)
            .map(|(_, m)| m.clone());
        if let Some(motion) = hit {
            self.motion_reuses.set(self.motion_reuses.get() + 1);
            return Ok(motion);
        }
        let scene = self.scene_at(x_si)?;
        let motion = Rc::new(self.motion_of(&scene)?);
        let mut kept = self.last_motions.borrow_mut();
        kept.insert(0, (key, motion.clone()));
        kept.truncate(2);
        Ok(motion)
    }
}

/// The full FE model's motion of `scene`.
pub fn full_motion(
    scene: &Scene,
    scene_dir: Option<std::path::PathBuf>,
    overrides: &ForwardOverrides,
) -> Result<Motion, ModelError> {
    let request = ForwardRequest {
        scene: scene.clone(),
        scene_dir,
        mesh: None,
        overrides: overrides.clone(),
        model: ModelKind::Full,
    };
    let run = run_forward(&request, &NoControl, &mut |_| {})?;
    run.completed()?;
    run.motion()
}

impl FitModel for SceneTraceModel {
    fn n_outputs(&self) -> usize {
        self.times_from_stop_s.len() + self.p1_times_from_stop_s.len()
    }

    fn evaluate(&self, x_si: &[f64], out: &mut [f64]) -> Result<(), FitModelError> {
        let (dx, _) = self.predict(x_si).map_err(|e| FitModelError::Failed {
            reason: e.to_string(),
        })?;
        out.copy_from_slice(&dx);
        Ok(())
    }

    /// The Δx baseline over the Δx samples and the P1 baseline over the
    /// P1 samples (mm of prediction per m).
    fn additive_offsets(&self) -> Vec<AdditiveOffset> {
        let n_dx = self.times_from_stop_s.len();
        let block = |key: &str, outputs: std::ops::Range<usize>| {
            self.keys
                .iter()
                .position(|k| k == key)
                .map(|param| AdditiveOffset {
                    param,
                    outputs,
                    gain: 1e3,
                })
        };
        let mut v: Vec<AdditiveOffset> = block(BASELINE_KEY, 0..n_dx).into_iter().collect();
        if !self.p1_times_from_stop_s.is_empty() {
            v.extend(block(
                P1_BASELINE_KEY,
                n_dx..n_dx + self.p1_times_from_stop_s.len(),
            ));
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A lens swinging after the stop, the globe at rest facing the camera.
    fn swinging() -> Motion {
        let times_s: Vec<f64> = (0..=400).map(|k| k as f64 * 0.5e-3).collect();
        let wave = |t: f64| {
            (-(t - 0.1).max(0.0) / 0.02).exp() * (2.0 * std::f64::consts::PI * 40.0 * t).sin()
        };
        Motion {
            dec_mm: times_s.iter().map(|&t| 0.01 * wave(t)).collect(),
            tilt_deg: times_s.iter().map(|&t| 0.3 * wave(t)).collect(),
            globe_deg: times_s.iter().map(|&t| 0.05 * wave(t + 0.004)).collect(),
            times_s,
            t_stop_s: 0.1,
            source: "test".into(),
        }
    }

    fn model(dx_times: Vec<f64>, p1_times: Vec<f64>) -> SceneTraceModel {
        let keys = [STOP_OFFSET_KEY, BASELINE_KEY, P1_BASELINE_KEY].map(String::from);
        SceneTraceModel::new(
            Scene::porcine_default(),
            None,
            keys.to_vec(),
            Engine::Full(ForwardOverrides::default()),
            dx_times,
            1e-3,
        )
        .unwrap()
        .with_p1(p1_times)
    }

    #[test]
    fn one_trace_per_frame_gives_the_separate_channels_traces() {
        // P1 samples: most at Δx sample times, two where Δx was lost
        let dx: Vec<f64> = (0..60).map(|k| -0.01 + k as f64 * 1.5625e-3).collect();
        let mut p1: Vec<f64> = dx.iter().step_by(2).copied().collect();
        p1.extend([0.0123, 0.0457]);
        let m = model(dx, p1);
        let motion = swinging();
        let (stop, b, b1) = (0.4e-3, 2e-6, -1e-3);
        let mut separate = m.trace_of(&motion, stop, b);
        separate.extend(m.p1_trace_of(&motion, stop, b1));
        let joint = m.predictions_of(&motion, stop, b, b1);
        assert_eq!(joint.len(), m.n_outputs());
        for (i, (a, s)) in joint.iter().zip(&separate).enumerate() {
            assert!(
                a.is_finite() && (a - s).abs() <= 1e-12,
                "sample {i}: {a} vs {s}"
            );
        }
        // the two nuisance offsets are declared over their own channels
        let offsets = m.additive_offsets();
        assert_eq!(offsets.len(), 2);
        assert_eq!((offsets[0].param, offsets[0].outputs.clone()), (1, 0..60));
        assert_eq!((offsets[1].param, offsets[1].outputs.clone()), (2, 60..92));
    }
}
