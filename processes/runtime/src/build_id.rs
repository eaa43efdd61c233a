//! The identity of the sources an executable was built from, kept in an ELF section of its own
//! so that another process can read it from the file without running it.

/// The ELF section [`build_id!`](crate::build_id) puts the identity in.
pub const BUILD_ID_SECTION: &str = ".auv_build_id";

/// Length of a build identity: 16 hexadecimal digits.
pub const BUILD_ID_LEN: usize = 16;

/// A build identity: the hexadecimal digits of the `auv` package's `AUV_BUILD_ID`.
pub type BuildId = [u8; BUILD_ID_LEN];

/// The first [`BUILD_ID_LEN`] bytes of `id` (zeros beyond its end), for a `static`.
pub const fn build_id_bytes(id: &str) -> BuildId {
    let bytes = id.as_bytes();
    let mut out = [0u8; BUILD_ID_LEN];
    let mut i = 0;
    while i < BUILD_ID_LEN && i < bytes.len() {
        out[i] = bytes[i];
        i += 1;
    }
    out
}

/// The identity of the sources this executable was built from, placed in the section
/// [`BUILD_ID_SECTION`] of the executable; an expression of type `&'static BuildId`. Only the
/// executables of the `auv` package, whose build script sets `AUV_BUILD_ID`, can use it; the
/// executable must evaluate it (in `main`), which also keeps the linker from dropping the
/// section.
#[macro_export]
macro_rules! build_id {
    () => {{
        #[used]
        #[link_section = ".auv_build_id"]
        static AUV_BUILD_ID: $crate::BuildId = $crate::build_id_bytes(env!("AUV_BUILD_ID"));
        ::core::hint::black_box(&AUV_BUILD_ID)
    }};
}

/// The build identity in the executable at `path`, if it is a 64-bit little-endian ELF file
/// with a [`BUILD_ID_SECTION`]. Reads the section headers and the section, not the whole file.
pub fn build_id_of(path: &std::path::Path) -> Option<BuildId> {
    let mut file = std::fs::File::open(path).ok()?;
    let header = read_at(&mut file, 0, 64)?;
    // Magic, 64-bit class, little-endian data.
    if header[..4] != *b"\x7fELF" || header[4] != 2 || header[5] != 1 {
        return None;
    }
    let table_offset = u64_at(&header, 0x28)?;
    let entry_size = usize::from(u16_at(&header, 0x3a)?);
    let count = usize::from(u16_at(&header, 0x3c)?);
    let names_index = usize::from(u16_at(&header, 0x3e)?);
    if entry_size < 64 || names_index >= count {
        return None;
    }
    let table = read_at(&mut file, table_offset, entry_size.checked_mul(count)?)?;
    // (name offset, file offset, size) of section `i`.
    let section = |i: usize| {
        let s = table.get(i * entry_size..(i + 1) * entry_size)?;
        Some((u32_at(s, 0)?, u64_at(s, 24)?, u64_at(s, 32)?))
    };
    let (_, names_offset, names_size) = section(names_index)?;
    let names = read_at(&mut file, names_offset, usize::try_from(names_size).ok()?)?;
    let wanted = BUILD_ID_SECTION.as_bytes();
    let (_, offset, _) = (0..count).filter_map(section).find(|(name, _, size)| {
        let name = usize::try_from(*name)
            .ok()
            .and_then(|n| names.get(n..))
            .unwrap_or_default();
        name.starts_with(wanted)
            && name.get(wanted.len()) == Some(&0)
            && *size >= BUILD_ID_LEN as u64
    })?;
    read_at(&mut file, offset, BUILD_ID_LEN)?.try_into().ok()
}

fn read_at(file: &mut std::fs::File, offset: u64, len: usize) -> Option<Vec<u8>> {
    use std::io::{Read, Seek, SeekFrom};
    // A corrupt header must not make us allocate without bound: no ELF structure read here is
    // larger than a few megabytes.
    const LIMIT: usize = 64 << 20;
    if len > LIMIT {
        return None;
    }
    let mut buf = vec![0u8; len];
    file.seek(SeekFrom::Start(offset)).ok()?;
    file.read_exact(&mut buf).ok()?;
    Some(buf)
}

