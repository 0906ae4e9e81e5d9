//! `agv clean`: remove a domain's shared memory completely.
use crate::args::{CleanArgs, Common};
use crate::exit::{self, Outcome};
use agv_shared::domain::{Domain, DomainError};

/// Cleans the domain; refuses while it is in use unless `--force`.
pub fn run(common: &Common, args: &CleanArgs) -> Outcome {
    let domain = Domain::new(&common.domain).map_err(exit::config)?;
    match domain.clean(args.force) {
        Ok(report) => {
            println!(
                "domain {}: {} dead node(s) cleaned, {} file(s) removed{}",
                domain.name(),
                report.dead_nodes_cleaned,
                report.files_removed,
                if report.alive_nodes > 0 {
                    format!(" ({} live node(s) ignored: --force)", report.alive_nodes)
                } else {
                    String::new()
                }
            );
            Ok(())
        }
        Err(e @ DomainError::InUse { .. }) => Err(exit::config(e)),
        Err(e) => Err(exit::runtime(e)),
    }
}
