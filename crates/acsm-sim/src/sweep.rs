//! How a run is set up from a scenario, and many of them on threads. The CLI (`acsm sim`,
//! `sweep`, `modes`) and Python (`acsm.simulate`, `acsm.sweep`) all go through here, so the
//! rules are written once:
//!
//! * a scenario's VSS/VOC errors ([`scenario::configure`]) are laid over the configuration;
//! * the start offset is the configuration's `run.start_offset_mm` when it is set (non-zero),
//!   else the scenario's (e.g. 1 in for `report-yx`);
//! * the mode is the caller's override when given, else the configuration's
//!   `supervisor.mode`.

use crate::config::SimConfig;
use crate::scenario::{self, UnknownScenario};
use crate::sim::{NoRecorder, SimError, Summary, run};
use acsm_lss::Crack;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// One run of a built-in scenario: which, with which seed and mode, over which configuration.
#[derive(Clone, Debug)]
pub struct RunSpec<'a> {
    pub scenario: &'a str,
    pub seed: u64,
    /// `None`: the configuration's `supervisor.mode`.
    pub mode: Option<u8>,
    pub base: &'a SimConfig,
}

impl RunSpec<'_> {
    /// The crack and the configuration of the run (the rules above).
    pub fn prepare(&self) -> Result<(Crack, SimConfig), UnknownScenario> {
        let (crack, offset) = scenario::build(self.scenario, self.seed)?;
        let mut cfg = self.base.clone();
        scenario::configure(self.scenario, self.seed, &mut cfg);
        if cfg.run.start_offset_mm == 0.0 {
            cfg.run.start_offset_mm = offset;
        }
        if let Some(m) = self.mode {
            cfg.supervisor.mode = m;
        }
        Ok((crack, cfg))
    }

    /// Runs it without a recorder.
    pub fn run(&self) -> Result<Summary, RunError> {
        let (crack, cfg) = self.prepare()?;
        Ok(run(&crack, &cfg, self.seed, &mut NoRecorder)?.summary)
    }
}

/// A run that could not be made.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("{0}")]
    Scenario(#[from] UnknownScenario),
    #[error("{0}")]
    Sim(#[from] SimError),
}

/// A sweep's run that could not be made, with its seed.
#[derive(Debug, thiserror::Error)]
#[error("seed {seed}: {source}")]
pub struct SweepError {
    pub seed: u64,
    pub source: RunError,
}

/// Runs `scenario` once per seed on `threads` threads; `done` counts finished runs as they
/// finish (a caller polls it for progress), and a set `cancel` stops the workers before
/// their next run. Returns the summaries in seed order, or the first error in seed order; a
/// cancelled sweep returns the runs that finished before it.
pub fn sweep(
    base: &SimConfig,
    scenario: &str,
    seeds: &[u64],
    mode: Option<u8>,
    threads: usize,
    done: &AtomicUsize,
    cancel: &AtomicBool,
) -> Result<Vec<Summary>, SweepError> {
    let next = AtomicUsize::new(0);
    let results: Vec<Mutex<Option<Result<Summary, RunError>>>> =
        seeds.iter().map(|_| Mutex::new(None)).collect();
    std::thread::scope(|scope| {
        for _ in 0..threads.max(1).min(seeds.len().max(1)) {
            scope.spawn(|| {
                while !cancel.load(Ordering::Relaxed) {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&seed) = seeds.get(k) else { break };
                    let spec = RunSpec {
                        scenario,
                        seed,
                        mode,
                        base,
                    };
                    let r = spec.run();
                    *results[k].lock().unwrap_or_else(|e| e.into_inner()) = Some(r);
                    done.fetch_add(1, Ordering::Release);
                }
            });
        }
    });
    let mut out = Vec::with_capacity(seeds.len());
    for (m, &seed) in results.into_iter().zip(seeds) {
        match m.into_inner().unwrap_or_else(|e| e.into_inner()) {
            Some(Ok(s)) => out.push(s),
            Some(Err(source)) => return Err(SweepError { seed, source }),
            None => break,
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn threads_do_not_change_the_results() {
        let base = SimConfig::default();
        let seeds = [1, 2, 3, 4, 5];
        let (done, cancel) = (AtomicUsize::new(0), AtomicBool::new(false));
        let one = sweep(&base, "rough", &seeds, None, 1, &done, &cancel).unwrap();
        let two = sweep(&base, "rough", &seeds, None, 2, &done, &cancel).unwrap();
        assert_eq!(one, two);
        assert_eq!(done.load(Ordering::Relaxed), 10);
        let solo = RunSpec {
            scenario: "rough",
            seed: 3,
            mode: None,
            base: &base,
        }
        .run()
        .unwrap();
        assert_eq!(one[2], solo);
    }

    #[test]
    fn a_configured_start_offset_wins_over_the_scenarios() {
        fn prepared(base: &SimConfig) -> SimConfig {
            let spec = RunSpec {
                scenario: "report-yx",
                seed: 1,
                mode: Some(3),
                base,
            };
            spec.prepare().unwrap().1
        }
        let mut base = SimConfig::default();
        let c = prepared(&base);
        assert_eq!((c.run.start_offset_mm, c.supervisor.mode), (25.4, 3));
        base.run.start_offset_mm = -10.0;
        let c = prepared(&base);
        assert_eq!(c.run.start_offset_mm, -10.0);
    }

    #[test]
    fn a_bad_seed_is_named_and_a_cancelled_sweep_stops() {
        let base = SimConfig::default();
        let (done, cancel) = (AtomicUsize::new(0), AtomicBool::new(false));
        let e = sweep(&base, "nope", &[7], None, 1, &done, &cancel).unwrap_err();
        assert_eq!(e.seed, 7);
        assert!(matches!(e.source, RunError::Scenario(_)));
        cancel.store(true, Ordering::Relaxed);
        let r = sweep(&base, "rough", &[1, 2, 3], None, 2, &done, &cancel).unwrap();
        assert!(r.is_empty());
    }
}
