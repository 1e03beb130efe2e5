//! A campaign on single-node Slurm (issue: capture windows, "Sharding on an existing engine"):
//! `tools/slurm/campaign.sh` runs the quick capture campaign as a 2-task array job, merges the
//! shards in a dependent job, and compares the merge with the one-process run byte for byte.
//!
//! Slurm is started here when it is not running and we are root (CI: `tools/slurm/local-up.sh`
//! installs slurm-wlm and munge from Debian and starts them without systemd), and the daemons
//! this test started are stopped by process id at its end. Without Slurm and without root the
//! test fails and says what is missing; it never passes without having run the job.

use std::path::Path;
use std::process::Command;

fn sh(cmd: &mut Command) -> (bool, String) {
    match cmd.output() {
        Ok(o) => (
            o.status.success(),
            format!(
                "{}{}",
                String::from_utf8_lossy(&o.stdout),
                String::from_utf8_lossy(&o.stderr)
            ),
        ),
        Err(e) => (false, format!("could not start: {e}")),
    }
}

fn slurm_up() -> bool {
    sh(Command::new("timeout").args(["5", "sinfo", "-h"])).0
}

fn is_root() -> bool {
    sh(Command::new("id").arg("-u")).1.trim() == "0"
}

/// Stops, on drop, the daemons `local-up.sh` started for this test.
struct Daemons(Option<std::path::PathBuf>);
impl Drop for Daemons {
    fn drop(&mut self) {
        if let Some(p) = &self.0 {
            let root = env!("CARGO_MANIFEST_DIR");
            let _ = Command::new(format!("{root}/tools/slurm/local-down.sh"))
                .arg(p)
                .status();
        }
    }
}

#[test]
fn sharded_campaign_on_slurm_equals_one_process() {
    let root = env!("CARGO_MANIFEST_DIR");
    let tmp = std::env::temp_dir().join(format!("mxer-slurm-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let mut daemons = Daemons(None);
    if !slurm_up() {
        assert!(
            is_root(),
            "Slurm is not running (no answer from `sinfo`) and this test is not root, so it \
             cannot start it. Install and start a single-node cluster with \
             `sudo tools/slurm/local-up.sh` (Debian: slurm-wlm, munge), then run the tests again."
        );
        let pids = tmp.join("daemons.pids");
        let (ok, out) = sh(Command::new(format!("{root}/tools/slurm/local-up.sh"))
            .env("MXER_SLURM_PIDFILE", &pids));
        daemons.0 = Some(pids);
        assert!(ok, "tools/slurm/local-up.sh failed:\n{out}");
    }
    let out_dir = tmp.join("campaign");
    let (ok, out) = sh(Command::new(format!("{root}/tools/slurm/campaign.sh"))
        .current_dir(root)
        .env("MXER", env!("CARGO_BIN_EXE_mxer"))
        .args([
            Path::new(root)
                .join("scenarios/capture_quick.ron")
                .to_str()
                .unwrap(),
            "2",
            out_dir.to_str().unwrap(),
        ]));
    assert!(ok, "tools/slurm/campaign.sh failed:\n{out}");
    assert!(
        out.contains("identical: 2 Slurm shards merged = one process"),
        "{out}"
    );
    let merged = std::fs::read(out_dir.join("merged.json")).unwrap();
    let single = std::fs::read(out_dir.join("single.json")).unwrap();
    assert_eq!(merged, single);
    drop(daemons);
    let _ = std::fs::remove_dir_all(&tmp);
}
