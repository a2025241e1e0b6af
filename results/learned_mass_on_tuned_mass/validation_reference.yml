return: -24.22644940357949
E_tot: 32.50221981541773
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
  return: -11.187603335206623
  E_tot: 27.645208241783198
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
  source: results/tuned_mass/schedule.json
