//! The first-run panel: four steps — run, compare, fit, diagnose — in the
//! app's own words, each ticked off when the lab has done it, with a
//! button that opens the control tab it needs. The app opens the bundled
//! synthetic recording with the default scene on start, so the steps work
//! from the first frame. Dismissed with "Hide the guide".

/// The steps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Step {
    Run,
    Compare,
    Fit,
    Diagnose,
}

/// What the lab has done so far.
#[derive(Clone, Copy, Debug, Default)]
pub struct Progress {
    pub recording: bool,
    pub simulated: bool,
    pub fitted: bool,
    pub diagnosed: bool,
}

/// The guide's state.
pub struct Guide {
    pub visible: bool,
}

impl Default for Guide {
    fn default() -> Self {
        Self { visible: true }
    }
}

impl Guide {
    /// Draw the panel; returns the step whose button was pressed.
    pub fn ui(&mut self, ui: &mut egui::Ui, done: Progress) -> Option<Step> {
        if !self.visible {
            return None;
        }
        let mut picked = None;
        egui::Frame::group(ui.style()).show(ui, |ui| {
            ui.strong("Getting started");
            let steps = [
                (
                    Step::Run,
                    done.simulated,
                    "1. Run the model",
                    "Build the fast model (once), or run the full FE model: the simulated trace appears over the recording.",
                ),
                (
                    Step::Compare,
                    done.simulated && done.recording,
                    "2. Compare",
                    "Drag the cursor or press Play: recorded and simulated frames move together. Move the zonular modulus and watch the trace follow.",
                ),
                (
                    Step::Fit,
                    done.fitted,
                    "3. Fit",
                    "Fit the zonular modulus (and more) to the recorded Δx; Apply writes the values into the scene.",
                ),
                (
                    Step::Diagnose,
                    done.diagnosed,
                    "4. Diagnose",
                    "Where do model and recording part, which effect explains it, and how much of the gap it closes.",
                ),
            ];
            for (step, ok, title, text) in steps {
                ui.horizontal(|ui| {
                    ui.label(if ok { "[x]" } else { "[ ]" });
                    if ui.button(title).on_hover_text(text).clicked() {
                        picked = Some(step);
                    }
                });
            }
            if ui.small_button("Hide the guide").clicked() {
                self.visible = false;
            }
        });
        picked
    }
}
