//! Where the bytes of a `recording.mcap` are: per channel, the messages' payload bytes and
//! what the channel costs compressed on its own; the file's parts (chunks, message indexes,
//! summary); and the same messages rewritten with other writer settings, for all channels and
//! for a subset of topics (`--variants`; `--topics a,b,...`: e.g. the five channels the JSON
//! file had); `--fields`: what each field of our own messages costs; `--bits`: the doubles of
//! our own messages rounded to fewer mantissa bits (`[record] mcap_mantissa_bits`; from a file
//! recorded with all 52, since bits a file has dropped cannot come back).
//!
//! ```sh
//! cargo run --release -p sim --example mcap_size -- out/paper_passivity/recording.mcap \
//!     --topics /plant/state,/arm_ctrl/command,/base_ctrl/command,/passivity/command,/errors
//! ```
//!
//! The "columnar" column is a lower bound for what a general compressor makes of a channel's
//! values when they are laid out by field and byte plane (every message's byte `i` together,
//! zstd level 19 over the whole run): MCAP's chunks of whole messages cannot hold that layout,
//! so it says how much of the size is the values' own entropy rather than the layout.
#![allow(clippy::print_stdout)]

use anyhow::{Context, Result};
use mcap::{Compression, Message, WriteOptions};
use std::collections::BTreeMap;
use std::io::Cursor;

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let file = args
        .first()
        .context("usage: mcap_size FILE [--topics a,b,...]")?;
    let subset: Option<Vec<String>> = args
        .iter()
        .position(|a| a == "--topics")
        .and_then(|i| args.get(i + 1))
        .map(|s| s.split(',').map(str::to_string).collect());
    let bytes = std::fs::read(file).with_context(|| format!("reading {file}"))?;
    let messages: Vec<Message> = mcap::MessageStream::new(&bytes)?.collect::<Result<_, _>>()?;
    println!("{file}: {} bytes, {} messages", bytes.len(), messages.len());
    parts(&bytes)?;
    channels(&messages)?;
    entropy(&messages)?;
    if args.iter().any(|a| a == "--fields") {
        fields(&messages)?;
    }
    if args.iter().any(|a| a == "--bits") {
        mantissa_bits(&messages, subset.as_deref())?;
    }
    if !args.iter().any(|a| a == "--variants") {
        return Ok(());
    }
    println!(
        "\nrewritten (all channels{}):",
        if subset.is_some() { " / subset" } else { "" }
    );
    println!("{:<34} {:>12} {:>12}", "settings", "all", "subset");
    for (name, options) in variants() {
        let all = rewrite(&messages, |_| true, options.clone())?;
        let sub = match &subset {
            Some(s) => rewrite(
                &messages,
                |m| s.iter().any(|t| *t == m.channel.topic),
                options,
            )?
            .to_string(),
            None => "-".into(),
        };
        println!("{name:<34} {all:>12} {sub:>12}");
    }
    Ok(())
}

/// The file's records by kind: chunks (compressed and not), message indexes, the rest.
fn parts(bytes: &[u8]) -> Result<()> {
    let summary = mcap::Summary::read(bytes)?.context("no summary section")?;
    let (mut chunk, mut compressed, mut raw, mut index) = (0u64, 0u64, 0u64, 0u64);
    for c in &summary.chunk_indexes {
        chunk += c.chunk_length;
        compressed += c.compressed_size;
        raw += c.uncompressed_size;
        index += c.message_index_length;
    }
    let n = summary.chunk_indexes.len();
    println!(
        "{n} chunks: {chunk} bytes ({compressed} compressed from {raw}, {:.2}:1), \
         message indexes {index} bytes, the rest {} bytes",
        raw as f64 / compressed.max(1) as f64,
        bytes.len() as u64 - chunk - index
    );
    Ok(())
}

