//! `auv campaign`: flies a campaign file's runs, or one shard of them, into a folder and
//! reports them ([`campaign`]); `auv campaign merge` joins the folders of a campaign's shards
//! into its report ([`merge`]).

use auv_campaign::{folder, CampaignReport, Shard};
use auv_supervisor::{EXIT_FAILED, EXIT_USAGE};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// How `auv campaign` flies its runs.
pub struct CampaignRuns<'a> {
    pub jobs: Option<usize>,
    pub keep_logs: Option<&'a str>,
    pub in_process: bool,
    /// `--shard I/N`.
    pub shard: Option<&'a str>,
}

/// `auv campaign FILE`: flies the runs of the campaign `file` (those of one shard, when a shard
/// is named) into `out`, resumably, and writes the report (a shard writes none). Exit code 0
/// when every run has a result; 2 for a refused campaign file, shard or folder; 1 when runs
/// could not be started or files written; 130 or 143 when stopped.
pub fn campaign(file: &Path, out: Option<PathBuf>, how: &CampaignRuns, exe: PathBuf) -> ExitCode {
    let CampaignRuns {
        jobs,
        keep_logs,
        in_process,
        shard,
    } = *how;
    use auv_campaign::{runner, Assessor, Campaign, KeepLogs};
    let shard = match shard.map(Shard::parse).transpose() {
        Ok(Some(shard)) => Some(shard),
        Ok(None) => match Shard::from_env(|name| std::env::var(name).ok()) {
            Ok(shard) => shard,
            Err(e) => {
                auv_console::errln!("auv: campaign: {e}");
                return ExitCode::from(EXIT_USAGE);
            }
        },
        Err(e) => {
            auv_console::errln!("auv: campaign: --shard {e}");
            return ExitCode::from(EXIT_USAGE);
        }
    };
    let campaign = match Campaign::load(file) {
        Ok(c) => c,
        Err(e) => {
            auv_console::errln!("auv: {e}");
            return ExitCode::from(EXIT_USAGE);
        }
    };
    let out = out.unwrap_or_else(|| {
        PathBuf::from("logs").join(format!("campaign-{}", campaign.file.campaign.name))
    });
    let keep_logs = match keep_logs {
        Some("all") => KeepLogs::All,
        Some("none") => KeepLogs::None,
        Some(_) => KeepLogs::Failures,
        None => campaign.file.campaign.keep_logs,
    };
    let jobs = jobs
        .unwrap_or_else(|| auv_runtime::allowed_cpus().len())
        .max(1);
    if let Err(e) = auv_runtime::install_stop_handlers() {
        auv_console::errln!("auv: cannot handle SIGINT and SIGTERM: {e}");
        return ExitCode::from(EXIT_FAILED);
    }
    if let Err(e) = folder::claim(&out, &campaign) {
        auv_console::errln!("auv: campaign: {e}");
        return ExitCode::from(EXIT_USAGE);
    }
    // A shard flies its own runs; their numbers, names and seeds are the whole campaign's.
    let runs: Vec<_> = campaign
        .runs
        .iter()
        .filter(|r| shard.is_none_or(|s| s.takes(r.index)))
        .cloned()
        .collect();
    let done = runner::existing_results(&out, &runs);
    auv_console::outln!(
        "auv: campaign {} ({}){}: {} runs, {} done already, {jobs} at a time{}, into {}",
        campaign.file.campaign.name,
        campaign.path.display(),
        shard.map_or_else(String::new, |s| format!(" shard {s}")),
        runs.len(),
        done.len(),
        if in_process { " in-process" } else { "" },
        out.display()
    );
    let options = runner::RunnerOptions {
        out: out.clone(),
        auv: exe,
        jobs,
        keep_logs,
        in_process,
    };
    let assessor = Assessor::new();
    let mut bar = auv_console::progress::Progress::new(
        runs.len() as u64,
        &format!("campaign {}", campaign.file.campaign.name),
        "runs",
    );
    let result = runner::run_all(
        &runs,
        done,
        &options,
        &|spec| assessor.assess(spec),
        &auv_runtime::stop_requested,
        &mut |p| {
            bar.set_message(&format!(
                "campaign {} ({} failed)",
                campaign.file.campaign.name, p.failed
            ));
            bar.set(p.done as u64);
        },
    );
    drop(bar);
    let (results, ended) = match result {
        Ok(r) => r,
        Err(e) => {
            auv_console::errln!("auv: campaign {}: {e}", campaign.file.campaign.name);
            return ExitCode::from(EXIT_FAILED);
        }
    };
    let mut code = ExitCode::SUCCESS;
    let done = results.len();
    if let Some(shard) = shard {
        // A shard's runs are part of a report: `merge` joins the shards' folders into it.
        auv_console::outln!(
            "auv: campaign {} shard {shard}: {done} of {} runs done, into {}; \
             `auv campaign merge` joins the shards' folders into the campaign's report",
            campaign.file.campaign.name,
            runs.len(),
            out.display()
        );
    } else {
        let report = CampaignReport::new(&campaign, results);
        auv_console::out!("{report}");
        if !write_report(&report, &out) {
            code = ExitCode::from(EXIT_FAILED);
        }
    }
    if ended == runner::Ended::Stopped {
        auv_console::outln!(
            "auv: campaign stopped with {done} of {} runs done; the same command resumes it",
            runs.len()
        );
        // Stopped by SIGINT or SIGTERM: the same command resumes it.
        return ExitCode::from(auv_supervisor::stop_exit_code(auv_runtime::stop_signal()));
    }
    code
}

/// Writes `report` and its plots into `out` and says which files; false when it could not.
fn write_report(report: &CampaignReport, out: &Path) -> bool {
    match auv_campaign::plots::write_report(report, out) {
        Ok(files) => {
            for f in files {
                auv_console::outln!("  wrote {}", f.display());
            }
            true
        }
        Err(e) => {
            auv_console::errln!("auv: campaign report: {e}");
            false
        }
    }
}

/// `auv campaign merge DIRS --out OUT`: the campaign's report from its shards' folders. Exit
/// code 0 with the report; 2 when the folders are not of one campaign; 1 when runs are missing
/// (they are named, and no report is written) or a file cannot be written.
pub fn merge(dirs: &[PathBuf], out: &Path) -> ExitCode {
    let merged = match folder::merge(dirs) {
        Ok(merged) => merged,
        Err(e @ folder::FolderError::Io { .. }) => {
            auv_console::errln!("auv: campaign merge: {e}");
            return ExitCode::from(EXIT_FAILED);
        }
        Err(e) => {
            auv_console::errln!("auv: campaign merge: {e}");
            return ExitCode::from(EXIT_USAGE);
        }
    };
    let name = &merged.campaign.file.campaign.name;
    if !merged.missing.is_empty() {
        auv_console::errln!(
            "auv: campaign merge: {name}: {} of {} runs have no result in these folders: {}",
            merged.missing.len(),
            merged.campaign.runs.len(),
            merged.missing.join(", ")
        );
        return ExitCode::from(EXIT_FAILED);
    }
    if let Err(e) = folder::write_merged(&merged, out) {
        auv_console::errln!("auv: campaign merge: {e}");
        return ExitCode::from(match e {
            folder::FolderError::OtherCampaign { .. } => EXIT_USAGE,
            _ => EXIT_FAILED,
        });
    }
    let results = merged.results.into_iter().map(|(r, _)| r).collect();
    let report = CampaignReport::new(&merged.campaign, results);
    auv_console::out!("{report}");
    if write_report(&report, out) {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(EXIT_FAILED)
    }
}
