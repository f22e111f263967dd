//! What the detecting agents did over the switches of one swept value: a [`Tally`] of switches,
//! delays, misses, false alarms and contexts opened, summarised into the [`DetectionColumns`] of a
//! study row.

use serde_json::Value;

use super::{ReadError, RowCells, num};
use crate::jobs::DetectionLog;

/// Running counts over the detecting agents' test traces.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct Tally {
    /// True switches seen.
    pub switches: u64,
    /// Delay of every detected switch (steps).
    pub delays: Vec<f64>,
    /// Switches not detected before the next one.
    pub missed: u64,
    /// Detections no true switch claims.
    pub alarms: u64,
    /// Steps in which an alarm would be false (outside the windows switch → detection).
    pub stationary: u64,
    /// Contexts the detector opened.
    pub created: u64,
}

impl Tally {
    /// Add a trace of `steps` steps with its detection log (as the tests count it: delays,
    /// misses, unclaimed detections and the steps outside the detection windows).
    pub fn add_log(&mut self, log: &DetectionLog, steps: u64) {
        let d = log.delays();
        self.switches += d.len() as u64;
        self.missed += d.iter().filter(|x| x.is_none()).count() as u64;
        self.delays.extend(d.iter().flatten().map(|&x| x as f64));
        self.alarms += log.false_alarms() as u64;
        self.stationary += steps - d.iter().map(|x| x.unwrap_or(0)).sum::<u64>();
        self.created += log.detections.iter().filter(|x| x.created).count() as u64;
    }

    /// The summary of the tally.
    pub fn columns(&self) -> DetectionColumns {
        let mut delays = self.delays.clone();
        DetectionColumns {
            switches: self.switches,
            delay_median: median(&mut delays),
            delay_max: self.delays.iter().copied().reduce(f64::max),
            missed: self.missed,
            false_alarms: self.alarms,
            false_alarms_per_1e4: 1e4 * self.alarms as f64 / self.stationary.max(1) as f64,
            contexts_opened: self.created,
        }
    }
}

/// The detection columns of a study row.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DetectionColumns {
    /// True switches.
    pub switches: u64,
    /// Median delay, steps (`None`: nothing detected).
    pub delay_median: Option<f64>,
    /// Largest delay, steps.
    pub delay_max: Option<f64>,
    /// Switches not detected before the next one.
    pub missed: u64,
    /// False alarms.
    pub false_alarms: u64,
    /// False alarms per 10⁴ stationary steps.
    pub false_alarms_per_1e4: f64,
    /// Contexts opened.
    pub contexts_opened: u64,
}

impl DetectionColumns {
    /// The cells, the false-alarm count under the column `alarms`.
    pub fn cells(&self, alarms: &str) -> RowCells {
        let opt = |v: Option<f64>| v.map_or(Value::Null, num);
        vec![
            ("switches".into(), self.switches.into()),
            ("delay_median".into(), opt(self.delay_median)),
            ("delay_max".into(), opt(self.delay_max)),
            ("missed".into(), self.missed.into()),
            (alarms.into(), self.false_alarms.into()),
            ("false_alarms_per_1e4".into(), num(self.false_alarms_per_1e4)),
            ("contexts_opened".into(), self.contexts_opened.into()),
        ]
    }

    /// Read back from a row object of `summary.json` (the false-alarm count under `alarms`).
    pub fn from_row(row: &Value, alarms: &str) -> Result<Self, ReadError> {
        let row = super::RowReader(row);
        Ok(DetectionColumns {
            switches: row.u64("switches")?,
            delay_median: row.opt_f64("delay_median")?,
            delay_max: row.opt_f64("delay_max")?,
            missed: row.u64("missed")?,
            false_alarms: row.u64(alarms)?,
            false_alarms_per_1e4: row.f64("false_alarms_per_1e4")?,
            contexts_opened: row.u64("contexts_opened")?,
        })
    }
}

/// The median of `v` (sorted in place); `None` for no value.
pub fn median(v: &mut [f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::jobs::Detection;

    /// The median of an odd count is the middle value, of an even count the mean of the two
    /// middle ones; nothing has no median.
    #[test]
    fn median_of_odd_even_and_empty() {
        assert_eq!(median(&mut [5.0, 1.0, 3.0]), Some(3.0));
        assert_eq!(median(&mut [4.0, 1.0, 3.0, 2.0]), Some(2.5));
        assert_eq!(median(&mut []), None);
    }

    /// Two traces: in the first (1000 steps, switches at 100, 300, 600) the switch at 100 is
    /// detected after 4 steps, the one at 300 is missed, the one at 600 caught after 6 steps by a
    /// new context, and a detection at 50 is a false alarm; the second (500 steps, a switch at 200)
    /// is detected after 2. The tally counts 4 switches, delays {4, 6, 2}, 1 miss, 1 false alarm
    /// in 1000 − 10 + 500 − 2 stationary steps and 1 context opened.
    #[test]
    fn tally_counts_switches_delays_misses_and_alarms() {
        let d = |step, created| Detection { step, from: 0, to: 1, created };
        let a = DetectionLog {
            true_switches: vec![100, 300, 600],
            detections: vec![d(50, false), d(103, false), d(605, true)],
        };
        let b = DetectionLog { true_switches: vec![200], detections: vec![d(201, false)] };
        let mut t = Tally::default();
        t.add_log(&a, 1000);
        t.add_log(&b, 500);
        assert_eq!((t.switches, t.missed, t.alarms, t.created), (4, 1, 1, 1));
        assert_eq!(t.delays, vec![4.0, 6.0, 2.0]);
        assert_eq!(t.stationary, 1000 - 10 + 500 - 2);
        let c = t.columns();
        assert_eq!((c.delay_median, c.delay_max), (Some(4.0), Some(6.0)));
        approx::assert_relative_eq!(c.false_alarms_per_1e4, 1e4 / 1488.0);
        // The cells round-trip through a summary row.
        let row = Value::Object(c.cells("false_alarms").into_iter().collect());
        assert_eq!(DetectionColumns::from_row(&row, "false_alarms").unwrap(), c);
    }
}
