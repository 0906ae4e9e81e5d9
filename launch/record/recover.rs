//! `agv record --recover FILE`: a recording cut short (the recorder killed,
//! the disk full, the power gone) copied into a complete file: every
//! message of every complete chunk, the run's notes, and a record of what
//! was recovered.
use super::file::{Compression, Extent, Recording, writer};
use anyhow::{Context as _, anyhow};
use mcap::records::Metadata;
use std::collections::BTreeMap;
use std::fs::OpenOptions;
use std::path::{Path, PathBuf};

/// The metadata record a recovered file gets.
pub const RECOVERED_METADATA: &str = "agv.recovered";

/// Where `input`'s recovered copy goes unless `-o` says: beside it,
/// `run.recovered.mcap`.
pub fn default_output(input: &Path) -> PathBuf {
    let stem = input
        .file_stem()
        .map_or_else(|| "recording".into(), |s| s.to_string_lossy().into_owned());
    input.with_file_name(format!("{stem}.recovered.mcap"))
}

/// Copies what can be read of `input` into `output`, which must not exist
/// (nothing is overwritten). Returns what was read.
pub fn recover(input: &Path, output: &Path, compression: Compression) -> anyhow::Result<Extent> {
    let recording = Recording::open(input)?;
    let file_bytes = std::fs::metadata(input)?.len();
    let out = OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(output)
        .with_context(|| format!("creating {} (it must not exist)", output.display()))?;
    let mut w = writer(out, compression)?;
    for (name, metadata) in recording.all_metadata()? {
        w.write_metadata(&Metadata { name, metadata })?;
    }
    let mut failure = None;
    let extent = recording.read_messages(|m| {
        if failure.is_none()
            && let Err(e) = w.write(m)
        {
            failure = Some(e);
        }
    })?;
    if let Some(e) = failure {
        return Err(anyhow!("writing {}: {e}", output.display()));
    }
    w.write_metadata(&Metadata {
        name: RECOVERED_METADATA.to_owned(),
        metadata: BTreeMap::from([
            ("source".to_owned(), input.display().to_string()),
            ("source_bytes".to_owned(), file_bytes.to_string()),
            (
                "readable_bytes".to_owned(),
                extent.readable_bytes.to_string(),
            ),
            ("messages".to_owned(), extent.messages.to_string()),
            ("source_complete".to_owned(), extent.complete.to_string()),
        ]),
    })?;
    w.finish()?;
    Ok(extent)
}

/// `agv record --recover INPUT [-o OUTPUT]`: prints what was recovered.
pub fn run(input: &Path, output: Option<&Path>, compression: Compression) -> crate::exit::Outcome {
    let output = output.map_or_else(|| default_output(input), Path::to_path_buf);
    let extent = recover(input, &output, compression).map_err(crate::exit::config)?;
    println!(
        "{}: {} messages in {} of {} bytes{}; written to {}",
        input.display(),
        extent.messages,
        extent.readable_bytes,
        std::fs::metadata(input).map_or(0, |m| m.len()),
        if extent.complete {
            " (the file was complete)"
        } else {
            " (cut short: the rest is lost)"
        },
        output.display()
    );
    Ok(())
}
