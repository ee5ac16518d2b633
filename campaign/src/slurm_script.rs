//! The Slurm scripts of a campaign: a job array of M tasks, task K running shard K/M
//! (`campaign run --shard K/M`), and a merge job (`campaign merge`, then `campaign report`)
//! to start after every task ended well. They name the launcher, the campaign and the output
//! folder by the paths given (absolute, on a file system every node sees).

use std::path::Path;

/// What the scripts are of.
pub struct SlurmScripts<'a> {
    /// The campaign's name and run count.
    pub name: &'a str,
    pub runs: u64,
    /// Array tasks (shards), at least 1.
    pub tasks: u64,
    pub cpus_per_task: u32,
    pub partition: Option<&'a str>,
    pub time: Option<&'a str>,
    pub launcher: &'a Path,
    pub file: &'a Path,
    pub out: &'a Path,
}

/// A path as one shell word.
fn quote(p: &Path) -> String {
    format!("'{}'", p.display().to_string().replace('\'', r"'\''"))
}

impl SlurmScripts<'_> {
    /// The `#SBATCH` lines both scripts share.
    fn common(&self) -> String {
        let mut common = String::new();
        if let Some(p) = self.partition {
            common += &format!("#SBATCH --partition={p}\n");
        }
        if let Some(t) = self.time {
            common += &format!("#SBATCH --time={t}\n");
        }
        common
    }

    /// `campaign.sbatch`: the job array.
    pub fn array(&self) -> String {
        format!(
            "#!/bin/bash\n\
             # Campaign `{name}`: {runs} runs as {m} array tasks, task K runs shard K/{m}.\n\
             # Written by `launcher campaign slurm`; a task killed or requeued resumes its shard.\n\
             #SBATCH --job-name=campaign-{name}\n\
             #SBATCH --array=0-{last}\n\
             #SBATCH --cpus-per-task={cpus}\n\
             #SBATCH --output={out_dir}/slurm-%A_%a.out\n\
             {common}\
             set -euo pipefail\n\
             exec {launcher} campaign run {file} --shard \"${{SLURM_ARRAY_TASK_ID}}/{m}\" --jobs {cpus} --out {outq}\n",
            name = self.name,
            runs = self.runs,
            m = self.tasks,
            last = self.tasks - 1,
            cpus = self.cpus_per_task,
            out_dir = self.out.display(),
            common = self.common(),
            launcher = quote(self.launcher),
            file = quote(self.file),
            outq = quote(self.out),
        )
    }

    /// `merge.sbatch`: the merge and the report, after the array.
    pub fn merge(&self) -> String {
        format!(
            "#!/bin/bash\n\
             # Campaign `{name}`: joins the {m} shards' results (after the whole array ended well),\n\
             # then writes the report. Written by `launcher campaign slurm`.\n\
             #SBATCH --job-name=campaign-{name}-merge\n\
             #SBATCH --cpus-per-task=1\n\
             #SBATCH --output={out_dir}/slurm-merge-%j.out\n\
             {common}\
             set -euo pipefail\n\
             {launcher} campaign merge {outq} --force\n\
             {launcher} campaign report {outq} --campaign {file} > /dev/null\n",
            name = self.name,
            m = self.tasks,
            out_dir = self.out.display(),
            common = self.common(),
            launcher = quote(self.launcher),
            file = quote(self.file),
            outq = quote(self.out),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_path_with_a_quote_stays_one_shell_word() {
        let s = SlurmScripts {
            name: "c",
            runs: 10,
            tasks: 4,
            cpus_per_task: 2,
            partition: None,
            time: Some("01:00:00"),
            launcher: Path::new("/opt/l"),
            file: Path::new("/d/it's.toml"),
            out: Path::new("/d/out"),
        };
        let a = s.array();
        assert!(a.contains("#SBATCH --array=0-3\n") && a.contains("#SBATCH --time=01:00:00\n"));
        assert!(!a.contains("--partition"));
        assert!(a.contains(r"'/d/it'\''s.toml' --shard"), "{a}");
        assert!(
            s.merge()
                .contains("'/opt/l' campaign merge '/d/out' --force\n")
        );
    }
}
