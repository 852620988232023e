//! The one-line outcome of a save or an export beside its button: the
//! message on success, the error in the error colour with what failed.

/// `outcome` (if any) as a label: `Ok` plain, `Err` as "`what`: error".
pub fn outcome_label(ui: &mut egui::Ui, what: &str, outcome: Option<&Result<String, String>>) {
    match outcome {
        Some(Ok(m)) => {
            ui.label(m);
        }
        Some(Err(e)) => {
            ui.colored_label(ui.visuals().error_fg_color, format!("{what}: {e}"));
        }
        None => {}
    }
}
