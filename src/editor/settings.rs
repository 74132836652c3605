//! What the editor remembers between sessions of a project: the panel layout (which panels
//! are open and how wide) and the recently opened graphs. Kept in `.atelier/editor.ron` of the
//! project (beside the recovery files, ignored by git); a missing or unreadable file means
//! the defaults, with a warning for the second.

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// How many graphs "Open Recent" lists.
pub const RECENT_FILES: usize = 10;

/// Least time between two writes of the settings file while panels are being resized.
const WRITE_EVERY: Duration = Duration::from_secs(1);

/// The side panels: whether each is open and its size (points).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PanelLayout {
    pub inspector_open: bool,
    pub inspector_width: f32,
    pub viewer_open: bool,
    pub viewer_width: f32,
    pub log_open: bool,
    pub log_height: f32,
}

impl Default for PanelLayout {
    /// The canvas gets most of the window: about 55 % of a 1500-point window.
    fn default() -> Self {
        PanelLayout {
            inspector_open: true,
            inspector_width: 270.0,
            viewer_open: true,
            viewer_width: 420.0,
            log_open: true,
            log_height: 64.0,
        }
    }
}

impl PanelLayout {
    /// Sizes clamped to what a panel can be (a hand-edited file may say anything).
    fn sane(mut self) -> PanelLayout {
        let fix = |v: f32, lo: f32, hi: f32, default: f32| {
            if v.is_finite() {
                v.clamp(lo, hi)
            } else {
                default
            }
        };
        let d = PanelLayout::default();
        self.inspector_width = fix(self.inspector_width, 160.0, 1200.0, d.inspector_width);
        self.viewer_width = fix(self.viewer_width, 200.0, 2000.0, d.viewer_width);
        self.log_height = fix(self.log_height, 40.0, 800.0, d.log_height);
        self
    }
}

/// The file's content.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct EditorSettings {
    pub layout: PanelLayout,
    /// Graphs opened or saved, most recent first.
    pub recent: Vec<PathBuf>,
}

impl EditorSettings {
    /// Puts `path` first in the recent list (once), dropping the oldest beyond
    /// [`RECENT_FILES`].
    pub fn remember(&mut self, path: &Path) {
        let path = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
        self.recent.retain(|p| *p != path);
        self.recent.insert(0, path);
        self.recent.truncate(RECENT_FILES);
    }
}

/// The settings and where they live.
pub(super) struct Settings {
    pub(super) now: EditorSettings,
    written: EditorSettings,
    path: Option<PathBuf>,
    last_write: Option<Instant>,
}

impl Settings {
    /// Reads the settings file (`None`: remember nothing, as in tests); the second value is a
    /// warning when the file exists but cannot be used.
    pub(super) fn load(path: Option<PathBuf>) -> (Settings, Option<String>) {
        let (now, warning) = match path.as_deref().map(read) {
            Some(Ok(s)) => (s, None),
            Some(Err(e)) => (EditorSettings::default(), Some(e)),
            None => (EditorSettings::default(), None),
        };
        let settings = Settings {
            written: now.clone(),
            now,
            path,
            last_write: None,
        };
        (settings, warning)
    }

    /// Writes the file when something changed (at most once a second unless `now` is set).
    pub(super) fn flush(&mut self, force: bool) -> Result<(), String> {
        if self.now == self.written {
            return Ok(());
        }
        if !force && self.last_write.is_some_and(|t| t.elapsed() < WRITE_EVERY) {
            return Ok(());
        }
        let Some(path) = &self.path else {
            self.written = self.now.clone();
            return Ok(());
        };
        self.last_write = Some(Instant::now());
        self.written = self.now.clone();
        write(path, &self.now)
    }
}

fn read(path: &Path) -> Result<EditorSettings, String> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Default::default()),
        Err(e) => {
            return Err(format!(
                "{}: {e}; the editor uses its defaults",
                path.display()
            ));
        }
    };
    let mut s: EditorSettings = ron::from_str(&text).map_err(|e| {
        format!(
            "{}: {e}; the editor uses its defaults (the file is rewritten when the layout changes)",
            path.display()
        )
    })?;
    s.layout = s.layout.sane();
    s.recent.truncate(RECENT_FILES);
    Ok(s)
}

fn write(path: &Path, settings: &EditorSettings) -> Result<(), String> {
    let text = ron::ser::to_string_pretty(settings, ron::ser::PrettyConfig::default())
        .map_err(|e| format!("editor settings: {e}"))?;
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let beside = path.with_extension("ron.tmp");
    std::fs::write(&beside, text).map_err(|e| format!("{}: {e}", beside.display()))?;
    std::fs::rename(&beside, path).map_err(|e| format!("{}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recent_files_are_unique_newest_first_and_bounded() {
        let mut s = EditorSettings::default();
        for i in 0..15 {
            s.remember(Path::new(&format!("/nowhere/g{i}.ron")));
        }
        s.remember(Path::new("/nowhere/g3.ron"));
        assert_eq!(s.recent.len(), RECENT_FILES);
        assert_eq!(s.recent[0], PathBuf::from("/nowhere/g3.ron"));
        assert_eq!(s.recent[1], PathBuf::from("/nowhere/g14.ron"));
        assert_eq!(s.recent.iter().filter(|p| p.ends_with("g3.ron")).count(), 1);
    }

    #[test]
    fn settings_round_trip_and_a_broken_file_means_defaults_with_a_warning() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("editor.ron");
        let (mut s, warning) = Settings::load(Some(path.clone()));
        assert!(warning.is_none());
        s.now.layout.viewer_open = false;
        s.now.layout.inspector_width = 333.0;
        s.now.remember(Path::new("/nowhere/a.ron"));
        s.flush(true).expect("written");
        let (again, _) = Settings::load(Some(path.clone()));
        assert_eq!(again.now, s.now);
        std::fs::write(&path, "(layout: (viewer_width: \"wide\"))").expect("write");
        let (broken, warning) = Settings::load(Some(path.clone()));
        assert_eq!(broken.now, EditorSettings::default());
        let warning = warning.expect("a warning");
        assert!(warning.contains("editor.ron"), "{warning}");
        std::fs::write(&path, "(layout: (viewer_width: inf, log_height: 1e9))").expect("write");
        let (clamped, _) = Settings::load(Some(path));
        assert_eq!(
            clamped.now.layout.viewer_width,
            PanelLayout::default().viewer_width
        );
        assert_eq!(clamped.now.layout.log_height, 800.0);
    }
}
