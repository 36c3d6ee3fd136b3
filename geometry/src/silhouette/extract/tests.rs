use super::*;
use crate::Mesh;
use crate::procedural;
use crate::silhouette::OpenMeshPolicy;
use glam::Vec3;

/// The bandwidth probe reads every element it claims to: its value is the wrapping sum
/// of the bit patterns of the five plane arrays (low half) and of the twins (high
/// half), summed here one element at a time. 20 faces (60 twins) leave a remainder to
/// the eight-lane loops; 80 to 1 280 faces leave none. Which lane an element goes to
/// does not change the total (only how the loop vectorises), so the lane index is not
/// checked.
#[test]
fn the_bandwidth_probe_sums_every_array_it_streams() {
    for level in 0..4 {
        let mesh = procedural::icosphere(level, 1.3).unwrap();
        let caster = Caster::new(&mesh, OpenMeshPolicy::Reject).unwrap();
        let p = &caster.planes;
        let mut planes = 0u32;
        for xs in [&p.nx, &p.ny, &p.nz, &p.d, &p.bound] {
            assert_eq!(xs.len(), caster.face_count());
            for x in xs.iter() {
                planes = planes.wrapping_add(x.to_bits());
            }
        }
        let twins = caster.twins.iter().fold(0u32, |a, &t| a.wrapping_add(t));
        assert_eq!(
            caster.bandwidth_probe(),
            u64::from(planes) | (u64::from(twins) << 32),
            "level {level}"
        );
    }
}

/// A flat grid of `w × h` unit squares facing +z (open: Doom's rule), its faces
/// shuffled within runs of `window` faces.
fn shuffled_grid(w: u32, h: u32, window: usize, seed: u64) -> Mesh {
    let mut p = Vec::new();
    for j in 0..=h {
        for i in 0..=w {
            p.push(Vec3::new(i as f32, j as f32, 0.0));
        }
    }
    let v = |i: u32, j: u32| j * (w + 1) + i;
    let mut t = Vec::new();
    for j in 0..h {
        for i in 0..w {
            t.push([v(i, j), v(i + 1, j), v(i + 1, j + 1)]);
            t.push([v(i, j), v(i + 1, j + 1), v(i, j + 1)]);
        }
    }
    let mut rng = gnomon_shadowmath::rng::SplitMix64::new(seed);
    for run in t.chunks_mut(window) {
        for k in (1..run.len()).rev() {
            let r = (rng.next_f32() * (k + 1) as f32) as usize;
            run.swap(k, r.min(k));
        }
    }
    Mesh::new(p, t).unwrap()
}

/// The words the pair loop must visit, from the facing bits and the twins: each word
/// with a light-facing face, unless all its faces face the light, and so do all faces
/// of each of its blocks' neighbours, of which it has at most `MAX_BLOCK_NEIGHBOURS`.
fn words_to_visit(caster: &Caster, words: &[u64]) -> (usize, Vec<usize>) {
    let faces = caster.face_count();
    let blocks = faces.div_ceil(64);
    let full = |b: usize| words[b].count_ones() as usize == (faces - 64 * b).min(64);
    let neighbours: Vec<usize> = (0..blocks)
        .map(|b| {
            let mut n: Vec<u32> = caster.twins[3 * 64 * b..3 * (64 * b + 64).min(faces)]
                .iter()
                .map(|&t| t / 64)
                .filter(|&o| o as usize != b)
                .collect();
            n.sort_unstable();
            n.dedup();
            n.len()
        })
        .collect();
    let visit = (0..blocks)
        .filter(|&b| {
            let mut skip = full(b) && neighbours[b] <= super::super::caster::MAX_BLOCK_NEIGHBOURS;
            for &t in &caster.twins[3 * 64 * b..3 * (64 * b + 64).min(faces)] {
                skip &= full(t as usize / 64);
            }
            words[b] != 0 && !skip
        })
        .count();
    (visit, neighbours)
}

