//! A domain is one isolated agv system on a host: its own iceoryx2 prefix
//! (shared-memory names) and root path (service and node directories). Two
//! domains never see each other's samples, which is what lets tests run in
//! parallel and several systems share a host.
//!
//! Layout for domain `NAME` (runtime dir `/dev/shm` unless `AGV_RUNTIME_DIR`
//! says otherwise; tmpfs, because iceoryx2's node liveness uses file locks
//! there on every discovery):
//! * shared memory `/dev/shm/agv.NAME.*`
//! * root directory `<runtime dir>/agv.NAME/` (owner-only)
//!
//! Shared memory is owner read/write only unless agv is built with the
//! `world-accessible-shm` feature (iceoryx2's `dev_permissions`).
use crate::transport::error::TransportError;
use iceoryx2::config::Config;
use iceoryx2::node::NodeView;
use iceoryx2::prelude::*;
use iceoryx2::prelude::{FileName, Path as IoxPath};
use std::os::unix::fs::DirBuilderExt;
use std::path::{Path, PathBuf};

/// The domain used when none is given.
pub const DEFAULT_DOMAIN: &str = "agv";
/// Longest domain name. The name appears twice in the path of iceoryx2's
/// event sockets (root directory and file prefix), and a Unix socket path
/// has 108 bytes: with the root in /dev/shm, 26 characters still fit, 28
/// do not (measured); 24 leaves room.
pub const MAX_DOMAIN_LEN: usize = 24;
/// Bytes of an event socket path besides the root directory and twice the
/// name (measured on iceoryx2 0.10 with a margin).
const SOCKET_PATH_OVERHEAD: usize = 47;
/// Longest Unix socket path.
const SOCKET_PATH_MAX: usize = 107;
/// Environment variable that moves the root directories.
pub const RUNTIME_DIR_ENV: &str = "AGV_RUNTIME_DIR";
const SHM_DIR: &str = "/dev/shm";

/// Why a domain cannot be used or cleaned.
#[derive(Debug, thiserror::Error)]
pub enum DomainError {
    /// The name has characters other than ASCII letters, digits, `_`, `-`.
    #[error(
        "invalid domain name {name:?}: use 1 to {MAX_DOMAIN_LEN} ASCII letters, digits, '_' or '-'"
    )]
    InvalidName {
        /// The offending name.
        name: String,
    },
    /// The runtime directory is so long that iceoryx2's socket paths would
    /// not fit.
    #[error(
        "domain {name:?} under {runtime_dir:?}: iceoryx2's socket paths would exceed {SOCKET_PATH_MAX} bytes; use a shorter {RUNTIME_DIR_ENV} or domain name"
    )]
    PathTooLong {
        /// The domain.
        name: String,
        /// The runtime directory.
        runtime_dir: PathBuf,
    },
    /// The root directory could not be created.
    #[error("cannot create domain directory {path}: {source}")]
    CreateDir {
        /// The directory.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The domain's directory is not this user's alone.
    #[error("refusing domain directory {path}: it {why}; remove it or choose another --domain")]
    Unsafe {
        /// The directory.
        path: PathBuf,
        /// What is wrong with it.
        why: String,
    },
    /// Live processes still use the domain.
    #[error(
        "domain {domain} is in use by {alive} live node(s) (pids {pids:?}); stop them or use --force"
    )]
    InUse {
        /// The domain.
        domain: String,
        /// Live nodes.
        alive: usize,
        /// Their process ids.
        pids: Vec<u32>,
    },
    /// A file could not be removed.
    #[error("cannot remove {path}: {source}")]
    Remove {
        /// The file or directory.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// iceoryx2 refused a path or name.
    #[error("iceoryx2 rejected {what} {value:?}")]
    Iceoryx {
        /// Which setting.
        what: &'static str,
        /// Its value.
        value: String,
    },
}

/// What `clean` did.
#[derive(Debug, Default, Clone, PartialEq, Eq)]
pub struct CleanReport {
    /// Dead nodes whose resources iceoryx2 removed.
    pub dead_nodes_cleaned: usize,
    /// Live nodes present (only with `force`).
    pub alive_nodes: usize,
    /// Files and directories removed afterwards.
    pub files_removed: usize,
}

/// An isolated agv system.
#[derive(Debug, Clone)]
pub struct Domain {
    name: String,
    root: PathBuf,
    config: Config,
}

