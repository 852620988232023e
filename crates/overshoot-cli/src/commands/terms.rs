//! `overshoot-cli terms`: the model's terms and the diagnosis's effect
//! terms, with the scene keys that set them.
//!
//! Solver terms come from `fsi::terms::TERMS` (each one module of the
//! core: its physics, scene keys with units, whether the reduced model
//! represents it); effect terms from `model::effects::REGISTRY` (the
//! candidates `diagnose` tests). `--json` prints both as one document.

use anyhow::Result;
use clap::Args;
use overshoot_core::fsi::terms::{ReducedSupport, TERMS};
use overshoot_core::model::effects::REGISTRY;
use serde_json::{Value, json};

#[derive(Args)]
pub struct TermsArgs {
    /// Print the listing as JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: TermsArgs) -> Result<()> {
    let listing = listing();
    if args.json {
        println!("{}", serde_json::to_string_pretty(&listing)?);
        return Ok(());
    }
    println!("Model terms of the FSI solver (fsi::terms):");
    for t in listing["model_terms"].as_array().into_iter().flatten() {
        println!(
            "  {}: {}",
            t["name"].as_str().unwrap_or(""),
            t["summary"].as_str().unwrap_or("")
        );
        println!(
            "    reduced model: {}",
            t["reduced_model"].as_str().unwrap_or("")
        );
        for k in t["scene_keys"].as_array().into_iter().flatten() {
            println!(
                "    {} [{}]: {}",
                k["key"].as_str().unwrap_or(""),
                k["unit"].as_str().unwrap_or(""),
                k["help"].as_str().unwrap_or("")
            );
        }
    }
    println!("Effect terms of the diagnosis (model::effects):");
    for t in listing["effect_terms"].as_array().into_iter().flatten() {
        println!(
            "  {}: {}",
            t["name"].as_str().unwrap_or(""),
            t["summary"].as_str().unwrap_or("")
        );
        let keys: Vec<&str> = t["scene_keys"]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(Value::as_str)
            .collect();
        if !keys.is_empty() {
            println!("    scene keys: {}", keys.join(", "));
        }
    }
    Ok(())
}

/// Both registries as one JSON value.
fn listing() -> Value {
    let model_terms: Vec<Value> = TERMS
        .iter()
        .map(|t| {
            json!({
                "name": t.name,
                "summary": t.summary,
                "reduced_model": match t.reduced {
                    ReducedSupport::Projected => "projected".to_string(),
                    ReducedSupport::Refused(why) => format!("refused: {why}"),
                },
                "scene_keys": t.scene_keys.iter().map(|k| json!({
                    "key": k.key, "unit": k.unit, "help": k.help,
                })).collect::<Vec<_>>(),
            })
        })
        .collect();
    let effect_terms: Vec<Value> = REGISTRY
        .iter()
        .map(|t| {
            json!({
                "name": t.name,
                "summary": t.summary,
                "scene_keys": t.params.iter().map(|p| p.key).collect::<Vec<_>>(),
            })
        })
        .collect();
    json!({ "model_terms": model_terms, "effect_terms": effect_terms })
}