/// The pair loop visits exactly the words it cannot skip (`words_to_visit`), in the
/// linear and the parallel path. On a shuffled flat grid lit from above every word is
/// full, so the words visited are the blocks with more than twelve neighbours; blocks
/// with exactly twelve and with more are there, and the last word holds 16 faces. On
/// an icosphere, under lights from several sides. (Visiting more words gives the same
/// edges more slowly: the linear path's speed in BENCHMARKS.md rests on the skip.)
#[test]
fn the_pair_loop_visits_exactly_the_words_it_cannot_skip() {
    let grid = shuffled_grid(40, 25, 300, 3);
    let sphere = procedural::icosphere(5, 1.0).unwrap();
    let cases = [
        (&grid, OpenMeshPolicy::DoomBoundary, true),
        (&sphere, OpenMeshPolicy::Reject, false),
    ];
    let mut s = Silhouette::new();
    for (mesh, policy, is_grid) in cases {
        let caster = Caster::new(mesh, policy).unwrap();
        let lights = if is_grid {
            vec![
                VolumeLight::Point(Vec3::new(20.0, 12.0, 5.0)),
                VolumeLight::Directional {
                    toward_light: Vec3::new(0.1, 0.2, 1.0),
                },
            ]
        } else {
            vec![
                VolumeLight::Point(Vec3::new(0.3, 1.0, 0.2) * 3.0),
                VolumeLight::Point(Vec3::new(-2.0, 0.4, 1.0)),
                VolumeLight::Directional {
                    toward_light: Vec3::new(0.5, -1.0, 0.3),
                },
            ]
        };
        for light in lights {
            caster.silhouette(light, &mut s).unwrap();
            let (visit, neighbours) = words_to_visit(&caster, &s.facing.words);
            assert_eq!(s.words_visited(), visit, "{light:?}");
            #[cfg(feature = "parallel")]
            {
                let mut p = Silhouette::new();
                caster.silhouette_split(light, &mut p).unwrap();
                assert_eq!(p.words_visited(), visit, "split, {light:?}");
            }
            if is_grid {
                assert_eq!(caster.face_count() % 64, 16);
                assert!(s.facing.words.iter().all(|&w| w != 0));
                let crowded = neighbours.iter().filter(|&&n| n > 12).count();
                assert_eq!(visit, crowded);
                assert!(crowded > 0 && neighbours.contains(&12), "{neighbours:?}");
            } else {
                assert!(visit > 0 && visit < s.facing.words.len() / 2, "{visit}");
            }
        }
    }
}

/// `silhouette_parallel` runs the split from `PARALLEL_MIN_FACES` faces on (exactly
/// 40 000 included) with one run of words per rayon thread, and the linear path below
/// it (which leaves the per-run buffers untouched), with the same edges.
#[cfg(feature = "parallel")]
#[test]
fn silhouette_parallel_splits_from_the_threshold_into_one_run_per_thread() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(4)
        .build()
        .unwrap();
    let light = VolumeLight::Point(Vec3::new(0.3, 1.0, 0.2) * 4.0);
    for (segments, runs) in [(99, 0), (100, 4), (128, 4)] {
        let torus = procedural::torus(1.0, 0.4, 2 * segments, 100).unwrap();
        let caster = Caster::new(&torus, OpenMeshPolicy::Reject).unwrap();
        assert_eq!(caster.face_count(), 400 * segments as usize);
        let mut p = Silhouette::new();
        pool.install(|| caster.silhouette_parallel(light, &mut p))
            .unwrap();
        assert_eq!(p.chunks.len(), runs, "{} faces", caster.face_count());
        let words = caster.face_count().div_ceil(64);
        let part = pool.install(|| parallel_part_words(words));
        assert_eq!(part, words.div_ceil(4));
        let mut s = Silhouette::new();
        caster.silhouette(light, &mut s).unwrap();
        assert_eq!(p.edges(), s.edges());
    }
}