/// Per channel: messages, payload bytes, the channel alone in a file at the recorder's
/// settings, and the columnar bound.
fn channels(messages: &[Message]) -> Result<()> {
    let mut topics: BTreeMap<u16, (&str, u64, u64)> = BTreeMap::new();
    for m in messages {
        let e = topics
            .entry(m.channel.id)
            .or_insert((&m.channel.topic, 0, 0));
        e.1 += 1;
        e.2 += m.data.len() as u64;
    }
    println!(
        "\n{:<20} {:>8} {:>12} {:>8} {:>12} {:>12} {:>12}",
        "topic", "messages", "payload", "B/msg", "alone", "columnar", "xor-prev"
    );
    for (id, (topic, n, payload)) in topics {
        let alone = rewrite(messages, |m| m.channel.id == id, recorder_options())?;
        let planes = columnar(messages.iter().filter(|m| m.channel.id == id), false)?;
        let xor = columnar(messages.iter().filter(|m| m.channel.id == id), true)?;
        println!(
            "{topic:<20} {n:>8} {payload:>12} {:>8.1} {alone:>12} {planes:>12} {xor:>12}",
            payload as f64 / n as f64
        );
    }
    Ok(())
}

/// Per field of our own messages: how much smaller the whole file (recorder's settings) is
/// without it.
fn fields(messages: &[Message]) -> Result<()> {
    use prost::Message as _;
    let whole = rewrite(messages, |_| true, recorder_options())?;
    println!("\nwithout one field (the whole file, {whole} bytes, at the recorder's settings):");
    println!("{:<20} {:<22} {:>10}", "topic", "field", "saves");
    let mut seen = std::collections::BTreeSet::new();
    for m in messages {
        let Some(schema) = m.channel.schema.as_ref() else {
            continue;
        };
        if !schema.name.starts_with("satbot.") || !seen.insert(m.channel.id) {
            continue;
        }
        let set = prost_types::FileDescriptorSet::decode(&schema.data[..])?;
        let message = set
            .file
            .first()
            .and_then(|f| f.message_type.first())
            .context("a schema without a message")?;
        for f in &message.field {
            let number = f.number() as u64;
            let id = m.channel.id;
            let stripped: Vec<Message> = messages
                .iter()
                .map(|x| {
                    let mut x = x.clone();
                    if x.channel.id == id {
                        x.data = std::borrow::Cow::Owned(strip(&x.data, number)?);
                    }
                    Ok(x)
                })
                .collect::<Result<_>>()?;
            let size = rewrite(&stripped, |_| true, recorder_options())?;
            println!(
                "{:<20} {:<22} {:>10}",
                m.channel.topic,
                f.name(),
                whole as i64 - size as i64
            );
        }
    }
    Ok(())
}

/// The file rewritten at the recorder's settings with the doubles of our own messages rounded
/// to each of a few mantissa bit counts (`/tf`'s doubles, in a well-known schema, stay as they
/// are: a bound, slightly above what the recorder writes at those bits).
fn mantissa_bits(messages: &[Message], subset: Option<&[String]>) -> Result<()> {
    println!("\ndoubles rounded (our own messages; /tf as it is):");
    println!(
        "{:<6} {:>14} {:>12} {:>12}",
        "bits", "max rel. err", "all", "subset"
    );
    for bits in [52u32, 44, 36, 32, 28, 24, 20] {
        let changed: Vec<Message> = messages
            .iter()
            .map(|m| {
                let mut m = m.clone();
                if is_own(&m) {
                    m.data = std::borrow::Cow::Owned(rounded(&m.data, bits)?);
                }
                Ok(m)
            })
            .collect::<Result<_>>()?;
        let all = rewrite(&changed, |_| true, recorder_options())?;
        let sub = match subset {
            Some(s) => rewrite(
                &changed,
                |m| s.iter().any(|t| *t == m.channel.topic),
                recorder_options(),
            )?
            .to_string(),
            None => "-".into(),
        };
        println!(
            "{bits:<6} {:>14.3e} {all:>12} {sub:>12}",
            sim::max_relative_error(bits)
        );
    }
    Ok(())
}

/// Whether a message is one of ours (schema `satbot.*`, flat), not a well-known one.
fn is_own(m: &Message) -> bool {
    m.channel
        .schema
        .as_ref()
        .is_some_and(|s| s.name.starts_with("satbot."))
}

