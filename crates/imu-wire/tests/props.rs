//! Property tests: random frame streams, chunked at random boundaries.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use common::*;
use imu_wire::{Decoder, Encoder};
use proptest::prelude::*;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// 256 cases from a fixed seed, the same on every run. A CRC-16 passes random bytes once in 65536, so a
/// random stream of damaged frames now and then holds a frame the decoder rightly accepts: with random seeds
/// `corruption_loses_only_touched_frames` failed about once in 20000 cases (a CI run failed so), even after
/// it redraws each garbage-and-frame unit that decodes wrongly alone (a damaged length can still reach a
/// lucky window in the next unit). `tests/fuzz.rs` counts those false accepts over 64 MiB instead.
fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 256,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x1A0_1AB),
        ..ProptestConfig::default()
    }
}

/// The frames a fresh decoder finds in `bytes`, fed at once.
fn decode_alone(bytes: &[u8]) -> Vec<Key> {
    let mut dec = Decoder::new();
    let mut got = Vec::new();
    dec.feed(bytes, |e| got.push(key(&e)));
    dec.finish(|e| got.push(key(&e)));
    got
}

proptest! {
    #![proptest_config(config())]

    /// An untouched stream decodes bit-exact, whatever the chunking, with no error counted.
    #[test]
    fn untouched_stream_is_bit_exact(seed in any::<u64>(), n in 1usize..300, seq0 in any::<u16>(), max_chunk in 1usize..200) {
        let mut rng = StdRng::seed_from_u64(seed);
        let mut enc = Encoder::with_seq(seq0);
        let mut bytes = Vec::new();
        let mut expected = Vec::new();
        for _ in 0..n {
            let (f, k) = random_frame(&mut rng, &mut enc);
            bytes.extend_from_slice(&f);
            expected.push(k);
        }
        let mut dec = Decoder::new();
        let got: Vec<Key> = feed_chunked(&mut dec, &bytes, &mut rng, max_chunk).iter().map(key).collect();
        prop_assert_eq!(&got, &expected);
        let s = *dec.stats();
        prop_assert_eq!((s.crc_failures, s.resyncs, s.garbage_bytes, s.seq_gaps, s.seq_restarts, s.truncated_bytes), (0, 0, 0, 0, 0, 0));
        prop_assert_eq!(s.frames(), n as u64);
        prop_assert_eq!(s.accounted_bytes(), bytes.len() as u64);
    }

    /// Any bytes at all: no panic, every byte accounted for.
    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..4096), seed in any::<u64>(), max_chunk in 1usize..300) {
        let mut rng = StdRng::seed_from_u64(seed);
        let mut dec = Decoder::new();
        feed_chunked(&mut dec, &bytes, &mut rng, max_chunk);
        prop_assert_eq!(dec.stats().bytes, bytes.len() as u64);
        prop_assert_eq!(dec.stats().accounted_bytes(), bytes.len() as u64);
    }

    /// Byte changes inside frames and garbage between frames: only the touched frames are lost,
    /// the decoder resynchronises on the next frame, and the gaps are counted.
    #[test]
    fn corruption_loses_only_touched_frames(seed in any::<u64>(), n in 2usize..200, max_chunk in 1usize..200, p_touch in 0.0f64..0.5) {
        let mut rng = StdRng::seed_from_u64(seed);
        let mut enc = Encoder::new();
        let mut bytes = Vec::new();
        let mut all = Vec::new();
        let mut untouched = Vec::new();
        let mut touched = 0u64;
        for _ in 0..n {
            let (frame, k) = random_frame(&mut rng, &mut enc);
            let touch = rng.random_bool(p_touch);
            // Garbage and the frame (touched or not), redrawn until they decode alone as intended: a
            // planted header's random CRC matches once in 65536, and what it then frames is a valid
            // frame the decoder must accept (CI drew one: a Status frame inside the garbage).
            let unit = loop {
                let mut u = Vec::new();
                if rng.random_bool(0.1) {
                    let len = rng.random_range(1..40);
                    u.extend(garbage(&mut rng, len));
                }
                let mut f = frame.clone();
                if touch {
                    let at = rng.random_range(0..f.len());
                    f[at] ^= rng.random_range(1..=255u8);
                }
                u.extend_from_slice(&f);
                if decode_alone(&u) == if touch { vec![] } else { vec![k] } {
                    break u;
                }
            };
            if touch {
                touched += 1;
            } else {
                untouched.push(k);
            }
            all.push(k);
            bytes.extend_from_slice(&unit);
        }
        let mut dec = Decoder::new();
        let got: Vec<Key> = feed_chunked(&mut dec, &bytes, &mut rng, max_chunk).iter().map(key).collect();
        prop_assert_eq!(&got, &untouched, "exactly the untouched frames, in order");
        prop_assert!(is_subsequence(&got, &all));
        let s = *dec.stats();
        prop_assert_eq!(s.frames(), untouched.len() as u64);
        prop_assert!(s.resyncs <= touched + n as u64);
        prop_assert_eq!(s.accounted_bytes(), bytes.len() as u64);
        // Each run of lost frames between two decoded ones is one gap of that many frames.
        let lost_between: u64 = got.windows(2).map(|w| {
            let seq = |k: &Key| match *k { Key::Data(s, _) | Key::Config(s, _) | Key::Status(s, _) | Key::Baro(s, _) => s, Key::Text => 0 };
            (seq(&w[1]).wrapping_sub(seq(&w[0])) - 1) as u64
        }).sum();
        prop_assert_eq!(s.frames_lost, lost_between);
    }
}

