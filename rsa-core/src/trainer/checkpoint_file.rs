//! One checkpoint file, `checkpoints/step_<N>.ckpt`: a verified header and a binary payload,
//! written atomically (temporary file, fsync, rename, fsync of the directory).
//!
//! Layout (all integers little-endian):
//!
//! | bytes | field |
//! |---|---|
//! | 0..8 | magic `RSACKPT\0` |
//! | 8..12 | format version (`u32`, now 1) |
//! | 12..20 | env step of the checkpoint (`u64`) |
//! | 20..28 | payload length in bytes (`u64`) |
//! | 28..32 | CRC-32 of the payload (`u32`) |
//! | 32..36 | CRC-32 of bytes 0..32 (`u32`) |
//! | 36.. | payload: the loop state and the agent's bytes ([`crate::to_bytes`], postcard) |

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::Error;

const MAGIC: &[u8; 8] = b"RSACKPT\0";
const VERSION: u32 = 1;
const HEADER: usize = 36;
/// File name suffix of a complete checkpoint.
pub(crate) const SUFFIX: &str = ".ckpt";
/// Suffix of a checkpoint being written (left behind only by a kill; removed on resume).
const TMP_SUFFIX: &str = ".ckpt.tmp";
/// Suffix a checkpoint that failed verification is renamed to on resume (kept for inspection).
pub(crate) const BAD_SUFFIX: &str = ".ckpt.bad";

/// The file name of the checkpoint at `env_step` (names sort by step).
pub(crate) fn file_name(env_step: u64) -> String {
    format!("step_{env_step:010}{SUFFIX}")
}

/// The places in [`write_atomic`] where a test can inject a kill: after creating the temporary
/// file, after its header, after each quarter of the payload, after its fsync, after the rename,
/// after the directory's fsync.
pub const WRITE_POINTS: usize = 9;

/// A simulated kill at write point `n` (`0..WRITE_POINTS`): the write stops there and leaves
/// the files as a killed process would (no clean-up).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WriteFault(pub usize);

/// The injected kill's error message.
pub(crate) const INJECTED: &str = "injected kill";

fn header(env_step: u64, payload: &[u8]) -> [u8; HEADER] {
    let mut h = [0u8; HEADER];
    h[0..8].copy_from_slice(MAGIC);
    h[8..12].copy_from_slice(&VERSION.to_le_bytes());
    h[12..20].copy_from_slice(&env_step.to_le_bytes());
    h[20..28].copy_from_slice(&(payload.len() as u64).to_le_bytes());
    h[28..32].copy_from_slice(&crc32fast::hash(payload).to_le_bytes());
    let c = crc32fast::hash(&h[0..32]);
    h[32..36].copy_from_slice(&c.to_le_bytes());
    h
}

/// Writes `payload` as the checkpoint of `env_step` into `dir` atomically: the file either holds
/// the whole verified checkpoint or does not exist under its final name. On an io error the
/// temporary file is removed. `fault` stops at a write point without clean-up (tests).
pub(crate) fn write_atomic(
    dir: &Path,
    env_step: u64,
    payload: &[u8],
    fault: Option<WriteFault>,
) -> Result<PathBuf, Error> {
    let path = dir.join(file_name(env_step));
    let tmp = dir.join(format!("step_{env_step:010}{TMP_SUFFIX}"));
    let mut point = 0;
    let mut at = |what: &Path| -> Result<(), Error> {
        let hit = fault == Some(WriteFault(point));
        point += 1;
        if hit { Err(Error::Checkpoint(format!("{}: {INJECTED}", what.display()))) } else { Ok(()) }
    };
    let io = |p: &Path, e: std::io::Error| Error::io(p, e);
    let result = (|| -> Result<(), Error> {
        let mut f = File::create(&tmp).map_err(|e| io(&tmp, e))?;
        at(&tmp)?;
        f.write_all(&header(env_step, payload)).map_err(|e| io(&tmp, e))?;
        at(&tmp)?;
        let quarter = payload.len().div_ceil(4).max(1);
        let mut chunks = payload.chunks(quarter);
        for _ in 0..4 {
            if let Some(c) = chunks.next() {
                f.write_all(c).map_err(|e| io(&tmp, e))?;
            }
            at(&tmp)?;
        }
        f.sync_all().map_err(|e| io(&tmp, e))?;
        at(&tmp)?;
        drop(f);
        std::fs::rename(&tmp, &path).map_err(|e| io(&path, e))?;
        at(&path)?;
        sync_dir(dir)?;
        at(dir)
    })();
    match result {
        Ok(()) => Ok(path),
        Err(Error::Checkpoint(m)) if m.ends_with(INJECTED) => Err(Error::Checkpoint(m)),
        Err(e) => {
            // A real failure (disk full, permissions): leave no half file behind.
            let _ = std::fs::remove_file(&tmp);
            Err(Error::Checkpoint(format!(
                "writing {}: {e}; the older checkpoints are intact (resume with --resume)",
                path.display()
            )))
        }
    }
}

