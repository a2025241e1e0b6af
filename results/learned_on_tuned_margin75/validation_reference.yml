return: -24.22647553176729
E_tot: 32.502245943393895
safety_stop: 0.0
holes_drilled: 3.0
operators:
- 985062
- 926978
- 907524
- 981327
- 950362
- 972949
- 955991
- 981585
- 939414
- 903358
- 984657
- 986317
base:
  return: -18.782154796745214
  E_tot: 28.62692586824427
  safety_stop: 0.0
  holes_drilled: 3.0
  operators:
  - 985062
  - 926978
  - 907524
  - 981327
  - 950362
  - 972949
  - 955991
  - 981585
  - 939414
  - 903358
  - 984657
  - 986317
  source: results/tuned_damping/schedule.json
