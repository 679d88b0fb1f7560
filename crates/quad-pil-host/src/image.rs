//! Which image a board runs: the linker's build id (issue 28, item 12).
//!
//! `firmware/pil` links its image with `--build-id=sha1`: the linker
//! hashes the whole output file (code, data, symbols, debug information)
//! with the id's own 20 bytes still zero, and writes the hash into a GNU
//! build-id note, which the image's memory.x places in flash. The board
//! reads the id from its flash and reports it in its hello; the host
//! computes the same hash from the file it gives QEMU. A file changed after
//! linking (bytes flipped, patched, stripped, or another image's id) hashes
//! to another id than the one it carries, and the handshake refuses it
//! naming both.
//!
//! NOTE: the hash is rust-lld's (ld.lld's `computeHash`): the file cut into
//! 1 MiB chunks, the hash of each, then the hash of those digests joined,
//! where the hash is BLAKE3 cut to 20 bytes (what lld computes for `sha1`
//! since LLVM 15).
//! The test `a_fresh_board_image_hashes_to_its_own_build_id` checks it on
//! the image the firmware test builds.

use std::fmt;
use std::path::Path;

/// A build id: the 20 bytes of the linker's hash.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct BuildId(pub [u8; 20]);

impl fmt::Display for BuildId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for byte in self.0 {
            write!(f, "{byte:02x}")?;
        }
        Ok(())
    }
}

impl fmt::Debug for BuildId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "BuildId({self})")
    }
}

/// What the host expects of the board running `image`: the id the file
/// carries, and the id its content hashes to (equal when the file is the
/// linker's output as it was written).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ImageIds {
    /// The id in the file's build-id note, if it has one.
    pub carried: Option<BuildId>,
    /// The hash of the file's content, computed here.
    pub computed: BuildId,
}

/// The build ids of the ELF file `image`.
///
/// # Errors
///
/// The file cannot be read.
pub fn image_ids(image: &Path) -> std::io::Result<ImageIds> {
    let mut bytes = std::fs::read(image)?;
    let note = build_id_note(&bytes);
    let carried = note.map(|at| {
        let mut id = [0; 20];
        id.copy_from_slice(&bytes[at..at + 20]);
        BuildId(id)
    });
    if let Some(at) = note {
        bytes[at..at + 20].fill(0);
    }
    Ok(ImageIds {
        carried,
        computed: linker_hash(&bytes),
    })
}

/// rust-lld's build id of a file whose id bytes are zero.
fn linker_hash(bytes: &[u8]) -> BuildId {
    let mut digests = Vec::with_capacity(bytes.len() / (1 << 20) * 20 + 20);
    for chunk in bytes.chunks(1 << 20) {
        digests.extend_from_slice(&blake3_20(chunk));
    }
    BuildId(blake3_20(&digests))
}

/// The file offset of the 20-byte descriptor of the GNU build-id note of a
/// 32-bit little-endian ELF file (the board's), if it has one.
fn build_id_note(elf: &[u8]) -> Option<usize> {
    let u16_at = |at: usize| Some(u16::from_le_bytes(elf.get(at..at + 2)?.try_into().ok()?));
    let u32_at = |at: usize| Some(u32::from_le_bytes(elf.get(at..at + 4)?.try_into().ok()?));
    // ELFCLASS32, ELFDATA2LSB.
    if elf.get(..6)? != b"\x7fELF\x01\x01" {
        return None;
    }
    let shoff = u32_at(0x20)? as usize;
    let shentsize = usize::from(u16_at(0x2e)?);
    let shnum = usize::from(u16_at(0x30)?);
    for i in 0..shnum {
        let header = shoff.checked_add(i.checked_mul(shentsize)?)?;
        const SHT_NOTE: u32 = 7;
        if u32_at(header + 4)? != SHT_NOTE {
            continue;
        }
        let offset = u32_at(header + 0x10)? as usize;
        let size = u32_at(header + 0x14)? as usize;
        let mut at = offset;
        while at + 12 <= offset.checked_add(size)? {
            let namesz = u32_at(at)? as usize;
            let descsz = u32_at(at + 4)? as usize;
            let kind = u32_at(at + 8)?;
            let name = at + 12;
            let desc = name + namesz.next_multiple_of(4);
            const NT_GNU_BUILD_ID: u32 = 3;
            if kind == NT_GNU_BUILD_ID
                && elf.get(name..name + namesz)? == b"GNU\0"
                && descsz == 20
                && desc + 20 <= elf.len()
            {
                return Some(desc);
            }
            at = desc + descsz.next_multiple_of(4);
        }
    }
    None
}

