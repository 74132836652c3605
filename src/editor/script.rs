//! Scripted input for the real window (`ATELIER_EDIT_SCRIPT`): keys, text and clicks fed to
//! egui as if typed, so a test under Xvfb drives the same event path as a user (shortcuts,
//! the file dialog, Quit) without an X automation tool.
//!
//! One command per line, `#` starts a comment:
//! `key [ctrl+][shift+][alt+]NAME` (egui key names: `S`, `Enter`, `Escape`, `A`, …),
//! `text WORDS`, `move X Y`, `click X Y` (window points), `wait FRAMES`.
//! Commands run one every few frames, after the first picture is on screen.

/// Frames between two commands, so each has been drawn (a dialog open, a field focused)
/// before the next arrives.
const FRAMES_BETWEEN: u32 = 3;

#[derive(Debug, Clone, PartialEq)]
pub enum Step {
    Key(egui::Modifiers, egui::Key),
    Text(String),
    Move(egui::Pos2),
    Click(egui::Pos2),
    Wait(u32),
}

/// Reads a script; an unknown command names its line.
pub fn parse(text: &str) -> Result<Vec<Step>, String> {
    let mut steps = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let at = |what: String| format!("editor script, line {}: {what}", n + 1);
        let (command, rest) = line.split_once(' ').unwrap_or((line, ""));
        let rest = rest.trim();
        let point = || -> Result<egui::Pos2, String> {
            let v: Vec<f32> = rest
                .split_whitespace()
                .map(str::parse)
                .collect::<Result<_, _>>()
                .map_err(|_| at(format!("`{rest}` is not two numbers")))?;
            match v[..] {
                [x, y] if x.is_finite() && y.is_finite() => Ok(egui::pos2(x, y)),
                _ => Err(at(format!("`{rest}` is not two numbers"))),
            }
        };
        steps.push(match command {
            "key" => {
                let mut modifiers = egui::Modifiers::NONE;
                let mut parts: Vec<&str> = rest.split('+').collect();
                let name = parts.pop().unwrap_or("");
                for m in parts {
                    match m.to_ascii_lowercase().as_str() {
                        "ctrl" | "cmd" => modifiers |= egui::Modifiers::COMMAND,
                        "shift" => modifiers |= egui::Modifiers::SHIFT,
                        "alt" => modifiers |= egui::Modifiers::ALT,
                        other => return Err(at(format!("unknown modifier `{other}`"))),
                    }
                }
                let key = egui::Key::from_name(name)
                    .ok_or_else(|| at(format!("unknown key `{name}`")))?;
                Step::Key(modifiers, key)
            }
            "text" => Step::Text(rest.to_string()),
            "move" => Step::Move(point()?),
            "click" => Step::Click(point()?),
            "wait" => Step::Wait(
                rest.parse()
                    .map_err(|_| at(format!("`{rest}` is not a number of frames")))?,
            ),
            other => return Err(at(format!("unknown command `{other}`"))),
        });
    }
    Ok(steps)
}

/// A script being played.
pub struct Player {
    steps: std::collections::VecDeque<Step>,
    countdown: u32,
}

impl Player {
    pub fn new(steps: Vec<Step>) -> Player {
        Player {
            steps: steps.into(),
            countdown: FRAMES_BETWEEN,
        }
    }

    pub fn finished(&self) -> bool {
        self.steps.is_empty()
    }

    /// The events of this frame (none most frames), once `ready`.
    pub fn events(&mut self, ready: bool) -> Vec<egui::Event> {
        if !ready {
            return Vec::new();
        }
        if self.countdown > 0 {
            self.countdown -= 1;
            return Vec::new();
        }
        let Some(step) = self.steps.pop_front() else {
            return Vec::new();
        };
        self.countdown = FRAMES_BETWEEN;
        match step {
            Step::Wait(frames) => {
                self.countdown = frames;
                Vec::new()
            }
            Step::Key(modifiers, key) => [true, false]
                .into_iter()
                .map(|pressed| egui::Event::Key {
                    key,
                    physical_key: None,
                    pressed,
                    repeat: false,
                    modifiers,
                })
                .collect(),
            Step::Text(text) => vec![egui::Event::Text(text)],
            Step::Move(pos) => vec![egui::Event::PointerMoved(pos)],
            Step::Click(pos) => [true, false]
                .into_iter()
                .map(|pressed| egui::Event::PointerButton {
                    pos,
                    button: egui::PointerButton::Primary,
                    pressed,
                    modifiers: egui::Modifiers::NONE,
                })
                .chain([egui::Event::PointerMoved(pos)])
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_script_reads_and_a_bad_line_is_named() {
        let steps =
            parse("# save a copy\nkey ctrl+shift+S\ntext copy\nkey Enter\nclick 10 20\nwait 5\n")
                .expect("parses");
        assert_eq!(
            steps[0],
            Step::Key(
                egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
                egui::Key::S
            )
        );
        assert_eq!(steps[1], Step::Text("copy".to_string()));
        assert_eq!(steps[3], Step::Click(egui::pos2(10.0, 20.0)));
        assert_eq!(steps[4], Step::Wait(5));
        let e = parse("key ctrl+S\nkey hyper+S").expect_err("bad modifier");
        assert_eq!(e, "editor script, line 2: unknown modifier `hyper`");
        let e = parse("click 1").expect_err("one number");
        assert!(e.contains("line 1") && e.contains("two numbers"), "{e}");
        let e = parse("dance").expect_err("no such command");
        assert_eq!(e, "editor script, line 1: unknown command `dance`");
    }

    #[test]
    fn steps_are_spaced_by_frames() {
        let mut p = Player::new(parse("text a\ntext b").expect("parses"));
        assert!(p.events(false).is_empty());
        let frames: Vec<usize> = (0..10).map(|_| p.events(true).len()).collect();
        assert_eq!(frames, [0, 0, 0, 1, 0, 0, 0, 1, 0, 0]);
        assert!(p.finished());
    }
}
