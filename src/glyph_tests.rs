//! Every character the app's string literals use is in the fonts it ships
//! with (egui's defaults): a missing glyph makes egui panic at layout.

use std::path::Path;

fn literals(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut chars = line.chars().peekable();
    let mut current: Option<String> = None;
    while let Some(c) = chars.next() {
        match (&mut current, c) {
            (None, '/') if chars.peek() == Some(&'/') => break,
            (None, '"') => current = Some(String::new()),
            (None, '\'') => {
                // a char literal such as '·' (lifetimes have no closing quote)
                let rest: String = chars.clone().take(3).collect();
                if let Some(end) = rest.find('\'')
                    && end > 0
                {
                    out.push(rest[..end].to_string());
                }
            }
            (Some(s), '\\') => {
                if let Some(n) = chars.next() {
                    s.push(n);
                }
            }
            (Some(s), '"') => {
                out.push(std::mem::take(s));
                current = None;
            }
            (Some(s), c) => s.push(c),
            _ => {}
        }
    }
    out
}

fn visit(dir: &Path, found: &mut Vec<(String, char)>) {
    for entry in std::fs::read_dir(dir).unwrap().flatten() {
        let path = entry.path();
        if path.is_dir() {
            visit(&path, found);
        } else if path.extension().is_some_and(|e| e == "rs") && !path.ends_with("glyph_tests.rs") {
            let text = std::fs::read_to_string(&path).unwrap();
            for (i, line) in text.lines().enumerate() {
                if line.trim_start().starts_with("//") {
                    continue;
                }
                for lit in literals(line) {
                    for c in lit.chars().filter(|c| !c.is_ascii()) {
                        found.push((format!("{}:{}", path.display(), i + 1), c));
                    }
                }
            }
        }
    }
}

#[test]
fn every_character_of_the_ui_texts_has_a_glyph() {
    let ctx = egui::Context::default();
    let mut output = ctx.run_ui(egui::RawInput::default(), |_| {});
    output.textures_delta.clear();
    let mut found = Vec::new();
    visit(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("src"),
        &mut found,
    );
    assert!(
        found.iter().any(|(_, c)| *c == 'Δ'),
        "the scan sees the texts"
    );
    let font = egui::FontId::proportional(14.0);
    let missing: Vec<&(String, char)> = ctx.fonts_mut(|f| {
        found
            .iter()
            .filter(|(_, c)| !f.has_glyph(&font, *c))
            .collect()
    });
    assert!(missing.is_empty(), "no glyph for {missing:?}");
}
