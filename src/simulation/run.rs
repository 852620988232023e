//! The FSI run off the UI thread: scene + current mesh in, [`SimRun`] out.
//!
//! [`SimWorker::start`] spawns a thread that runs the core's forward model
//! (`model::run_forward`: the scene on the shown mesh, optionally a
//! shorter simulated time, the full solver or the reduced preview; its
//! assembly and factorisation cannot be interrupted) with a [`RunControl`]
//! that publishes the stage, the fraction and simulated time and polls the
//! cancel flag after every step. Field frames go into [`StoredFrames`] as they come.
//! A cancelled or diverged run still delivers the frames and lens poses it
//! got to, marked as such ([`RunEnd`]); nothing is delivered for a run that
//! failed before its first step (invalid scene, bad mesh).

use super::frames::{StoredFrame, StoredFrames};
use super::phases::{PhaseSpan, rotation_phases};
use crate::mesh_source::MeshProduct;
use overshoot_core::fsi::output::LensPose;
use overshoot_core::fsi::{FieldFrame, FsiParams, Material, RunControl};
use overshoot_core::model::{ForwardOverrides, ForwardRequest, ModelError, ModelKind, run_forward};
use overshoot_core::scene::Scene;
use std::cell::Cell;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, TryRecvError};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// What to simulate.
#[derive(Clone)]
pub struct RunRequest {
    pub scene: Scene,
    /// Resolves files the scene names (a measured rotation CSV).
    pub scene_dir: Option<PathBuf>,
    /// The mesh of `scene` the run uses (and the view deforms).
    pub mesh: Arc<MeshProduct>,
    /// The app's counter of that mesh, to tell later whether it is still shown.
    pub mesh_generation: u64,
    /// Stop at this simulated time (s) instead of rotation + settling.
    pub end_override_s: Option<f64>,
    /// Memory budget of the stored frames (bytes).
    pub budget_bytes: usize,
    /// `Some(N)`: the reduced-order model with N Krylov states per sequence
    /// (`fsi::reduced`) instead of the full solver.
    pub reduced_states: Option<usize>,
}

/// How a run ended (the forward model's).
pub use overshoot_core::model::RunEnd;

/// Colour ranges over the whole run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FieldRanges {
    /// Largest |u| at vertices of solid regions (m).
    pub displacement_max_m: f64,
    /// Largest |v| (m/s).
    pub velocity_max_m_s: f64,
    /// Pressure perturbation range (Pa).
    pub pressure_min_pa: f64,
    pub pressure_max_pa: f64,
}

/// A finished (or stopped) run with everything the GUI shows of it.
pub struct SimRun {
    /// The scene as it was when the run started.
    pub scene: Scene,
    pub mesh: Arc<MeshProduct>,
    pub mesh_generation: u64,
    pub params: FsiParams,
    pub frames: Vec<StoredFrame>,
    /// Every how many solver outputs one frame was stored.
    pub stride: usize,
    /// Solver outputs produced (stored or not).
    pub outputs: usize,
    pub stored_bytes: usize,
    pub budget_bytes: usize,
    /// Lens pose at every solver output (not decimated).
    pub lens_pose: Vec<LensPose>,
    pub phases: Vec<PhaseSpan>,
    pub ranges: FieldRanges,
    /// Whether each mesh vertex touches a deformable solid element (the view
    /// moves only those; fluid vertices keep their place, see `mesh_view`).
    pub solid_vertex: Vec<bool>,
    /// Per mesh region: a deformable solid.
    pub solid_region: Vec<bool>,
    pub end: RunEnd,
    pub unknowns: usize,
    /// Dimension of the reduced-order model when the run was a reduced
    /// preview.
    pub reduced_dimension: Option<usize>,
    pub wall_s: f64,
}

impl SimRun {
    /// The simulated span the run was set up for (s).
    pub fn planned_end_s(&self) -> f64 {
        self.params.time.end_s
    }
}

/// Progress of the running job.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunProgress {
    /// 0..=1 of the time steps.
    pub fraction: f64,
    /// Simulated time reached (s).
    pub t_s: f64,
    /// Simulated time the run will end at (s), once known.
    pub end_s: f64,
    pub stage: String,
    pub elapsed_s: f64,
}

/// What a job delivers.
pub enum SimEvent {
    /// Complete, cancelled or diverged: see [`SimRun::end`].
    Finished(Box<SimRun>),
    /// Nothing to show: cancelled before the first step.
    CancelledEarly,
    /// Nothing to show: failed before the first step.
    Failed(String),
}

