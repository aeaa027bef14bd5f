# Roads the evaluation suite (configs/eval.yml) never shows: other ISO 8608 classes (A, the smoothest, and
# E, rougher than anything trained on: the training mix is classes A–D), other speeds (15, 25 and 35 m/s;
# training draws 10–30 m/s) and other profile seeds. `evaluate.py --suite configs/eval_unseen.yml` reports
# how a policy tuned or trained on the usual roads generalises.
seeds: [9101, 9102, 9103]
duration: 10.0
scenarios:
  iso-A-25: {type: iso8608, road_class: A, speed: 25.0}
  iso-B-35: {type: iso8608, road_class: B, speed: 35.0}
  iso-C-15: {type: iso8608, road_class: C, speed: 15.0}
  iso-C-25: {type: iso8608, road_class: C, speed: 25.0}
  iso-D-15: {type: iso8608, road_class: D, speed: 15.0}
  iso-E-15: {type: iso8608, road_class: E, speed: 15.0}