/// BLAKE3 of `data`, its first 20 bytes: what rust-lld's `--build-id=sha1`
/// computes (since LLVM 15 its `md5` and `sha1` ids are BLAKE3, truncated,
/// for speed). An id, not a defence against a forger.
fn blake3_20(data: &[u8]) -> [u8; 20] {
    const CHUNK: usize = 1024;
    let mut stack: Vec<[u32; 8]> = Vec::new();
    let mut chunks = data.chunks(CHUNK).peekable();
    let mut counter = 0u64;
    let root = loop {
        let chunk = chunks.next().unwrap_or(&[]);
        let output = chunk_output(chunk, counter);
        if chunks.peek().is_none() {
            // The last chunk: fold the stack into it, the root last.
            let mut output = output;
            while let Some(left) = stack.pop() {
                output = parent_output(&left, &output.chaining_value());
            }
            break output;
        }
        // A full chunk with more to come: merge complete subtrees.
        let mut cv = output.chaining_value();
        counter += 1;
        let mut total = counter;
        while total & 1 == 0 {
            let Some(left) = stack.pop() else { break };
            cv = parent_output(&left, &cv).chaining_value();
            total >>= 1;
        }
        stack.push(cv);
    };
    let words = root.compress(ROOT);
    let mut out = [0; 20];
    for (bytes, word) in out.chunks_mut(4).zip(words) {
        bytes.copy_from_slice(&word.to_le_bytes()[..bytes.len()]);
    }
    out
}

const IV: [u32; 8] = [
    0x6A09_E667,
    0xBB67_AE85,
    0x3C6E_F372,
    0xA54F_F53A,
    0x510E_527F,
    0x9B05_688C,
    0x1F83_D9AB,
    0x5BE0_CD19,
];
const CHUNK_START: u32 = 1;
const CHUNK_END: u32 = 2;
const PARENT: u32 = 4;
const ROOT: u32 = 8;

/// A compression not yet run: its inputs, so the root can add its flag.
struct Output {
    cv: [u32; 8],
    block: [u32; 16],
    counter: u64,
    len: u32,
    flags: u32,
}

impl Output {
    fn compress(&self, extra: u32) -> [u32; 16] {
        compress(
            &self.cv,
            &self.block,
            self.counter,
            self.len,
            self.flags | extra,
        )
    }

    fn chaining_value(&self) -> [u32; 8] {
        let full = self.compress(0);
        let mut cv = [0; 8];
        cv.copy_from_slice(&full[..8]);
        cv
    }
}

fn words(block: &[u8]) -> [u32; 16] {
    let mut padded = [0u8; 64];
    padded[..block.len()].copy_from_slice(block);
    let mut w = [0; 16];
    for (word, bytes) in w.iter_mut().zip(padded.chunks_exact(4)) {
        *word = u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]);
    }
    w
}

/// The chunk `counter` (at most 1024 bytes) up to its last compression.
fn chunk_output(chunk: &[u8], counter: u64) -> Output {
    let mut cv = IV;
    let mut blocks = chunk.chunks(64).peekable();
    let mut flags = CHUNK_START;
    loop {
        let block = blocks.next().unwrap_or(&[]);
        if blocks.peek().is_none() {
            return Output {
                cv,
                block: words(block),
                counter,
                len: block.len() as u32,
                flags: flags | CHUNK_END,
            };
        }
        let out = compress(&cv, &words(block), counter, 64, flags);
        cv.copy_from_slice(&out[..8]);
        flags = 0;
    }
}

fn parent_output(left: &[u32; 8], right: &[u32; 8]) -> Output {
    let mut block = [0; 16];
    block[..8].copy_from_slice(left);
    block[8..].copy_from_slice(right);
    Output {
        cv: IV,
        block,
        counter: 0,
        len: 64,
        flags: PARENT,
    }
}

