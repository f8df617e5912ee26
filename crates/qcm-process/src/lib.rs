//! A world whose steps happen in another process, driven over a line protocol on its standard
//! input and output, so that a simulator in any language (a Python physics engine, a game, a
//! real robot's bridge) can be explored, learned and controlled like a built-in world.
//!
//! # Protocol
//!
//! One JSON object per line, UTF-8, in both directions.
//!
//! 1. The world starts by describing itself:
//!    `{"observed": ["temp"], "actions": [{"name": "heater", "signs": "0+"}], "step_s": 1.0}`
//!    (`signs` is a sign set as in model files, `?` for all three).
//! 2. Then, and after every request below, it sends one observation:
//!    `{"values": [18.5], "done": false}`, one number or `null` (missing) per observed variable,
//!    and whether the episode has ended.
//! 3. The agent sends `{"act": ["+"]}` (one sign or `null`, for idle, per action) to take a step,
//!    `{"reset": true}` to start a new episode, and `{"quit": true}` before it closes the pipe.
//!
//! Every read waits at most the timeout. A process that dies, falls silent, or sends a line that
//! is not what the protocol says ends the episode with a [`ProcessError`] naming the line and
//! what is wrong ([`ProcessWorld::error`]); nothing panics or hangs.
//!
//! `examples/worlds/thermostat.py` is a world in Python with only its standard library.

use std::io::{BufRead, BufReader, Write};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{Receiver, RecvTimeoutError, channel};
use std::time::Duration;

use qcm_algebra::{Sign, SignSet};
use qcm_world::{ActionVar, World};
use serde::Deserialize;

