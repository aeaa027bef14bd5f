# The evaluation suite of evaluate.py. Its roads are never seen by training (validation roads are
# training-sampler roads with seed 424242) or by tuning (seed 7): the ISO scenarios here are
# independent per-seed ISO 8608 profiles, generated from these evaluation seeds.
seeds: [9001, 9002, 9003]
duration: 10.0  # s per episode (1000 control steps)
scenarios:
  paper-harmonic: {type: harmonic, amplitude: 0.1, frequency: 1.0}
  paper-step: {type: step, height: 0.1, time: 0.0}
  bump: {type: bump, height: 0.05, length: 2.0, speed: 10.0, start: 1.0}
  iso-B-10: {type: iso8608, road_class: B, speed: 10.0}
  iso-B-20: {type: iso8608, road_class: B, speed: 20.0}
  iso-B-30: {type: iso8608, road_class: B, speed: 30.0}
  iso-C-10: {type: iso8608, road_class: C, speed: 10.0}
  iso-C-20: {type: iso8608, road_class: C, speed: 20.0}
  iso-C-30: {type: iso8608, road_class: C, speed: 30.0}
  iso-D-10: {type: iso8608, road_class: D, speed: 10.0}
  iso-D-20: {type: iso8608, road_class: D, speed: 20.0}
  iso-D-30: {type: iso8608, road_class: D, speed: 30.0}
