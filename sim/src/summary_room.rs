//! Room for `summary.json` on a disk that fills during the run.
//!
//! A run that runs out of space must still say so in its summary: the verdict for every way a
//! run ends. So when a run's files are created, [`ROOM_BYTES`] of zeros are written beside
//! them ([`ROOM_FILE`], real blocks, not a sparse file), and whoever writes `summary.json` gives
//! them back first ([`give_back`]). The recording, which is what fills a disk, fails first; the
//! summary then finds the room it needs. A summary is 10-30 kB; the room is four times that.

use std::io::Write;
use std::path::Path;

/// The file that holds the room, in the run's folder while the run goes on.
pub const ROOM_FILE: &str = ".summary-room";
/// Its size.
pub const ROOM_BYTES: usize = 128 * 1024;

/// Sets the room aside in `dir` (written and synced, so the blocks are the run's).
pub fn set_aside(dir: &Path) -> std::io::Result<()> {
    let path = dir.join(ROOM_FILE);
    let mut f = std::fs::File::create(&path)?;
    f.write_all(&[0u8; ROOM_BYTES])?;
    f.sync_data()
}

/// Gives the room back before `summary.json` is written; nothing if it was given already.
pub fn give_back(dir: &Path) {
    let _ = std::fs::remove_file(dir.join(ROOM_FILE));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_room_is_real_blocks_and_goes_when_given_back() {
        let dir = std::env::temp_dir().join(format!("summary-room-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        set_aside(&dir).expect("room");
        let meta = std::fs::metadata(dir.join(ROOM_FILE)).expect("room file");
        assert_eq!(meta.len(), ROOM_BYTES as u64);
        // Allocated, not a hole: 512-byte blocks covering the length.
        assert!(
            std::os::unix::fs::MetadataExt::blocks(&meta) * 512 >= ROOM_BYTES as u64,
            "sparse"
        );
        give_back(&dir);
        give_back(&dir);
        assert!(!dir.join(ROOM_FILE).exists());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
