//! Summaries, tables and text histograms (the paper's Figs. 6 and 7).

use std::fmt::Write as _;

use serde::Serialize;

/// Order statistics of a sample.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Dist {
    /// Arithmetic mean.
    pub mean: f64,
    /// 50th percentile.
    pub median: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Largest value.
    pub max: f64,
}

impl Dist {
    /// The statistics of `v` (nearest-rank percentiles); zeros when empty.
    pub fn of(v: &[f64]) -> Dist {
        if v.is_empty() {
            return Dist::default();
        }
        let mut s = v.to_vec();
        s.sort_by(f64::total_cmp);
        let rank = |p: f64| s[((p * s.len() as f64).ceil() as usize).clamp(1, s.len()) - 1];
        Dist {
            mean: s.iter().sum::<f64>() / s.len() as f64,
            median: rank(0.5),
            p95: rank(0.95),
            max: s[s.len() - 1],
        }
    }
}

/// A table with a header column and one column per solver.
pub struct Table {
    header: Vec<String>,
    rows: Vec<(String, Vec<String>)>,
}

impl Table {
    /// A table whose columns are `header`.
    pub fn new(header: Vec<String>) -> Table {
        Table {
            header,
            rows: Vec::new(),
        }
    }

    /// Adds a row.
    pub fn row(&mut self, name: &str, cells: Vec<String>) {
        self.rows.push((name.to_string(), cells));
    }

    /// The table as aligned text.
    pub fn render(&self) -> String {
        let w0 = self
            .rows
            .iter()
            .map(|r| r.0.chars().count())
            .max()
            .unwrap_or(0);
        let ncol = self.header.len();
        let widths: Vec<usize> = (0..ncol)
            .map(|c| {
                self.rows
                    .iter()
                    .filter_map(|r| r.1.get(c))
                    .chain(std::iter::once(&self.header[c]))
                    .map(|s| s.chars().count())
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        let mut out = String::new();
        let line = |name: &str, cells: &[String], out: &mut String| {
            let _ = write!(out, "{name:<w0$}");
            for (c, w) in widths.iter().enumerate() {
                let cell = cells.get(c).map_or("", String::as_str);
                let _ = write!(out, "  {cell:>w$}");
            }
            out.push('\n');
        };
        line("", &self.header, &mut out);
        let total = w0 + widths.iter().map(|w| w + 2).sum::<usize>();
        out.push_str(&"-".repeat(total));
        out.push('\n');
        for (name, cells) in &self.rows {
            line(name, cells, &mut out);
        }
        out
    }
}

/// The smallest of 1, 2, 5 × 10ⁿ that is at least `x`.
fn nice(x: f64) -> f64 {
    if x <= 1.0 {
        return 1.0;
    }
    let p = 10f64.powf(x.log10().floor());
    for m in [1.0, 2.0, 5.0, 10.0] {
        if m * p >= x {
            return m * p;
        }
    }
    10.0 * p
}

/// A text histogram of non-negative integers `v`, at most `max_bins` bins of a round width.
pub fn histogram(title: &str, v: &[u32], max_bins: usize) -> String {
    let mut out = format!("{title}\n");
    if v.is_empty() {
        out.push_str("  (no data)\n");
        return out;
    }
    let top = f64::from(*v.iter().max().expect("non-empty"));
    let width = nice((top + 1.0) / max_bins as f64) as u64;
    let bins = (top as u64 / width + 1) as usize;
    let mut counts = vec![0usize; bins];
    for &x in v {
        counts[(u64::from(x) / width) as usize] += 1;
    }
    let peak = *counts.iter().max().expect("non-empty");
    let label = |b: usize| {
        let lo = b as u64 * width;
        if width == 1 {
            format!("{lo}")
        } else {
            format!("{lo}–{}", lo + width - 1)
        }
    };
    let lw = (0..bins)
        .map(|b| label(b).chars().count())
        .max()
        .unwrap_or(0);
    for (b, &c) in counts.iter().enumerate() {
        let bar = (c * 50).div_ceil(peak.max(1));
        let _ = writeln!(out, "  {:>lw$} | {:<50} {c}", label(b), "#".repeat(bar));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_by_nearest_rank() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        let d = Dist::of(&v);
        assert_eq!(d.median, 50.0);
        assert_eq!(d.p95, 95.0);
        assert_eq!(d.max, 100.0);
        assert!((d.mean - 50.5).abs() < 1e-12);
    }

    #[test]
    fn histogram_counts_everything() {
        let v: Vec<u32> = (0..1000).collect();
        let h = histogram("t", &v, 20);
        let total: usize = h
            .lines()
            .skip(1)
            .map(|l| l.rsplit(' ').next().unwrap().parse::<usize>().unwrap())
            .sum();
        assert_eq!(total, 1000);
    }
}
