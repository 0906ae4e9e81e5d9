//! `agv record --recover FILE`: a recording cut short (the recorder killed,
//! the disk full, the power gone) copied into a complete file: every
//! message of every complete chunk, the run's notes, and a record of what
//! was recovered.
use super::file::{CHUNK_BYTES, Compression, Extent, Recording};
use anyhow::{Context as _, anyhow};
use mcap::records::Metadata;
use std::collections::BTreeMap;
use std::fs::OpenOptions;
use std::io::BufWriter;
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
    let compression = match compression {
        Compression::Zstd => Some(mcap::Compression::Zstd),
        Compression::Lz4 => Some(mcap::Compression::Lz4),
        Compression::None => None,
    };
    let mut w = mcap::WriteOptions::new()
        .compression(compression)
        .chunk_size(Some(CHUNK_BYTES))
        .compression_threads(0)
        .profile("")
        .library(concat!("agv ", env!("CARGO_PKG_VERSION")))
        .create(BufWriter::new(out))?;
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
