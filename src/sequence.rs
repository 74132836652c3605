//! Frame ranges of an image sequence (`render --frames 1..48 -o shot_####.png`): parsing the
//! range, the file name of each frame and its scene time.
//!
//! A frame's image depends only on its number (time = frame / fps), never on the frames
//! rendered before it, so a farm can split a range into chunks on any machines.

use std::path::{Path, PathBuf};

/// The most frames one command renders (a typo such as `1..10000000` is refused).
pub const MAX_FRAMES: u32 = 100_000;

/// Why a frame range or an output pattern is refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SequenceError {
    #[error("`{text}` is not a frame range; use FIRST..LAST with whole numbers ≥ 0, e.g. 1..48")]
    NotARange { text: String },
    #[error("frame range {first}..{last}: the last frame comes before the first")]
    Backwards { first: u32, last: u32 },
    #[error(
        "frame range {first}..{last}: {} frames is more than one command renders (limit {MAX_FRAMES}); split the range",
        u64::from(*.last - *.first) + 1
    )]
    TooLong { first: u32, last: u32 },
    #[error(
        "{}: with --frames the output names each frame; put a run of # where the number goes, e.g. out_####.png",
        .pattern.display()
    )]
    NoFrameNumber { pattern: PathBuf },
    #[error(
        "{}: the file name holds {runs} runs of #; use one, e.g. out_####.png",
        .pattern.display()
    )]
    SeveralRuns { pattern: PathBuf, runs: usize },
}

/// For front ends that still report errors as text.
impl From<SequenceError> for String {
    fn from(e: SequenceError) -> String {
        e.to_string()
    }
}

/// An inclusive range of frame numbers, `A..B` (or `N` for one frame).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameRange {
    pub first: u32,
    pub last: u32,
}

impl FrameRange {
    pub fn parse(text: &str) -> Result<FrameRange, SequenceError> {
        let number = |s: &str| {
            s.trim()
                .parse::<u32>()
                .map_err(|_| SequenceError::NotARange {
                    text: text.to_string(),
                })
        };
        let (first, last) = match text.split_once("..") {
            Some((a, b)) => (number(a)?, number(b.trim_start_matches('='))?),
            None => {
                let n = number(text)?;
                (n, n)
            }
        };
        if last < first {
            return Err(SequenceError::Backwards { first, last });
        }
        if last - first >= MAX_FRAMES {
            return Err(SequenceError::TooLong { first, last });
        }
        Ok(FrameRange { first, last })
    }

    pub fn len(&self) -> u32 {
        self.last - self.first + 1
    }

    pub fn frames(&self) -> impl Iterator<Item = u32> {
        self.first..=self.last
    }
}

/// The scene time of a frame in seconds.
pub fn time_of(frame: u32, fps: f32) -> f32 {
    (f64::from(frame) / f64::from(fps)) as f32
}

/// Checks that an output pattern names the frame: its file name holds one run of `#`, which
/// each frame fills with its number padded to the run's width (`out_####.png`, frame 7:
/// `out_0007.png`).
pub fn check_pattern(pattern: &Path) -> Result<(), SequenceError> {
    let name = pattern
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    let runs = name
        .split(|c| c != '#')
        .filter(|run| !run.is_empty())
        .count();
    match runs {
        1 => Ok(()),
        0 => Err(SequenceError::NoFrameNumber {
            pattern: pattern.to_path_buf(),
        }),
        _ => Err(SequenceError::SeveralRuns {
            pattern: pattern.to_path_buf(),
            runs,
        }),
    }
}

/// The file of one frame (see [`check_pattern`]). A number wider than the run is written in
/// full.
pub fn frame_path(pattern: &Path, frame: u32) -> PathBuf {
    let name = pattern
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    let Some(start) = name.find('#') else {
        return pattern.to_path_buf();
    };
    let width = name[start..].chars().take_while(|c| *c == '#').count();
    let file = format!(
        "{}{:0width$}{}",
        &name[..start],
        frame,
        &name[start + width..],
        width = width
    );
    pattern.with_file_name(file)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_parse_inclusively_and_refuse_nonsense() {
        assert_eq!(
            FrameRange::parse("1..3"),
            Ok(FrameRange { first: 1, last: 3 })
        );
        assert_eq!(FrameRange::parse("1..3").map(|r| r.len()), Ok(3));
        assert_eq!(
            FrameRange::parse("12"),
            Ok(FrameRange {
                first: 12,
                last: 12
            })
        );
        assert!(
            FrameRange::parse("5..2")
                .unwrap_err()
                .to_string()
                .contains("comes before")
        );
        assert!(
            FrameRange::parse("a..b")
                .unwrap_err()
                .to_string()
                .contains("FIRST..LAST")
        );
        assert!(FrameRange::parse("-1..3").is_err());
        assert!(
            FrameRange::parse("0..4000000000")
                .unwrap_err()
                .to_string()
                .contains("split the range")
        );
    }

    #[test]
    fn frame_paths_fill_the_hash_run() {
        let p = Path::new("renders/out_####.png");
        assert_eq!(frame_path(p, 7), Path::new("renders/out_0007.png"));
        assert_eq!(frame_path(p, 123456), Path::new("renders/out_123456.png"));
        assert!(check_pattern(p).is_ok());
        assert!(
            check_pattern(Path::new("out.png"))
                .unwrap_err()
                .to_string()
                .contains("run of #")
        );
        assert!(
            check_pattern(Path::new("a_##_##.png"))
                .unwrap_err()
                .to_string()
                .contains("2 runs")
        );
    }
}
