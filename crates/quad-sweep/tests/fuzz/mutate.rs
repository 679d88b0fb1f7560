//! Mutations of a TOML text, drawn from a seeded ChaCha stream.

use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};

/// Numbers that sit at the edges of what a float, an integer or a
/// validation bound accepts.
const EXTREMES: &[&str] = &[
    "0",
    "-0.0",
    "1e308",
    "-1e308",
    "1e-308",
    "5e-324",
    "1e400",
    "nan",
    "inf",
    "-inf",
    "-1",
    "18446744073709551615",
    "9223372036854775807",
    "-9223372036854775808",
    "1e19",
    "0.0000001",
    "4294967296",
    "1e6",
    "3.4e38",
    "\"text\"",
    "[]",
    "{}",
    "true",
];

/// Text pasted in: tables and arrays of tables every schema knows, others
/// no schema knows, half-written constructs.
const SNIPPETS: &[&str] = &[
    "[[mission]]\nkind = \"hover\"\nduration = 1.0\n",
    "[[mission]]\nkind = \"land\"\n",
    "[[mission]]\nkind = \"waypoints\"\npoints = [[0.0, 0.0, 1.0]]\n",
    "[[mission]]\nkind = \"step\"\n",
    "[wind]\nmean = [1e308, 0, 0]\n",
    "[wind.dryden]\nsigma = [1.0, 1.0, 1.0]\n",
    "[estimator]\nkind = \"complementary\"\n",
    "[controller]\nkind = \"pid\"\n",
    "[controller]\nkind = \"se3\"\n",
    "[[sweep.parameter]]\nkey = \"vehicle.mass\"\nlaw = \"grid\"\nfrom = 0.1\nto = 1e308\ncount = 4294967296\n",
    "[sweep.boundary]\nkey = \"wind.mean[0]\"\nfrom = 0\nto = 1e308\n",
    "[unknown]\nx = 1\n",
    "x = [",
    "\"unterminated",
    "a.b.c.d = 1\n",
    "[[mission]]\n",
];

struct Stream(ChaCha8Rng);

impl Stream {
    fn below(&mut self, n: usize) -> usize {
        (self.0.next_u64() % n.max(1) as u64) as usize
    }
}

/// Byte spans of the numbers in `text`.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit()
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'));
        if starts {
            let s = if i > 0 && b[i - 1] == b'-' { i - 1 } else { i };
            let mut e = i;
            while e < b.len() && (b[e].is_ascii_alphanumeric() || b"._+-".contains(&b[e])) {
                e += 1;
            }
            spans.push((s, e));
            i = e;
        } else {
            i += 1;
        }
    }
    spans
}

/// `text` with one to three mutations, chosen by `seed`.
pub fn mutate(text: &str, seed: u64) -> String {
    let mut rng = Stream(ChaCha8Rng::seed_from_u64(seed));
    let mut bytes = text.as_bytes().to_vec();
    for _ in 0..1 + rng.below(3) {
        let lines: Vec<Vec<u8>> = bytes
            .split_inclusive(|&c| c == b'\n')
            .map(<[u8]>::to_vec)
            .collect();
        match rng.below(8) {
            0 if !bytes.is_empty() => {
                // A byte flipped to any value (maybe invalid UTF-8).
                let at = rng.below(bytes.len());
                bytes[at] = rng.0.next_u32() as u8;
            }
            1 if !lines.is_empty() => {
                let at = rng.below(lines.len());
                bytes = lines
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| *i != at)
                    .flat_map(|(_, l)| l.clone())
                    .collect();
            }
            2 if !lines.is_empty() => {
                let at = rng.below(lines.len());
                let mut out = Vec::new();
                for (i, l) in lines.iter().enumerate() {
                    out.extend_from_slice(l);
                    if i == at {
                        out.extend_from_slice(l);
                    }
                }
                bytes = out;
            }
            3 if lines.len() > 1 => {
                let (a, b) = (rng.below(lines.len()), rng.below(lines.len()));
                let mut lines = lines;
                lines.swap(a, b);
                bytes = lines.concat();
            }
            4 | 5 => {
                let text = String::from_utf8_lossy(&bytes).into_owned();
                let spans = numbers(&text);
                if !spans.is_empty() {
                    let (s, e) = spans[rng.below(spans.len())];
                    let with = EXTREMES[rng.below(EXTREMES.len())];
                    bytes = [
                        &text.as_bytes()[..s],
                        with.as_bytes(),
                        &text.as_bytes()[e..],
                    ]
                    .concat();
                }
            }
            6 => {
                let at = rng.below(bytes.len() + 1);
                bytes.truncate(at);
            }
            _ => {
                let at = rng.below(lines.len() + 1);
                let snippet = SNIPPETS[rng.below(SNIPPETS.len())].as_bytes();
                let mut out: Vec<u8> = lines[..at].concat();
                if out.last().is_some_and(|&c| c != b'\n') {
                    out.push(b'\n');
                }
                out.extend_from_slice(snippet);
                out.extend(lines[at..].concat());
                bytes = out;
            }
        }
    }
    // A file read as text: invalid UTF-8 is a read error before parsing,
    // which `Document::load` reports; the parser gets text.
    String::from_utf8_lossy(&bytes).into_owned()
}