/// A flat message with every double rounded to `bits` mantissa bits.
fn rounded(data: &[u8], bits: u32) -> Result<Vec<u8>> {
    let mut out = data.to_vec();
    for f in walk(data)?.into_iter().filter(|f| matches!(f.wire, 1 | 2)) {
        for c in out[f.value].chunks_exact_mut(8) {
            let mut b = [0u8; 8];
            b.copy_from_slice(c);
            let v = sim::round_mantissa(f64::from_le_bytes(b), bits);
            c.copy_from_slice(&v.to_le_bytes());
        }
    }
    Ok(out)
}

/// The doubles of our own messages by byte (0: the lowest mantissa byte, 7: sign and top of
/// the exponent): order-0 entropy in bits of each byte over the run, of the value and of the
/// value XOR the same field's in the message before. 8 bits is noise that no lossless coder
/// of the byte alone can shorten.
fn entropy(messages: &[Message]) -> Result<()> {
    println!("\nentropy of the doubles' bytes (bits; byte 0 lowest mantissa ... 7 sign/exponent):");
    let mut by_topic: BTreeMap<&str, Vec<Vec<u64>>> = BTreeMap::new();
    for m in messages {
        if is_own(m) {
            by_topic
                .entry(&m.channel.topic)
                .or_default()
                .push(doubles(&m.data)?);
        }
    }
    for (topic, rows) in by_topic {
        for xor in [false, true] {
            let mut counts = [[0u64; 256]; 8];
            for (k, row) in rows.iter().enumerate() {
                for (i, v) in row.iter().enumerate() {
                    let prev = match k {
                        k if xor && k > 0 => rows[k - 1].get(i).copied().unwrap_or(0),
                        _ => 0,
                    };
                    for (b, c) in counts.iter_mut().enumerate() {
                        c[((v ^ prev) >> (8 * b)) as usize & 0xff] += 1;
                    }
                }
            }
            let bits: Vec<f64> = counts.iter().map(shannon).collect();
            let doubles = rows.iter().map(Vec::len).sum::<usize>();
            println!(
                "{topic:<20} {:<6} {} = {:.2} bytes/double, {doubles} doubles",
                if xor { "xor" } else { "value" },
                bits.iter()
                    .map(|b| format!("{b:4.2}"))
                    .collect::<Vec<_>>()
                    .join(" "),
                bits.iter().sum::<f64>() / 8.0
            );
        }
    }
    Ok(())
}

fn shannon(counts: &[u64; 256]) -> f64 {
    let n = counts.iter().sum::<u64>() as f64;
    counts
        .iter()
        .filter(|&&c| c > 0)
        .map(|&c| {
            let p = c as f64 / n;
            -p * p.log2()
        })
        .sum()
}

/// The doubles of a flat message (64-bit fields and packed arrays), as bits.
fn doubles(data: &[u8]) -> Result<Vec<u64>> {
    let mut out = Vec::new();
    for f in walk(data)? {
        if matches!(f.wire, 1 | 2) {
            out.extend(data[f.value].chunks_exact(8).map(|c| {
                let mut b = [0u8; 8];
                b.copy_from_slice(c);
                u64::from_le_bytes(b)
            }));
        }
    }
    Ok(out)
}

/// A protobuf message without field `number` (top level).
fn strip(data: &[u8], number: u64) -> Result<Vec<u8>> {
    let mut out = Vec::with_capacity(data.len());
    for f in walk(data)?.into_iter().filter(|f| f.number != number) {
        out.extend_from_slice(&data[f.whole]);
    }
    Ok(out)
}

/// One top-level field of a protobuf message: number, wire type, where its value and the
/// whole field (key included) are.
struct Field {
    number: u64,
    wire: u64,
    value: std::ops::Range<usize>,
    whole: std::ops::Range<usize>,
}

