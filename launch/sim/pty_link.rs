//! The link an emulated serial device (the NAV-200 on a pseudo-terminal)
//! is reached through. Making it must never destroy a user's file: an
//! existing path is replaced only when it is a symbolic link to a
//! pseudo-terminal (what an earlier emulator left), and on the way out the
//! link is removed only while it still points at this process's pty.
use anyhow::{Context as _, bail};
use std::path::{Path, PathBuf};

/// A symbolic link to a pty, removed on drop if it is still ours.
#[derive(Debug)]
pub struct PtyLink {
    link: PathBuf,
    target: PathBuf,
}

impl PtyLink {
    /// Links `link` to `target` (a `/dev/pts/N`).
    pub fn create(link: &Path, target: &Path) -> anyhow::Result<Self> {
        if let Ok(meta) = std::fs::symlink_metadata(link) {
            let stale_pty_link = meta.file_type().is_symlink()
                && std::fs::read_link(link).is_ok_and(|t| t.starts_with("/dev/pts/"));
            if !stale_pty_link {
                bail!(
                    "{} exists and is not a link to a pseudo-terminal (a file, a directory or another link): refusing to replace it; remove it or choose another path",
                    link.display()
                );
            }
            std::fs::remove_file(link)
                .with_context(|| format!("removing the stale link {}", link.display()))?;
        }
        std::os::unix::fs::symlink(target, link)
            .with_context(|| format!("linking {} to {}", link.display(), target.display()))?;
        Ok(Self {
            link: link.to_owned(),
            target: target.to_owned(),
        })
    }
}

impl Drop for PtyLink {
    fn drop(&mut self) {
        if std::fs::read_link(&self.link).is_ok_and(|t| t == self.target) {
            let _ = std::fs::remove_file(&self.link);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_regular_file_is_refused_and_kept_and_a_stale_pty_link_replaced() {
        let dir = std::env::temp_dir().join(format!("agv-ptylink-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("precious");
        std::fs::write(&file, "user data").unwrap();
        let err = PtyLink::create(&file, Path::new("/dev/pts/0")).unwrap_err();
        assert!(err.to_string().contains("precious"), "{err}");
        assert_eq!(std::fs::read_to_string(&file).unwrap(), "user data");

        let other = dir.join("other-link");
        std::os::unix::fs::symlink(&file, &other).unwrap();
        assert!(PtyLink::create(&other, Path::new("/dev/pts/0")).is_err());
        assert_eq!(std::fs::read_link(&other).unwrap(), file);

        let stale = dir.join("stale");
        std::os::unix::fs::symlink("/dev/pts/999", &stale).unwrap();
        let link = PtyLink::create(&stale, Path::new("/dev/pts/1")).unwrap();
        assert_eq!(std::fs::read_link(&stale).unwrap(), Path::new("/dev/pts/1"));
        drop(link);
        assert!(
            std::fs::symlink_metadata(&stale).is_err(),
            "removed on drop"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
