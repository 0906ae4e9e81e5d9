//! Split recordings: `-o run.mcap` with `--max-size` or `--max-duration`
//! writes `run-0000.mcap`, `run-0001.mcap`, ..., each a complete file, and
//! keeps the directory's files of that name within a size and age budget.
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

/// The split files of one output name.
#[derive(Debug, Clone)]
pub struct Series {
    dir: PathBuf,
    stem: String,
}

/// When a file is full, and what the directory may keep.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Limits {
    /// Start a new file once this one has this many bytes.
    pub max_bytes: Option<u64>,
    /// Start a new file once this one spans this long of the run's clock.
    pub max_duration: Option<Duration>,
    /// Delete the oldest files of the series while they take more.
    pub keep_bytes: Option<u64>,
    /// Delete files of the series last written longer ago.
    pub keep_age: Option<Duration>,
}

impl Limits {
    /// Whether the output is split at all.
    pub fn splits(&self) -> bool {
        self.max_bytes.is_some() || self.max_duration.is_some()
    }

    /// Whether a file of `bytes` spanning `span` is full.
    pub fn full(&self, bytes: u64, span: Duration) -> bool {
        self.max_bytes.is_some_and(|m| bytes >= m) || self.max_duration.is_some_and(|m| span >= m)
    }
}

impl Series {
    /// The series `output` names: `dir/run.mcap` is `dir/run-NNNN.mcap`.
    pub fn new(output: &Path) -> Self {
        let dir = output
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."))
            .to_path_buf();
        let stem = output.file_stem().map_or_else(
            || "recording".to_owned(),
            |s| s.to_string_lossy().into_owned(),
        );
        Self { dir, stem }
    }

    /// File `index` of the series.
    pub fn path(&self, index: u64) -> PathBuf {
        self.dir.join(format!("{}-{index:04}.mcap", self.stem))
    }

    fn index_of(&self, name: &str) -> Option<u64> {
        let digits = name
            .strip_prefix(&self.stem)?
            .strip_prefix('-')?
            .strip_suffix(".mcap")?;
        // At most 15 digits: a planted name near u64::MAX must not leave the
        // series without numbers.
        if !(4..=15).contains(&digits.len()) || !digits.bytes().all(|b| b.is_ascii_digit()) {
            return None;
        }
        digits.parse().ok()
    }

    /// The series' files in the directory, oldest (lowest index) first,
    /// with their sizes and modification times. Links and directories of a
    /// matching name are not the series' and are left alone.
    pub fn existing(&self) -> Vec<(u64, PathBuf, u64, SystemTime)> {
        let Ok(entries) = std::fs::read_dir(&self.dir) else {
            return Vec::new();
        };
        let mut out: Vec<_> = entries
            .filter_map(Result::ok)
            .filter_map(|e| {
                let index = self.index_of(&e.file_name().to_string_lossy())?;
                let meta = std::fs::symlink_metadata(e.path()).ok()?;
                meta.is_file().then(|| {
                    let modified = meta.modified().unwrap_or(SystemTime::UNIX_EPOCH);
                    (index, e.path(), meta.len(), modified)
                })
            })
            .collect();
        out.sort_by_key(|(index, ..)| *index);
        out
    }

    /// The index after the highest already in the directory: a recorder
    /// started again numbers on, it never overwrites an earlier run.
    pub fn next_index(&self) -> u64 {
        self.existing()
            .last()
            .map_or(0, |(i, ..)| i.saturating_add(1))
    }

    /// Deletes the oldest files of the series beyond `limits`' budget,
    /// never `current` (the file being written); returns what it deleted.
    pub fn prune(&self, limits: &Limits, current: &Path, now: SystemTime) -> Vec<PathBuf> {
        if limits.keep_bytes.is_none() && limits.keep_age.is_none() {
            return Vec::new();
        }
        let files = self.existing();
        let mut total: u64 = files.iter().map(|(_, _, len, _)| len).sum();
        let mut deleted = Vec::new();
        for (_, path, len, modified) in files {
            if path == current {
                continue;
            }
            let too_much = limits.keep_bytes.is_some_and(|k| total > k);
            let too_old = limits
                .keep_age
                .is_some_and(|age| now.duration_since(modified).unwrap_or_default() > age);
            if !(too_much || too_old) {
                continue;
            }
            match std::fs::remove_file(&path) {
                Ok(()) => {
                    total -= len;
                    deleted.push(path);
                }
                Err(e) => tracing::warn!(file = %path.display(), "could not delete: {e}"),
            }
        }
        deleted
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("agv-rotate-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn series_names_number_on_after_earlier_runs() {
        let dir = temp_dir("names");
        let series = Series::new(&dir.join("run.mcap"));
        assert_eq!(series.path(3), dir.join("run-0003.mcap"));
        assert_eq!(series.next_index(), 0);
        for name in [
            "run-0000.mcap",
            "run-0007.mcap",
            "run-7.mcap",
            "other-0009.mcap",
            "run-00x1.mcap",
        ] {
            std::fs::write(dir.join(name), b"x").unwrap();
        }
        assert_eq!(series.next_index(), 8);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn prune_deletes_the_oldest_beyond_the_budget_never_the_current_file() {
        let dir = temp_dir("prune");
        let series = Series::new(&dir.join("run.mcap"));
        for i in 0..5 {
            std::fs::write(series.path(i), vec![0u8; 100]).unwrap();
        }
        let limits = Limits {
            keep_bytes: Some(250),
            ..Limits::default()
        };
        let deleted = series.prune(&limits, &series.path(4), SystemTime::now());
        assert_eq!(
            deleted,
            vec![series.path(0), series.path(1), series.path(2)]
        );
        assert_eq!(series.existing().len(), 2);
        // An age budget: everything older goes, but the current file.
        let limits = Limits {
            keep_age: Some(Duration::from_secs(60)),
            ..Limits::default()
        };
        let later = SystemTime::now() + Duration::from_secs(3600);
        let deleted = series.prune(&limits, &series.path(4), later);
        assert_eq!(deleted, vec![series.path(3)]);
        assert!(series.path(4).exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_link_named_like_the_series_is_not_deleted() {
        let dir = temp_dir("link");
        let series = Series::new(&dir.join("run.mcap"));
        let target = dir.join("precious");
        std::fs::write(&target, vec![0u8; 1000]).unwrap();
        std::os::unix::fs::symlink(&target, series.path(0)).unwrap();
        let limits = Limits {
            keep_bytes: Some(1),
            ..Limits::default()
        };
        assert!(
            series
                .prune(&limits, &series.path(1), SystemTime::now())
                .is_empty()
        );
        assert!(target.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