proptest! {
    #![proptest_config(config())]

    /// SI -> counts -> SI stays within half a count for every range, and saturates outside it.
    #[test]
    fn si_round_trip_every_range(a in 0u8..4, g in 0u8..4, bits16 in any::<bool>(), asa in proptest::array::uniform3(0u8..=255),
                                 acc in proptest::array::uniform3(-1.2f64..1.2), gyr in proptest::array::uniform3(-1.2f64..1.2),
                                 mag in proptest::array::uniform3(-1.0f64..1.0), temp in -40.0f64..85.0, dt in 0.0f64..0.065) {
        use imu_wire::{AccelRange, Config, GyroRange, MagResolution, SiSample};
        let cfg = Config {
            accel_range: AccelRange::from_code(a).unwrap(),
            gyro_range: GyroRange::from_code(g).unwrap(),
            mag_resolution: if bits16 { MagResolution::Bits16 } else { MagResolution::Bits14 },
            asa,
            ..Config::default()
        };
        let fs_acc = cfg.accel_range.full_scale_g() * imu_wire::si::STANDARD_GRAVITY;
        let fs_gyr = cfg.gyro_range.full_scale_dps() * imu_wire::si::RAD_PER_DEG;
        // Magnetometer within 1000 uT per axis (inside the 4912 uT range at any ASA).
        let si = SiSample {
            dt_s: Some(dt),
            acc: acc.map(|x| x * fs_acc),
            gyr: gyr.map(|x| x * fs_gyr),
            mag: Some(mag.map(|x| x * 1000.0)),
            mag_fresh: true,
            mag_overflow: false,
            temp_c: Some(temp),
        };
        let raw = cfg.from_si(&si);
        let back = cfg.to_si(&raw);
        for i in 0..3 {
            let (lo, hi) = (i16::MIN as f64 * cfg.acc_scale(), i16::MAX as f64 * cfg.acc_scale());
            let want = si.acc[i].clamp(lo, hi);
            prop_assert!((back.acc[i] - want).abs() <= cfg.acc_scale() / 2.0 + 1e-9, "acc {} vs {}", back.acc[i], si.acc[i]);
            let (lo, hi) = (i16::MIN as f64 * cfg.gyr_scale(), i16::MAX as f64 * cfg.gyr_scale());
            let want = si.gyr[i].clamp(lo, hi);
            prop_assert!((back.gyr[i] - want).abs() <= cfg.gyr_scale() / 2.0 + 1e-12);
        }
        // Magnetometer axes: MPU x = AK y, MPU y = AK x, MPU z = -AK z.
        let m = back.mag.unwrap();
        let scale = [cfg.mag_scale(1), cfg.mag_scale(0), cfg.mag_scale(2)];
        for i in 0..3 {
            let max = cfg.mag_resolution.max_count() as f64 * scale[i];
            let want = si.mag.unwrap()[i].clamp(-max, max);
            prop_assert!((m[i] - want).abs() <= scale[i] / 2.0 + 1e-9, "mag {i}: {} vs {}", m[i], want);
        }
        prop_assert!((back.temp_c.unwrap() - temp).abs() <= 0.5 / 333.87 + 1e-12);
        prop_assert!((back.dt_s.unwrap() - dt).abs() <= 0.5e-6 + 1e-12);
    }
}