impl Domain {
    /// The domain `name`, with its root under the runtime directory.
    pub fn new(name: &str) -> Result<Self, DomainError> {
        let runtime = std::env::var_os(RUNTIME_DIR_ENV)
            .map(PathBuf::from)
            .unwrap_or_else(|| PathBuf::from(SHM_DIR));
        Self::with_runtime_dir(name, &runtime)
    }

    /// The domain `name` with its root directory under `runtime_dir`.
    pub fn with_runtime_dir(name: &str, runtime_dir: &Path) -> Result<Self, DomainError> {
        let valid = !name.is_empty()
            && name.len() <= MAX_DOMAIN_LEN
            && name
                .bytes()
                .all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-');
        if !valid {
            return Err(DomainError::InvalidName {
                name: name.to_owned(),
            });
        }
        let dir_len = runtime_dir.as_os_str().len();
        if dir_len + 2 * name.len() + SOCKET_PATH_OVERHEAD > SOCKET_PATH_MAX {
            return Err(DomainError::PathTooLong {
                name: name.to_owned(),
                runtime_dir: runtime_dir.to_owned(),
            });
        }
        let root = runtime_dir.join(format!("agv.{name}"));
        let mut config = Config::default();
        let prefix = shm_prefix(name);
        config.global.prefix =
            FileName::new(prefix.as_bytes()).map_err(|_| DomainError::Iceoryx {
                what: "prefix",
                value: prefix.clone(),
            })?;
        let root_text = format!("{}/", root.display());
        let root_path = IoxPath::new(root_text.as_bytes()).map_err(|_| DomainError::Iceoryx {
            what: "root path",
            value: root_text.clone(),
        })?;
        config.global.set_root_path(&root_path);
        Ok(Self {
            name: name.to_owned(),
            root,
            config,
        })
    }

    /// The domain's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The iceoryx2 configuration every process of this domain uses.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The root directory (services and nodes).
    pub fn root_dir(&self) -> &Path {
        &self.root
    }

    /// Creates a node in this domain; `node_name` is a label for tools.
    pub fn node(&self, node_name: &str) -> Result<Node<ipc::Service>, TransportError> {
        self.ensure_root().map_err(|e| TransportError::Node {
            domain: self.name.clone(),
            cause: e.to_string(),
        })?;
        let node_name = NodeName::new(node_name).map_err(|e| TransportError::Node {
            domain: self.name.clone(),
            cause: format!("node name {node_name:?}: {e:?}"),
        })?;
        let node = NodeBuilder::new()
            .name(&node_name)
            .config(&self.config)
            // The services handle SIGINT/SIGTERM themselves through
            // `Node::wait` and the wait loop.
            .signal_handling_mode(SignalHandlingMode::HandleTerminationRequests)
            .create::<ipc::Service>()
            .map_err(|e| TransportError::Node {
                domain: self.name.clone(),
                cause: format!("{e:?}"),
            })?;
        self.restrict_permissions();
        Ok(node)
    }

    /// iceoryx2 creates its per-prefix node counter (`*.global_mgmt`)
    /// world-writable whatever the build; everything else is owner-only
    /// already. Tighten it so another user cannot tamper with the domain.
    fn restrict_permissions(&self) {
        if cfg!(feature = "world-accessible-shm") {
            return;
        }
        use std::os::unix::fs::PermissionsExt;
        for path in self.leftovers() {
            let Ok(meta) = std::fs::metadata(&path) else {
                continue;
            };
            let mode = meta.permissions().mode();
            let allowed = if meta.is_dir() { 0o755 } else { 0o600 };
            if mode & 0o777 & !allowed != 0 {
                let tightened = std::fs::Permissions::from_mode(mode & allowed);
                if let Err(e) = std::fs::set_permissions(&path, tightened) {
                    tracing::warn!(path = %path.display(), "cannot restrict permissions: {e}");
                }
            }
        }
    }

    /// Where an operator's latched stop is on record: beside the root
    /// directory, not in it, so that cleaning the domain (the launcher's
    /// end-of-run clean, a tool's) keeps it. Only `agv release` (or `agv
    /// clean --force`) removes it.
    pub fn operator_stop_record(&self) -> PathBuf {
        self.root
            .with_file_name(format!("agv.{}.operator-stop", self.name))
    }

    /// agv's own files in the domain (the launcher's lock, the NAV-200
    /// link, the plant's and the world's records), beside iceoryx2's.
    pub fn run_dir(&self) -> PathBuf {
        self.root.join("run")
    }