fn u16_at(b: &[u8], at: usize) -> Option<u16> {
    Some(u16::from_le_bytes(b.get(at..at + 2)?.try_into().ok()?))
}

fn u32_at(b: &[u8], at: usize) -> Option<u32> {
    Some(u32::from_le_bytes(b.get(at..at + 4)?.try_into().ok()?))
}

fn u64_at(b: &[u8], at: usize) -> Option<u64> {
    Some(u64::from_le_bytes(b.get(at..at + 8)?.try_into().ok()?))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A minimal ELF64 little-endian file: the header, then the section names, then the
    /// sections' contents, then the section header table (null, names, then `sections`).
    fn elf(sections: &[(&str, &[u8])]) -> Vec<u8> {
        let mut names = vec![0u8];
        let mut name_at = Vec::new();
        for name in std::iter::once(".shstrtab").chain(sections.iter().map(|(n, _)| *n)) {
            name_at.push(names.len() as u32);
            names.extend_from_slice(name.as_bytes());
            names.push(0);
        }
        let mut file = vec![0u8; 64];
        let names_offset = file.len() as u64;
        file.extend_from_slice(&names);
        let mut contents = Vec::new();
        for (_, data) in sections {
            contents.push((file.len() as u64, data.len() as u64));
            file.extend_from_slice(data);
        }
        let table_offset = file.len() as u64;
        let mut entry = |name: u32, offset: u64, size: u64| {
            let mut e = [0u8; 64];
            e[0..4].copy_from_slice(&name.to_le_bytes());
            e[24..32].copy_from_slice(&offset.to_le_bytes());
            e[32..40].copy_from_slice(&size.to_le_bytes());
            file.extend_from_slice(&e);
        };
        entry(0, 0, 0);
        entry(name_at[0], names_offset, names.len() as u64);
        for (i, (offset, size)) in contents.iter().enumerate() {
            entry(name_at[i + 1], *offset, *size);
        }
        file[..6].copy_from_slice(b"\x7fELF\x02\x01");
        file[0x28..0x30].copy_from_slice(&table_offset.to_le_bytes());
        file[0x3a..0x3c].copy_from_slice(&64u16.to_le_bytes());
        file[0x3c..0x3e].copy_from_slice(&(sections.len() as u16 + 2).to_le_bytes());
        file[0x3e..0x40].copy_from_slice(&1u16.to_le_bytes());
        file
    }

    fn check(bytes: &[u8], expected: Option<&str>) {
        let dir = std::env::temp_dir().join(format!("auv-build-id-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("scratch folder");
        let path = dir.join(format!("{:016x}", bytes.len()));
        std::fs::write(&path, bytes).expect("write");
        let got = build_id_of(&path);
        let _ = std::fs::remove_file(&path);
        let _ = std::fs::remove_dir(&dir);
        assert_eq!(got, expected.map(build_id_bytes), "{} bytes", bytes.len());
    }

    #[test]
    fn the_identity_is_read_from_its_section_only() {
        let id = b"0123456789abcdef";
        check(
            &elf(&[(".text", b"code"), (BUILD_ID_SECTION, id)]),
            Some("0123456789abcdef"),
        );
        // Another section, one whose name only begins the same, one too short, none at all.
        check(&elf(&[(".auv_build_idx", id)]), None);
        check(&elf(&[(BUILD_ID_SECTION, b"0123")]), None);
        check(&elf(&[(".text", id)]), None);
        // Not ELF, 32-bit ELF, truncated.
        check(b"#!/bin/sh\necho auv\n", None);
        let mut class32 = elf(&[(BUILD_ID_SECTION, id)]);
        class32[4] = 1;
        check(&class32, None);
        let whole = elf(&[(BUILD_ID_SECTION, id)]);
        check(&whole[..whole.len() - 10], None);
    }
}