/// The top-level fields of a protobuf message, by the wire format alone.
fn walk(data: &[u8]) -> Result<Vec<Field>> {
    let (mut out, mut i) = (Vec::new(), 0);
    while i < data.len() {
        let start = i;
        let key = varint(data, &mut i)?;
        let value = match key & 7 {
            0 => {
                let s = i;
                varint(data, &mut i)?;
                s..i
            }
            1 => i..i + 8,
            2 => {
                let n = usize::try_from(varint(data, &mut i)?)?;
                i..i + n
            }
            5 => i..i + 4,
            w => anyhow::bail!("wire type {w} at byte {start}"),
        };
        anyhow::ensure!(
            value.end <= data.len(),
            "field at byte {start} runs past the message"
        );
        i = value.end;
        out.push(Field {
            number: key >> 3,
            wire: key & 7,
            value,
            whole: start..i,
        });
    }
    Ok(out)
}

fn varint(data: &[u8], i: &mut usize) -> Result<u64> {
    let mut v = 0u64;
    for shift in (0..64).step_by(7) {
        let b = *data.get(*i).context("a varint runs past the message")?;
        *i += 1;
        v |= u64::from(b & 0x7f) << shift;
        if b < 0x80 {
            return Ok(v);
        }
    }
    anyhow::bail!("a varint longer than 10 bytes")
}

/// The recorder's settings (`McapRecorder::new`).
fn recorder_options() -> WriteOptions {
    WriteOptions::new()
        .compression(Some(Compression::Zstd))
        .compression_level(sim::ZSTD_LEVEL)
        .compression_threads(0)
        .chunk_size(Some(sim::CHUNK_BYTES))
}

/// Writer settings to compare (name, options). Without message indexes is a measure only:
/// Foxglove's indexed reader refuses such a file (README, "The MCAP file").
fn variants() -> Vec<(String, WriteOptions)> {
    let base = recorder_options;
    let mut v = vec![
        ("recorder's".to_string(), base()),
        (
            "no message indexes".to_string(),
            base().emit_message_indexes(false),
        ),
    ];
    for level in [1, 3, 6, 9, 19] {
        let options = base().compression_level(level);
        v.push((format!("zstd {level}"), options.clone()));
        v.push((
            format!("zstd {level}, no msg idx"),
            options.emit_message_indexes(false),
        ));
    }
    for kib in [1024u64, 4096] {
        let options = base().compression_level(3).chunk_size(Some(kib * 1024));
        v.push((format!("zstd 3, {kib} KiB"), options));
    }
    v.push(("uncompressed".to_string(), base().compression(None)));
    v
}

/// Bytes of a file holding the messages `keep` selects, written with `options`.
fn rewrite(
    messages: &[Message],
    keep: impl Fn(&Message) -> bool,
    options: WriteOptions,
) -> Result<u64> {
    let mut w = options.create(Cursor::new(Vec::new()))?;
    for m in messages.iter().filter(|m| keep(m)) {
        w.write(m)?;
    }
    w.finish()?;
    Ok(w.into_inner().into_inner().len() as u64)
}

/// zstd level 19 over the messages' bytes by byte position (messages of equal length; the
/// others after them as they are); with `xor`, each byte XOR the same byte of the message
/// before (what a predictor that guesses "as last period" leaves of smooth values).
fn columnar<'a>(messages: impl Iterator<Item = &'a Message<'a>>, xor: bool) -> Result<u64> {
    let all: Vec<&[u8]> = messages.map(|m| m.data.as_ref()).collect();
    let len = all.first().map_or(0, |d| d.len());
    let same: Vec<&[u8]> = all.iter().copied().filter(|d| d.len() == len).collect();
    let mut planes = Vec::new();
    for i in 0..len {
        planes.extend(same.iter().enumerate().map(|(k, d)| match k {
            k if xor && k > 0 => d[i] ^ same[k - 1][i],
            _ => d[i],
        }));
    }
    for d in all.iter().filter(|d| d.len() != len) {
        planes.extend_from_slice(d);
    }
    Ok(zstd::bulk::compress(&planes, 19)?.len() as u64)
}
