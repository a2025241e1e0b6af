return: -38.13147553176114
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
  return: -32.08673813007382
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