/// What went wrong with a world process.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ProcessError {
    /// The command could not be started.
    #[error("cannot start `{command}`: {message}")]
    Start {
        /// The command.
        command: String,
        /// The operating system's message.
        message: String,
    },
    /// The process closed its output (it exited or crashed).
    #[error("the world process ended before line {line} of its output")]
    Ended {
        /// The line that was expected.
        line: usize,
    },
    /// The process sent nothing within the timeout.
    #[error("the world process sent nothing for {timeout_s} s (waiting for line {line})")]
    Timeout {
        /// The line that was expected.
        line: usize,
        /// The timeout.
        timeout_s: f64,
    },
    /// A line that is not what the protocol says.
    #[error("line {line} of the world process: {message}")]
    Malformed {
        /// The line, from 1.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The agent could not write to the process.
    #[error("cannot write to the world process: {message}")]
    Write {
        /// The operating system's message.
        message: String,
    },
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Hello {
    observed: Vec<String>,
    actions: Vec<HelloAction>,
    step_s: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct HelloAction {
    name: String,
    #[serde(default = "any")]
    signs: String,
}

fn any() -> String {
    "?".to_owned()
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Values {
    values: Vec<Option<f64>>,
    #[serde(default)]
    done: bool,
}

/// A world in another process.
#[derive(Debug)]
pub struct ProcessWorld {
    child: Child,
    stdin: ChildStdin,
    lines: Receiver<Option<String>>,
    timeout: Duration,
    n_read: usize,
    observed: Vec<String>,
    actions: Vec<ActionVar>,
    step_s: f64,
    values: Vec<Option<f64>>,
    done: bool,
    error: Option<ProcessError>,
}

impl ProcessWorld {
    /// Starts `command` (the program, then its arguments) in the folder `dir` and reads its
    /// description and first observation, each within `timeout_s` (5 s where it is not a
    /// positive number).
    pub fn start(
        command: &[String],
        dir: &std::path::Path,
        timeout_s: f64,
    ) -> Result<ProcessWorld, ProcessError> {
        let text = command.join(" ");
        let (program, args) = command.split_first().ok_or_else(|| ProcessError::Start {
            command: text.clone(),
            message: "the command is empty".to_owned(),
        })?;
        let mut child = Command::new(program)
            .args(args)
            .current_dir(dir)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .map_err(|e| ProcessError::Start {
                command: text.clone(),
                message: e.to_string(),
            })?;
        let (Some(stdin), Some(stdout)) = (child.stdin.take(), child.stdout.take()) else {
            let _ = child.kill();
            return Err(ProcessError::Start {
                command: text,
                message: "no pipes to the process".to_owned(),
            });
        };
        // A reader thread, so that every read can time out.
        let (send, lines) = channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines() {
                if send.send(line.ok()).is_err() {
                    return;
                }
            }
            let _ = send.send(None);
        });
        let timeout = Duration::from_secs_f64(if timeout_s.is_finite() && timeout_s > 0.0 {
            timeout_s
        } else {
            5.0
        });
        let mut world = ProcessWorld {
            child,
            stdin,
            lines,
            timeout,
            n_read: 0,
            observed: Vec::new(),
            actions: Vec::new(),
            step_s: 1.0,
            values: Vec::new(),
            done: false,
            error: None,
        };
        let hello: Hello = world.read_line()?;
        let mut actions = Vec::new();
        for a in hello.actions {
            let signs = a
                .signs
                .parse::<SignSet>()
                .map_err(|e| world.malformed(format!("action `{}`: {e}", a.name)))?;
            actions.push(ActionVar {
                name: a.name,
                signs,
            });
        }
        if !(hello.step_s.is_finite() && hello.step_s > 0.0) {
            return Err(world.malformed(format!("step_s must be positive, not {}", hello.step_s)));
        }
        world.observed = hello.observed;
        world.actions = actions;
        world.step_s = hello.step_s;
        world.read_values()?;
        Ok(world)
    }

    /// The error that ended the episode, if one did.
    pub fn error(&self) -> Option<&ProcessError> {
        self.error.as_ref()
    }

    /// Asks the world for a new episode and reads its first observation.
    pub fn reset(&mut self) -> Result<(), ProcessError> {
        self.send(&serde_json::json!({"reset": true}))?;
        self.read_values()
    }

    fn malformed(&self, message: String) -> ProcessError {
        ProcessError::Malformed {
            line: self.n_read,
            message,
        }
    }

    fn read_line<T: for<'de> Deserialize<'de>>(&mut self) -> Result<T, ProcessError> {
        let line = self.n_read + 1;
        let text = match self.lines.recv_timeout(self.timeout) {
            Ok(Some(text)) => text,
            Ok(None) | Err(RecvTimeoutError::Disconnected) => {
                return Err(ProcessError::Ended { line });
            }
            Err(RecvTimeoutError::Timeout) => {
                return Err(ProcessError::Timeout {
                    line,
                    timeout_s: self.timeout.as_secs_f64(),
                });
            }
        };
        self.n_read = line;
        serde_json::from_str(&text).map_err(|e| self.malformed(e.to_string()))
    }

    fn read_values(&mut self) -> Result<(), ProcessError> {
        let values: Values = self.read_line()?;
        if values.values.len() != self.observed.len() {
            return Err(self.malformed(format!(
                "{} values for {} observed variables",
                values.values.len(),
                self.observed.len()
            )));
        }
        self.values = values.values;
        self.done = values.done;
        Ok(())
    }

    fn send(&mut self, message: &serde_json::Value) -> Result<(), ProcessError> {
        writeln!(self.stdin, "{message}")
            .and_then(|()| self.stdin.flush())
            .map_err(|e| ProcessError::Write {
                message: e.to_string(),
            })
    }

    fn fail(&mut self, error: ProcessError) {
        if self.error.is_none() {
            self.error = Some(error);
        }
        self.done = true;
        self.values = vec![None; self.observed.len()];
    }
}

impl World for ProcessWorld {
    fn observed(&self) -> Vec<String> {
        self.observed.clone()
    }

    fn actions(&self) -> Vec<ActionVar> {
        self.actions.clone()
    }

    fn sense(&mut self) -> Vec<Option<f64>> {
        self.values.clone()
    }

    fn step(&mut self, actions: &[Option<Sign>]) {
        if self.error.is_some() {
            return;
        }
        let signs: Vec<Option<String>> = actions.iter().map(|a| a.map(|s| s.to_string())).collect();
        let result = self
            .send(&serde_json::json!({ "act": signs }))
            .and_then(|()| self.read_values());
        if let Err(e) = result {
            self.fail(e);
        }
    }

    fn step_s(&self) -> f64 {
        self.step_s
    }

    fn episode_over(&self) -> bool {
        self.done
    }
}

impl Drop for ProcessWorld {
    fn drop(&mut self) {
        let _ = self.send(&serde_json::json!({"quit": true}));
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}
