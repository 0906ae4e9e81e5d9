//! One launcher per domain: an exclusive `flock` on a file in the domain's
//! run directory, held for the launcher's life (the kernel drops it when
//! the process dies, however it dies, so a crashed launcher never blocks
//! the next one). The file holds the holder's pid, for the refusal message.
use agv_shared::domain::Domain;
use anyhow::{Context as _, bail};
use std::fs::File;
use std::io::{Read as _, Seek as _, Write as _};
use std::os::fd::AsRawFd as _;
use std::path::PathBuf;

/// The held lock; released on drop.
#[derive(Debug)]
pub struct LaunchLock {
    _file: File,
}

impl LaunchLock {
    /// Takes the lock, or says which launcher holds it.
    pub fn take(domain: &Domain) -> anyhow::Result<Self> {
        domain.ensure_run_dir()?;
        let path: PathBuf = domain.launcher_lock();
        let mut file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .with_context(|| format!("opening {}", path.display()))?;
        // SAFETY: flock on a descriptor this function owns.
        let locked = unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) } == 0;
        if !locked {
            let mut holder = String::new();
            let _ = file.read_to_string(&mut holder);
            bail!(
                "domain {} already has a running launcher (pid {}); stop it first or use another --domain",
                domain.name(),
                holder.trim()
            );
        }
        file.set_len(0)?;
        file.rewind()?;
        writeln!(file, "{}", std::process::id())?;
        Ok(Self { _file: file })
    }
}
