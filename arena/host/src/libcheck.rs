//! The check of a plugin file before it is opened as a library: `dlopen` maps the file, so a
//! truncated library (a build or copy cut short) or one rewritten while it is loaded crashes the
//! process with SIGBUS or SIGSEGV instead of returning an error. [`check_library`] reads the
//! ELF header and program headers and refuses, with a message saying what is wrong, a file that
//! is not a shared library of this machine, is shorter than its headers say, or is changing
//! while it is checked.

use std::{
    fs::File,
    io::{Read, Seek, SeekFrom},
    path::Path,
    time::{Duration, SystemTime},
};

use crate::plugin::PluginError;

/// A file modified less than this long ago is looked at twice, a moment apart.
const RECENT: Duration = Duration::from_secs(2);

/// How long to wait before looking at a recently modified file again.
const SETTLE: Duration = Duration::from_millis(150);

fn open_error(path: &Path, message: String) -> PluginError {
    PluginError::Open {
        path: path.to_owned(),
        message,
    }
}

/// Size and modification time: what changes while a file is written.
fn stamp(path: &Path) -> Result<(u64, Option<SystemTime>), PluginError> {
    let meta = std::fs::metadata(path).map_err(|e| {
        open_error(
            path,
            if e.kind() == std::io::ErrorKind::NotFound {
                "no such file".to_owned()
            } else {
                format!("cannot read it: {e}")
            },
        )
    })?;
    if !meta.is_file() {
        return Err(open_error(path, "not a regular file".to_owned()));
    }
    Ok((meta.len(), meta.modified().ok()))
}

/// Checks that `path` is a complete shared library for this machine and is not being written
/// (see the module docs). Cheap: a few hundred bytes are read.
pub fn check_library(path: &Path) -> Result<(), PluginError> {
    let before = stamp(path)?;
    let mut file =
        File::open(path).map_err(|e| open_error(path, format!("cannot open it: {e}")))?;
    check_headers(&mut file, before.0).map_err(|m| open_error(path, m))?;
    let recent = before
        .1
        .and_then(|t| SystemTime::now().duration_since(t).ok())
        .is_none_or(|age| age < RECENT);
    if recent {
        std::thread::sleep(SETTLE);
    }
    let after = stamp(path)?;
    if after != before {
        return Err(open_error(
            path,
            format!(
                "the file is being written (its size went from {} to {} bytes while it was checked); load it once the build or copy has finished",
                before.0, after.0
            ),
        ));
    }
    Ok(())
}

#[cfg(target_os = "linux")]
fn check_headers(file: &mut File, len: u64) -> Result<(), String> {
    const EHDR: usize = 64;
    const PHDR: u64 = 56;
    let hint = "was it cut short while being built or copied? rebuild or copy it again";
    if len < EHDR as u64 {
        return Err(format!(
            "not a shared library: the file has only {len} bytes ({hint})"
        ));
    }
    let mut h = [0u8; EHDR];
    file.read_exact(&mut h)
        .map_err(|e| format!("cannot read its header: {e}"))?;
    if &h[..4] != b"\x7fELF" {
        return Err(format!(
            "not a shared library: it does not start with the ELF magic number (it starts with {:02x?})",
            &h[..4]
        ));
    }
    if h[4] != 2 || h[5] != 1 {
        return Err(format!(
            "an ELF file of another kind of machine (class {}, byte order {}); this arena needs a 64-bit little-endian library",
            h[4], h[5]
        ));
    }
    let u16_at = |i: usize| u16::from_le_bytes([h[i], h[i + 1]]);
    let u64_at = |b: &[u8], i: usize| {
        let mut a = [0u8; 8];
        a.copy_from_slice(&b[i..i + 8]);
        u64::from_le_bytes(a)
    };
    let e_type = u16_at(16);
    if e_type != 3 {
        return Err(format!(
            "an ELF file but not a shared library (type {e_type}; a cdylib plugin has type 3)"
        ));
    }
    let machine = u16_at(18);
    let expected: Option<u16> = if cfg!(target_arch = "x86_64") {
        Some(62)
    } else if cfg!(target_arch = "aarch64") {
        Some(183)
    } else {
        None
    };
    if let Some(m) = expected
        && machine != m
    {
        return Err(format!(
            "a library for another processor (ELF machine {machine}, this arena's is {m})"
        ));
    }
    let (phoff, shoff) = (u64_at(&h, 32), u64_at(&h, 40));
    let (phentsize, phnum) = (u64::from(u16_at(54)), u64::from(u16_at(56)));
    let (shentsize, shnum) = (u64::from(u16_at(58)), u64::from(u16_at(60)));
    let truncated = |needed: u64, what: &str| {
        format!("truncated: {what} needs {needed} bytes but the file has {len} ({hint})")
    };
    let ph_end = phoff.saturating_add(phentsize.saturating_mul(phnum));
    if ph_end > len {
        return Err(truncated(ph_end, "its program header table"));
    }
    let sh_end = shoff.saturating_add(shentsize.saturating_mul(shnum));
    if sh_end > len {
        return Err(truncated(sh_end, "its section header table"));
    }
    if phentsize < PHDR || phnum == 0 {
        return Err("a shared library without program headers".to_owned());
    }
    let mut phdrs = vec![0u8; (phentsize * phnum) as usize];
    file.seek(SeekFrom::Start(phoff))
        .and_then(|_| file.read_exact(&mut phdrs))
        .map_err(|e| format!("cannot read its program headers: {e}"))?;
    for ph in phdrs.chunks_exact(phentsize as usize) {
        let p_type = u32::from_le_bytes([ph[0], ph[1], ph[2], ph[3]]);
        const PT_LOAD: u32 = 1;
        if p_type != PT_LOAD {
            continue;
        }
        let end = u64_at(ph, 8).saturating_add(u64_at(ph, 32));
        if end > len {
            return Err(truncated(end, "a loadable segment"));
        }
    }
    Ok(())
}

