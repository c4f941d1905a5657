//! `mcvar reproduce`.

use super::output::{emit, json};
use mcvar::experiment::reproduce::{append_csv, full_recipe, quick_recipe, run_all, table};
use mcvar::experiment::{Progress, Study};
use mcvar::{Error, Result};
use std::io::Write as _;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// The quick recipe (N = 16..4096, 1000 trials); without it, the full one (N = 16..65536, 4000 trials).
    #[arg(long)]
    quick: bool,
    /// Output folder (default out/reproduce-quick or out/reproduce-full).
    #[arg(long)]
    out_dir: Option<PathBuf>,
    /// No progress lines on stderr.
    #[arg(long)]
    quiet: bool,
}

fn out_err(path: &std::path::Path, e: std::io::Error) -> Error {
    Error::Output {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

pub fn run(a: Args) -> Result<()> {
    let recipe = if a.quick {
        quick_recipe()
    } else {
        full_recipe()
    };
    let dir = a.out_dir.unwrap_or_else(|| {
        PathBuf::from(if a.quick {
            "out/reproduce-quick"
        } else {
            "out/reproduce-full"
        })
    });
    std::fs::create_dir_all(&dir).map_err(|e| out_err(&dir, e))?;
    let csv = dir.join("results.csv");
    let jsonl = dir.join("studies.jsonl");
    // Each finished study is appended at once, so an interrupted run keeps its work.
    for p in [&csv, &jsonl] {
        if p.exists() {
            std::fs::remove_file(p).map_err(|e| out_err(p, e))?;
        }
    }
    let progress = Progress::new(!a.quiet);
    let studies: Vec<Study> = run_all(&recipe, &progress, |s| {
        append_csv(&csv, s)?;
        let mut f = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&jsonl)
            .map_err(|e| out_err(&jsonl, e))?;
        writeln!(
            f,
            "{}",
            serde_json::to_string(s).expect("studies serialize")
        )
        .map_err(|e| out_err(&jsonl, e))
    })?;
    let summary = dir.join("summary.json");
    emit(
        Some(&summary),
        &json(&serde_json::json!({ "recipe": recipe, "studies": studies })),
    )?;
    let text = table(&studies);
    emit(Some(&dir.join("table.txt")), &text)?;
    emit(None, &text)?;
    progress.note(&format!(
        "wrote {}, {}, {} and table.txt",
        summary.display(),
        csv.display(),
        jsonl.display()
    ));
    Ok(())
}