fn compress(cv: &[u32; 8], block: &[u32; 16], counter: u64, len: u32, flags: u32) -> [u32; 16] {
    const PERMUTATION: [usize; 16] = [2, 6, 3, 10, 7, 0, 4, 13, 1, 11, 12, 5, 9, 14, 15, 8];
    let mut s = [
        cv[0],
        cv[1],
        cv[2],
        cv[3],
        cv[4],
        cv[5],
        cv[6],
        cv[7],
        IV[0],
        IV[1],
        IV[2],
        IV[3],
        counter as u32,
        (counter >> 32) as u32,
        len,
        flags,
    ];
    let g = |s: &mut [u32; 16], a: usize, b: usize, c: usize, d: usize, x: u32, y: u32| {
        s[a] = s[a].wrapping_add(s[b]).wrapping_add(x);
        s[d] = (s[d] ^ s[a]).rotate_right(16);
        s[c] = s[c].wrapping_add(s[d]);
        s[b] = (s[b] ^ s[c]).rotate_right(12);
        s[a] = s[a].wrapping_add(s[b]).wrapping_add(y);
        s[d] = (s[d] ^ s[a]).rotate_right(8);
        s[c] = s[c].wrapping_add(s[d]);
        s[b] = (s[b] ^ s[c]).rotate_right(7);
    };
    let mut m = *block;
    for round in 0..7 {
        g(&mut s, 0, 4, 8, 12, m[0], m[1]);
        g(&mut s, 1, 5, 9, 13, m[2], m[3]);
        g(&mut s, 2, 6, 10, 14, m[4], m[5]);
        g(&mut s, 3, 7, 11, 15, m[6], m[7]);
        g(&mut s, 0, 5, 10, 15, m[8], m[9]);
        g(&mut s, 1, 6, 11, 12, m[10], m[11]);
        g(&mut s, 2, 7, 8, 13, m[12], m[13]);
        g(&mut s, 3, 4, 9, 14, m[14], m[15]);
        if round < 6 {
            m = PERMUTATION.map(|i| m[i]);
        }
    }
    for i in 0..8 {
        s[i] ^= s[i + 8];
        s[i + 8] ^= cv[i];
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hex(bytes: [u8; 20]) -> String {
        BuildId(bytes).to_string()
    }

    #[test]
    fn blake3_gives_the_reference_test_vectors() {
        // BLAKE3's test_vectors.json (input byte i = i % 251), the first
        // 20 bytes of each hash: one block, a chunk's edges, trees of
        // 2, 3, 9 and 1025 chunks.
        let vectors = [
            (0, "af1349b9f5f9a1a6a0404dea36dcc9499bcb25c9"),
            (1, "2d3adedff11b61f14c886e35afa036736dcd87a7"),
            (64, "4eed7141ea4a5cd4b788606bd23f46e212af9cac"),
            (1023, "10108970eeda3eb932baac1428c7a2163b0e924c"),
            (1024, "42214739f095a406f3fc83deb889744ac00df831"),
            (1025, "d00278ae47eb27b34faecf67b4fe263f82d54129"),
            (2048, "e776b6028c7cd22a4d0ba182a8bf62205d2ef576"),
            (3073, "7124b49501012f81cc7f11ca069ec9226cecb8a2"),
            (8193, "bab6c09cb8ce8cf459261398d2e7aef35700bf48"),
            (1_048_577, "2f053cd7472cf0cd2f9adaf45c1180255b91b9a8"),
        ];
        for (n, expected) in vectors {
            let input: Vec<u8> = (0..n).map(|i| (i % 251) as u8).collect();
            assert_eq!(hex(blake3_20(&input)), expected, "{n} bytes");
        }
    }

    #[test]
    fn a_file_without_a_note_carries_no_id() {
        let dir = std::env::temp_dir().join(format!("quadsim-image-{}", std::process::id()));
        std::fs::write(&dir, b"not an elf file").unwrap();
        let ids = image_ids(&dir).unwrap();
        let _ = std::fs::remove_file(&dir);
        assert_eq!(ids.carried, None);
    }
}