#[cfg(not(target_os = "linux"))]
fn check_headers(_file: &mut File, len: u64) -> Result<(), String> {
    if len < 64 {
        return Err(format!(
            "not a shared library: the file has only {len} bytes"
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// This test executable is an ELF file too (a PIE executable is type 3 as well), with
    /// headers and segments that a truncated copy breaks.
    fn me() -> Vec<u8> {
        std::fs::read(std::env::current_exe().expect("exe")).expect("read exe")
    }

    fn write(dir: &Path, name: &str, bytes: &[u8]) -> std::path::PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, bytes).expect("write");
        // Old enough not to be looked at twice.
        let old = SystemTime::now() - Duration::from_secs(60);
        File::options()
            .write(true)
            .open(&p)
            .and_then(|f| f.set_modified(old))
            .expect("set mtime");
        p
    }

    fn message(r: Result<(), PluginError>) -> String {
        r.expect_err("refused").to_string()
    }

    #[test]
    fn complete_elf_passes_and_damaged_files_are_named() {
        let tmp = std::env::temp_dir().join(format!("arena-libcheck-{}", std::process::id()));
        std::fs::create_dir_all(&tmp).expect("dir");
        let exe = me();
        assert!(check_library(&write(&tmp, "whole.so", &exe)).is_ok());
        let m = message(check_library(&write(
            &tmp,
            "half.so",
            &exe[..exe.len() / 2],
        )));
        assert!(m.contains("truncated") && m.contains("half.so"), "{m}");
        let m = message(check_library(&write(&tmp, "tiny.so", &exe[..10])));
        assert!(m.contains("only 10 bytes"), "{m}");
        let m = message(check_library(&write(&tmp, "text.so", &[b'x'; 100])));
        assert!(m.contains("ELF magic"), "{m}");
        let m = message(check_library(&tmp.join("absent.so")));
        assert!(m.contains("no such file"), "{m}");
        let _ = std::fs::remove_dir_all(&tmp);
    }

    #[test]
    fn a_file_growing_while_checked_is_being_written() {
        let tmp = std::env::temp_dir().join(format!("arena-libcheck-w-{}", std::process::id()));
        std::fs::create_dir_all(&tmp).expect("dir");
        let exe = me();
        let p = tmp.join("growing.so");
        std::fs::write(&p, &exe).expect("write");
        let p2 = p.clone();
        let writer = std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(40));
            let mut f = File::options().append(true).open(&p2).expect("open");
            std::io::Write::write_all(&mut f, b"more").expect("append");
        });
        let m = message(check_library(&p));
        writer.join().expect("writer");
        assert!(m.contains("being written"), "{m}");
        let _ = std::fs::remove_dir_all(&tmp);
    }
}
