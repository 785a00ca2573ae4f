//! The match log (thesis §6.1.1): writing messages as the station records
//! them (protobuf, zstd chunks, indexes), opening a log, and seeking to a
//! time and decoding every channel's newest message, as the log player's
//! slider does. The messages are the synthetic five-robot team's
//! (log/synth.rs), passed through the team codec.
//!
//! `cargo bench -p touchline-net --bench log`

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::io::Cursor;
use std::time::{Duration, Instant};
use touchline_net::log::message::LogRecord;
use touchline_net::log::reader::LogReader;
use touchline_net::log::synth::{SynthParams, SyntheticMatch};
use touchline_net::log::writer::{LogWriter, WriterOptions};

/// The station's live recording: zstd 3, 1 MiB chunks.
const OPTIONS: WriterOptions = WriterOptions { zstd_level: 3, chunk_bytes: 1 << 20 };
/// Minutes of match in the seek benchmark's log.
const SEEK_LOG_MINUTES: f64 = 10.0;

fn records(seconds: f64) -> Vec<LogRecord> {
    let params = SynthParams::MSL_FIVE;
    let mut synth = SyntheticMatch::new(params, 1);
    let steps = (seconds / params.period_s).round() as u64;
    let mut out = Vec::new();
    for k in 0..steps {
        let t = 1_700_000_000_000_000_000 + k * (params.period_s * 1e9) as u64;
        out.extend(synth.step().iter().map(|m| LogRecord::new(m, t, t - 2_000_000)));
    }
    out
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("log");
    let minute = records(60.0);
    g.bench_function("write_message", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            let mut done = 0;
            while done < iters {
                let mut w = LogWriter::new(Cursor::new(Vec::new()), OPTIONS).unwrap();
                let t = Instant::now();
                for r in minute.iter().take((iters - done) as usize) {
                    w.write(r).unwrap();
                    done += 1;
                }
                black_box(w.finish().unwrap());
                total += t.elapsed();
            }
            total
        })
    });

    let log = {
        let mut w = LogWriter::new(Cursor::new(Vec::new()), OPTIONS).unwrap();
        for r in records(SEEK_LOG_MINUTES * 60.0) {
            w.write(&r).unwrap();
        }
        w.finish().unwrap().into_inner()
    };
    g.bench_function("open_10_min", |b| b.iter(|| black_box(LogReader::from_bytes(log.clone()).unwrap())));
    let mut reader = LogReader::from_bytes(log.clone()).unwrap();
    let (start, end) = (reader.start_ns().unwrap(), reader.end_ns().unwrap());
    // Times spread over the log in a fixed scrambled order, like a dragged slider.
    let mut k: u64 = 0;
    g.bench_function("seek_10_min", |b| {
        b.iter(|| {
            k = k.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let t = start + (k >> 11) % (end - start);
            black_box(reader.seek(t).unwrap())
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
