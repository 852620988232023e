//! A tiny fast model for the lab tests (a short span, few Krylov states,
//! two moduli, the zonular modulus alone in the box), so a build takes
//! seconds, not minutes; and the bundled recording's sampling.

use overshoot::lab::fast_model::FastModelSettings;
use overshoot::lab::simulated::Sampling;
use overshoot_core::fsi::reduced::parametric::ParametricOptions;
use overshoot_core::model::ForwardOverrides;
use overshoot_core::model::fast::KeyRange;
use overshoot_core::scene::{MeshPreset, Scene};

/// Zonular modulus box of the tiny model (Pa).
pub const TINY_E_LO_PA: f64 = 50e3;
pub const TINY_E_HI_PA: f64 = 2e6;

pub fn tiny_settings() -> FastModelSettings {
    FastModelSettings {
        overrides: ForwardOverrides {
            preset: Some(MeshPreset::Coarse),
            end_s: Some(0.12),
            dt_s: Some(0.8e-3),
            ..Default::default()
        },
        options: ParametricOptions {
            states_per_sequence: 4,
            moduli: 2,
            pod_tolerance: 1e-6,
            threads: 0,
            ..ParametricOptions::default()
        },
        ranges: vec![KeyRange {
            key: "zonules.youngs_modulus".into(),
            lo_si: TINY_E_LO_PA,
            hi_si: TINY_E_HI_PA,
            log: true,
        }],
        training_interior: 0,
    }
}

/// The bundled recording's frames (640 fps, 166 frames from 10.7 ms
/// before the stop; its truth.json).
pub fn bundled_sampling(scene: &Scene) -> Sampling {
    Sampling {
        first_tau_s: -0.0107,
        fps: 640.0,
        frames: 166,
        exposure_s: scene.camera.exposure.si(),
        offset_s: 0.0,
    }
}