    /// Creates [`Domain::run_dir`], owner-only, if it is missing.
    pub fn ensure_run_dir(&self) -> Result<(), DomainError> {
        self.ensure_root()?;
        let dir = self.run_dir();
        std::fs::DirBuilder::new()
            .mode(0o700)
            .create(&dir)
            .or_else(|e| {
                if e.kind() == std::io::ErrorKind::AlreadyExists {
                    Ok(())
                } else {
                    Err(e)
                }
            })
            .map_err(|source| DomainError::CreateDir {
                path: dir.clone(),
                source,
            })?;
        check_private_dir(&dir)
    }

    /// Creates the root directory, owner-only, if it is missing.
    pub fn ensure_root(&self) -> Result<(), DomainError> {
        std::fs::DirBuilder::new()
            .recursive(true)
            .mode(0o700)
            .create(&self.root)
            .map_err(|source| DomainError::CreateDir {
                path: self.root.clone(),
                source,
            })?;
        check_private_dir(&self.root)
    }

    /// Everything this domain has on the file system: shared-memory objects
    /// and the root directory. Empty after a complete clean.
    pub fn leftovers(&self) -> Vec<PathBuf> {
        let prefix = shm_prefix(&self.name);
        let mut found: Vec<PathBuf> = std::fs::read_dir(SHM_DIR)
            .into_iter()
            .flatten()
            .flatten()
            .filter(|e| e.file_name().to_string_lossy().starts_with(&prefix))
            .map(|e| e.path())
            .collect();
        if self.root.exists() {
            found.push(self.root.clone());
        }
        let record = self.operator_stop_record();
        if record.exists() && !found.contains(&record) {
            found.push(record);
        }
        found.sort();
        found
    }

    /// The process ids of the live nodes in this domain.
    pub fn live_pids(&self) -> Vec<u32> {
        let mut pids = Vec::new();
        if !self.root.exists() {
            return pids;
        }
        let _ = Node::<ipc::Service>::list(&self.config, |state| {
            if let NodeState::Alive(view) = state
                && let Some(details) = view.details()
            {
                pids.push(details.process_id().value() as u32);
            }
            CallbackProgression::Continue
        });
        pids
    }

    /// The launcher's lock file (`flock`ed while a launcher runs).
    pub fn launcher_lock(&self) -> PathBuf {
        self.run_dir().join("launcher.lock")
    }

    /// The pid a running launcher wrote into its lock, if one holds it.
    pub fn running_launcher(&self) -> Option<String> {
        use std::io::Read as _;
        use std::os::fd::AsRawFd as _;
        let mut file = std::fs::File::open(self.launcher_lock()).ok()?;
        // SAFETY: flock on a descriptor this function owns; released when
        // it is closed at the end of the function.
        let free = unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_SH | libc::LOCK_NB) } == 0;
        if free {
            return None;
        }
        let mut pid = String::new();
        let _ = file.read_to_string(&mut pid);
        Some(pid.trim().to_owned())
    }

    /// Removes the domain's shared memory completely: first iceoryx2's own
    /// cleanup of dead nodes, then every remaining file of the domain but
    /// an operator's stop on record. Refuses while live nodes use it or a
    /// launcher holds it, unless `force` (which removes the record too).
    pub fn clean(&self, force: bool) -> Result<CleanReport, DomainError> {
        if !force && let Some(pid) = self.running_launcher() {
            return Err(DomainError::InUse {
                domain: self.name.clone(),
                alive: 1,
                pids: pid.parse().into_iter().collect(),
            });
        }
        self.clean_unlocked(force)
    }

    /// [`Domain::clean`] for the launcher that holds the lock, at its end.
    pub fn clean_as_launcher(&self) -> Result<CleanReport, DomainError> {
        self.clean_unlocked(false)
    }

    fn clean_unlocked(&self, force: bool) -> Result<CleanReport, DomainError> {
        let mut report = CleanReport::default();
        if self.root.exists() {
            let pids = self.live_pids();
            report.alive_nodes = pids.len();
            if !pids.is_empty() && !force {
                return Err(DomainError::InUse {
                    domain: self.name.clone(),
                    alive: pids.len(),
                    pids,
                });
            }
            report.dead_nodes_cleaned = cleanup_dead_nodes(self).cleaned;
        }
        let record = self.operator_stop_record();
        for path in self.leftovers() {
            if path == record && !force {
                // An operator's stop outlives the system it stopped.
                continue;
            }
            let removed = if path.is_dir() {
                std::fs::remove_dir_all(&path)
            } else {
                std::fs::remove_file(&path)
            };
            match removed {
                Ok(()) => report.files_removed += 1,
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(source) => return Err(DomainError::Remove { path, source }),
            }
        }
        Ok(report)
    }
}