/// Flushes a directory's entries (a rename is durable only once its directory is synced).
pub(crate) fn sync_dir(dir: &Path) -> Result<(), Error> {
    File::open(dir).and_then(|d| d.sync_all()).map_err(|e| Error::io(dir, e))
}

/// Reads and verifies a checkpoint file; returns its env step and payload, or why it is unusable.
pub(crate) fn read_verified(path: &Path) -> Result<(u64, Vec<u8>), String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read it: {e}"))?;
    if bytes.len() < HEADER {
        return Err(format!("truncated: {} bytes, shorter than the {HEADER}-byte header", bytes.len()));
    }
    let h = &bytes[..HEADER];
    if &h[0..8] != MAGIC {
        return Err("not an rsa checkpoint (bad magic bytes)".into());
    }
    let word = |r: std::ops::Range<usize>| -> [u8; 4] { h[r].try_into().unwrap_or_default() };
    let long = |r: std::ops::Range<usize>| -> [u8; 8] { h[r].try_into().unwrap_or_default() };
    if u32::from_le_bytes(word(32..36)) != crc32fast::hash(&h[0..32]) {
        return Err("header checksum mismatch (the file is corrupted)".into());
    }
    let version = u32::from_le_bytes(word(8..12));
    if version != VERSION {
        return Err(format!("format version {version}; this rsa reads version {VERSION}"));
    }
    let step = u64::from_le_bytes(long(12..20));
    let len = u64::from_le_bytes(long(20..28));
    let have = (bytes.len() - HEADER) as u64;
    if have != len {
        return Err(format!("truncated or padded: payload of {have} bytes, header says {len}"));
    }
    let payload = &bytes[HEADER..];
    if u32::from_le_bytes(word(28..32)) != crc32fast::hash(payload) {
        return Err("payload checksum mismatch (the file is corrupted)".into());
    }
    Ok((step, payload.to_vec()))
}

/// The env step in a checkpoint file name, if it is one.
pub(crate) fn step_of(path: &Path) -> Option<u64> {
    let name = path.file_name()?.to_str()?;
    name.strip_prefix("step_")?.strip_suffix(SUFFIX)?.parse().ok()
}

/// Removes temporary files left by a kill during a write.
pub(crate) fn remove_temporaries(dir: &Path) {
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            if e.file_name().to_str().is_some_and(|n| n.ends_with(TMP_SUFFIX)) {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("rsa-ckpt-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).expect("dir");
        d
    }

    #[test]
    fn a_written_file_verifies_and_every_damage_is_named() {
        let d = dir("damage");
        let payload: Vec<u8> = (0..1000u32).map(|i| (i * 7) as u8).collect();
        let p = write_atomic(&d, 42, &payload, None).expect("write");
        assert_eq!(p.file_name().and_then(|n| n.to_str()), Some("step_0000000042.ckpt"));
        assert_eq!(step_of(&p), Some(42));
        assert_eq!(read_verified(&p).expect("verifies"), (42, payload.clone()));
        let good = std::fs::read(&p).expect("read");
        let mut flipped = good.clone();
        flipped[HEADER + 500] ^= 0x10;
        std::fs::write(&p, &flipped).expect("write");
        assert!(read_verified(&p).unwrap_err().contains("payload checksum"));
        std::fs::write(&p, &good[..good.len() - 1]).expect("write");
        assert!(read_verified(&p).unwrap_err().contains("truncated"));
        std::fs::write(&p, &good[..10]).expect("write");
        assert!(read_verified(&p).unwrap_err().contains("header"));
        let mut bad_header = good.clone();
        bad_header[21] ^= 1;
        std::fs::write(&p, &bad_header).expect("write");
        assert!(read_verified(&p).unwrap_err().contains("header checksum"));
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_kill_at_any_write_point_leaves_no_half_file_under_the_final_name() {
        for n in 0..WRITE_POINTS {
            let d = dir(&format!("kill{n}"));
            let payload = vec![7u8; 4096];
            let e = write_atomic(&d, 5, &payload, Some(WriteFault(n))).expect_err("killed");
            assert!(e.to_string().contains(INJECTED), "{e}");
            let fin = d.join(file_name(5));
            if fin.exists() {
                assert_eq!(read_verified(&fin).expect("a renamed file is whole").1, payload);
            }
            remove_temporaries(&d);
            let left: Vec<_> = std::fs::read_dir(&d).expect("ls").flatten().map(|e| e.file_name()).collect();
            assert!(left.len() <= 1, "{left:?}");
            let _ = std::fs::remove_dir_all(&d);
        }
    }
}
