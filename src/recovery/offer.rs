//! The offer at start: "Restore unsaved work from <time>?", what the
//! recovery file holds, Restore / Discard; and the notice that a recovery
//! file could not be used (it stays on screen until acknowledged: a status
//! line would be replaced by the first remesh message).

use super::file::Recovered;

/// The user's answer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Answer {
    Restore,
    Discard,
}

/// `unix_ms` as `2026-12-21 09:41:07 UTC` (civil date from days since 1970,
/// H. Hinnant's algorithm; no time-zone database needed).
pub fn format_utc(unix_ms: u64) -> String {
    let secs = unix_ms / 1000;
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02} {:02}:{:02}:{:02} UTC",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// The lines that say what a recovery file holds.
pub fn contents(r: &Recovered) -> Vec<String> {
    let s = &r.snapshot;
    let mut lines = Vec::new();
    let file = match &s.scene.path {
        Some(p) if p.exists() => format!("file {}", p.display()),
        Some(p) => format!("file {} (no longer there)", p.display()),
        None => "never saved".to_string(),
    };
    let state = if s.scene.dirty {
        "with unsaved edits"
    } else {
        "as saved"
    };
    lines.push(format!("Scene “{}” {state} ({file})", r.scene.name));
    if let Some(rec) = &s.recording {
        let gone = if rec.path.exists() {
            ""
        } else {
            " — the file is gone: it cannot be re-opened"
        };
        let analysed = if rec.analysed {
            ", analysed (the analysis is redone from the file)"
        } else {
            ""
        };
        lines.push(format!("Recording {}{analysed}{gone}", rec.path.display()));
    }
    if let Some(fit) = &s.fit {
        lines.push(format!("Fit result: {}", fit.summary));
    }
    if let Some(d) = &s.diagnosis {
        lines.push(format!("Diagnosis: {}", d.summary));
    }
    lines
}

/// Show the offer as a modal; `Some` once the user has answered.
pub fn ui(ctx: &egui::Context, r: &Recovered) -> Option<Answer> {
    let mut answer = None;
    egui::Modal::new(egui::Id::unique("recovery_offer")).show(ctx, |ui| {
        ui.set_max_width(520.0);
        ui.heading(format!(
            "Restore unsaved work from {}?",
            format_utc(r.snapshot.saved_unix_ms)
        ));
        ui.label(format!(
            "Overshoot did not exit cleanly last time (pid {}). The recovery file {} holds:",
            r.snapshot.pid,
            r.path.display()
        ));
        for line in contents(r) {
            ui.label(format!("• {line}"));
        }
        ui.add_space(6.0);
        ui.horizontal(|ui| {
            if ui
                .button("Restore")
                .on_hover_text("put this scene back (Undo returns to the scene of this start) and re-open the recording")
                .clicked()
            {
                answer = Some(Answer::Restore);
            }
            if ui
                .button("Discard")
                .on_hover_text("delete the recovery file and keep the scene of this start")
                .clicked()
            {
                answer = Some(Answer::Discard);
            }
        });
    });
    answer
}

/// Show why a recovery file was not used; `true` once acknowledged.
pub fn notice_ui(ctx: &egui::Context, text: &str) -> bool {
    let mut ok = false;
    egui::Modal::new(egui::Id::unique("recovery_notice")).show(ctx, |ui| {
        ui.set_max_width(520.0);
        ui.heading("The recovery file could not be used");
        ui.label(text);
        ui.add_space(6.0);
        ok = ui.button("OK").clicked();
    });
    ok
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utc_times_are_written_as_calendar_dates() {
        assert_eq!(format_utc(0), "1970-01-01 00:00:00 UTC");
        // 2000-02-29 12:34:56 UTC (a leap day of a century leap year).
        assert_eq!(format_utc(951_827_696_000), "2000-02-29 12:34:56 UTC");
        assert_eq!(format_utc(1_798_761_600_999), "2027-01-01 00:00:00 UTC");
    }
}
