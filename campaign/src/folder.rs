//! A campaign's output folder and the merge of several ([`merge`]).
//!
//! Every folder a campaign (or a shard of it) writes into holds `campaign.json`
//! ([`FolderMark`]): the campaign's identity (the hash of its file and its base launch file),
//! and both texts, so that the folder says which campaign its results belong to and a merge can
//! plan the campaign again without its files. [`claim`] refuses a folder that holds another
//! campaign's results. [`merge`] joins the results of folders of one campaign (the shards of a
//! job array) into the results a single folder would hold, refusing folders of other campaigns
//! and naming the runs no folder has.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::campaign::Campaign;
use crate::result::RunResult;
use crate::runner::{existing_results, failure_path, result_path};
use crate::spec::CampaignError;

/// The file of a campaign folder that names its campaign.
pub const MARK_FILE: &str = "campaign.json";

/// What `campaign.json` says.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FolderMark {
    /// The campaign's identity ([`Campaign::id`]).
    pub id: String,
    /// Its name.
    pub name: String,
    /// The number of runs in the whole campaign.
    pub runs: usize,
    /// Where the campaign file was, and its text.
    pub campaign_file: PathBuf,
    pub campaign_text: String,
    /// Where the base launch file was, and its text.
    pub base_file: PathBuf,
    pub base_text: String,
}

impl FolderMark {
    /// The mark of `campaign`.
    pub fn of(campaign: &Campaign) -> FolderMark {
        FolderMark {
            id: campaign.id.clone(),
            name: campaign.file.campaign.name.clone(),
            runs: campaign.runs.len(),
            campaign_file: campaign.path.clone(),
            campaign_text: campaign.text.clone(),
            base_file: campaign.base_path.clone(),
            base_text: campaign.base_text.clone(),
        }
    }

    /// The campaign planned again from the texts.
    pub fn campaign(&self) -> Result<Campaign, CampaignError> {
        Campaign::from_texts(
            &self.campaign_file,
            &self.campaign_text,
            &self.base_file,
            &self.base_text,
        )
    }
}

/// Why a folder could not be used or merged.
#[derive(Debug, Error)]
pub enum FolderError {
    /// A file of the folder could not be read or written.
    #[error("{}: {reason}", path.display())]
    Io { path: PathBuf, reason: String },
    /// The folder is not a campaign's (no `campaign.json`).
    #[error("{}: not a campaign's folder (no {MARK_FILE})", dir.display())]
    NotACampaign { dir: PathBuf },
    /// The folder holds another campaign's results.
    #[error(
        "{} holds the results of campaign {other_name} ({other_id}), not of {name} ({id}): \
         give each campaign its own folder",
        dir.display()
    )]
    OtherCampaign {
        dir: PathBuf,
        other_name: String,
        other_id: String,
        name: String,
        id: String,
    },
    /// The campaign recorded in the folder no longer plans.
    #[error("{}: {source}", dir.display())]
    Campaign { dir: PathBuf, source: CampaignError },
    /// Nothing to merge.
    #[error("no folder to merge")]
    Empty,
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> FolderError + '_ {
    move |e| FolderError::Io {
        path: path.to_path_buf(),
        reason: e.to_string(),
    }
}

/// The mark of the campaign folder `dir`, `None` when it has none.
pub fn read_mark(dir: &Path) -> Result<Option<FolderMark>, FolderError> {
    let path = dir.join(MARK_FILE);
    let text = match std::fs::read_to_string(&path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(io(&path)(e)),
    };
    serde_json::from_str(&text)
        .map(Some)
        .map_err(|e| FolderError::Io {
            path,
            reason: e.to_string(),
        })
}

/// Makes `out` the folder of `campaign`: refused when it holds another campaign's results;
/// otherwise its mark is written (once: a folder being resumed keeps it).
pub fn claim(out: &Path, campaign: &Campaign) -> Result<(), FolderError> {
    let mark = FolderMark::of(campaign);
    if let Some(found) = read_mark(out)? {
        if found.id != mark.id {
            return Err(FolderError::OtherCampaign {
                dir: out.to_path_buf(),
                other_name: found.name,
                other_id: found.id,
                name: mark.name,
                id: mark.id,
            });
        }
        return Ok(());
    }
    std::fs::create_dir_all(out).map_err(io(out))?;
    let path = out.join(MARK_FILE);
    let text = serde_json::to_string_pretty(&mark).map_err(|e| FolderError::Io {
        path: path.clone(),
        reason: e.to_string(),
    })?;
    // Shards of one job array may share the folder and claim it at once: each writes its own
    // file and renames it into place, so the mark is whole whichever lands last.
    let tmp = out.join(format!("{MARK_FILE}.{}.tmp", std::process::id()));
    std::fs::write(&tmp, text + "\n").map_err(io(&tmp))?;
    std::fs::rename(&tmp, &path).map_err(io(&path))
}

/// The results of one campaign gathered from its folders.
#[derive(Debug)]
pub struct Merged {
    /// The campaign, planned from the first folder's mark.
    pub campaign: Campaign,
    /// Every run's result that some folder holds, in run order, and the folder it came from.
    pub results: Vec<(RunResult, PathBuf)>,
    /// The runs no folder holds a result of, by name, in run order.
    pub missing: Vec<String>,
}

/// Gathers the results of the campaign folders `dirs`: all of one campaign (the same
/// identity), else refused. A run found in several folders (a shard flown twice) counts once,
/// from the first folder that holds it.
pub fn merge(dirs: &[PathBuf]) -> Result<Merged, FolderError> {
    let first = dirs.first().ok_or(FolderError::Empty)?;
    let mark = read_mark(first)?.ok_or_else(|| FolderError::NotACampaign { dir: first.clone() })?;
    for dir in &dirs[1..] {
        let other =
            read_mark(dir)?.ok_or_else(|| FolderError::NotACampaign { dir: dir.clone() })?;
        if other.id != mark.id {
            return Err(FolderError::OtherCampaign {
                dir: dir.clone(),
                other_name: other.name,
                other_id: other.id,
                name: mark.name.clone(),
                id: mark.id.clone(),
            });
        }
    }
    let campaign = mark.campaign().map_err(|source| FolderError::Campaign {
        dir: first.clone(),
        source,
    })?;
    let mut found: BTreeMap<usize, (RunResult, PathBuf)> = BTreeMap::new();
    for dir in dirs {
        for (index, result) in existing_results(dir, &campaign.runs) {
            found.entry(index).or_insert((result, dir.clone()));
        }
    }
    let missing = campaign
        .runs
        .iter()
        .filter(|r| !found.contains_key(&r.index))
        .map(|r| r.name.clone())
        .collect();
    Ok(Merged {
        campaign,
        results: found.into_values().collect(),
        missing,
    })
}

/// Writes the merged results into the folder `out` as a campaign's own run would have: its
/// mark, every result and every failed run's launch file (the report names them).
pub fn write_merged(merged: &Merged, out: &Path) -> Result<(), FolderError> {
    claim(out, &merged.campaign)?;
    for (result, from) in &merged.results {
        let mut files = vec![result_path(Path::new(""), &result.name)];
        if result.failed() {
            files.push(failure_path(Path::new(""), &result.name));
        }
        for file in files {
            let (source, target) = (from.join(&file), out.join(&file));
            if source == target {
                continue;
            }
            if let Some(parent) = target.parent() {
                std::fs::create_dir_all(parent).map_err(io(parent))?;
            }
            std::fs::copy(&source, &target).map_err(io(&source))?;
        }
    }
    Ok(())
}