/// What a dead-node sweep did.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct CleanupReport {
    /// Dead nodes whose resources were removed.
    pub cleaned: usize,
    /// Dead nodes that could not be cleaned (permissions, or being cleaned
    /// by someone else).
    pub failed: usize,
    /// Live nodes seen.
    pub alive: usize,
}

/// Removes the resources of every dead node in the domain (iceoryx2 has no
/// background thread: someone must do this after a crash, and the launcher
/// does it after every child exit).
pub fn cleanup_dead_nodes(domain: &Domain) -> CleanupReport {
    let mut report = CleanupReport::default();
    let listed = Node::<ipc::Service>::list(domain.config(), |state| {
        match state {
            NodeState::Alive(_) => report.alive += 1,
            NodeState::Dead(view) => match view.try_remove_stale_resources() {
                Ok(()) => report.cleaned += 1,
                Err(_) => report.failed += 1,
            },
            NodeState::Inaccessible(_) | NodeState::Undefined(_) => report.failed += 1,
        }
        CallbackProgression::Continue
    });
    if let Err(e) = listed {
        tracing::warn!(domain = domain.name(), "cannot list nodes: {e:?}");
    }
    report
}

/// Refuses a directory another user owns, one others may write, or a link
/// where a directory should be: someone else could plant, remove or swap
/// the domain's files.
fn check_private_dir(dir: &Path) -> Result<(), DomainError> {
    use std::os::unix::fs::MetadataExt;
    let meta = std::fs::symlink_metadata(dir).map_err(|source| DomainError::CreateDir {
        path: dir.to_owned(),
        source,
    })?;
    // SAFETY: geteuid has no preconditions and cannot fail.
    let uid = unsafe { libc::geteuid() };
    // Group or world write is what lets another user plant or remove files;
    // read and search bits only show names (the files are owner-only).
    let open_to_others = !cfg!(feature = "world-accessible-shm") && meta.mode() & 0o022 != 0;
    let why = if !meta.is_dir() {
        Some("is not a directory (a link or a file)".to_owned())
    } else if meta.uid() != uid && !cfg!(feature = "world-accessible-shm") {
        // (Built to share the domain between users, others may own it.)
        Some(format!(
            "is owned by uid {}, not by this user (uid {uid})",
            meta.uid()
        ))
    } else if open_to_others {
        Some(format!(
            "has mode {:o}: other users may write to it",
            meta.mode() & 0o777
        ))
    } else {
        None
    };
    match why {
        Some(why) => Err(DomainError::Unsafe {
            path: dir.to_owned(),
            why,
        }),
        None => Ok(()),
    }
}

/// Shared-memory names of domain `name` start with this. The trailing dot
/// cannot occur in a domain name, so `agv.a.` never matches domain `a_b`.
fn shm_prefix(name: &str) -> String {
    format!("agv.{name}.")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn domain_names_are_checked() {
        for bad in [
            "",
            "a.b",
            "a/b",
            "with space",
            "ü",
            &"x".repeat(MAX_DOMAIN_LEN + 1),
        ] {
            assert!(
                matches!(Domain::new(bad), Err(DomainError::InvalidName { .. })),
                "{bad:?} accepted"
            );
        }
        for good in ["agv", "test_1-a", "X"] {
            assert_eq!(
                Domain::new(good).map(|d| d.name().to_owned()).ok(),
                Some(good.to_owned())
            );
        }
    }

    #[test]
    fn a_runtime_dir_too_long_for_the_socket_paths_is_refused() {
        let longest = "x".repeat(MAX_DOMAIN_LEN);
        assert!(Domain::with_runtime_dir(&longest, Path::new(SHM_DIR)).is_ok());
        let deep = Path::new("/run/user/1000/a/rather/deep/runtime/directory");
        assert!(matches!(
            Domain::with_runtime_dir(&longest, deep),
            Err(DomainError::PathTooLong { .. })
        ));
        assert!(Domain::with_runtime_dir("agv", deep).is_ok());
    }

    #[test]
    fn domains_differ_in_prefix_and_root() {
        let a = Domain::new("a").expect("a");
        let ab = Domain::new("a_b").expect("a_b");
        assert_ne!(a.config().global.prefix, ab.config().global.prefix);
        assert_ne!(a.root_dir(), ab.root_dir());
        assert!(!shm_prefix("a_b").starts_with(&shm_prefix("a")));
    }
}
