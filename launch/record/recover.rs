//! `agv record --recover FILE`: a recording cut short (the recorder killed,
//! the disk full, the power gone) copied into a complete file: every
//! message of every complete chunk, the run's notes, and a record of what
//! was recovered.
use super::file::{Compression, Extent, Recording, writer};
use crate::exit::{self, Failure, Outcome};
use anyhow::Context as _;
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
/// (nothing is overwritten). An unreadable input is a configuration error
/// (exit 1), a failed write a runtime one (exit 2); either way no output
/// is left behind. Returns what was read.
pub fn recover(input: &Path, output: &Path, compression: Compression) -> Result<Extent, Failure> {
    // Read as if cut short even when complete: a damaged chunk then ends
    // the copy instead of refusing it.
    let recording = Recording::open(input).map_err(exit::config)?.as_cut_short();
    let metadata = recording
        .all_metadata()
        .with_context(|| format!("reading {}", input.display()))
        .map_err(exit::config)?;
    let file_bytes = std::fs::metadata(input).map_or(0, |m| m.len());
    let out = OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(output)
        .with_context(|| format!("creating {} (it must not exist)", output.display()))
        .map_err(exit::config)?;
    let copied = copy(&recording, metadata, out, compression, input, file_bytes);
    // Ours (created above): a half-written or empty copy is no copy.
    let remove = || {
        let _ = std::fs::remove_file(output);
    };
    match copied {
        Ok(extent) if extent.messages == 0 => {
            remove();
            Err(exit::config(anyhow::anyhow!(
                "{}: not one complete chunk to recover",
                input.display()
            )))
        }
        Ok(extent) => Ok(extent),
        Err(e) => {
            remove();
            Err(exit::runtime(
                e.context(format!("writing {}", output.display())),
            ))
        }
    }
}

fn copy(
    recording: &Recording,
    metadata: BTreeMap<String, BTreeMap<String, String>>,
    out: std::fs::File,
    compression: Compression,
    input: &Path,
    file_bytes: u64,
) -> anyhow::Result<Extent> {
    let mut w = writer(out, compression)?;
    for (name, metadata) in metadata {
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
        return Err(e.into());
    }

    w.write_metadata(&Metadata {
        name: RECOVERED_METADATA.to_owned(),
        metadata: BTreeMap::from([
            ("source".to_owned(), input.display().to_string()),
            ("source_bytes".to_owned(), file_bytes.to_string()),
            ("last_log_ns".to_owned(), extent.last_log_ns.to_string()),
            ("messages".to_owned(), extent.messages.to_string()),
            (
                "source_complete".to_owned(),
                recording.was_complete().to_string(),
            ),
        ]),
    })?;
    w.finish()?;
    w.into_inner()
        .into_inner()
        .map_err(std::io::IntoInnerError::into_error)?
        .sync_data()?;
    Ok(extent)
}

/// `agv record --recover INPUT [-o OUTPUT]`: prints what was recovered.
pub fn run(input: &Path, output: Option<&Path>, compression: Compression) -> Outcome {
    let output = output.map_or_else(|| default_output(input), Path::to_path_buf);
    let extent = recover(input, &output, compression)?;
    println!(
        "{}: {} messages, up to {:.3} s of the run's clock; written to {}",
        input.display(),
        extent.messages,
        extent.last_log_ns as f64 * 1e-9,
        output.display()
    );
    Ok(())
}
