//! Folder watching through notify's debouncer. Folders, not files, are watched, so editors that
//! save by writing a temporary file and renaming it over the original (vim, JetBrains,
//! Sublime) are seen like any other write.

use notify::RecursiveMode;
use notify_debouncer_full::{DebounceEventResult, Debouncer, RecommendedCache, new_debouncer};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, RecvTimeoutError, channel};
use std::time::Duration;

/// How long the debouncer waits for a burst of events to settle.
pub const DEBOUNCE: Duration = Duration::from_millis(50);

/// Why watching stopped or could not start.
#[derive(Debug, thiserror::Error)]
pub enum WatchError {
    #[error("cannot start the file watcher: {0}")]
    Start(notify::Error),
    #[error("cannot watch {}: {source}", .folder.display())]
    Folder {
        folder: PathBuf,
        source: notify::Error,
    },
    #[error("the file watcher stopped")]
    Stopped,
    #[error("file watcher: {}", .0.join("; "))]
    Events(Vec<String>),
}

pub struct Watcher {
    _debouncer: Debouncer<notify::RecommendedWatcher, RecommendedCache>,
    events: Receiver<DebounceEventResult>,
}

/// Whether a path is worth reacting to: our own atomic-save temporaries and editors' swap and
/// backup files are not.
pub fn relevant(path: &Path) -> bool {
    let Some(name) = path.file_name().map(|n| n.to_string_lossy()) else {
        return false;
    };
    if name.starts_with('.')
        || name.ends_with('~')
        || name.ends_with(".swp")
        || name.ends_with(".swx")
    {
        return false;
    }
    // vim probes write permission with a file named 4913.
    name != "4913"
}

impl Watcher {
    /// Watches each existing folder (recursively).
    pub fn new(folders: &[PathBuf]) -> Result<Watcher, WatchError> {
        let (tx, rx) = channel();
        let mut debouncer = new_debouncer(DEBOUNCE, None, tx).map_err(WatchError::Start)?;
        let mut watched = BTreeSet::new();
        for folder in folders {
            if folder.is_dir() && watched.insert(folder.clone()) {
                debouncer
                    .watch(folder, RecursiveMode::Recursive)
                    .map_err(|source| WatchError::Folder {
                        folder: folder.clone(),
                        source,
                    })?;
            }
        }
        Ok(Watcher {
            _debouncer: debouncer,
            events: rx,
        })
    }

    /// Waits up to `timeout` for changes; returns the changed paths (sorted, deduplicated),
    /// empty on timeout. Watcher errors are returned as messages.
    pub fn wait(&self, timeout: Duration) -> Result<Vec<PathBuf>, WatchError> {
        let mut paths = BTreeSet::new();
        let first = match self.events.recv_timeout(timeout) {
            Ok(batch) => batch,
            Err(RecvTimeoutError::Timeout) => return Ok(Vec::new()),
            Err(RecvTimeoutError::Disconnected) => {
                return Err(WatchError::Stopped);
            }
        };
        let mut batches = vec![first];
        while let Ok(more) = self.events.try_recv() {
            batches.push(more);
        }
        for batch in batches {
            match batch {
                Ok(events) => {
                    for e in events {
                        if matches!(e.event.kind, notify::EventKind::Access(_)) {
                            continue;
                        }
                        for p in &e.event.paths {
                            if relevant(p) {
                                paths.insert(p.clone());
                            }
                        }
                    }
                }
                Err(errors) => {
                    return Err(WatchError::Events(
                        errors.iter().map(|e| e.to_string()).collect(),
                    ));
                }
            }
        }
        Ok(paths.into_iter().collect())
    }
}
