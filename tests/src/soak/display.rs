//! The soak's report as `scripts/soak` prints it: the `Display` of [`SoakReport`].

use super::probe::STALL_NS;
use super::report::{anon_growth_allowed_kb, MemorySample, SoakReport};

impl std::fmt::Display for SoakReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "soak: run {} for {:.0} s of real time ({} cycles, {:.1} s simulated, {:.0} m flown), exit {}",
            self.run_id,
            self.duration_s,
            self.cycles,
            self.sim_time_s,
            self.path_length_m,
            self.exit_code.map_or("by a signal".to_string(), |c| c.to_string())
        )?;
        writeln!(
            f,
            "  memory, kB: at {:.0} s (after the warm-up) and at the last sample before the time limit; \
             CPU wait: the longest wait for a CPU within one second",
            self.warm_up_s
        )?;
        writeln!(
            f,
            "  {:<12} {:>9} {:>9} {:>8}   {:>10} {:>9} {:>8} {:>9} {:>8}   {:>10}",
            "process",
            "RSS start",
            "RSS end",
            "growth",
            "anon start",
            "anon end",
            "growth",
            "per hour",
            "allowed",
            "CPU wait"
        )?;
        let kb = |s: Option<MemorySample>, f: fn(&MemorySample) -> u64| {
            s.map_or("-".to_string(), |s| f(&s).to_string())
        };
        let growth = |g: Option<i64>| g.map_or("-".to_string(), |g| format!("{g:+}"));
        for p in &self.processes {
            let per_hour = p
                .anon_growth_kb()
                .zip(p.start.zip(p.end))
                .map(|(g, (s, e))| {
                    (g as f64 * 3600.0 / (e.at_s - s.at_s).max(1e-9)).round() as i64
                });
            let mut gone = p
                .gone_at_s
                .filter(|t| *t < self.duration_s - 1.0)
                .map_or(String::new(), |t| format!("  gone at {t:.1} s"));
            if p.started_at_s > 0.0 {
                gone = format!("  started again, seen from {:.1} s{gone}", p.started_at_s);
            }
            writeln!(
                f,
                "  {:<12} {:>9} {:>9} {:>8}   {:>10} {:>9} {:>8} {:>9} {:>8}   {:>7.1} ms{gone}",
                p.name,
                kb(p.start, |s| s.vm_rss_kb),
                kb(p.end, |s| s.vm_rss_kb),
                growth(p.rss_growth_kb()),
                kb(p.start, |s| s.rss_anon_kb),
                kb(p.end, |s| s.rss_anon_kb),
                growth(p.anon_growth_kb()),
                growth(per_hour),
                anon_growth_allowed_kb(&p.name, self.chunks),
                p.worst_run_queue_ms,
            )?;
        }
        let stages: Vec<String> = self
            .stage_misses
            .iter()
            .map(|(p, n)| format!("{p} {n}"))
            .collect();
        writeln!(
            f,
            "  deadline misses: {} in all; stages: {}; end to end: {} (p99 {:.0} us, max {:.0} us, deadline {:.0} us)",
            self.total_misses(),
            stages.join(", "),
            self.end_to_end_misses,
            self.end_to_end_p99_us,
            self.end_to_end_max_us,
            self.end_to_end_deadline_us
        )?;
        if !self.restarts.is_empty() {
            writeln!(f, "  restarts: {:?}", self.restarts)?;
        }
        for incident in &self.incidents {
            writeln!(f, "  event {incident}")?;
        }
        writeln!(
            f,
            "  log: {} bytes in {} file(s), {:.0} bytes per minute ({:.1} MB per hour)",
            self.log_bytes,
            self.log_files.len(),
            self.log_bytes_per_minute,
            self.log_bytes_per_minute * 60.0 / 1e6
        )?;
        for log in &self.log_files {
            writeln!(f, "       {}", log.display())?;
        }
        let m = &self.machine;
        let steal: Vec<String> = m
            .steal_ms
            .iter()
            .enumerate()
            .map(|(cpu, ms)| format!("CPU{cpu} {ms:.0} ms"))
            .collect();
        for (c, whose) in std::iter::once((&m.loop_cpu, "the control loop's"))
            .chain(m.logger_cpu.iter().map(|c| (c, "the logger's")))
        {
            writeln!(
                f,
                "  machine: CPU{} ({whose}) woke a {} probe more than {:.0} ms late {} times, worst {:.1} ms",
                c.cpu,
                if c.fifo { "SCHED_FIFO" } else { "normal-priority" },
                STALL_NS as f64 / 1e6,
                c.stalls,
                c.worst_stall_ms,
            )?;
        }
        writeln!(f, "  machine: steal {}", steal.join(", "))?;
        if !self.misses.is_empty() {
            writeln!(
                f,
                "  misses the machine explains (the CPU stalled longer than the cycle could spare, the logger kept waiting for one): {} of {}",
                self.misses.iter().filter(|m| m.machine_stalled).count(),
                self.misses.len()
            )?;
        }
        const LISTED: usize = 20;
        for miss in self.misses.iter().take(LISTED) {
            let mut why = Vec::new();
            if let Some(ms) = miss.loop_cpu_stall_ms {
                let slack = miss
                    .slack_ms
                    .map_or(String::new(), |s| format!(" (slack {s:.1} ms)"));
                why.push(format!("CPU{} stalled {ms:.1} ms{slack}", m.loop_cpu.cpu));
            }
            if let (Some(ms), Some(c)) = (miss.logger_cpu_stall_ms, &m.logger_cpu) {
                why.push(format!("CPU{} stalled {ms:.1} ms", c.cpu));
            }
            if let Some(ms) = miss.logger_run_queue_ms {
                why.push(format!("logger waited {ms:.0} ms for a CPU that second"));
            }
            if why.is_empty() {
                why.push("no stall of the machine seen".into());
            }
            writeln!(f, "  miss  {}  [{}]", miss.text, why.join("; "))?;
        }
        if self.misses.len() > LISTED {
            writeln!(f, "  ... and {} more misses", self.misses.len() - LISTED)?;
        }
        if !self.leftover_files.is_empty() || !self.leftover_processes.is_empty() {
            writeln!(
                f,
                "  left behind: files {:?}, processes {:?}",
                self.leftover_files, self.leftover_processes
            )?;
        }
        writeln!(f, "  timing report {}", self.timing_report.display())
    }
}
