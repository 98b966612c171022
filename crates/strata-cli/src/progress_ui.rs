//! Live progress on stderr: on a terminal, one bar per stage (indicatif) with its count, the
//! elapsed time and an estimate of the time left (a spinner where the amount of work is not
//! known); elsewhere (a pipe, a CI log), one timestamped line when a stage starts and at most
//! one every [`LINE_INTERVAL_S`] while it runs. `--quiet` silences both. The library reports
//! through [`strata::mesh::progress::Progress`]; what it computes does not depend on this.

use std::io::IsTerminal;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use strata::mesh::progress::Progress;

/// Seconds between two progress lines of one stage when stderr is not a terminal.
pub const LINE_INTERVAL_S: f64 = 5.0;

enum Mode {
    Quiet,
    Bars,
    Lines,
}

struct State {
    mode: Mode,
    start: Instant,
    stage: String,
    bar: Option<ProgressBar>,
    last_line: Instant,
}

impl State {
    fn line(&mut self, text: &str) {
        eprintln!("strata: [{:8.1} s] {text}", self.start.elapsed().as_secs_f64());
        self.last_line = Instant::now();
    }

    fn close_bar(&mut self) {
        if let Some(b) = self.bar.take() {
            b.finish_and_clear();
        }
    }

    fn begin(&mut self, stage: &str, total: u64) {
        self.close_bar();
        self.stage = stage.to_string();
        match self.mode {
            Mode::Quiet => {}
            Mode::Lines => self.line(stage),
            Mode::Bars => {
                let (bar, template) = if total > 0 {
                    (ProgressBar::new(total), "{msg:>28} [{elapsed_precise}] {wide_bar} {pos}/{len}, {eta} left")
                } else {
                    (ProgressBar::new_spinner(), "{msg:>28} [{elapsed_precise}] {spinner} {prefix}")
                };
                bar.set_draw_target(ProgressDrawTarget::stderr());
                if let Ok(style) = ProgressStyle::with_template(template) {
                    bar.set_style(style);
                }
                bar.set_message(stage.to_string());
                bar.enable_steady_tick(Duration::from_millis(200));
                self.bar = Some(bar);
            }
        }
    }

    fn update(&mut self, stage: &str, done: u64, total: u64) {
        if stage != self.stage {
            self.begin(stage, total);
        }
        match self.mode {
            Mode::Quiet => {}
            Mode::Bars => {
                if let Some(b) = &self.bar {
                    if total > 0 {
                        b.set_length(total);
                        b.set_position(done);
                    } else if done > 0 {
                        // a count with no total (points inserted so far) goes beside the spinner
                        b.set_prefix(done.to_string());
                    }
                }
            }
            Mode::Lines => {
                if self.last_line.elapsed().as_secs_f64() >= LINE_INTERVAL_S {
                    let of = if total > 0 { format!("{done}/{total}") } else { format!("{done}") };
                    self.line(&format!("{stage} {of}"));
                }
            }
        }
    }
}

/// The progress display of one command.
#[derive(Clone)]
pub(crate) struct Ui(Arc<Mutex<State>>);

impl Ui {
    /// Bars on a terminal, lines elsewhere, nothing with `quiet`.
    pub(crate) fn new(quiet: bool) -> Ui {
        let mode = if quiet {
            Mode::Quiet
        } else if std::io::stderr().is_terminal() {
            Mode::Bars
        } else {
            Mode::Lines
        };
        let now = Instant::now();
        Ui(Arc::new(Mutex::new(State { mode, start: now, stage: String::new(), bar: None, last_line: now })))
    }

    /// A stage without counts (read, write, ...).
    pub(crate) fn stage(&self, name: &str) {
        if let Ok(mut s) = self.0.lock() {
            s.begin(name, 0);
        }
    }

    /// The callback handle for the library's stages.
    pub(crate) fn progress(&self) -> Progress {
        let ui = self.clone();
        Progress::new(move |stage, done, total| {
            if let Ok(mut s) = ui.0.lock() {
                s.update(stage, done, total);
            }
        })
    }

    /// Ends the last stage (its bar is cleared).
    pub(crate) fn finish(&self) {
        if let Ok(mut s) = self.0.lock() {
            s.close_bar();
        }
    }
}
