//! Each finished cell's records, kept under `<out>/<experiment>/.cells/`
//! while an experiment runs, so that `rlsp reproduce --resume` after a run
//! that was cut short runs only the cells still missing. A kept cell is
//! used only if its settings are the ones asked for now (its key is the
//! cell's full description), and the directory is removed once the
//! experiment's outputs are written.

use crate::experiments::{Cell, Record};
use anyhow::{Context, Result};
use rlsp_figures::atomic;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One kept cell: what it was, and its records (TOML keeps every f64 bit
/// for bit, NaN and infinities included). `R` is `&[Record]` when it is
/// written, `Vec<Record>` when it is read back.
#[derive(Serialize, Deserialize)]
struct Kept<R> {
    key: String,
    records: R,
}

/// The kept cells of one experiment.
pub struct Checkpoint {
    dir: PathBuf,
}

fn key(cell: &Cell) -> String {
    format!("{cell:?}")
}

impl Checkpoint {
    /// The checkpoint under `experiment_dir`; without `resume`, what an
    /// earlier run kept is dropped first.
    pub fn open(experiment_dir: &Path, resume: bool) -> Result<Self> {
        let dir = experiment_dir.join(".cells");
        if !resume && dir.exists() {
            std::fs::remove_dir_all(&dir).with_context(|| format!("removing {}", dir.display()))?;
        }
        std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
        Ok(Self { dir })
    }

    fn path(&self, i: usize) -> PathBuf {
        self.dir.join(format!("cell-{i}.toml"))
    }

    /// Cell `i`'s records if a run kept them for these same settings.
    pub fn load(&self, i: usize, cell: &Cell) -> Option<Vec<Record>> {
        let text = std::fs::read_to_string(self.path(i)).ok()?;
        let kept: Kept<Vec<Record>> = toml::from_str(&text).ok()?;
        (kept.key == key(cell)).then_some(kept.records)
    }

    /// Keeps cell `i`'s records (written atomically).
    pub fn save(&self, i: usize, cell: &Cell, records: &[Record]) -> Result<()> {
        let kept = Kept {
            key: key(cell),
            records,
        };
        let text = toml::to_string(&kept).context("keeping a finished cell")?;
        atomic::write(&self.path(i), text)
    }

    /// Drops the kept cells (the experiment's outputs are written).
    pub fn clear(self) -> Result<()> {
        std::fs::remove_dir_all(&self.dir)
            .with_context(|| format!("removing {}", self.dir.display()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiments::{cells, Experiment, Scale};

    #[test]
    fn kept_records_read_back_bit_for_bit() {
        let p = rlsp::Problem::by_name("room/default").unwrap();
        let cell = &cells(Experiment::Table1, Scale::Smoke)[0];
        let mut records = crate::experiments::run_cell(cell, &p).unwrap();
        records[0].achieved = 0.1 + 0.2;
        records[0].best = -0.0;
        records[0].log_likelihood = Some(f64::NAN);
        records[0].acceptance_rate = Some(5e-324);
        records[0].theta_alice = vec![f64::INFINITY, 1e300, -1.0 / 3.0];
        let dir = std::env::temp_dir().join(format!("rlsp-resume-{}", std::process::id()));
        let kept = Checkpoint::open(&dir, false).unwrap();
        kept.save(0, cell, &records).unwrap();
        let back = kept.load(0, cell).unwrap();
        assert_eq!(back.len(), records.len());
        for (a, b) in back.iter().zip(&records) {
            assert_eq!(format!("{a:?}"), format!("{b:?}"));
            assert_eq!(a.best.to_bits(), b.best.to_bits());
        }
        // Another cell's settings do not match what was kept.
        let other = &cells(Experiment::Table1, Scale::Smoke)[1];
        assert!(kept.load(0, other).is_none());
        kept.clear().unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