struct Job {
    cancel: Arc<AtomicBool>,
    progress: Arc<Mutex<RunProgress>>,
    result: Receiver<SimEvent>,
    started: Instant,
}

/// Runs at most one simulation at a time, off the UI thread.
#[derive(Default)]
pub struct SimWorker {
    job: Option<Job>,
}

impl SimWorker {
    /// Start `request`, cancelling a running job first. `repaint` is called
    /// from the worker thread when there is news (at most every 30 ms).
    pub fn start(&mut self, request: RunRequest, repaint: impl Fn() + Send + Sync + 'static) {
        self.cancel();
        let cancel = Arc::new(AtomicBool::new(false));
        let progress = Arc::new(Mutex::new(RunProgress {
            stage: "setting up".into(),
            ..Default::default()
        }));
        let (tx, rx) = mpsc::channel();
        let (cancel_t, progress_t) = (cancel.clone(), progress.clone());
        let spawned = std::thread::Builder::new()
            .name("simulate".into())
            .spawn(move || {
                let event = simulate(&request, &progress_t, &cancel_t, &repaint);
                let _ = tx.send(event);
                repaint();
            });
        let result = match spawned {
            Ok(_) => rx,
            Err(e) => {
                let (tx, rx) = mpsc::channel();
                let _ = tx.send(SimEvent::Failed(format!(
                    "cannot start the simulation thread: {e}"
                )));
                rx
            }
        };
        self.job = Some(Job {
            cancel,
            progress,
            result,
            started: Instant::now(),
        });
    }

    /// Ask the running job to stop after its current step.
    pub fn cancel(&mut self) {
        if let Some(job) = &self.job {
            job.cancel.store(true, Ordering::Relaxed);
        }
    }

    pub fn is_busy(&self) -> bool {
        self.job.is_some()
    }

    pub fn is_cancelling(&self) -> bool {
        self.job
            .as_ref()
            .is_some_and(|j| j.cancel.load(Ordering::Relaxed))
    }

    pub fn progress(&self) -> Option<RunProgress> {
        let job = self.job.as_ref()?;
        let mut p = job.progress.lock().map(|p| p.clone()).unwrap_or_default();
        p.elapsed_s = job.started.elapsed().as_secs_f64();
        Some(p)
    }

    /// The outcome once the job has ended.
    pub fn poll(&mut self) -> Option<SimEvent> {
        let job = self.job.as_ref()?;
        let event = match job.result.try_recv() {
            Ok(event) => event,
            Err(TryRecvError::Empty) => return None,
            Err(TryRecvError::Disconnected) => {
                SimEvent::Failed("the simulation thread stopped unexpectedly".into())
            }
        };
        self.job = None;
        Some(event)
    }
}

/// Publishes progress and reads the cancel flag for the solver.
struct GuiControl<'a> {
    progress: &'a Mutex<RunProgress>,
    cancel: &'a AtomicBool,
    repaint: &'a (dyn Fn() + Send + Sync),
    end_s: f64,
    last_repaint: Cell<Instant>,
}

impl RunControl for GuiControl<'_> {
    fn progress(&self, fraction: f64, t_s: f64) {
        if let Ok(mut p) = self.progress.lock() {
            p.fraction = fraction;
            p.t_s = t_s;
        }
        if self.last_repaint.get().elapsed() > Duration::from_millis(30) {
            self.last_repaint.set(Instant::now());
            (self.repaint)();
        }
    }

    fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }

    fn stage(&self, label: &str) {
        set_stage(self.progress, label, self.end_s);
        (self.repaint)();
    }
}

fn set_stage(progress: &Mutex<RunProgress>, stage: &str, end_s: f64) {
    if let Ok(mut p) = progress.lock() {
        p.stage = stage.to_string();
        p.end_s = end_s;
    }
}

/// The forward-model request of a GUI run: the scene on the shown mesh.
fn forward_request(request: &RunRequest) -> ForwardRequest {
    ForwardRequest {
        scene: request.scene.clone(),
        scene_dir: request.scene_dir.clone(),
        mesh: Some(Arc::new(request.mesh.mesh.clone())),
        overrides: ForwardOverrides {
            end_s: request.end_override_s,
            ..Default::default()
        },
        model: match request.reduced_states {
            None => ModelKind::Full,
            Some(states_per_sequence) => ModelKind::Reduced {
                states_per_sequence,
            },
        },
    }
}

/// The solver parameters of `request`: the scene's, with the end override.
pub fn params_for(request: &RunRequest) -> Result<FsiParams, String> {
    let forward = forward_request(request);
    overshoot_core::model::run::params_for(&forward, &request.mesh.mesh)
        .map(|(params, _, _)| params)
        .map_err(|e| format!("invalid scene: {e}"))
}

fn simulate(
    request: &RunRequest,
    progress: &Mutex<RunProgress>,
    cancel: &AtomicBool,
    repaint: &(dyn Fn() + Send + Sync),
) -> SimEvent {
    let params = match params_for(request) {
        Ok(p) => p,
        Err(message) => return SimEvent::Failed(message),
    };
    let mesh = &request.mesh.mesh;
    let time = &params.time;
    set_stage(progress, "setting up", time.end_s);
    repaint();
    let steps = (time.end_s / time.dt_s).round().max(1.0) as usize;
    let every = ((time.output_interval_s / time.dt_s).round() as usize).max(1);
    let vertices = mesh.nodes.len();
    let mut store = StoredFrames::new(vertices, steps / every + 2, request.budget_bytes);
    let solid_region = solid_regions(mesh, &params);
    let solid_vertex = solid_vertices(mesh, &solid_region);
    let mut ranges = FieldRanges::default();
    let mut outputs = 0usize;
    let control = GuiControl {
        progress,
        cancel,
        repaint,
        end_s: time.end_s,
        last_repaint: Cell::new(Instant::now()),
    };
    let mut sink = |frame: &FieldFrame| {
        widen_ranges(&mut ranges, frame, &solid_vertex);
        store.push(frame);
        outputs += 1;
    };
    let run = match run_forward(&forward_request(request), &control, &mut sink) {
        Ok(run) => run,
        Err(ModelError::Cancelled { .. }) => return SimEvent::CancelledEarly,
        Err(e) => return SimEvent::Failed(e.to_string()),
    };
    let end = run.end;
    let stride = store.stride();
    let frames = store.finish();
    let stored_bytes = frames.len() * vertices * super::frames::BYTES_PER_VERTEX;
    let phases = rotation_phases(&run.params.rotation, run.params.time.end_s, 2000);
    SimEvent::Finished(Box::new(SimRun {
        scene: request.scene.clone(),
        mesh: request.mesh.clone(),
        mesh_generation: request.mesh_generation,
        lens_pose: run.output.lens_pose.clone(),
        unknowns: run.output.stats.n_unknowns,
        reduced_dimension: run.reduced_dimension,
        params: run.params,
        stored_bytes,
        frames,
        stride,
        outputs,
        budget_bytes: request.budget_bytes,
        phases,
        ranges,
        solid_vertex,
        solid_region,
        end,
        wall_s: run.wall_s,
    }))
}

/// Per mesh region: whether its material is a deformable solid.
fn solid_regions(mesh: &overshoot_core::mesh::TriMesh, params: &FsiParams) -> Vec<bool> {
    mesh.regions
        .iter()
        .map(|r| matches!(params.material(&r.name), Some(Material::Solid { .. })))
        .collect()
}

/// Vertices of elements in deformable solid regions.
fn solid_vertices(mesh: &overshoot_core::mesh::TriMesh, solid: &[bool]) -> Vec<bool> {
    let mut on = vec![false; mesh.nodes.len()];
    for (t, tri) in mesh.triangles.iter().enumerate() {
        if mesh
            .triangle_region
            .get(t)
            .is_some_and(|&r| solid.get(r).copied().unwrap_or(false))
        {
            for &n in tri {
                on[n] = true;
            }
        }
    }
    on
}

fn widen_ranges(ranges: &mut FieldRanges, frame: &FieldFrame, solid_vertex: &[bool]) {
    let norm = |a: &[f64; 2]| a[0].hypot(a[1]);
    for (u, &solid) in frame.displacement_m.iter().zip(solid_vertex) {
        if solid {
            ranges.displacement_max_m = ranges.displacement_max_m.max(norm(u));
        }
    }
    for v in &frame.velocity_m_s {
        ranges.velocity_max_m_s = ranges.velocity_max_m_s.max(norm(v));
    }
    for &p in &frame.pressure_pa {
        ranges.pressure_min_pa = ranges.pressure_min_pa.min(p);
        ranges.pressure_max_pa = ranges.pressure_max_pa.max(p);
    }
}
